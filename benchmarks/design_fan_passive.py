"""How the ring geometry of the fan's passive bearings in configs/fan.yaml was chosen.

The paper (Yeh 2015, sec. 3, Table 1) gives no dimensions. These are chosen
so that a coaxial rigid-magnet model (NdFeB, Br 1.23 T) comes as close to
Table 1 as it can, with fixed proportions a 127 mm fan allows:

Bearing I (two rings in attraction, rotor ring below the stationary one):
  height 5 mm each, axial gap 2 mm; the radii are solved so that the axial
  force is 49.44 N and the radial stiffness 8,000 N/m (two equations, two
  unknowns), then the height of the gap above the pivot O so that the tilting
  stiffness about O is 16.62 N m/rad. The axial instability then follows from
  Earnshaw (2 k_r = 16,000 N/m): Table 1's 26,300 N/m cannot be reached by
  rigid magnets without iron.

Bearing II (rotor stack of 4 rings inside a housing stack of 3, alternating,
repelling): the FIRST rings, 2 mm x 2 mm on a 15 mm hub, the radial gap solved
for k_r = 38,000 N/m and the stack's height above O for 1.4 N m/rad, the
housing's poles 0.2 mm above the rotor's. They miss the force (-26.6 N) and
the paper's 0.5 mm gap (1.031 mm), and they put the bearing's force centre
18.6 mm above O, where the free rotor is statically unstable: they are kept
in configs/fan-unstable.yaml, the failing example, and this script prints
them with the paper's ring-count study on them. The bundled fan's bearing II
rings were found by ``ambdesign design configs/fan-rings.design.yaml``
instead (docs/passive.md), and ``--write`` keeps them.

Run: python benchmarks/design_fan_passive.py [--write]   (about 1 s)
``--write`` rewrites the passive_bearings section of configs/fan.yaml and of
its byte-identical copy src/ambdesign/data/fan.yaml up to bearing II with bearing I's geometry,
keeping ``use: stated`` (Table 1 drives the analyses, the rings are
shown beside it); the rest of the spec is left as it is.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

from scipy.optimize import brentq, least_squares

from ambdesign.magnets.rings import compute_bearing
from ambdesign.model import PassiveBearing, Ring

BR = 1.23
TABLE_1 = {
    "I": {"radial_stiffness": 8000.0, "tilt_stiffness": 16.62, "axial_instability": 26300.0,
          "axial_force": 49.44},
    "II": {"radial_stiffness": 38000.0, "tilt_stiffness": 1.4, "axial_instability": 74400.0,
           "axial_force": -21.2},
}


def bearing_i(r_in: float, r_out: float, *, height: float = 5e-3, gap: float = 2e-3,
              z_gap: float = 0.045) -> PassiveBearing:
    """Two equal rings, both magnetised up (attracting), the gap plane at z_gap."""
    rotor = Ring(r_in, r_out, height, z_gap - gap / 2 - height / 2, BR)
    stator = Ring(r_in, r_out, height, z_gap + gap / 2 + height / 2, BR)
    return PassiveBearing("I", rotor_rings=(rotor,), stator_rings=(stator,))


def stack(count: int, r_in: float, r_out: float, height: float, bottom: float) -> tuple[Ring, ...]:
    """Alternating stack, lowest ring magnetised up, lower face at ``bottom``."""
    return tuple(
        Ring(r_in, r_out, height, bottom + (k + 0.5) * height, BR * (-1.0) ** k)
        for k in range(count)
    )


def bearing_ii(gap: float, *, rotor_count: int = 4, housing_count: int = 3, height: float = 2e-3,
               width: float = 2e-3, hub: float = 15e-3, offset: float = 0.2e-3,
               bottom: float = 0.0) -> PassiveBearing:
    """Rotor stack inside, housing stack outside, housing poles ``offset`` above the rotor's."""
    rotor = stack(rotor_count, hub - width, hub, height, bottom)
    housing = stack(housing_count, hub + gap, hub + gap + width, height, bottom + offset)
    return PassiveBearing("II", rotor_rings=rotor, stator_rings=housing)


def design() -> dict[str, PassiveBearing]:
    """Solve the geometry (see the module docstring)."""
    t1 = TABLE_1["I"]

    def res(x: list[float]) -> list[float]:
        r = compute_bearing(bearing_i(*x))
        return [r.axial_force / t1["axial_force"] - 1, r.radial_stiffness / t1["radial_stiffness"] - 1]

    sol = least_squares(res, [5e-3, 13e-3], xtol=1e-14, ftol=1e-14)
    r_in, r_out = (round(v, 6) for v in sol.x)
    z_gap = brentq(
        lambda z: compute_bearing(bearing_i(r_in, r_out, z_gap=z)).tilt_stiffness - t1["tilt_stiffness"],
        0.01, 0.1,
    )
    b1 = bearing_i(r_in, r_out, z_gap=round(z_gap, 6))

    t2 = TABLE_1["II"]
    gap = brentq(lambda g: compute_bearing(bearing_ii(g)).radial_stiffness - t2["radial_stiffness"],
                 0.5e-3, 5e-3)
    gap = round(gap, 6)
    bottom = brentq(
        lambda zb: compute_bearing(bearing_ii(gap, bottom=zb)).tilt_stiffness - t2["tilt_stiffness"],
        0.0, 0.05,
    )
    b2 = bearing_ii(gap, bottom=round(bottom, 6))
    return {"I": b1, "II": b2}


def _mm(x: float) -> str:
    return f"{x * 1e3:.6g} mm"


