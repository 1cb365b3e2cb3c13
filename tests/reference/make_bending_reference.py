"""Reference eigenvalues of flexible rotors from ROSS 3.1 (an independent rotordynamics code).

Writes ``bending_ross.json`` beside this script: for each case the complex
eigenvalues of the lowest lateral modes (rigid-body and bending, forward and
backward) at three spin speeds, computed by ROSS (https://github.com/petrobras/ross,
Timoshenko shaft elements with Cowper's shear coefficient, rotary inertia and
gyroscopic effects; version in the JSON). ``tests/test_bending_reference.py``
builds the same shaft, disks and bearings with :mod:`ambdesign.rotor.beam` and
compares (0.5 %).

ROSS is not a dependency of ambdesign. ROSS 3.1 needs Python >= 3.13. To
regenerate, in a separate venv::

    python3.13 -m venv /tmp/ross31env && /tmp/ross31env/bin/pip install "ross-rotordynamics==3.1.0"
    /tmp/ross31env/bin/python tests/reference/make_bending_reference.py

Modelling choices:

- every shaft element here is one ambdesign element (equal lengths within a
  case, so ambdesign's mesh with ``elements = len(shaft)`` reproduces it);
- ROSS has six degrees of freedom a node; its axial and torsional modes are
  left out by their eigenvectors (a mode is lateral when more than 99 % of
  its displacement norm is in x, y, alpha, beta);
- bearings are isotropic radial springs (kxx = kyy, cxx = cyy), no gravity.

Cases: ``two-disk`` (a uniform solid shaft between end bearings with two
disks, damped bearings), ``overhung`` (stepped hollow and solid sections,
bearings inside the span, an overhung disk whose gyroscopic stiffening
separates forward and backward whirl, undamped).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import ross as rs

HERE = Path(__file__).resolve().parent
RPM = 2 * math.pi / 60
MATERIAL = {"rho": 7850.0, "E": 210e9, "G_s": 81e9}

CASES = {
    "two-disk": {
        "shaft": [{"L": 0.1, "odl": 0.02, "idl": 0.0}] * 10,
        "disks": [{"n": 3, "m": 5.0, "Id": 0.01, "Ip": 0.02}, {"n": 7, "m": 3.0, "Id": 0.008, "Ip": 0.015}],
        "bearings": [{"n": 0, "k": 1e6, "c": 200.0}, {"n": 10, "k": 1e6, "c": 200.0}],
        "speeds_rpm": [0.0, 3000.0, 6000.0],
    },
    "overhung": {
        "shaft": [{"L": 0.05, "odl": 0.03, "idl": 0.01}] * 4
        + [{"L": 0.05, "odl": 0.025, "idl": 0.0}] * 4
        + [{"L": 0.05, "odl": 0.02, "idl": 0.0}] * 2,
        "disks": [{"n": 10, "m": 2.0, "Id": 0.006, "Ip": 0.011}],
        "bearings": [{"n": 1, "k": 5e5, "c": 0.0}, {"n": 7, "k": 2e5, "c": 0.0}],
        "speeds_rpm": [0.0, 5000.0, 10000.0],
    },
}
#: lowest lateral modes kept (each a forward and a backward whirl, each with its conjugate)
MODES = 4


def build(case: dict) -> rs.Rotor:
    mat = rs.Material(name="steel_ref", **MATERIAL)
    shaft = [rs.ShaftElement(L=e["L"], idl=e["idl"], odl=e["odl"], material=mat) for e in case["shaft"]]
    disks = [rs.DiskElement(n=d["n"], m=d["m"], Id=d["Id"], Ip=d["Ip"]) for d in case["disks"]]
    brgs = [
        rs.BearingElement(n=b["n"], kxx=b["k"], kyy=b["k"], cxx=b["c"], cyy=b["c"]) for b in case["bearings"]
    ]
    return rs.Rotor(shaft, disks, brgs)


def lateral_eigenvalues(rotor: rs.Rotor, speed: float) -> np.ndarray:
    """The 4 MODES lowest lateral eigenvalues (real form: conjugate pairs), sorted by |lambda|."""
    modal = rotor.run_modal(speed=speed, sparse=False)
    ev = np.asarray(modal.evalues)
    vec = np.asarray(modal.evectors)
    ndof = rotor.ndof
    disp = vec[:ndof] if vec.shape[0] == 2 * ndof else vec
    lateral = np.zeros(ndof, bool)
    for k in (0, 1, 3, 4):
        lateral[k::6] = True
    share = np.linalg.norm(disp[lateral], axis=0) / np.linalg.norm(disp, axis=0)
    keep = (share > 0.99) & (np.abs(ev) > 1.0)
    ev = np.concatenate([ev[keep], np.conj(ev[keep])])
    ev = np.unique(np.round(ev, 6))
    ev = ev[np.argsort(np.abs(ev))]
    return ev[: 4 * MODES]


def main() -> None:
    out = {
        "generator": "tests/reference/make_bending_reference.py",
        "ross_version": rs.__version__,
        "material": MATERIAL,
        "cases": {},
    }
    for name, case in CASES.items():
        rotor = build(case)
        out["cases"][name] = {
            **case,
            "eigenvalues": {
                str(s): [[float(v.real), float(v.imag)] for v in lateral_eigenvalues(rotor, s * RPM)]
                for s in case["speeds_rpm"]
            },
        }
        print(name, [abs(complex(*v)) for v in out["cases"][name]["eigenvalues"]["0.0"]])
    (HERE / "bending_ross.json").write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
