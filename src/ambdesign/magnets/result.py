"""The result of a passive ring bearing's analysis, shared by the closed forms and the magpylib reference.

:class:`PassiveBearingResult` and its assembly from the force and stiffness
moments (the coupling-free centre by the parallel-axis rule, the Earnshaw
residual). Both :mod:`ambdesign.magnets.rings` (closed forms) and
:mod:`ambdesign.magnets.reference` (magpylib) return it.

References
----------
S. Earnshaw (1842), On the nature of the molecular forces which regulate the
constitution of the luminiferous ether, Trans. Camb. Phil. Soc. 7, 97-112
(for rigid magnets dF_z/dz = 2 k_r).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any, Literal

Method = Literal["fast", "reference"]


@dataclass(frozen=True)
class PassiveBearingResult:
    """Properties of one passive bearing at the nominal coaxial pose.

    Attributes
    ----------
    name : str
        Bearing name.
    method : {"fast", "reference"}
        ``fast``: this module's closed forms; ``reference``: magpylib meshing.
    pivot : float
        Axial position of the tilt pivot [m] (rotor frame, O at 0).
    axial_force : float
        Axial force on the rotor [N], positive up.
    radial_stiffness : float
        k_r = -dF_x/dx [N/m], positive restoring.
    axial_instability : float
        dF_z/dz [N/m], positive destabilising (= -k_z).
    tilt_stiffness : float
        k_t = -dT_y/dtheta about the pivot [N m/rad], positive restoring.
    coupling : float
        Force-tilt coupling k_xt = -dF_x/dtheta = -dT_y/dx about the pivot
        [N/rad]; positive when the bearing's radial force acts above the pivot.
    tilt_centre : float
        Axial position e where the coupling vanishes, e = pivot + k_xt / k_r [m]
        (nan when k_r = 0).
    tilt_stiffness_centre : float
        k_t about ``tilt_centre`` [N m/rad].
    earnshaw_residual : float
        (dF_z/dz - 2 k_r) / (2 |k_r|): zero for rigid magnets (Earnshaw).
    """

    name: str
    method: Method
    pivot: float
    axial_force: float
    radial_stiffness: float
    axial_instability: float
    tilt_stiffness: float
    coupling: float
    tilt_centre: float
    tilt_stiffness_centre: float
    earnshaw_residual: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (SI)."""
        return asdict(self)

    @property
    def axial_stiffness(self) -> float:
        """k_z = -dF_z/dz [N/m] (negative for a passive bearing)."""
        return -self.axial_instability


def result_from_moments(
    name: str,
    method: Method,
    pivot: float,
    *,
    force: float,
    radial: float,
    axial_instability: float,
    coupling: float,
    tilt: float,
) -> PassiveBearingResult:
    """Assemble a result, adding the coupling-free centre and the Earnshaw residual.

    e = pivot + k_xt / k_r; k_t(e) = k_t(p) - (e - p) F_z - (e - p)^2 k_r
    (module docstring, parallel-axis rule).
    """
    if radial != 0.0:
        d = coupling / radial
        centre = pivot + d
        tilt_centre = tilt - d * force - d * d * radial
        residual = (axial_instability - 2.0 * radial) / (2.0 * abs(radial))
    else:
        centre = tilt_centre = residual = math.nan
    return PassiveBearingResult(
        name=name,
        method=method,
        pivot=pivot,
        axial_force=force,
        radial_stiffness=radial,
        axial_instability=axial_instability,
        tilt_stiffness=tilt,
        coupling=coupling,
        tilt_centre=centre,
        tilt_stiffness_centre=tilt_centre,
        earnshaw_residual=residual,
    )
