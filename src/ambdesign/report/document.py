"""The design report as data: a registry of sections built from the analyses.

A design review gets one document: the verdict and its gates, the spec with
units, then one section per analysis (stiffness bounds, Campbell diagram,
unbalance response, run-up, passive bearings, axial budget, plant,
controller, robust stability, lift-off, disturbance rejection). This module
builds that document as plain data (:class:`Report`); the renderers
(:mod:`ambdesign.report.html`, :mod:`ambdesign.report.markdown`) turn it into
files, and :func:`ambdesign.io.write_text` writes them.

Sections are thin. Every number comes from an analysis result reached
through :class:`ambdesign.analyses.Results` and every figure from the
owning module's ``plot_*(result, *, ax=None) -> Figure``; nothing is
recomputed here (one formula, one place). A section whose analysis is not
part of this build, or does not apply to the design (the analysis raises
:class:`~ambdesign.errors.DesignError`), is left out with a note saying why.

Adding a section is one function in a module of :data:`SECTION_MODULES`::

    @section("campbell", title="Campbell diagram and critical speeds", analyses=("campbell",))
    def _campbell(ctx: Context) -> Body | Omit:
        r = ctx.results["campbell"]
        return Body(
            blocks=(ctx.plot("ambdesign.plots.rotor:plot_campbell", r, name="campbell",
                             caption="..."),),
            assumptions=("...",),
            equations=("eq. 5: ...",),
        )

The report is deterministic for a given design and ambdesign version apart
from its ``generated`` timestamp, which the caller passes in.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field, fields, is_dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

from ambdesign.display import display, fmt, margin_text
from ambdesign.errors import DesignError

if TYPE_CHECKING:
    from matplotlib.figure import Figure as MplFigure

    from ambdesign.analyses import Results
    from ambdesign.gates.verdict import CheckOutcome
    from ambdesign.model import Design

RPM = 60.0 / (2.0 * math.pi)
"""rad/s -> rpm."""

FIGURE_DPI = 150
"""Resolution of the embedded and saved PNG figures [dots per inch]."""


# --------------------------------------------------------------------------- document model


@dataclass(frozen=True)
class Paragraph:
    """A paragraph of plain text (renderers escape it)."""

    text: str


@dataclass(frozen=True)
class Table:
    """A table of preformatted cells.

    Attributes
    ----------
    columns : tuple of str
        Header cells.
    rows : tuple of tuple of str
        Body cells, one tuple per row, ``len(columns)`` each.
    caption : str
        One line above the table.
    numeric : tuple of bool
        Per column: right-align (numbers). Default: every column but the first.
    """

    columns: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    caption: str = ""
    numeric: tuple[bool, ...] = ()

    def __post_init__(self) -> None:
        for row in self.rows:
            if len(row) != len(self.columns):
                raise ValueError(f"expected {len(self.columns)} cells per row, instead received {row!r}")
        if not self.numeric:
            object.__setattr__(self, "numeric", tuple(i > 0 for i in range(len(self.columns))))


@dataclass(frozen=True)
class Figure:
    """A rendered figure.

    Attributes
    ----------
    name : str
        File stem, unique in the report (``<section>-<name>``).
    caption : str
        What the figure shows.
    png : bytes
        The PNG image (deterministic for a given matplotlib version).
    width, height : int
        Pixel size of the PNG.
    """

    name: str
    caption: str
    png: bytes = field(repr=False)
    width: int = 0
    height: int = 0


@dataclass(frozen=True)
class Note:
    """A highlighted remark: ``info`` (an omission, a modelling note) or ``warning``."""

    text: str
    level: Literal["info", "warning"] = "info"


Block = Paragraph | Table | Figure | Note


@dataclass(frozen=True)
class Body:
    """What a section function returns.

    Attributes
    ----------
    blocks : tuple of Block
        Content in reading order.
    assumptions : tuple of str
        Modelling assumptions the numbers rest on.
    equations : tuple of str
        Equations and sources cited (paper eq. numbers, standards, textbooks).
    summary : str
        One sentence for the table of contents and the top of the section.
    """

    blocks: tuple[Block, ...] = ()
    assumptions: tuple[str, ...] = ()
    equations: tuple[str, ...] = ()
    summary: str = ""


@dataclass(frozen=True)
class Omit:
    """A section function's answer when the section does not apply: why."""

    reason: str


