"""The validation page: every number of Yeh (2015) that ambdesign computes, beside ambdesign's.

Each :class:`Row` holds the paper's value as printed, where it is printed,
ambdesign's value, the relative difference, whether they agree at the
tolerance the printed figure supports, and the reason for every difference
(extraction garbling, an inconsistent printed parameter, a modelling
choice). ``expect`` records what the page claims; the tests and
``ambdesign validate`` fail when a row comes out otherwise.

Numbers come from the owning modules' public functions and analysis
results, never re-derived here. Rows are grouped by topic providers
registered with :func:`provider`; a provider whose module is not part of the
build yields one "not computed" row saying so. Adding a row is one call in
the topic's provider.

The paper's printed parameters are the bundled fan's; where the paper's own
numbers follow from another value (the polar inertia 1.4e-5 kg m^2 instead
of the printed 1.4e-4), the row says which it uses. Rows about the paper's
Table 1 sums use the *stated* bearing properties even when the spec gives
ring geometry (geometry-computed values have their own rows).
"""

from __future__ import annotations

import dataclasses
import importlib
import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

from ambdesign.cli.common import fmt

if TYPE_CHECKING:
    from ambdesign.model import Design

Status = Literal["agrees", "differs", "not computed"]
Expect = Literal["agrees", "differs"]
Kind = Literal["equal", "above", "below", "within", "claim"]

RPM = 60.0 / (2.0 * math.pi)
"""rad/s -> rpm."""

PAPER = "Yeh (2015)"
PAPER_POLAR_INERTIA = 1.4e-5
"""The polar inertia [kg m^2] the paper's 55 N m/rad and 2,200 rpm follow from."""


@dataclass(frozen=True)
class Row:
    """One line of the validation page.

    Attributes
    ----------
    topic : str
        Provider (group) the row belongs to.
    quantity : str
        What is compared.
    source : str
        Where the paper prints it (section, equation, table, figure).
    paper_text : str
        The paper's value as printed (with its unit).
    value_text : str
        ambdesign's value as shown (same unit).
    status : {"agrees", "differs", "not computed"}
    expect : {"agrees", "differs"} or None
        What the page claims (None: not asserted, e.g. a designer's choice).
    reason : str
        Why the row differs, or on what basis it agrees.
    paper : float or None
        The paper's value [unit] (None for a claim without one number).
    value : float or None
        ambdesign's value [unit].
    unit : str
        Unit of ``paper`` and ``value`` as shown.
    tolerance : float or None
        Relative tolerance of an ``equal`` comparison.
    kind : {"equal", "above", "below", "within", "claim"}
        How the comparison is made.
    """

    topic: str
    quantity: str
    source: str
    paper_text: str
    value_text: str
    status: Status
    expect: Expect | None
    reason: str
    paper: float | None = None
    value: float | None = None
    unit: str = ""
    tolerance: float | None = None
    kind: Kind = "equal"

    @property
    def relative_difference(self) -> float | None:
        """(value - paper) / |paper| for numeric rows, None otherwise."""
        if self.kind != "equal" or self.paper in (None, 0.0) or self.value is None:
            return None
        assert self.paper is not None
        return (self.value - self.paper) / abs(self.paper)

    @property
    def difference_text(self) -> str:
        """The relative difference for the table (``-`` when not a numeric comparison)."""
        d = self.relative_difference
        if d is None:
            return "-"
        if abs(d) < 5e-5:
            return "0.00%"
        return f"{d:+.2%}" if abs(d) < 0.1 else f"{d:+.0%}"

    @property
    def as_expected(self) -> bool:
        """True when the status is what the page claims (or nothing is claimed)."""
        return self.expect is None or self.status == self.expect

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        d = dataclasses.asdict(self)
        d["relative_difference"] = self.relative_difference
        return d


def _num(x: float, digits: int) -> str:
    return fmt(x, digits)


