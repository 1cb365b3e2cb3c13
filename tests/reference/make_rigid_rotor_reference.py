"""Reference whirl frequencies of rigid rotors from ROSS (an independent rotordynamics code).

Writes ``rigid_rotor_ross.json`` beside this script: for each case the
complex eigenvalues of the rotor's four rigid-body modes at three spin speeds
and the speeds where a whirl frequency crosses the 1x line, computed by ROSS
(https://github.com/petrobras/ross, finite-element rotordynamics; version in
the JSON) on a stiff, nearly massless shaft carrying one disk with the rotor's
mass and inertias at its centre of gravity, and plain radial springs at the
bearing planes. ``tests/test_rotor_reference.py`` compares ambdesign's free
rigid rotor with these numbers (0.1 %).

ROSS is not a dependency of ambdesign. To regenerate, in a separate venv::

    python -m venv /tmp/rossenv && /tmp/rossenv/bin/pip install ross-rotordynamics "plotly<6"
    /tmp/rossenv/bin/python tests/reference/make_rigid_rotor_reference.py

(ROSS 2.3 imports plotly's ``scattermapbox``, which plotly 6 removed.)

Modelling choices (each keeps the ROSS model a rigid rotor within 1e-5):

- shaft: 10 mm solid, E = 2.1e15 Pa, G = 8.1e14 Pa (10^4 x steel), density
  1 kg/m^3 (shaft mass ~ 5e-6 kg against the 0.2 kg disk), so its bending
  modes lie near 1e7 rad/s;
- the frame origin O is where ambdesign puts it; ROSS measures node positions
  from the shaft's first node, so every plane is shifted by ``-min(z)``;
- a bearing is a radial spring k at its plane (ROSS BearingElement kxx = kyy
  = k, no damping); its tilting stiffness about O is then k z^2 and its
  coupling k z, which is what the ambdesign side of the test states.

Cases: ``centred`` (L = 0, sum k_i z_i = 0), ``offset`` (the fan's CG height
and bearing planes near its ring force centres, coupled), ``unstable`` (a
negative spring making the stiffness matrix indefinite: one divergent mode).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import ross as rs

HERE = Path(__file__).resolve().parent
RPM = 2 * math.pi / 60

CASES = {
    "centred": {
        "mass": 0.2,
        "inertia_cg": 2.0e-4,  # diametral about the CG [kg m^2]
        "inertia_polar": 1.4e-4,
        "cg_to_pivot": 0.0,
        "bearings": [(-0.03, 20000.0), (0.03, 20000.0)],  # (z [m], k [N/m])
    },
    "offset": {
        "mass": 0.2,
        "inertia_cg": 3e-4 - 0.2 * 0.022**2,
        "inertia_polar": 1.4e-4,
        "cg_to_pivot": 0.022,
        "bearings": [(0.0, 1000.0), (0.0219, 38000.0), (0.0469, 8000.0)],
    },
    "unstable": {
        "mass": 0.2,
        "inertia_cg": 2.0e-4,
        "inertia_polar": 1.0e-4,
        "cg_to_pivot": 0.01,
        "bearings": [(-0.01, -6000.0), (0.04, 30000.0)],
    },
}
SPEEDS_RPM = [0.0, 2000.0, 4000.0]
CROSSING_RANGE_RPM = (1.0, 8000.0)


def build(case: dict) -> rs.Rotor:
    """ROSS rotor: stiff light shaft through every plane, one disk at the CG, springs at the planes."""
    planes = sorted({case["cg_to_pivot"], *(z for z, _ in case["bearings"])})
    z0 = planes[0]
    mat = rs.Material(name="stiff", rho=1.0, E=2.1e15, G_s=8.1e14)
    lengths = np.diff(planes)
    shaft = [rs.ShaftElement(L=float(ln), idl=0.0, odl=0.01, material=mat) for ln in lengths]
    node = {z: i for i, z in enumerate(planes)}
    disk = rs.DiskElement(
        n=node[case["cg_to_pivot"]], m=case["mass"], Id=case["inertia_cg"], Ip=case["inertia_polar"]
    )
    brgs = [rs.BearingElement(n=node[z], kxx=k, kyy=k, cxx=0.0) for z, k in case["bearings"]]
    del z0
    return rs.Rotor(shaft, [disk], brgs)


#: below this |lambda| [1/s] an eigenvalue is one of the unrestrained axial and torsional
#: rigid-body modes of ROSS's 6-DOF-per-node model (0 in exact arithmetic, ~0.1 here);
#: every lateral mode of the cases lies above 50 1/s
RIGID_BODY_NOISE = 1.0


def rigid_eigenvalues(rotor: rs.Rotor, speed: float) -> np.ndarray:
    """The eight eigenvalues of the four lateral rigid-body whirl modes, sorted by Im.

    The smallest |lambda| of ROSS's eigenvalues after dropping the axial and
    torsional rigid-body modes (:data:`RIGID_BODY_NOISE`).
    """
    ev = np.asarray(rotor.run_modal(speed=speed, num_modes=24).evalues)
    ev = ev[np.abs(ev) > RIGID_BODY_NOISE]
    ev = ev[np.argsort(np.abs(ev))][:8]
    return ev[np.argsort(ev.imag)]


def whirl(rotor: rs.Rotor, speed: float) -> np.ndarray:
    """Whirl frequencies Im lambda > 0 of the oscillating modes, ascending [rad/s].

    The real 4-DOF form gives every whirl frequency of the complex (isotropic)
    form once with each sign; a divergent mode's real eigenvalues have none.
    """
    ev = rigid_eigenvalues(rotor, speed)
    return np.sort(ev.imag[ev.imag > 1e-6 * np.abs(ev)])


def crossings(rotor: rs.Rotor) -> list[float]:
    """Speeds where a whirl frequency equals the spin speed, by bisection on each ordered frequency."""
    grid = np.linspace(*(r * RPM for r in CROSSING_RANGE_RPM), 161)
    rows = [whirl(rotor, w) for w in grid]
    n = min(len(r) for r in rows)
    f = np.array([r[-n:] for r in rows])  # the n highest, present at every speed
    out = []
    for k in range(f.shape[1]):
        g = f[:, k] - grid
        for i in np.nonzero(np.sign(g[:-1]) * np.sign(g[1:]) < 0)[0]:
            lo, hi = grid[i], grid[i + 1]
            glo = g[i]
            for _ in range(40):
                mid = 0.5 * (lo + hi)
                gm = whirl(rotor, mid)[-n:][k] - mid
                if np.sign(gm) == np.sign(glo):
                    lo, glo = mid, gm
                else:
                    hi = mid
            out.append(0.5 * (lo + hi))
    return sorted(out)


def main() -> None:
    out = {
        "generator": "tests/reference/make_rigid_rotor_reference.py",
        "ross_version": rs.__version__,
        "speeds_rpm": SPEEDS_RPM,
        "crossing_range_rpm": list(CROSSING_RANGE_RPM),
        "cases": {},
    }
    for name, case in CASES.items():
        rotor = build(case)
        ev = {
            str(s): [[float(v.real), float(v.imag)] for v in rigid_eigenvalues(rotor, s * RPM)]
            for s in SPEEDS_RPM
        }
        out["cases"][name] = {
            **{k: v for k, v in case.items() if k != "bearings"},
            "bearings": [{"z": z, "k": k} for z, k in case["bearings"]],
            "eigenvalues": ev,
            "crossings_1x": crossings(rotor),
        }
        print(name, out["cases"][name]["crossings_1x"])
    (HERE / "rigid_rotor_ross.json").write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