@dataclass(frozen=True)
class Section:
    """A built section of the report."""

    id: str
    title: str
    blocks: tuple[Block, ...]
    assumptions: tuple[str, ...]
    equations: tuple[str, ...]
    summary: str = ""

    @property
    def figures(self) -> tuple[Figure, ...]:
        """The figures of this section."""
        return tuple(b for b in self.blocks if isinstance(b, Figure))


@dataclass(frozen=True)
class Omitted:
    """A section left out, and why."""

    id: str
    title: str
    reason: str


@dataclass(frozen=True)
class Report:
    """The whole report of one design.

    Attributes
    ----------
    title : str
        Document title.
    design_name : str
    spec : str
        The spec as named by the user.
    version : str
        ambdesign version.
    generated : str
        Timestamp (ISO 8601, UTC) given by the caller; the only non-deterministic field.
    passed : bool
        The verdict: no error-severity gate fails.
    sections : tuple of Section
        In report order.
    omitted : tuple of Omitted
        Sections left out, with the reason.
    check : dict
        The JSON document of ``ambdesign check`` for the same spec.
    """

    title: str
    design_name: str
    spec: str
    version: str
    generated: str
    passed: bool
    sections: tuple[Section, ...]
    omitted: tuple[Omitted, ...]
    check: dict[str, Any]

    @property
    def figures(self) -> tuple[Figure, ...]:
        """Every figure, in report order."""
        return tuple(f for s in self.sections for f in s.figures)


# --------------------------------------------------------------------------- context


@dataclass
class Context:
    """What a section function sees.

    Attributes
    ----------
    design : Design
    results : Results
        Lazy analysis results of ``design`` (shared by every section).
    outcome : CheckOutcome
        The evaluated gates (the verdict).
    section_id : str
        Id of the section being built (prefix of its figure names).
    """

    design: Design
    results: Results
    outcome: CheckOutcome
    section_id: str = ""

    def plot(
        self,
        ref: str,
        result: Any,
        *,
        name: str,
        caption: str,
        **kwargs: Any,
    ) -> Figure | Note:
        """Draw a figure with another module's plot function and render it to PNG.

        Parameters
        ----------
        ref : str
            ``"module:function"``, e.g. ``"ambdesign.plots.rotor:plot_campbell"``.
        result : object
            The analysis result the plot function takes.
        name : str
            Figure name within the section.
        caption : str
            Caption under the figure.
        **kwargs
            Further keyword options of the plot function.

        Returns
        -------
        Figure or Note
            The figure, or a note saying the plot function is not in this build.
        """
        module, _, attr = ref.partition(":")
        fn = _optional_attr(module, attr)
        if fn is None:
            return Note(f"Figure not available: {ref} is not part of this ambdesign build.")
        fig = fn(result, **kwargs)
        return render_figure(fig, name=f"{self.section_id}-{name}", caption=caption)

    def gate(self, gate_id: str) -> Any | None:
        """The evaluated gate ``gate_id`` (None when disabled or not applicable)."""
        return next((g for g in self.outcome.gates if g.id == gate_id), None)

    def gate_table(self, ids: Sequence[str], *, caption: str = "Gates of this section") -> Table | None:
        """A table of the evaluated gates among ``ids`` (None when none was evaluated)."""
        wanted = set(ids)
        gates = [g for g in self.outcome.gates if g.id in wanted]
        return gates_table(gates, caption=caption) if gates else None


def _optional_attr(module: str, attr: str) -> Any | None:
    """``module.attr``, or None when that ambdesign module (or the attribute) does not exist."""
    try:
        mod = importlib.import_module(module)
    except ModuleNotFoundError as exc:
        if exc.name is not None and (module == exc.name or module.startswith(exc.name + ".")):
            return None
        raise
    return getattr(mod, attr, None)