def equal(
    topic: str,
    quantity: str,
    source: str,
    *,
    paper: float,
    value: float,
    unit: str,
    tolerance: float,
    expect: Expect | None,
    reason: str,
    printed: str | None = None,
    digits: int = 4,
) -> Row:
    """A row comparing two numbers at a relative tolerance."""
    agrees = abs(value - paper) <= tolerance * abs(paper)
    return Row(
        topic=topic,
        quantity=quantity,
        source=source,
        paper_text=printed or f"{_num(paper, digits)} {unit}".rstrip(),
        value_text=f"{_num(value, digits)} {unit}".rstrip(),
        status="agrees" if agrees else "differs",
        expect=expect,
        reason=reason,
        paper=paper,
        value=value,
        unit=unit,
        tolerance=tolerance,
        kind="equal",
    )


def inequality(
    topic: str,
    quantity: str,
    source: str,
    *,
    limit: float,
    value: float,
    sense: Literal["above", "below"],
    unit: str,
    expect: Expect | None,
    reason: str,
    printed: str | None = None,
    digits: int = 4,
) -> Row:
    """A row for a claim 'above' or 'below' a printed limit."""
    holds = value > limit if sense == "above" else value < limit
    sign = ">" if sense == "above" else "<"
    return Row(
        topic=topic,
        quantity=quantity,
        source=source,
        paper_text=printed or f"{sign} {_num(limit, digits)} {unit}".rstrip(),
        value_text=f"{_num(value, digits)} {unit}".rstrip(),
        status="agrees" if holds else "differs",
        expect=expect,
        reason=reason,
        paper=limit,
        value=value,
        unit=unit,
        kind=sense,
    )


def within(
    topic: str,
    quantity: str,
    source: str,
    *,
    low: float,
    high: float,
    values: Iterable[float | None],
    unit: str,
    expect: Expect | None,
    reason: str,
    printed: str | None = None,
    digits: int = 4,
) -> Row:
    """A row for values claimed to lie in a printed range."""
    vals = list(values)
    inside = all(v is not None and low <= v <= high for v in vals)
    shown = ", ".join("none" if v is None else _num(v, digits) for v in vals)
    return Row(
        topic=topic,
        quantity=quantity,
        source=source,
        paper_text=printed or f"{_num(low, digits)} to {_num(high, digits)} {unit}",
        value_text=f"{shown} {unit}".rstrip(),
        status="agrees" if inside else "differs",
        expect=expect,
        reason=reason,
        unit=unit,
        kind="within",
    )


def claim(
    topic: str,
    quantity: str,
    source: str,
    *,
    printed: str,
    holds: bool,
    value_text: str,
    expect: Expect | None,
    reason: str,
) -> Row:
    """A row for a statement of the paper that ambdesign confirms or not."""
    return Row(
        topic=topic,
        quantity=quantity,
        source=source,
        paper_text=printed,
        value_text=value_text,
        status="agrees" if holds else "differs",
        expect=expect,
        reason=reason,
        kind="claim",
    )


# --------------------------------------------------------------------------- providers

ProviderFn = Callable[["Design", Any], list[Row]]


@dataclass(frozen=True)
class Provider:
    """A topic's rows: ``fn(design, results)`` and the modules it needs."""

    topic: str
    title: str
    fn: ProviderFn
    modules: tuple[str, ...]


PROVIDERS: dict[str, Provider] = {}
"""Topic -> provider, in page order."""


def provider(topic: str, *, title: str, modules: Iterable[str] = ()) -> Callable[[ProviderFn], ProviderFn]:
    """Register the rows of one topic (decorator)."""

    def deco(fn: ProviderFn) -> ProviderFn:
        PROVIDERS[topic] = Provider(topic, title, fn, tuple(modules))
        return fn

    return deco


def _missing(modules: Iterable[str]) -> str | None:
    for module in modules:
        mod, _, attr = module.partition(":")
        try:
            m = importlib.import_module(mod)
        except ModuleNotFoundError as exc:
            if exc.name is not None and (mod == exc.name or mod.startswith(exc.name + ".")):
                return module
            raise
        if attr and not hasattr(m, attr):
            return module
    return None


