"""Generate configs/fan-frf.csv: a SYNTHETIC measured frequency response of the fan's axial plant.

The paper (Yeh 2015, Figure 8) shows a measured response that follows the
identified model eq. 10 except for a structural mode at about 200 Hz and
more modes above 500 Hz; its data are not published. This script makes a
stand-in with that character:

    G_true(s) = G_10(s) + sum_k g_k w_k^2 / (s^2 + 2 zeta_k w_k s + w_k^2)

with G_10(s) = -10 (s/5027 + 1) / ((0.21 s^2 - 100,000)(s/942 + 1)) [m/A],
eq. 10 in the project's sign convention (z up per coil current, G(0) = +1e-4
m/A; the paper's print lost the sign and ambdesign.axial.plant aligns the
identified model with the physics of eq. 8 the same way), the modes of MODES below
(the same form as ambdesign.model.StructuralMode), and 0.2 % complex
Gaussian noise (seed 2015). The 200 Hz mode's gain is tuned so that the
small-gain test (eq. 11) passes at a designated 50 Hz and fails at 60 Hz,
as the paper reports; the modes above 500 Hz stay below the bound of every
bandwidth up to 100 Hz.

Run from the repository root:

    python configs/make_fan_frf.py            # writes configs/fan-frf.csv and the package copy,
                                              # and configs/fan-frf.uff (the same data as an
                                              # analyser's Universal File Format dataset 58)
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

#: (frequency [Hz], damping ratio, static gain [m/A]) of each synthetic structural mode.
MODES: tuple[tuple[float, float, float], ...] = (
    (200.0, 0.02, 4.70e-7),
    (640.0, 0.015, 2.7e-8),
    (1350.0, 0.01, 6.0e-9),
    (3100.0, 0.01, 1.2e-9),
)
NOISE = 0.002
SEED = 2015
FREQUENCY = np.geomspace(10.0, 10_000.0, 601)


def nominal(frequency: np.ndarray) -> np.ndarray:
    """Eq. 10 in the project's sign convention [m/A]."""
    s = 2j * np.pi * frequency
    return -10 * (s / 5027 + 1) / ((0.21 * s**2 - 1e5) * (s / 942 + 1))


def modes(frequency: np.ndarray) -> np.ndarray:
    """Sum of the structural modes [m/A]."""
    s = 2j * np.pi * frequency
    out = np.zeros(frequency.shape, complex)
    for f, zeta, gain in MODES:
        w = 2 * math.pi * f
        out += gain * w**2 / (s**2 + 2 * zeta * w * s + w**2)
    return out


def measured(frequency: np.ndarray) -> np.ndarray:
    """True response with the measurement noise."""
    rng = np.random.default_rng(SEED)
    g = nominal(frequency) + modes(frequency)
    noise = rng.standard_normal(frequency.size) + 1j * rng.standard_normal(frequency.size)
    return g * (1 + NOISE / math.sqrt(2) * noise)


def csv_text() -> str:
    """The CSV file contents."""
    header = [
        "SYNTHETIC measured axial-plant frequency response of the Yeh (2015) fan -- not measured data.",
        "Made by configs/make_fan_frf.py: eq. 10 in the project's sign convention (G(0) > 0),",
        "  -10 (s/5027 + 1) / ((0.21 s^2 - 100000)(s/942 + 1)) m/A,",
        "plus structural modes g w^2 / (s^2 + 2 zeta w s + w^2):",
        *[f"  {f:g} Hz, zeta {z:g}, g {g:.3g} m/A" for f, z, g in MODES],
        f"plus {NOISE:.1%} complex Gaussian noise (seed {SEED});",
        f"{FREQUENCY.size} log-spaced points 10 Hz - 10 kHz. The 200 Hz mode is tuned so that the",
        "small-gain test passes at a designated 50 Hz and fails at 60 Hz.",
        "Columns: frequency [Hz], magnitude [m/A], phase [deg].",
    ]
    lines = [f"# {h}" for h in header]
    lines.append("frequency_hz,magnitude,phase_deg")
    for f, g in zip(FREQUENCY, measured(FREQUENCY), strict=True):
        lines.append(f"{f:.10g},{abs(g):.10g},{math.degrees(math.atan2(g.imag, g.real)):.10g}")
    return "\n".join(lines) + "\n"


def write_uff(path: Path) -> None:
    """The same data as a UFF dataset 58 (ASCII), as a modal or vibration analyser exports an FRF.

    Function type 4 (frequency response function), abscissa in Hz (specific data type 18),
    ordinate displacement in m (type 8) over coil current in A; pyuff writes the abscissa
    with six significant digits (E13.5), the complex ordinates with 13.
    """
    import pyuff

    dset = pyuff.prepare_58(
        binary=0, func_type=4, rsp_node=1, rsp_dir=3, ref_node=1, ref_dir=3, rsp_ent_name="rotor",
        ref_ent_name="coil", data=measured(FREQUENCY), x=FREQUENCY, abscissa_spacing=0,
        id1="SYNTHETIC axial-plant FRF of the Yeh (2015) fan -- not measured data",
        id2="made by configs/make_fan_frf.py: the data of configs/fan-frf.csv",
        abscissa_spec_data_type=18, abscissa_axis_units_lab="Hz",
        ordinate_spec_data_type=8, ordinate_axis_units_lab="m",
        orddenom_spec_data_type=0, orddenom_axis_units_lab="A",
    )
    if path.exists():
        path.unlink()
    pyuff.UFF(str(path)).write_sets(dset, mode="overwrite")


def main() -> int:
    root = Path(__file__).resolve().parent.parent
    text = csv_text()
    for target in (root / "configs" / "fan-frf.csv", root / "src" / "ambdesign" / "data" / "fan-frf.csv"):
        target.write_text(text, encoding="utf-8")
        print(f"wrote {target}")
    write_uff(root / "configs" / "fan-frf.uff")
    print(f"wrote {root / 'configs' / 'fan-frf.uff'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