def render_figure(fig: MplFigure, *, name: str, caption: str) -> Figure:
    """Render a matplotlib figure to deterministic PNG bytes (and let it go)."""
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=FIGURE_DPI, metadata={"Software": None})
    width, height = fig.canvas.get_width_height()
    scale = FIGURE_DPI / fig.dpi
    return Figure(
        name=name,
        caption=caption,
        png=buf.getvalue(),
        width=round(width * scale),
        height=round(height * scale),
    )


# --------------------------------------------------------------------------- registry

SectionFn = Callable[[Context], Body | Omit]


@dataclass(frozen=True)
class SectionDef:
    """A registered section.

    Attributes
    ----------
    id : str
        Stable id (HTML anchor, figure prefix).
    title : str
    fn : callable
        ``fn(ctx) -> Body | Omit``.
    analyses : tuple of str
        Analyses the section needs; the section is omitted when one is not
        registered in :data:`ambdesign.analyses.ANALYSES` or its module is
        missing.
    """

    id: str
    title: str
    fn: SectionFn
    analyses: tuple[str, ...] = ()


SECTION_MODULES: tuple[str, ...] = (
    "ambdesign.report.overview",
    "ambdesign.report.rotor",
    "ambdesign.report.axial",
)
"""Modules holding section functions, in report order (within one: order of definition)."""

SECTIONS: dict[str, SectionDef] = {}
"""Section id -> definition, in report order (the order of registration)."""


def sections() -> dict[str, SectionDef]:
    """Every registered section, in report order (imports :data:`SECTION_MODULES`)."""
    for module in SECTION_MODULES:
        importlib.import_module(module)
    return SECTIONS


def section(id: str, *, title: str, analyses: Iterable[str] = ()) -> Callable[[SectionFn], SectionFn]:
    """Register a report section (decorator)."""

    def deco(fn: SectionFn) -> SectionFn:
        if id in SECTIONS and SECTIONS[id].fn is not fn:
            raise RuntimeError(f"report section {id!r} registered twice")
        SECTIONS[id] = SectionDef(id, title, fn, tuple(analyses))
        return fn

    return deco


def missing_analysis(name: str) -> str | None:
    """Why analysis ``name`` cannot run in this build (None when it can)."""
    from ambdesign.analyses import ANALYSES

    if name not in ANALYSES:
        return f"the analysis {name!r} is not part of this ambdesign build yet"
    module, _, attr = ANALYSES[name].partition(":")
    if _optional_attr(module, attr) is None:
        return f"the analysis {name!r} is registered but {ANALYSES[name]} is missing"
    return None


# --------------------------------------------------------------------------- building


def build_report(
    design: Design,
    *,
    spec_label: str,
    generated: str,
    only: Iterable[str] | None = None,
    progress: Callable[[str], None] | None = None,
) -> Report:
    """Build the report of a design.

    Parameters
    ----------
    design : Design
    spec_label : str
        How the spec is named (as in ``ambdesign check``).
    generated : str
        Timestamp to print (the caller's clock; tests pass a fixed one).
    only : iterable of str, optional
        Build only these section ids (the rest are not mentioned).
    progress : callable, optional
        Called with a short label before each step (the CLI shows it).

    Returns
    -------
    Report
    """
    from ambdesign import __version__
    from ambdesign.analyses import Results

    step = progress or (lambda _label: None)
    step("gates")
    results = Results(design)
    from ambdesign.gates.verdict import run_check

    outcome = run_check(design, spec_label=spec_label, results=results)  # check's verdict, shared results
    ctx = Context(design=design, results=results, outcome=outcome)
    wanted = None if only is None else set(only)
    built: list[Section] = []
    omitted: list[Omitted] = []
    for sid, sdef in sections().items():
        if wanted is not None and sid not in wanted:
            continue
        step(sdef.title)
        one = build_section(sdef, ctx)
        if isinstance(one, Section):
            built.append(one)
        else:
            omitted.append(one)
    return Report(
        title=f"Design report: {design.name}",
        design_name=design.name,
        spec=spec_label,
        version=__version__,
        generated=generated,
        passed=outcome.passed,
        sections=tuple(built),
        omitted=tuple(omitted),
        check=outcome.to_dict(),
    )


