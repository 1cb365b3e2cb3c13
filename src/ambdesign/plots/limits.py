"""Which reference lines a figure may draw: the paper's limits only on the paper's fan.

The gates of lift-off and disturbance rejection default to the paper's own
numbers (sec. 5: settles within 0.3 s, peak below 2.5 A, steady below
0.1 A, static stiffness above 1e7 N/m). Drawn on any design as "paper:"
lines they would read as requirements of that design; so a figure draws a
limit only when the spec sets it (``gates.<id>.limit``, labelled "spec:")
or when the design is the paper's fan (labelled "paper:").
"""

from __future__ import annotations

from dataclasses import dataclass

from ambdesign.model import Design

#: the bundled spec's name (src/ambdesign/data/fan.yaml): the design the paper's limits belong to.
PAPER_DESIGN_PREFIX = "Yeh (2015)"


@dataclass(frozen=True)
class ReferenceLimit:
    """A limit line for a figure.

    Attributes
    ----------
    gate : str
        Gate id the limit belongs to.
    value : float
        The limit [the gate's SI unit].
    label : str
        Legend text, saying where the limit comes from ("paper: ..." or "spec: ...").
    """

    gate: str
    value: float
    label: str


def _paper() -> dict[str, tuple[float, str]]:
    from ambdesign.axial.budget import PAPER_STEADY_CURRENT
    from ambdesign.gates.liftoff import PAPER_PEAK_CURRENT, PAPER_SETTLING_TIME
    from ambdesign.timedomain.disturbance import PAPER_STATIC_STIFFNESS

    return {
        "liftoff-settling": (PAPER_SETTLING_TIME, "within {:g} s"),
        "liftoff-peak-current": (PAPER_PEAK_CURRENT, "peak < {:g} A"),
        "liftoff-steady-current": (PAPER_STEADY_CURRENT, "steady < {:g} A"),
        "static-stiffness": (PAPER_STATIC_STIFFNESS, "static > {:.3g} N/m"),
    }


def is_paper_design(design: Design) -> bool:
    """Whether ``design`` is the paper's fan (the bundled spec, by its name)."""
    return design.name.startswith(PAPER_DESIGN_PREFIX)


def reference_limits(design: Design, gate_ids: tuple[str, ...]) -> dict[str, ReferenceLimit]:
    """The limit lines of ``gate_ids`` a figure of ``design`` may draw, by gate id.

    A limit the spec sets (``gates.<id>.limit``) is drawn as "spec: ...";
    the paper's default only for the paper's own fan, as "paper: ...";
    otherwise none.
    """
    paper = _paper()
    out: dict[str, ReferenceLimit] = {}
    for gid in gate_ids:
        value, form = paper[gid]
        cfg = design.gates.get(gid)
        if cfg is not None and cfg.limit is not None:
            out[gid] = ReferenceLimit(gid, cfg.limit, "spec: " + form.format(cfg.limit))
        elif is_paper_design(design):
            out[gid] = ReferenceLimit(gid, value, "paper: " + form.format(value))
    return out
