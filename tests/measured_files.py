"""One known frequency response and one known force curve, written in every form ambdesign reads.

The tests' own generator (issue 25): the response is the fan's eq. 10 plant
in the project's sign convention plus one structural mode at 200 Hz (the
character of configs/fan-frf.csv, without noise), so every form holds the
same numbers and what a reader returns can be compared with the model
itself. Frequencies are multiples of 0.1 Hz with at most six significant
digits, which UFF's ASCII abscissa field (E13.5) holds exactly; values are
written with 17 significant digits (``repr``), so CSV round trips are exact
to an ulp or two.

The files are committed in tests/data/measured/ (one per form, what a user's
instrument would hand over) and checked by tests/test_measured.py to be what this
generator writes; regenerate them with::

    python tests/measured_files.py
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

#: frequencies [Hz]: 400 points from 10 Hz to 5 kHz, rounded to 0.1 Hz
FREQUENCY = np.unique(np.round(np.geomspace(10.0, 5000.0, 400), 1))
#: the structural mode: frequency [Hz], damping ratio, static gain [m/A] (as configs/make_fan_frf.py)
MODE = (200.0, 0.02, 4.70e-7)


def response(frequency: np.ndarray) -> np.ndarray:
    """Eq. 10 (project sign, G(0) = +1e-4 m/A) plus :data:`MODE` [m/A]."""
    s = 2j * np.pi * frequency
    f, zeta, gain = MODE
    w = 2 * math.pi * f
    return -10 * (s / 5027 + 1) / ((0.21 * s**2 - 1e5) * (s / 942 + 1)) + gain * w**2 / (
        s**2 + 2 * zeta * w * s + w**2
    )


def _csv(path: Path, header: list[str], columns: list[np.ndarray], comments: tuple[str, ...] = ()) -> None:
    lines = [f"# {c}" for c in comments]
    lines.append(",".join(header))
    lines += [",".join(repr(float(c[i])) for c in columns) for i in range(columns[0].size)]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def write_frf_forms(folder: Path) -> dict[str, Any]:
    """Write :func:`response` on :data:`FREQUENCY` in every supported form.

    Returns
    -------
    dict
        Form name -> the spec's ``measured.frf`` value (a file name or a mapping).
    """
    import pyuff
    import scipy.io

    f = FREQUENCY
    h = response(f)
    mag, phase = np.abs(h), np.angle(h)
    unwrapped = np.unwrap(phase)
    forms: dict[str, Any] = {}

    _csv(
        folder / "real-imag-si.csv",
        ["frequency [Hz]", "real [m/A]", "imag [m/A]"],
        [f, h.real, h.imag],
        ("real and imaginary parts in SI",),
    )
    forms["real/imag m/A"] = "real-imag-si.csv"
    _csv(
        folder / "mag-phase-deg.csv",
        ["frequency [Hz]", "magnitude [m/A]", "phase [deg]"],
        [f, mag, np.degrees(phase)],
    )
    forms["magnitude m/A, phase deg"] = "mag-phase-deg.csv"
    _csv(
        folder / "um-per-a.csv",
        ["frequency [Hz]", "real [um/A]", "imag [um/A]"],
        [f, h.real * 1e6, h.imag * 1e6],
    )
    forms["real/imag um/A"] = "um-per-a.csv"
    # columns in another order, phase unwrapped in radians, magnitude in dB re 1 m/A
    _csv(
        folder / "db-rad.csv",
        ["phase [rad]", "frequency [Hz]", "magnitude [dB]"],
        [unwrapped, f, 20 * np.log10(mag)],
    )
    forms["dB re 1 m/A, rad unwrapped"] = "db-rad.csv"
    _csv(
        folder / "db-um.csv",
        ["frequency [kHz]", "magnitude [dB re 1 um/A]", "phase [deg]"],
        [f / 1e3, 20 * np.log10(mag / 1e-6), np.degrees(phase)],
    )
    forms["dB re 1 um/A, kHz"] = "db-um.csv"
    _csv(
        folder / "rad-per-s.csv",
        ["frequency [rad/s]", "real [mm/A]", "imag [mm/A]"],
        [2 * np.pi * f, h.real * 1e3, h.imag * 1e3],
    )
    forms["rad/s, mm/A"] = "rad-per-s.csv"
    legacy = [
        "frequency_hz,real,imag",
        *(f"{float(a)!r},{float(b)!r},{float(c)!r}" for a, b, c in zip(f, h.real, h.imag, strict=True)),
    ]
    (folder / "legacy.csv").write_text("\n".join(legacy) + "\n", encoding="utf-8")
    forms["legacy frequency_hz,real,imag"] = "legacy.csv"

    uff = folder / "frf.uff"
    dset = pyuff.prepare_58(
        binary=0,
        func_type=4,
        rsp_node=1,
        rsp_dir=3,
        ref_node=1,
        ref_dir=3,
        data=h,
        x=f,
        id1="ambdesign test FRF: eq. 10 + 200 Hz mode",
        rsp_ent_name="rotor",
        ref_ent_name="coil",
        abscissa_spacing=0,
        abscissa_spec_data_type=18,
        abscissa_axis_units_lab="Hz",
        ordinate_spec_data_type=8,
        ordinate_axis_units_lab="m",
        orddenom_spec_data_type=0,
        orddenom_axis_units_lab="A",
    )
    pyuff.UFF(str(uff)).write_sets(dset, mode="overwrite")
    forms["UFF 58"] = "frf.uff"

    scipy.io.savemat(folder / "rig.mat", {"f": f, "H": h})
    forms["MATLAB"] = {
        "file": "rig.mat",
        "frequency": "f",
        "frequency_unit": "Hz",
        "response": "H",
        "response_unit": "m/A",
    }
    return forms


#: the force curve: gap [m], current [A] and the pull of the paper's eq. 6 shape [N]
def force_points() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Points of a smooth pull law on a 3 x 8 grid of currents and gaps (exact values, not a fit)."""
    current = np.repeat([0.0, 1.0, 2.0], 8)
    gap = np.tile(np.linspace(0.1e-3, 0.8e-3, 8), 3)
    force = 5.0 * (1.0 + 0.4 * current) ** 2 / (1.0 + gap / 0.5e-3) ** 2
    return current, gap, force