def bundled_design() -> Design:
    """The bundled fan (the paper's printed parameters)."""
    from importlib.resources import files

    from ambdesign.spec import load_spec

    return load_spec(str(files("ambdesign") / "data" / "fan.yaml"), display="fan.yaml")


def stated_design(design: Design) -> Design:
    """The design with every passive bearing reduced to its stated (Table 1) values."""
    bearings = tuple(
        dataclasses.replace(b, rotor_rings=(), stator_rings=())
        for b in design.passive_bearings
        if b.stated is not None
    )
    return dataclasses.replace(design, passive_bearings=bearings)


def with_polar_inertia(design: Design, inertia_polar: float) -> Design:
    """The design with another polar inertia."""
    return dataclasses.replace(design, rotor=dataclasses.replace(design.rotor, inertia_polar=inertia_polar))


def validation_rows(design: Design | None = None) -> list[Row]:
    """Every row of the validation page, in page order.

    Parameters
    ----------
    design : Design, optional
        The design standing for the paper's fan (default: the bundled fan).
    """
    from ambdesign.analyses import Results

    d = design if design is not None else bundled_design()
    results = Results(d)
    rows: list[Row] = []
    for p in PROVIDERS.values():
        missing = _missing(p.modules)
        if missing is not None:
            rows.append(
                Row(
                    topic=p.topic,
                    quantity=p.title,
                    source="-",
                    paper_text="-",
                    value_text="-",
                    status="not computed",
                    expect=None,
                    reason=f"{missing} is not part of this ambdesign build yet.",
                    kind="claim",
                )
            )
            continue
        rows.extend(p.fn(d, results))
    return rows


# --------------------------------------------------------------------------- bounds and crossings

_GARBLED_IA = (
    "Inconsistent printed parameter: with the printed I_a = 1.4e-4 kg m^2 the bound is this; "
    "the paper's figure follows from I_a = 1.4e-5 kg m^2 (next rows), an exponent lost or "
    "mistyped in print."
)


@provider("bounds", title="Stiffness bounds (sec. 2)", modules=("ambdesign.bounds",))
def _bounds_rows(design: Design, results: Any) -> list[Row]:
    from ambdesign import bounds

    rotor = design.rotor
    fwd, bwd = bounds.tilt_crossing_free_bounds(rotor)
    fwd5, bwd5 = bounds.tilt_crossing_free_bounds(with_polar_inertia(design, PAPER_POLAR_INERTIA).rotor)
    t = "bounds"
    return [
        equal(
            t,
            "Radial resonance-free bound m Ω_r²",
            "sec. 2",
            paper=35_092.0,
            value=bounds.radial_resonance_free_bound(rotor),
            unit="N/m",
            tolerance=2e-5,
            expect="agrees",
            reason="Exact; printed to 1 N/m.",
            digits=5,
        ),
        equal(
            t,
            "Radial unbalance-amplitude bound m Ω_r² (1 + e/X)",
            "sec. 2",
            paper=47_000.0,
            value=bounds.radial_unbalance_bound(rotor),
            unit="N/m",
            tolerance=0.011,
            expect="agrees",
            reason="The exact bound is 47,023 N/m; the paper rounds it to the thousand "
            "(tolerance half a printed unit, 500 N/m).",
            digits=5,
        ),
        inequality(
            t,
            "Tilt stability: design k_θ above m g L",
            "sec. 2, eq. 3-4",
            limit=bounds.tilt_stability_bound(rotor),
            value=results["bearings"].tilt_stiffness,
            sense="above",
            unit="N m/rad",
            expect="agrees",
            printed="k_θ > m g L (= 0.0432 N m/rad, not printed)",
            reason="The paper states the condition only; m g L = 0.2 x 9.807 x 0.022 = 0.0432 N m/rad.",
        ),
        equal(
            t,
            "Crossing-free tilt bound, backward whirl, printed I_a",
            "sec. 2, eq. 5, Fig. 4",
            paper=55.0,
            value=bwd,
            unit="N m/rad",
            tolerance=0.01,
            expect="differs",
            reason=_GARBLED_IA,
            digits=3,
        ),
        equal(
            t,
            "Crossing-free tilt bound, forward whirl, printed I_a",
            "sec. 2, eq. 5, Fig. 4",
            paper=55.0,
            value=fwd,
            unit="N m/rad",
            tolerance=0.01,
            expect="differs",
            reason=_GARBLED_IA,
            digits=3,
        ),
        equal(
            t,
            "Crossing-free tilt bound (backward binds), I_a = 1.4e-5",
            "sec. 2, eq. 5",
            paper=55.0,
            value=max(fwd5, bwd5),
            unit="N m/rad",
            tolerance=0.01,
            expect="agrees",
            reason="Reproduces with I_a = 1.4e-5 kg m^2 (forward then needs "
            f"{fwd5:.1f} N m/rad); printed to 2 significant figures.",
            digits=3,
        ),
    ]


