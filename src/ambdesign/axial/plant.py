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

The design plant is the loop that runs, from the current *command* to the
position. With ``plant.source: physics`` it is eq. 8 behind the coil and
current loop the spec states: the coil obeys ``L di/dt = v - R i`` and the
amplifier drives ``v = R i_c + L w_a (i_c - i)`` (``w_a = 2 pi
current_loop_bandwidth``, 0 for a voltage-mode drive), so
``di/dt = (R/L + w_a)(i_c - i)``: the lag ``r / (s + r)``, ``r = w_a + R/L``
(:func:`coil_lag`; the same coil :mod:`ambdesign.timedomain.liftoff`
integrates). With ``plant.source: identified`` it is the identified model
alone: it was measured from the current command (paper sec. 4.1), so it
holds the coil's lag already (eq. 10's pole at 942 rad/s is the fan's
``R/L = 943`` rad/s, "to account for the additional phase lag").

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
The coil: Kirchhoff's voltage law of an RL circuit, ``L di/dt = v - R i``,
driven by a proportional current loop (the model
:mod:`ambdesign.timedomain.liftoff` integrates and states).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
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
        THE design plant, the loop that runs (module docstring): input the
        coil-current command [A], output rotor position up [m], project sign
        convention. Physics: eq. 8 behind the coil lag (states i [A], z, z'),
        or eq. 8 alone without coil inductance; identified: that model.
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
    coil_rate : float
        ``r = w_a + R/L`` of the coil and current loop [1/s] (0: no coil inductance).
    nominal_note : str
        Which model :attr:`nominal` is and why (the coil counted once).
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
    coil_rate: float = 0.0
    nominal_note: str = ""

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


def coil_rate(design: Design) -> float:
    """Rate of the coil and current loop ``r = w_a + R/L`` [1/s] (0 without inductance).

    ``w_a = 2 pi current_loop_bandwidth``; a voltage-mode drive (``w_a = 0``)
    leaves the coil's own ``R/L`` (module docstring).
    """
    a = design.active_bearing
    if a.coil_inductance <= 0:
        return 0.0
    return 2.0 * math.pi * a.current_loop_bandwidth + a.coil_resistance / a.coil_inductance


def coil_lag(rate: float) -> StateSpace:
    """The unsaturated coil from current command to current, ``r / (s + r)`` (1 when ``r = 0``)."""
    if rate <= 0:
        return StateSpace(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.ones((1, 1)))
    return StateSpace(np.full((1, 1), -rate), np.full((1, 1), rate), np.ones((1, 1)), np.zeros((1, 1)))


def series(first: StateSpace, second: StateSpace) -> StateSpace:
    """``second`` after ``first`` (SISO, continuous): y = second(first(u)).

    States: those of ``first``, then those of ``second``.
    """
    n1, n2 = first.order, second.order
    A = np.block([[first.A, np.zeros((n1, n2))], [second.B @ first.C, second.A]])
    B = np.vstack([first.B, second.B @ first.D])
    C = np.hstack([second.D @ first.C, second.C])
    D = second.D @ first.D
    return StateSpace(A, B, C, D)


def _identified_note(nominal: StateSpace, rate: float) -> str:
    """Says that the identified model holds the coil lag, and whether a pole of it is near the coil rate."""
    note = "the identified plant as measured from the current command (it holds the coil lag)"
    if rate <= 0:
        return note
    poles = np.asarray(nominal.poles())
    near = poles[np.abs(poles.real + rate) < 0.1 * rate] if poles.size else poles
    if near.size:
        return note + (f"; its pole at {abs(near[0].real):.4g} rad/s is the coil's rate "
                       f"{rate:.4g} rad/s, not added again")
    return note + (f"; it has no pole within 10 % of the coil rate {rate:.4g} rad/s, so the "
                   "measurement's amplifier differs from the spec's: check the spec")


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
    num_p, den_p = (np.asarray(x, dtype=float) for x in physics_tf)
    poles_ph = np.roots(den_p)
    return _Identified(identified, np.asarray(frequency, dtype=float)).compare(
        num_p[None, :], den_p[None, :], [poles_ph]
    )[0]


class _Identified:
    """The identified model's side of :func:`compare`, computed once for every variant that shares it.

    Its static gain, unstable pole, sign-aligned model and response depend
    only on the identified coefficients and the frequencies, which a study's
    variants share unless a parameter changes them.
    """

    def __init__(self, identified: TransferFunction, frequency: FloatArray) -> None:
        self.tf = identified
        self.frequency = frequency
        self.gain = _static_gain(identified)
        poles = np.roots(np.asarray(identified.den, dtype=float))
        self.pole = _unstable_pole(poles)
        self.s = 2j * np.pi * frequency
        self._aligned: dict[bool, tuple[TransferFunction, Any, StateSpace | None]] = {}

    def aligned(self, flipped: bool) -> tuple[TransferFunction, Any]:
        """The model in the physics sign and its response at ``frequency``."""
        if flipped not in self._aligned:
            sign = -1.0 if flipped else 1.0
            tf = TransferFunction(tuple(sign * x for x in self.tf.num), tuple(self.tf.den))
            self._aligned[flipped] = (tf, np.polyval(tf.num, self.s) / np.polyval(tf.den, self.s), None)
        tf, response, _ = self._aligned[flipped]
        return tf, response

    def state_space(self, flipped: bool) -> StateSpace:
        """The aligned model's realisation (one object for every variant: it is read-only)."""
        tf, response, ss = self._aligned[flipped]
        if ss is None:
            ss = tf2ss(tf.num, tf.den)
            self._aligned[flipped] = (tf, response, ss)
        return ss

    def compare(self, num_p: FloatArray, den_p: FloatArray, poles_ph: Any) -> list[dict[str, Any]]:
        """:func:`compare` for physics plants stacked along a leading axis.

        Parameters
        ----------
        num_p, den_p : ndarray, shape (n, q), (n, r)
            Physics coefficients, one row per variant.
        poles_ph : sequence of ndarray, length n
            The roots of each ``den_p`` row (``np.roots``).
        """
        G_ph = _polyval_rows(num_p, self.s) / _polyval_rows(den_p, self.s)
        g_ph = [float(num_p[k, -1] / den_p[k, -1]) for k in range(num_p.shape[0])]
        flipped = np.array([(self.gain > 0) != (g > 0) for g in g_ph], dtype=bool)
        G_id = np.empty_like(G_ph)
        for sign in (False, True):
            if np.any(flipped == sign):
                G_id[flipped == sign] = self.aligned(sign)[1]
        diff = np.abs(G_id - G_ph) / np.abs(G_ph)
        worst = np.argmax(diff, axis=1)
        return [
            {
                "identified_dcgain": self.gain,
                "identified_sign_flipped": bool(flipped[k]),
                "identified_unstable_pole": self.pole,
                "gain_ratio": abs(self.gain) / abs(g_ph[k]),
                "pole_ratio": self.pole / _unstable_pole(poles_ph[k]),
                "response_difference": float(diff[k, j]),
                "response_difference_frequency": float(self.frequency[j]),
                "aligned": self.aligned(bool(flipped[k]))[0],
            }
            for k, j in enumerate(worst)
        ]


def _unstable_pole(poles: Any) -> float:
    """Largest positive real pole [rad/s] (NaN when none)."""
    unstable = poles[(poles.real > 0) & (np.abs(poles.imag) <= 1e-9 * np.abs(poles))]
    return float(unstable.real.max()) if unstable.size else float("nan")


def _polyval_rows(p: FloatArray, x: Any) -> Any:
    """``np.polyval(p[k], x)`` for every row k at once (the same Horner steps), shape (n, len(x))."""
    y = np.zeros((p.shape[0], *np.shape(x)), dtype=np.result_type(p, x))
    for j in range(p.shape[1]):
        y = y * x + p[:, j : j + 1]
    return y


def _physics_poles(den: FloatArray) -> list[Any]:
    """``np.roots`` of every row of ``den`` (shape (n, 3), non-zero leading terms), by one stacked solve.

    np.roots takes the eigenvalues of the companion matrix (first row
    ``-den[1:] / den[0]``, ones below the diagonal); the same matrices,
    stacked, give the same eigenvalues. A row with a zero constant term
    (k_s + k_p = 0, which np.roots drops) takes np.roots itself.
    """
    n = den.shape[0]
    A = np.zeros((n, 2, 2))
    A[:, 0, :] = -den[:, 1:] / den[:, :1]
    A[:, 1, 0] = 1.0
    w = np.linalg.eigvals(A) if n else np.zeros((0, 2))
    return [w[k] if den[k, -1] != 0 else np.roots(den[k]) for k in range(n)]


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
    return axial_plant_batch(
        [design],
        current_gains=[current_gain],
        negative_stiffnesses=[negative_stiffness],
        passive_stiffnesses=[passive_stiffness],
    )[0]


def axial_plant_batch(
    designs: Sequence[Design],
    *,
    current_gains: Sequence[float],
    negative_stiffnesses: Sequence[float],
    passive_stiffnesses: Sequence[float],
) -> list[PlantResult]:
    """:func:`axial_plant` of many designs over a leading axis of variants.

    The physics models, their poles and responses are stacked; the
    identified model's side is computed once for the variants that share
    exactly its inputs (coefficients and frequency grid).

    Parameters
    ----------
    designs : sequence of Design, length n
    current_gains, negative_stiffnesses, passive_stiffnesses : sequences of float, length n
        As for :func:`axial_plant`, one per variant.

    Returns
    -------
    list of PlantResult, length n

    Raises
    ------
    DesignError
        As :func:`axial_plant`, for any variant.
    """
    n = len(designs)
    m = np.array([d.rotor.mass for d in designs], dtype=float)
    ki = np.array(current_gains, dtype=float)
    k_tot = np.array(
        [ks + kp for ks, kp in zip(negative_stiffnesses, passive_stiffnesses, strict=True)], dtype=float
    )
    num_p = -ki[:, None]
    den_p = np.stack([m, np.zeros(n), -k_tot], axis=1)
    A = np.zeros((n, 2, 2))
    A[:, 0, 1] = 1.0
    A[:, 1, 0] = k_tot / m
    B = np.zeros((n, 2, 1))
    B[:, 1, 0] = -ki / m
    C, D = np.array([[1.0, 0.0]]), np.zeros((1, 1))
    fields: list[dict[str, Any]] = [{} for _ in range(n)]
    ident: list[StateSpace | None] = [None] * n
    groups: dict[Any, list[int]] = {}
    for k, d in enumerate(designs):
        tf, an = d.plant.identified, d.analysis
        if tf is not None:
            key = (tf.num, tf.den, an.frequency_min, an.frequency_max, an.frequency_points)
            groups.setdefault(key, []).append(k)
    for key, members in groups.items():
        tf = designs[members[0]].plant.identified
        assert tf is not None
        f_min, f_max, points = key[2:]
        side = _Identified(tf, np.geomspace(f_min, f_max, min(points, 400)))
        rows = np.array(members)
        compared = side.compare(num_p[rows], den_p[rows], _physics_poles(den_p[rows]))
        for k, found in zip(members, compared, strict=True):
            ident[k] = side.state_space(found["identified_sign_flipped"])
            found.pop("aligned")
            found["identified_num"] = tuple(float(x) for x in tf.num)
            found["identified_den"] = tuple(float(x) for x in tf.den)
            fields[k] = found
    out = []
    notes: dict[tuple[int, float], str] = {}  # variants sharing an identified model and coil
    for k, d in enumerate(designs):
        ph = StateSpace(A[k], B[k], C, D)
        rate = coil_rate(d)
        if d.plant.source == "identified":
            nominal = ident[k]
            if nominal is None:
                raise DesignError(
                    "expected plant.identified when plant.source is 'identified', instead received none"
                )
            shared = (id(nominal), rate)  # the shared model is alive in ``ident`` while ``notes`` is
            if shared not in notes:
                notes[shared] = _identified_note(nominal, rate)
            note = notes[shared]
        elif rate > 0:
            nominal = series(coil_lag(rate), ph)
            note = f"eq. 8 behind the coil and current loop r / (s + r), r = {rate:.4g} rad/s"
        else:
            nominal = ph
            note = "eq. 8 with the current following the command (no coil inductance)"
        mk, kt, gain = d.rotor.mass, float(k_tot[k]), float(current_gains[k])
        out.append(
            PlantResult(
                source=d.plant.source,
                nominal=nominal,
                physics=ph,
                identified=ident[k],
                mass=mk,
                current_gain=gain,
                negative_stiffness=negative_stiffnesses[k],
                passive_stiffness=passive_stiffnesses[k],
                total_stiffness=kt,
                physics_num=(float(num_p[k, 0]),),
                physics_den=tuple(float(x) for x in den_p[k]),
                physics_dcgain=gain / kt,
                physics_unstable_pole=math.sqrt(kt / mk) if kt > 0 else float("nan"),
                coil_rate=rate,
                nominal_note=note,
                **fields[k],
            )
        )
    return out


# --------------------------------------------------------------------------- consistency

#: Factor by which the spec's total negative stiffness k_s + k_p may be off before an
#: identified model counts as describing another rotor. k_p is the sum of the passive
#: bearings' finite-element (or ring-model) axial instabilities and k_s comes from eq. 7:
#: the fan's bearing I states 26,300 N/m where Earnshaw's 2 k_r gives 16,000 (39 % apart),
#: and eq. 9's printed 114,000 N/m against the printed parameters' 122,000; a factor 1.5
#: covers both. k_i is good to the force law's 3 % (sec. 4, eta fit) and the mass is weighed.
STIFFNESS_FACTOR = 1.5
#: Tolerance on the static gain k_i / (k_s + k_p), a factor either way: that of k_s + k_p.
GAIN_TOLERANCE = STIFFNESS_FACTOR
#: Tolerance on the unstable pole sqrt((k_s + k_p) / m), a factor either way: the square
#: root of that of k_s + k_p (1.22); a mass off by more than 1.5 x shows here.
POLE_TOLERANCE = math.sqrt(STIFFNESS_FACTOR)
#: Largest median relative difference |G_measured - G_identified| / |G_identified| over the
#: lowest decade of the measurement, where the rigid rotor and the coil set the response and
#: the structural modes do not yet (the paper's response matches eq. 10 "except for" its modes,
#: the first at about 200 Hz, sec. 4.1). The bundled eq. 10 and FRF differ there by a median
#: 0.6 % (0.2 % noise, the modes' static part); the fan's physics plant, a model of another
#: gain and pole, by 26 %. 10 %: more than noise and mode tails, less than another rotor.
FRF_TOLERANCE = 0.1


@dataclass(frozen=True, eq=False)
class PlantConsistency:
    """How far the identified model (eq. 10) is from the spec's physics (eq. 8) and measured FRF.

    Ratios are identified / physics, by magnitude (the identified model's sign
    convention is compared separately, :attr:`PlantResult.identified_sign_flipped`).

    Attributes
    ----------
    mass, current_gain, total_stiffness : float
        The spec's m [kg], k_i [N/A], k_s + k_p [N/m].
    identified_dcgain, physics_dcgain : float
        |G(0)| of each [m/A].
    gain_ratio : float
        identified / physics static gain.
    implied_stiffness : float
        ``k_i / |G_id(0)|``: the k_s + k_p that would give the identified static
        gain with the spec's k_i [N/m].
    identified_pole, physics_pole : float or None
        Unstable poles [rad/s] (None: the model has none).
    pole_ratio : float or None
        identified / physics unstable pole (None when either has none).
    implied_mass : float or None
        ``(k_s + k_p) / p_id^2``: the mass that would put the physics pole at
        the identified one with the spec's k_s + k_p [kg].
    frf_difference : float or None
        Median of ``|G_measured - G_id| / |G_id|`` over the lowest decade of
        the measured points (None: no measured response); the measured sign is
        aligned first.
    frf_physics_difference : float or None
        The same of the physics design plant (:attr:`PlantResult.nominal` of
        the physics source: eq. 8 behind the coil lag) against the measurement.
    frf_points : int
        Measured points compared (those of the lowest decade).
    gain_tolerance, pole_tolerance, frf_tolerance : float
        :data:`GAIN_TOLERANCE`, :data:`POLE_TOLERANCE`, :data:`FRF_TOLERANCE`.
    """

    mass: float
    current_gain: float
    total_stiffness: float
    identified_dcgain: float
    physics_dcgain: float
    gain_ratio: float
    implied_stiffness: float
    identified_pole: float | None
    physics_pole: float | None
    pole_ratio: float | None
    implied_mass: float | None
    frf_difference: float | None
    frf_physics_difference: float | None
    frf_points: int
    gain_tolerance: float = GAIN_TOLERANCE
    pole_tolerance: float = POLE_TOLERANCE
    frf_tolerance: float = FRF_TOLERANCE

    @property
    def usage(self) -> dict[str, float]:
        """Each comparison as a fraction of its tolerance (> 1 disagrees).

        ``gain`` and ``pole``: ``|ln ratio| / ln tolerance``; ``frf``:
        ``frf_difference / frf_tolerance``. A pole that only one model has
        is missing here (:attr:`pole_mismatch`).
        """
        out = {"gain": abs(math.log(self.gain_ratio)) / math.log(self.gain_tolerance)}
        if self.pole_ratio is not None:
            out["pole"] = abs(math.log(self.pole_ratio)) / math.log(self.pole_tolerance)
        if self.frf_difference is not None:
            out["frf"] = self.frf_difference / self.frf_tolerance
        return out

    @property
    def pole_mismatch(self) -> bool:
        """One model has an unstable pole and the other none: they describe different rotors."""
        return (self.identified_pole is None) != (self.physics_pole is None)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (SI)."""
        out: dict[str, Any] = {name: getattr(self, name) for name in self.__dataclass_fields__}
        out["usage"] = self.usage
        out["pole_mismatch"] = self.pole_mismatch
        return out


def consistency(p: PlantResult, frf_frequency: FloatArray | None = None,
                frf_response: Any = None) -> PlantConsistency:
    """Compare the identified model with the spec's physics and the measured response.

    The static gain ``k_i / (k_s + k_p)`` and the unstable pole
    ``sqrt((k_s + k_p) / m)`` of eq. 8 against the identified model's (eq. 10:
    ``|G(0)| = 10 / 100,000`` m/A and ``sqrt(100,000 / 0.21)`` rad/s), and the
    identified model against the measured response (Figure 8) over its lowest
    decade, below the structural modes.

    Parameters
    ----------
    p : PlantResult
        With an identified model (:attr:`PlantResult.identified` not None).
    frf_frequency : ndarray, shape (k,), optional
        Measured frequencies [Hz].
    frf_response : ndarray of complex, shape (k,), optional
        Measured response [m/A], either sign convention.

    Returns
    -------
    PlantConsistency

    Raises
    ------
    DesignError
        The plant has no identified model.

    References
    ----------
    Yeh et al. (2015), eq. 8-10 and sec. 4.1 (eq. 10 "only differs slightly from the
    theoretical model"; the response matches it except at the structural modes).
    """
    if p.identified is None or p.identified_dcgain is None:
        raise DesignError("expected an identified plant model to compare, instead received none")
    g_id, g_ph = abs(p.identified_dcgain), abs(p.physics_dcgain)
    id_pole = p.identified_unstable_pole
    id_pole = id_pole if id_pole is not None and math.isfinite(id_pole) else None
    ph_pole = p.physics_unstable_pole if math.isfinite(p.physics_unstable_pole) else None
    diff = phys_diff = None
    points = 0
    if frf_frequency is not None and frf_response is not None and np.size(frf_frequency):
        f = np.asarray(frf_frequency, dtype=float)
        measured = np.asarray(frf_response, dtype=complex)
        diff = _median_difference(f, p.identified.freqresp(f), measured)
        ph = series(coil_lag(p.coil_rate), p.physics)
        phys_diff = _median_difference(f, ph.freqresp(f), measured)
        points = int(np.count_nonzero(f <= f[0] * 10))
    return PlantConsistency(
        mass=p.mass, current_gain=p.current_gain, total_stiffness=p.total_stiffness,
        identified_dcgain=g_id, physics_dcgain=g_ph, gain_ratio=g_id / g_ph,
        implied_stiffness=p.current_gain / g_id,
        identified_pole=id_pole, physics_pole=ph_pole,
        pole_ratio=id_pole / ph_pole if id_pole is not None and ph_pole is not None else None,
        implied_mass=(p.total_stiffness / id_pole**2 if id_pole is not None and p.total_stiffness > 0
                      else None),
        frf_difference=diff, frf_physics_difference=phys_diff, frf_points=points,
    )


def _median_difference(frequency: FloatArray, model: Any, measured: Any) -> float:
    """Median of ``|G_measured - G_model| / |G_model|`` over the lowest decade of the data.

    The measured sign is aligned to the model's where they agree over that
    decade, as :func:`ambdesign.control.robust.error_from_measured` aligns it.
    """
    low = frequency <= frequency[0] * 10
    m, g = measured[low], model[low]
    aligned = -m if float(np.real(np.sum(m * np.conj(g)))) < 0 else m
    return float(np.median(np.abs(aligned - g) / np.abs(g)))


def analyse(design: Design, results: Any) -> PlantResult:
    """Analysis entry point "plant" (the batch of one)."""
    return analyse_batch([design], [results])[0]


def analyse_batch(designs: Sequence[Design], results: Sequence[Any]) -> list[PlantResult]:
    """Batch entry point of "plant" (:data:`ambdesign.analyses.BATCHED`)."""
    lins = [r["actuator"] for r in results]
    return axial_plant_batch(
        designs,
        current_gains=[lin.current_gain for lin in lins],
        negative_stiffnesses=[lin.negative_stiffness for lin in lins],
        passive_stiffnesses=[r["bearings"].axial_instability for r in results],
    )
