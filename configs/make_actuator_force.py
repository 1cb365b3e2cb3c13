"""Generate configs/actuator-force.csv: SYNTHETIC force-against-gap data of the fan's active bearing.

The paper (Yeh 2015, Figure 7) fits its leakage factor eta = 0.946 to
finite-element forces that are not published. This script makes a stand-in:
the force law (paper eq. 6 with l -> eta l) with the printed Table 2
parameters and eta = 0.946, at the currents and gaps below, each force
multiplied by (1 + 1 % Gaussian noise), seed 2015. Fitting it
(``ambdesign actuator --fit configs/actuator-force.csv``) must give back
eta near 0.946 with no further correction; it cannot show what the paper's
finite elements would (their departure from eq. 6 is unknown).

Run from the repository root:

    python configs/make_actuator_force.py    # writes configs/actuator-force.csv and the package copy
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from ambdesign.axial.actuator import force
from ambdesign.model import ActiveBearing

#: the bearing of Table 2 with the paper's eta (resistance and limit do not enter the force)
BEARING = ActiveBearing(
    pole_area_inner=3.14e-4,
    pole_area_outer=7.06e-4,
    turns=300,
    remanence=0.55,
    magnet_thickness=2e-3,
    magnet_mu_r=1.06,
    leakage_factor=0.946,
    nominal_gap=0.2e-3,
    coil_resistance=2.0,
    current_limit=3.0,
)
CURRENTS = (-1.0, 0.0, 1.0, 2.0)  # [A]
GAPS_MM = tuple(round(0.1 * k, 1) for k in range(1, 11))  # 0.1 ... 1.0 mm
NOISE = 0.01
SEED = 2015


def csv_text() -> str:
    """The CSV file contents."""
    i, z = np.meshgrid(np.array(CURRENTS), np.array(GAPS_MM) * 1e-3, indexing="ij")
    rng = np.random.default_rng(SEED)
    f = force(BEARING, i, z) * (1 + NOISE * rng.standard_normal(i.shape))
    header = [
        "SYNTHETIC actuator force data of the Yeh (2015) fan's active bearing -- not measured, not FEM.",
        "Made by configs/make_actuator_force.py: paper eq. 6 with l -> eta l, eta = 0.946,",
        "A1 3.14e-4 m^2, A2 7.06e-4 m^2, N 300, Br 0.55 T, l 2 mm, mu_r 1.06 (Table 2),",
        f"each force times (1 + {NOISE:.0%} Gaussian noise), seed {SEED};",
        f"currents {', '.join(f'{c:g}' for c in CURRENTS)} A; gaps {GAPS_MM[0]:g}-{GAPS_MM[-1]:g} mm.",
        "Columns: coil current [A], air gap [mm], downward pull [N].",
    ]
    lines = [f"# {h}" for h in header]
    lines.append("current_a,gap_mm,force_n")
    for ci, zi, fi in zip(i.ravel(), z.ravel(), f.ravel(), strict=True):
        lines.append(f"{ci:g},{zi * 1e3:.4g},{fi:.6g}")
    return "\n".join(lines) + "\n"


def main() -> int:
    root = Path(__file__).resolve().parent.parent
    text = csv_text()
    for target in (
        root / "configs" / "actuator-force.csv",
        root / "src" / "ambdesign" / "data" / "actuator-force.csv",
    ):
        target.write_text(text, encoding="utf-8")
        print(f"wrote {target}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