@provider(
    "totals",
    title="Bearing totals (sec. 3, 4.1)",
    modules=("ambdesign.bearings",),
)
def _totals_rows(design: Design, results: Any) -> list[Row]:
    from ambdesign.bearings import totals

    stated = totals(stated_design(design))
    passive_radial = sum(p.radial_stiffness for p in stated.passive)
    passive_tilt = sum(p.tilt_stiffness for p in stated.passive)
    t = "totals"
    return [
        equal(
            t,
            "Total passive radial stiffness (Table 1 sum)",
            "sec. 3",
            paper=46_000.0,
            value=passive_radial,
            unit="N/m",
            tolerance=1e-9,
            expect="agrees",
            reason="Sum of Table 1.",
            digits=5,
        ),
        equal(
            t,
            "Total radial stiffness with the active bearing",
            "sec. 3, 4.1",
            paper=47_000.0,
            value=stated.radial_stiffness,
            unit="N/m",
            tolerance=1e-9,
            expect="agrees",
            reason="Table 1 plus the active bearing's 1,000 N/m; 23 N/m short of the exact "
            "unbalance bound, which the spec relaxes to a warning with the paper's reason.",
            digits=5,
        ),
        equal(
            t,
            "Total passive tilting stiffness (Table 1 sum)",
            "sec. 3",
            paper=18.02,
            value=passive_tilt,
            unit="N m/rad",
            tolerance=1e-9,
            expect="agrees",
            reason="Sum of Table 1 (the active bearing adds 0.01 N m/rad).",
        ),
    ]


