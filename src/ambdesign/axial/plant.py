"""The axial plant: from physics (eq. 8) and as identified (eq. 10).

Sign convention (the whole project's): z is the rotor's axial displacement
**up** from the nominal pose, which opens the actuator gap; i is the coil
current, positive when it **increases the downward pull**. Linearising the
net axial force ``F_p(z) - m g - F(i, z0 + z)`` (paper eq. 7-8)::

    m z'' = (k_s + k_p) z - k_i i
    G(s) = z(s) / i(s) = -k_i / (m s^2 - (k_s + k_p))

so ``G(0) = +k_i / (k_s + k_p) > 0``: more pull moves the (unstable)
equilibrium *up*. The unstable pole is ``p = sqrt((k_s + k_p) / m)``.

The physics state space uses the states (z [m], z' [m/s]).

An identified model (paper eq. 10, printed as
``10 (s/5027 + 1) / ((0.21 s^2 - 100,000)(s/942 + 1))``) may come with the
other sign (its minus sign was lost in extraction, or its sensor or current
direction differs). It is compared by magnitude, and the design plant uses it
in the project's convention: when its static gain has the opposite sign to
the physics model's, it is negated, and :attr:`PlantResult.identified_sign_flipped`
says so.

References
----------
Yeh et al. (2015), eq. 8 (axial dynamics), eq. 9 (printed physics model
``11.9 / (0.2 s^2 - 114,000)``), eq. 10 (identified model).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ambdesign.errors import DesignError
from ambdesign.lti import StateSpace, tf2ss
from ambdesign.model import Design, TransferFunction

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class PlantResult:
    """The axial plant models and their comparison.

    Attributes
    ----------
    source : {"physics", "identified"}
        Which model is the design plant.
    nominal : StateSpace
        THE design plant: input coil current [A], output rotor position
        up [m], project sign convention.
    physics : StateSpace
        Eq. 8, states (z, z').
    identified : StateSpace or None
        The identified model in the project's sign convention (None when the spec has none).
    mass : float
        m [kg].
    current_gain : float
        k_i [N/A].
    negative_stiffness : float
        k_s [N/m] (actuator).
    passive_stiffness : float
        k_p [N/m] (passive bearings).
    total_stiffness : float
        k_s + k_p [N/m].
    physics_num, physics_den : tuple of float
        Physics transfer function coefficients (display only).
    physics_dcgain : float
        G(0) = k_i / (k_s + k_p) [m/A].
    physics_unstable_pole : float
        sqrt((k_s + k_p) / m) [rad/s] (NaN when k_s + k_p <= 0: no unstable pole).
    identified_num, identified_den : tuple of float or None
        The identified coefficients as given (before any sign change).
    identified_dcgain : float or None
        Its G(0) as given [m/A].
    identified_sign_flipped : bool or None
        True when the identified model was negated to match the physics sign.
    identified_unstable_pole : float or None
        Largest positive real pole of the identified model [rad/s].
    gain_ratio : float or None
        |G_id(0)| / |G_ph(0)|.
    pole_ratio : float or None
        identified / physics unstable pole.
    response_difference : float or None
        Largest relative difference |G_id - G_ph| / |G_ph| over the analysis
        frequency range (sign-aligned).
    response_difference_frequency : float or None
        Where it occurs [Hz].
    """

    source: Literal["physics", "identified"]
    nominal: StateSpace
    physics: StateSpace
    identified: StateSpace | None
    mass: float
    current_gain: float
    negative_stiffness: float
    passive_stiffness: float
    total_stiffness: float
    physics_num: tuple[float, ...]
    physics_den: tuple[float, ...]
    physics_dcgain: float
    physics_unstable_pole: float
    identified_num: tuple[float, ...] | None = None
    identified_den: tuple[float, ...] | None = None
    identified_dcgain: float | None = None
    identified_sign_flipped: bool | None = None
    identified_unstable_pole: float | None = None
    gain_ratio: float | None = None
    pole_ratio: float | None = None
    response_difference: float | None = None
    response_difference_frequency: float | None = None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (SI); state spaces as matrices."""
        out: dict[str, Any] = {}
        for name in self.__dataclass_fields__:
            value = getattr(self, name)
            out[name] = value.to_dict() if isinstance(value, StateSpace) else value
        return out


def physics_plant(mass: float, current_gain: float, total_stiffness: float) -> StateSpace:
    """Eq. 8 as a state space, states (z [m], z' [m/s]), input i [A], output z [m].

    Parameters
    ----------
    mass : float
        m [kg].
    current_gain : float
        k_i [N/A].
    total_stiffness : float
        k_s + k_p [N/m] (positive destabilising).

    Returns
    -------
    StateSpace
        ``z'' = (k_s + k_p)/m z - k_i/m i``.
    """
    A = np.array([[0.0, 1.0], [total_stiffness / mass, 0.0]])
    B = np.array([[0.0], [-current_gain / mass]])
    C = np.array([[1.0, 0.0]])
    return StateSpace(A, B, C, np.zeros((1, 1)))


def _static_gain(tf: TransferFunction) -> float:
    num = np.asarray(tf.num, dtype=float)
    den = np.asarray(tf.den, dtype=float)
    if den[-1] == 0 or num[-1] == 0:
        raise DesignError(
            "expected an identified plant with a finite non-zero static gain (non-zero constant "
            f"terms), instead received num {tf.num!r}, den {tf.den!r}"
        )
    return float(num[-1] / den[-1])


def compare(
    physics_tf: tuple[FloatArray, FloatArray],
    identified: TransferFunction,
    frequency: FloatArray,
) -> dict[str, Any]:
    """Gain, unstable pole and frequency-response difference of two plants.

    Parameters
    ----------
    physics_tf : (num, den)
        Physics coefficients (highest power first).
    identified : TransferFunction
        As given.
    frequency : ndarray, shape (k,)
        Frequencies of the response comparison [Hz].

    Returns
    -------
    dict
        Fields ``identified_*``, ``gain_ratio``, ``pole_ratio``,
        ``response_difference(_frequency)`` of :class:`PlantResult` plus
        ``aligned`` (the sign-aligned identified TransferFunction).
    """
    num_p, den_p = physics_tf
    g_ph = float(num_p[-1] / den_p[-1])
    g_id = _static_gain(identified)
    flipped = (g_id > 0) != (g_ph > 0)
    sign = -1.0 if flipped else 1.0
    aligned = TransferFunction(tuple(sign * x for x in identified.num), tuple(identified.den))
    poles_id = np.roots(np.asarray(identified.den, dtype=float))
    unstable = poles_id[(poles_id.real > 0) & (np.abs(poles_id.imag) <= 1e-9 * np.abs(poles_id))]
    p_id = float(unstable.real.max()) if unstable.size else float("nan")
    poles_ph = np.roots(den_p)
    real_ph = poles_ph[(poles_ph.real > 0) & (np.abs(poles_ph.imag) <= 1e-9 * np.abs(poles_ph))]
    p_ph = float(real_ph.real.max()) if real_ph.size else float("nan")
    s = 2j * np.pi * np.asarray(frequency, dtype=float)
    G_ph = np.polyval(num_p, s) / np.polyval(den_p, s)
    G_id = np.polyval(aligned.num, s) / np.polyval(aligned.den, s)
    diff = np.abs(G_id - G_ph) / np.abs(G_ph)
    k = int(np.argmax(diff))
    return {
        "identified_dcgain": g_id,
        "identified_sign_flipped": bool(flipped),
        "identified_unstable_pole": p_id,
        "gain_ratio": abs(g_id) / abs(g_ph),
        "pole_ratio": p_id / p_ph,
        "response_difference": float(diff[k]),
        "response_difference_frequency": float(frequency[k]),
        "aligned": aligned,
    }


def axial_plant(
    design: Design,
    *,
    current_gain: float,
    negative_stiffness: float,
    passive_stiffness: float,
) -> PlantResult:
    """The axial plant models of a design and the design plant they select.

    Parameters
    ----------
    design : Design
        Mass from ``rotor``, model choice and identified model from ``plant``,
        comparison frequencies from ``analysis``.
    current_gain, negative_stiffness : float
        k_i [N/A] and k_s [N/m] of the actuator at the nominal gap.
    passive_stiffness : float
        k_p [N/m].

    Returns
    -------
    PlantResult

    Raises
    ------
    DesignError
        ``plant.source`` is "identified" but no identified model is given, or
        the identified model has no finite static gain.
    """
    m = design.rotor.mass
    k_tot = negative_stiffness + passive_stiffness
    num_p = np.array([-current_gain])
    den_p = np.array([m, 0.0, -k_tot])
    ph = physics_plant(m, current_gain, k_tot)
    fields: dict[str, Any] = {}
    ident: StateSpace | None = None
    tf = design.plant.identified
    if tf is not None:
        an = design.analysis
        freq = np.geomspace(an.frequency_min, an.frequency_max, min(an.frequency_points, 400))
        fields = compare((num_p, den_p), tf, freq)
        aligned = fields.pop("aligned")
        ident = tf2ss(aligned.num, aligned.den)
        fields["identified_num"] = tuple(float(x) for x in tf.num)
        fields["identified_den"] = tuple(float(x) for x in tf.den)
    if design.plant.source == "identified":
        if ident is None:
            raise DesignError(
                "expected plant.identified when plant.source is 'identified', instead received none"
            )
        nominal = ident
    else:
        nominal = ph
    return PlantResult(
        source=design.plant.source,
        nominal=nominal,
        physics=ph,
        identified=ident,
        mass=m,
        current_gain=current_gain,
        negative_stiffness=negative_stiffness,
        passive_stiffness=passive_stiffness,
        total_stiffness=k_tot,
        physics_num=tuple(float(x) for x in num_p),
        physics_den=tuple(float(x) for x in den_p),
        physics_dcgain=current_gain / k_tot,
        physics_unstable_pole=math.sqrt(k_tot / m) if k_tot > 0 else float("nan"),
        **fields,
    )


def analyse(design: Design, results: Any) -> PlantResult:
    """Analysis entry point "plant"."""
    lin = results["actuator"]
    return axial_plant(
        design,
        current_gain=lin.current_gain,
        negative_stiffness=lin.negative_stiffness,
        passive_stiffness=results["bearings"].axial_instability,
    )