def yaml_section(bearings: dict[str, PassiveBearing]) -> str:
    """The passive_bearings section of configs/fan.yaml up to bearing II (:func:`with_section`)."""
    b1 = bearings["I"]
    r, s = b1.rotor_rings[0], b1.stator_rings[0]
    z_gap = (r.z + r.height / 2 + s.z - s.height / 2) / 2
    gap = s.z - s.height / 2 - (r.z + r.height / 2)
    t1 = TABLE_1["I"]

    def ring(x: Ring) -> str:
        return (f"{{inner_radius: {_mm(x.inner_radius)}, outer_radius: {_mm(x.outer_radius)}, "
                f"height: {_mm(x.height)}, z: {_mm(x.z)}, magnetization: up}}")

    c1 = compute_bearing(b1)
    return f"""passive_bearings:
  # Ring geometry: the paper gives no dimensions. Bearing I's rings are CHOSEN
  # (benchmarks/design_fan_passive.py) to meet three of its Table 1 values; bearing II's are FOUND by
  # `ambdesign design fan-rings.design.yaml` (docs/passive.md): its four Table 1 values within 3 %,
  # the paper's 0.5 mm radial gap and 0.2 mm pole offset, every error gate passing. The coaxial
  # rigid-magnet model (NdFeB Br 1.23 T, no iron) computes them. `use: stated` keeps the paper's
  # Table 1 stiffnesses in the analyses and shows the geometry beside it; the rings still place each
  # bearing (its force centre) for the free rigid rotor. Delete the `use` lines to design from the rings.
  - name: I                        # sec. 3, Fig. 5: two axially polarised rings in attraction
    stated:                        # Table 1 (finite elements)
      radial_stiffness: 8000 N/m
      tilt_stiffness: 16.62 N*m/rad
      axial_instability: 26300 N/m
      axial_force: 49.44 N         # upward
    use: stated                    # Table 1 drives the analyses; the rings are shown beside it
    remanence: 1.23 T              # NdFeB, sec. 3
    # radii solved for {t1['axial_force']} N and {t1['radial_stiffness']:,.0f} N/m ({_mm(r.height)} rings, \
{_mm(gap)} axial gap), gap plane
    # {_mm(z_gap)} above O for {t1['tilt_stiffness']} N*m/rad; axial instability then \
{c1.axial_instability:,.0f} N/m (Earnshaw: 2 k_r), not 26,300
    rotor_rings:                   # on top of the rotor
      - {ring(r)}
    stator_rings:                  # on the structural member above (attracting: same direction)
      - {ring(s)}
"""


ROOT = Path(__file__).resolve().parents[1]
#: the bundled fan and its byte-identical copy inside the package
FAN_SPECS = (ROOT / "configs" / "fan.yaml", ROOT / "src" / "ambdesign" / "data" / "fan.yaml")


def with_section(fan: str, bearings: dict[str, PassiveBearing]) -> str:
    """Spec text ``fan`` with its passive_bearings section up to bearing II replaced.

    Bearing II's rings are not this script's: ``ambdesign design configs/fan-rings.design.yaml``
    found them, and they are kept as the spec has them.
    """
    start, end = fan.index("\npassive_bearings:") + 1, fan.index("\n  - name: II ") + 1
    return fan[:start] + yaml_section(bearings) + fan[end:]


def write_specs(bearings: dict[str, PassiveBearing]) -> tuple[Path, ...]:
    """Rewrite the passive_bearings section of configs/fan.yaml; the package copy gets the same bytes."""
    from ambdesign.io import write_text

    text = with_section(FAN_SPECS[0].read_text(encoding="utf-8"), bearings)
    for path in FAN_SPECS:
        write_text(path, text, force=True)
    return FAN_SPECS


def main() -> None:
    bearings = design()
    if "--write" in sys.argv[1:]:
        for path in write_specs(bearings):
            print(f"wrote {path.relative_to(ROOT)}")
    for name, b in bearings.items():
        r = compute_bearing(b)
        print(f"bearing {name}:")
        for k, v in TABLE_1[name].items():
            c = getattr(r, k)
            print(f"  {k:18s} computed {c:12.4g}  Table 1 {v:10.4g}  difference {100 * (c / v - 1):+6.1f} %")
        for side, rings in (("rotor", b.rotor_rings), ("stator", b.stator_rings)):
            for ring in rings:
                print(f"  {side:6s} r {ring.inner_radius * 1e3:.3f}-{ring.outer_radius * 1e3:.3f} mm "
                      f"h {ring.height * 1e3:.3f} mm z {ring.z * 1e3:.3f} mm J {ring.polarization:+.2f} T")
    b2 = bearings["II"]
    gap = b2.stator_rings[0].inner_radius - b2.rotor_rings[0].outer_radius
    bottom = b2.rotor_rings[0].z - b2.rotor_rings[0].height / 2
    print("ring-count study of bearing II (outer + inner), paper footnote 1:")
    for outer, inner, paper in ((3, 3, 33450.0), (3, 4, 38000.0), (4, 4, 44510.0)):
        r = compute_bearing(bearing_ii(gap, rotor_count=inner, housing_count=outer, bottom=bottom))
        print(f"  {outer}+{inner}: k_r {r.radial_stiffness:8.0f} N/m (paper {paper:6.0f}, "
              f"{100 * (r.radial_stiffness / paper - 1):+5.1f} %), axial instability "
              f"{r.axial_instability:8.0f} N/m, force {r.axial_force:6.1f} N")
    assert math.isfinite(gap)


if __name__ == "__main__":
    main()