@provider(
    "crossings", title="Tilt resonance and critical speeds (sec. 2, 3, 5)", modules=("ambdesign.bounds",)
)
def _crossing_rows(design: Design, results: Any) -> list[Row]:
    from ambdesign import bounds
    from ambdesign.bearings import totals

    stated = totals(stated_design(design))
    k_t = sum(p.tilt_stiffness for p in stated.passive)  # the paper's 18.02
    fwd, bwd = bounds.tilt_crossings(design.rotor, k_t)
    rotor5 = with_polar_inertia(design, PAPER_POLAR_INERTIA).rotor
    fwd5, bwd5 = bounds.tilt_crossings(rotor5, k_t)
    rpm_ = [None if w is None else w * RPM for w in (fwd, bwd, fwd5, bwd5)]
    f, b, f5, b5 = rpm_
    t = "crossings"
    rows = [
        equal(
            t,
            "Tilt resonance of k_θ = 18.02 N m/rad (first crossing, backward), printed I_a",
            "sec. 3",
            paper=2_200.0,
            value=b if b is not None else math.nan,
            unit="rpm",
            tolerance=0.05,
            expect="differs",
            reason="Inconsistent printed parameter: with I_a = 1.4e-4 the crossings are "
            f"{b:,.0f} rpm (backward) and {f:,.0f} rpm (forward); the paper's 2,200 follows "
            "from I_a = 1.4e-5 (next row).",
        ),
        equal(
            t,
            "Tilt resonance of k_θ = 18.02 N m/rad (first crossing, backward), I_a = 1.4e-5",
            "sec. 3",
            paper=2_200.0,
            value=b5 if b5 is not None else math.nan,
            unit="rpm",
            tolerance=0.05,
            expect="agrees",
            reason=f"Crossings at {b5:,.0f} (backward) and {f5:,.0f} rpm (forward) bracket the "
            "paper's value; 2,200 is quoted to two significant figures, as read off Fig. 4 "
            "(tolerance 5 %).",
        ),
        within(
            t,
            "Tilt crossings inside the measured vibration peak, printed I_a",
            "sec. 5, Fig. 15",
            low=2_000.0,
            high=3_000.0,
            values=(b, f),
            unit="rpm",
            expect="differs",
            printed="peak between 2,000 and 3,000 rpm",
            reason="With the printed I_a the forward crossing (3,201 rpm) falls outside the "
            "measured band: the printed I_a is inconsistent with the experiment too.",
        ),
        within(
            t,
            "Tilt crossings inside the measured vibration peak, I_a = 1.4e-5",
            "sec. 5, Fig. 15",
            low=2_000.0,
            high=3_000.0,
            values=(b5, f5),
            unit="rpm",
            expect="agrees",
            printed="peak between 2,000 and 3,000 rpm",
            reason="Both crossings lie in the band where the paper measures the largest radial vibration.",
        ),
    ]
    radial = results["bounds"].radial_resonance
    rows.append(
        inequality(
            t,
            "Radial critical speed of k_r = 47,000 N/m above rated speed",
            "sec. 2",
            limit=design.rotor.rated_speed * RPM,
            value=(radial or 0.0) * RPM,
            sense="above",
            unit="rpm",
            expect="agrees",
            reason=f"√(k_r/m) = {(radial or 0.0) * RPM:,.0f} rpm: the resonance is placed above "
            "the rated 4,000 rpm, as the paper designs it (the number itself is not printed).",
        )
    )
    return rows


# --------------------------------------------------------------------------- rendering


def render_markdown(rows: list[Row]) -> str:
    """The validation page (deterministic: no timestamp, rows in page order)."""
    n = len(rows)
    n_agree = sum(r.status == "agrees" for r in rows)
    n_differ = sum(r.status == "differs" for r in rows)
    n_missing = sum(r.status == "not computed" for r in rows)
    lines = [
        "# Validation against Yeh (2015)",
        "",
        "<!-- Generated by `ambdesign validate -o docs/validation.md --force`; do not edit by hand. -->",
        "",
        "Every number of the paper that ambdesign computes, beside ambdesign's value for the bundled "
        "fan (`configs/fan.yaml`, the paper's printed parameters). *Agrees* means within the "
        "tolerance the printed figure supports (half its last printed digit unless the row says "
        "otherwise); for a claim (above, below, within a range) it means the claim holds. Every "
        "difference has its reason: extraction garbling, an inconsistent printed parameter, or a "
        "modelling choice.",
        "",
        f"**{n} rows: {n_agree} agree, {n_differ} differ**"
        + (f", {n_missing} not computed" if n_missing else "")
        + ". The tests (`tests/test_validation.py`) assert the status of every row the page "
        "claims; `ambdesign validate` exits 1 when one comes out otherwise.",
        "",
    ]
    topics: dict[str, list[Row]] = {}
    for r in rows:
        topics.setdefault(r.topic, []).append(r)
    i = 0
    for topic, trs in topics.items():
        title = PROVIDERS[topic].title if topic in PROVIDERS else topic
        lines += [f"## {title}", ""]
        lines.append("| # | quantity | paper | source | ambdesign | rel. diff. | status | reason |")
        lines.append("|---:|---|---:|---|---:|---:|---|---|")
        for r in trs:
            i += 1
            status = {"agrees": "agrees", "differs": "**differs**"}.get(r.status, r.status)
            lines.append(
                "| "
                + " | ".join(
                    _cell(c)
                    for c in (
                        str(i),
                        r.quantity,
                        r.paper_text,
                        r.source,
                        r.value_text,
                        r.difference_text,
                        status,
                        r.reason,
                    )
                )
                + " |"
            )
        lines.append("")
    return "\n".join(lines).rstrip() + "\n"


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")
