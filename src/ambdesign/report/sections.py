"""The report's sections: their registry, the context they are built in, shared formatting.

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
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, fields, is_dataclass
from typing import TYPE_CHECKING, Any

from ambdesign.display import display, fmt
from ambdesign.report.document import Body, Figure, Note, Omit, Table

if TYPE_CHECKING:
    from matplotlib.figure import Figure as MplFigure

    from ambdesign.analyses import Results
    from ambdesign.gates.verdict import CheckOutcome
    from ambdesign.model import Design


RPM = 60.0 / (2.0 * math.pi)


FIGURE_DPI = 150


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
    "ambdesign.report.bending",
    "ambdesign.report.axial",
)


SECTIONS: dict[str, SectionDef] = {}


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


def gates_table(gates: Sequence[Any], *, caption: str) -> Table:
    """Rows of evaluated gates: result, id, value, limit, margin, severity, explanation."""
    from ambdesign.display import gate_margin

    rows = []
    for g in gates:
        ran = getattr(g, "not_run", None) is None
        mark = "pass" if g.passed else ("FAIL" if g.severity == "error" else "warn")
        sense = ">=" if g.sense == "min" else "<="
        text = g.explanation + (f" Relaxed: {g.reason}" if g.reason else "")
        limit = "" if g.limit is None else f"{sense} {display(g.limit, g.unit)}"  # None: not run, none set
        if not ran or g.value is not None:
            value = display(g.value, g.unit)
        else:  # no value: a dash, the reason once (in its explanation: "because static-stability fails")
            value = "unbounded" if g.missing == "unbounded" else "-"
        rows.append(
            (
                mark if ran else "not run",
                g.id,
                value,
                limit,
                gate_margin(g) if ran else "-",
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
    "eccentricity": ("um", 1e6),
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
    "sensor_noise": ("um", 1e6),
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