def build_section(sdef: SectionDef, ctx: Context) -> Section | Omitted:
    """Build one section, or say why it is left out."""
    for name in sdef.analyses:
        why = missing_analysis(name)
        if why is not None:
            return Omitted(sdef.id, sdef.title, why + ".")
    ctx.section_id = sdef.id
    try:
        out = sdef.fn(ctx)
    except DesignError as exc:
        return Omitted(sdef.id, sdef.title, f"does not apply to this design: {exc}")
    finally:
        ctx.section_id = ""
    if isinstance(out, Omit):
        return Omitted(sdef.id, sdef.title, out.reason)
    return Section(
        id=sdef.id,
        title=sdef.title,
        blocks=tuple(b for b in out.blocks if b is not None),
        assumptions=out.assumptions,
        equations=out.equations,
        summary=out.summary,
    )


# --------------------------------------------------------------------------- formatting helpers


def gates_table(gates: Sequence[Any], *, caption: str) -> Table:
    """Rows of evaluated gates: result, id, value, limit, margin, severity, explanation."""
    rows = []
    for g in gates:
        mark = "pass" if g.passed else ("FAIL" if g.severity == "error" else "warn")
        sense = ">=" if g.sense == "min" else "<="
        text = g.explanation + (f" Relaxed: {g.reason}" if g.reason else "")
        rows.append(
            (
                mark,
                g.id,
                display(g.value, g.unit),
                f"{sense} {display(g.limit, g.unit)}",
                margin_text(g.margin),
                g.severity,
                text,
            )
        )
    return Table(
        columns=("result", "gate", "value", "limit", "margin", "severity", "what it means"),
        rows=tuple(rows),
        caption=caption,
        numeric=(False, False, True, True, True, False, False),
    )


def q(value: float | None, unit: str = "", *, digits: int = 4, scale: float = 1.0) -> str:
    """A number with ``digits`` significant digits and its unit (``-`` for None)."""
    if value is None:
        return "-"
    text = fmt(float(value) * scale, digits)
    return f"{text} {unit}".rstrip()


def rpm(speed: float | None, *, digits: int = 4) -> str:
    """An angular speed [rad/s] shown in rpm."""
    return "none" if speed is None else q(speed, "rpm", digits=digits, scale=RPM)


# Display units of model fields for the spec table: field name -> (unit, factor from SI).
_FIELD_UNITS: dict[str, tuple[str, float]] = {
    "mass": ("kg", 1.0),
    "inertia_transverse": ("kg m²", 1.0),
    "inertia_polar": ("kg m²", 1.0),
    "cg_to_pivot": ("mm", 1e3),
    "eccentricity": ("µm", 1e6),
    "balance_grade": ("mm/s", 1e3),
    "rated_speed": ("rpm", RPM),
    "bearing_gap": ("mm", 1e3),
    "vibration_limit": ("mm", 1e3),
    "damping_ratio": ("", 1.0),
    "radial_stiffness": ("N/m", 1.0),
    "tilt_stiffness": ("N m/rad", 1.0),
    "axial_instability": ("N/m", 1.0),
    "axial_force": ("N", 1.0),
    "position": ("mm", 1e3),
    "radial_damping": ("N s/m", 1.0),
    "pole_area_inner": ("mm²", 1e6),
    "pole_area_outer": ("mm²", 1e6),
    "turns": ("", 1.0),
    "remanence": ("T", 1.0),
    "magnet_thickness": ("mm", 1e3),
    "magnet_mu_r": ("", 1.0),
    "leakage_factor": ("", 1.0),
    "current_factor": ("", 1.0),
    "nominal_gap": ("mm", 1e3),
    "coil_resistance": ("Ω", 1.0),
    "coil_inductance": ("mH", 1e3),
    "current_limit": ("A", 1.0),
    "supply_voltage": ("V", 1.0),
    "bandwidth": ("Hz", 1.0),
    "sample_rate": ("Hz", 1.0),
    "recovery": ("", 1.0),
    "recovery_error": ("", 1.0),
    "safety_factor": ("", 1.0),
    "sweep_from": ("Hz", 1.0),
    "sweep_to": ("Hz", 1.0),
    "touchdown_gap": ("mm", 1e3),
    "time_constant": ("ms", 1e3),
    "duration": ("s", 1.0),
    "sensor_noise": ("µm", 1e6),
    "settling_band": ("", 1.0),
    "acceleration": ("rad/s²", 1.0),
    "motor_torque": ("mN m", 1e3),
    "speed_min": ("rpm", RPM),
    "speed_max": ("rpm", RPM),
    "operating_min": ("rpm", RPM),
    "operating_max": ("rpm", RPM),
    "speed_points": ("", 1.0),
    "harmonics": ("", 1.0),
    "frequency_min": ("Hz", 1.0),
    "frequency_max": ("Hz", 1.0),
    "frequency_points": ("", 1.0),
    "disturbance_speeds": ("rpm", RPM),
    "inner_radius": ("mm", 1e3),
    "outer_radius": ("mm", 1e3),
    "height": ("mm", 1e3),
    "z": ("mm", 1e3),
    "polarization": ("T", 1.0),
    "mu_r": ("", 1.0),
    "frequency": ("Hz", 1.0),
    "gain": ("m/A", 1.0),
}