def write_force_forms(folder: Path) -> dict[str, Any]:
    """Write :func:`force_points` in every supported form (form name -> the spec's value)."""
    import scipy.io

    i, z, F = force_points()
    forms: dict[str, Any] = {}
    legacy = [
        "current_a,gap_mm,force_n",
        *(f"{float(a)!r},{float(b * 1e3)!r},{float(c)!r}" for a, b, c in zip(i, z, F, strict=True)),
    ]
    (folder / "force-legacy.csv").write_text("\n".join(legacy) + "\n", encoding="utf-8")
    forms["legacy"] = "force-legacy.csv"
    _csv(folder / "force-units.csv", ["gap [um]", "force [mN]", "current [mA]"], [z * 1e6, F * 1e3, i * 1e3])
    forms["units, other order"] = "force-units.csv"
    scipy.io.savemat(folder / "force.mat", {"g": z * 1e3, "F": F, "I": i})
    forms["MATLAB"] = {
        "file": "force.mat",
        "gap": "g",
        "gap_unit": "mm",
        "force": "F",
        "force_unit": "N",
        "current": "I",
        "current_unit": "A",
    }
    return forms


#: where the committed sample files live
DATA = Path(__file__).resolve().parent / "data" / "measured"


def main() -> int:
    """Write every sample file into :data:`DATA`."""
    DATA.mkdir(parents=True, exist_ok=True)
    for old in DATA.iterdir():
        old.unlink()
    write_frf_forms(DATA)
    write_force_forms(DATA)
    for path in sorted(DATA.iterdir()):
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
