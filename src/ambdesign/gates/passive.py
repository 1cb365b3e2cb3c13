"""Gates on passive ring bearings.

``earnshaw-consistency`` (warning): for rigid magnets without iron Earnshaw's
theorem makes the axial instability exactly twice the radial stiffness
(k_p = 2 k_r for a coaxial bearing; the three translational stiffnesses sum to
zero). Stated values that break it were not computed for rigid magnets
without iron, or are inconsistent: the paper's bearing I (26,300 vs
2 x 8,000 N/m) breaks it by 39 %, bearing II by 2 %. Values computed from
geometry obey it by construction (tests/test_passive.py checks that).
"""

from __future__ import annotations

from typing import Any

from ambdesign.gates import Measure, NotRun, gate
from ambdesign.model import Design


@gate(
    "earnshaw-consistency",
    title="stated passive stiffnesses obey Earnshaw (k_p = 2 k_r)",
    unit="1",
    sense="max",
    severity="warning",
)
def earnshaw_consistency(design: Design, results: Any) -> Measure | NotRun:
    """Largest |k_p - 2 k_r| / k_p over bearings with stated values."""
    worst: tuple[float, str] | None = None
    for b in design.passive_bearings:
        s = b.stated
        if s is None or s.axial_instability == 0.0:
            continue
        dev = abs(s.axial_instability - 2.0 * s.radial_stiffness) / abs(s.axial_instability)
        if worst is None or dev > worst[0]:
            worst = (dev, b.name)
    if worst is None:
        return NotRun("no passive bearing states both radial_stiffness and axial_instability")
    dev, name = worst
    return Measure(
        value=dev,
        limit=0.05,
        explanation=(
            f"bearing {name}'s stated axial instability differs from twice its radial stiffness "
            f"by {100 * dev:.0f} %, which rigid magnets without iron cannot do (Earnshaw); "
            "give ring geometry to compute consistent values"
        ),
    )