def field_value(name: str, value: Any) -> str:
    """A model field's value in its display unit (SI with ``(SI)`` for unknown fields)."""
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, str):
        return value or "-"
    unit, factor = _FIELD_UNITS.get(name, ("(SI)", 1.0))
    if isinstance(value, tuple | list):
        if not value:
            return "-"
        if all(isinstance(v, int | float) for v in value):
            return (", ".join(_plain(float(v) * factor) for v in value) + f" {unit}").rstrip()
        return f"{len(value)} items"
    if isinstance(value, int | float):
        return f"{_plain(float(value) * factor)} {unit}".rstrip()
    return str(value)


def _plain(x: float) -> str:
    """A spec value as written: up to 6 significant digits, no trailing zeros."""
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return f"{x:,.6g}"


def dataclass_rows(obj: Any, *, skip: Iterable[str] = ()) -> tuple[tuple[str, str], ...]:
    """(field, display value) rows of a model dataclass's scalar and numeric-tuple fields."""
    skipped = set(skip)
    rows = []
    for f in fields(obj):
        if f.name in skipped:
            continue
        value = getattr(obj, f.name)
        if is_dataclass(value) or (isinstance(value, tuple) and value and is_dataclass(value[0])):
            continue  # nested parts get their own tables
        if isinstance(value, Mapping) or (isinstance(value, tuple) and not value):
            continue  # maps (gate settings) have their own table; empty parts are not shown
        rows.append((f.name, field_value(f.name, value)))
    return tuple(rows)


# --------------------------------------------------------------------------- writing


REPORT_FILES = ("report.html", "report.md", "check.json")
"""Files of a report folder (figures go to ``figures/`` beside them)."""


def write_report(report: Report, directory: str | Path, *, force: bool = False) -> list[Path]:
    """Write the HTML, the Markdown with its PNG figures and ``check.json`` into ``directory``.

    The folder is created when missing. Nothing is written when a target
    exists and ``force`` is false (the whole set is checked first).

    Returns
    -------
    list of Path
        The files written, HTML first.
    """
    from ambdesign.errors import OutputExistsError
    from ambdesign.io import write_bytes, write_json, write_text
    from ambdesign.report.html import render_html
    from ambdesign.report.markdown import render_markdown

    out = Path(directory)
    markdown, figures = render_markdown(report)
    targets = [out / name for name in REPORT_FILES] + [out / rel for rel in figures]
    if not force:
        existing = [str(p) for p in targets if p.exists()]
        if existing:
            raise OutputExistsError(
                f"{', '.join(existing)} exist{'s' if len(existing) == 1 else ''}: "
                "expected a new report folder, pass --force to overwrite"
            )
    out.mkdir(parents=True, exist_ok=True)
    (out / "figures").mkdir(exist_ok=True)
    written = [
        write_text(out / "report.html", render_html(report), force=force),
        write_text(out / "report.md", markdown, force=force),
    ]
    json_path = write_json(out / "check.json", report.check, force=force)
    assert json_path is not None
    written.append(json_path)
    written += [write_bytes(out / rel, png, force=force) for rel, png in figures.items()]
    return written
