"""The README's figures and their captions, from the current code.

- ``docs/figures/campbell.png``: ``ambdesign campbell --plot`` on the bundled fan
  (its free rigid rotor: statically unstable);
- ``docs/figures/campbell-fixed-point.png``: the same fan with
  ``rotor.model: fixed-point``, the paper's reading (pivot O held radially).

Each caption quotes what its figure draws, computed here from the same
result (critical speeds, the modes that grow), so a change of the physics
changes the caption. ``docs/make_docs.py`` writes the figures and puts
:func:`readme_block` between the figure markers of README.md; its
``--check`` (tests/test_docs.py) compares the captions. The PNG files are
rewritten, not compared: their bytes depend on the matplotlib version.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

DOCS = Path(__file__).resolve().parent
FIGURES = DOCS / "figures"
FAN = DOCS.parent / "configs" / "fan.yaml"
RPM = 60.0 / (2.0 * math.pi)
START, END = "<!-- figures:start -->", "<!-- figures:end -->"


@dataclass(frozen=True)
class ReadmeFigure:
    """One README figure: its file name, alt text, what it is and how to draw it, the result it draws."""

    name: str
    alt: str
    command: str
    result: Any


def _fan(edits: dict[str, Any]) -> Any:
    """The bundled fan with ``edits`` (dotted spec paths) applied, loaded beside its data files."""
    import yaml

    from ambdesign.spec import load_spec, load_spec_text
    from ambdesign.spec.variants import set_path

    if not edits:
        return load_spec(FAN)
    data = yaml.safe_load(FAN.read_text(encoding="utf-8"))
    for path, value in edits.items():
        set_path(data, path, value)
    return load_spec_text(yaml.safe_dump(data, sort_keys=False), file="fan.yaml", base=FAN.parent)


def figures() -> list[ReadmeFigure]:
    """The README's figures, each with the Campbell result ``ambdesign campbell`` computes."""
    from ambdesign.analyses import Results

    out = []
    for name, edits, alt, command in (
        ("campbell", {}, "Campbell diagram of the bundled fan",
         "The bundled fan (`ambdesign campbell --plot campbell.png`)"),
        ("campbell-fixed-point", {"rotor.model": "fixed-point"},
         "Campbell diagram of the fan with rotor.model: fixed-point",
         "The same fan with `rotor.model: fixed-point` in its spec, the paper's reading "
         "(`ambdesign campbell SPEC --plot campbell.png`)"),
    ):
        out.append(ReadmeFigure(name, alt, command, Results(_fan(edits))["campbell"]))
    return out


def _where(speed: float, operating: tuple[float, float]) -> str:
    lo, hi = operating
    if speed < lo:
        return "below the operating range"
    if speed > hi:
        return "above rated speed"
    return "inside the shaded operating range"


def campbell_caption(result: Any) -> str:
    """What the Campbell diagram ``result`` shows, in a sentence or two, with its numbers."""
    if not result.stable:
        grow = [b for b in result.branches if (b.damping_ratio < -1e-12).any()]
        kinds = sorted({b.mode_type for b in grow})
        every = all(
            any(b.damping_ratio[k] < -1e-12 for b in grow) for k in range(result.speed.size)
        )
        where = "at every speed drawn" if every else "over part of the speed range"
        return (
            f"the {result.assembly} rigid rotor is statically unstable (gate `static-stability`): "
            f"its {' and '.join(kinds)} mode grows {where} (the red band under the branch), so "
            f"it has no critical speeds, and the diagram's title says so"
        )
    parts = []
    by_type: dict[str, list[Any]] = {}
    for c in result.critical(harmonic=1.0):
        by_type.setdefault(c.mode_type, []).append(c)
    for kind, crossings in by_type.items():
        speeds = sorted({round(c.speed * RPM) for c in crossings})
        if len(speeds) == 1:
            dirs = " and ".join(sorted({c.direction for c in crossings}))
            parts.append(f"the {kind} mode at {speeds[0]:,} rpm ({dirs}), "
                         f"{_where(crossings[0].speed, result.operating_range)}")
        else:
            each = " and ".join(f"{round(c.speed * RPM):,} rpm ({c.direction})"
                                for c in sorted(crossings, key=lambda c: c.speed))
            places = {_where(c.speed, result.operating_range) for c in crossings}
            parts.append(f"the {kind} whirl meets the 1x line at {each}, {', '.join(sorted(places))}")
    return "; ".join(parts) if parts else "no branch crosses the 1x line"


def readme_block(figs: list[ReadmeFigure] | None = None) -> str:
    """The README text between the figure markers: each image and its caption."""
    import textwrap

    figs = figures() if figs is None else figs
    out = [START]
    for f in figs:
        caption = textwrap.fill(f"*{f.command}: {campbell_caption(f.result)}.*", 78)
        out += ["", f"![{f.alt}](docs/figures/{f.name}.png)", "", caption]
    note = ("*The paper's \"resonance at 2,200 rpm\" follows from I_a = 1.4e-5 kg m^2 instead "
            "(docs/validation.md). `python docs/make_docs.py` draws these figures and writes "
            "their captions.*")
    out += ["", textwrap.fill(note, 78), "", END]
    return "\n".join(out)


def write(figs: list[ReadmeFigure] | None = None) -> list[Path]:
    """Draw every README figure into docs/figures/ (``save_figure``: what ``--plot`` writes)."""
    from ambdesign.io import save_figure
    from ambdesign.plots.rotor import plot_campbell

    figs = figures() if figs is None else figs
    FIGURES.mkdir(exist_ok=True)
    return [save_figure(plot_campbell(f.result), FIGURES / f"{f.name}.png", force=True) for f in figs]
