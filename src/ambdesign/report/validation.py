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
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

from ambdesign.display import fmt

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


@provider("bounds", title="Stiffness bounds (sec. 2)", modules=("ambdesign.rotor.bounds",))
def _bounds_rows(design: Design, results: Any) -> list[Row]:
    from ambdesign.rotor import bounds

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
            printed="55 N m/rad",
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
            printed="55 N m/rad",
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
            printed="55 N m/rad",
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
    modules=("ambdesign.magnets.bearings",),
)
def _totals_rows(design: Design, results: Any) -> list[Row]:
    from ambdesign.magnets.bearings import totals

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
    "crossings",
    title="Tilt resonance and critical speeds (sec. 2, 3, 5)",
    modules=("ambdesign.rotor.bounds",),
)
def _crossing_rows(design: Design, results: Any) -> list[Row]:
    from ambdesign.magnets.bearings import totals
    from ambdesign.rotor import bounds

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
    rows.extend(_unbalance_rows(design, results))
    return rows


def _unbalance_rows(design: Design, results: Any) -> list[Row]:
    from ambdesign.analyses import ANALYSES

    if "unbalance" not in ANALYSES:
        return []
    u = results["unbalance"]
    return [
        inequality(
            "crossings",
            "Steady radial vibration at rated speed within half the bearing gap",
            "sec. 2, 5, Fig. 15",
            limit=design.rotor.bearing_gap / 2 * 1e6,
            value=u.at_rated * 1e6,
            sense="below",
            unit="µm",
            expect="agrees",
            printed="< 250 µm (half the 0.5 mm gap)",
            reason=f"Damped steady response (modal damping {design.rotor.damping_ratio:g}, assumed) with "
            "47,000 N/m: just inside, as the paper's 'just enough' says.",
        )
    ]


# --------------------------------------------------------------------------- passive bearings


_TABLE1 = (
    ("radial_stiffness", "radial stiffness", "N/m"),
    ("tilt_stiffness", "tilting stiffness", "N m/rad"),
    ("axial_instability", "axial instability", "N/m"),
    ("axial_force", "axial force", "N"),
)


PACKAGED_FRF = Path(__file__).resolve().parent / "data" / "fan-frf.csv"
"""The synthetic measured response of the fan shipped with the package (configs/make_fan_frf.py)."""

_RING_STUDY = "II.stator_stack.count+II.rotor_stack.count=3+3,3+4,4+4"
_FOOTNOTE = {"3+3": 33_450.0, "3+4": 38_000.0, "4+4": 44_510.0}


@provider("passive", title="Passive bearings (Table 1, sec. 3)", modules=("ambdesign.magnets.rings",))
def _passive_rows(design: Design, results: Any) -> list[Row]:
    t = "passive"
    rows: list[Row] = []
    for b in stated_design(design).passive_bearings:
        st = b.stated
        assert st is not None
        rows.append(
            equal(
                t,
                f"Bearing {b.name}: axial instability against Earnshaw's 2 k_r",
                "Table 1",
                paper=st.axial_instability,
                value=2.0 * st.radial_stiffness,
                unit="N/m",
                tolerance=0.05,
                expect="agrees" if b.name == "II" else "differs",
                printed=f"{st.axial_instability:,.0f} N/m",
                reason="Earnshaw's theorem, exact for rigid magnets without iron, makes a coaxial pair's "
                "axial instability twice its radial stiffness (gate earnshaw-consistency). Bearing II "
                "obeys it within 2 %; bearing I breaks it by 39 %: the finite-element model has iron or "
                "µr > 1, or Table 1 is inconsistent.",
                digits=5,
            )
        )
    with_rings = [b for b in design.passive_bearings if b.has_geometry and b.stated is not None]
    if not with_rings:
        rows.append(_not_computed(t, "Table 1 from ring geometry", "The spec gives no ring geometry."))
        return rows
    from ambdesign.magnets.rings import compute_bearing

    for b in with_rings:
        g = compute_bearing(b)
        st = b.stated
        assert st is not None
        for key, label, unit in _TABLE1:
            forced = b.name == "I" and key == "axial_instability"
            rows.append(
                equal(
                    t,
                    f"Bearing {b.name} {label} from the chosen ring geometry",
                    "Table 1",
                    paper=getattr(st, key),
                    value=getattr(g, key),
                    unit=unit,
                    tolerance=0.05,
                    expect="differs" if forced else None,
                    reason=(
                        "Earnshaw: rigid magnets give exactly 2 k_r, so no geometry reaches Table 1's "
                        "26,300 N/m with 8,000 N/m radial."
                        if forced
                        else "Modelling choice: the paper gives no dimensions; the spec's rings are chosen "
                        "so the coaxial rigid-magnet model (no iron) comes near Table 1 (tolerance 5 %, "
                        "docs/passive.md); finite elements with iron need not be reachable."
                    ),
                    digits=4,
                )
            )
    rows.extend(_ring_count_rows())
    return rows


def _ring_count_rows() -> list[Row]:
    """The sec. 3 footnote study (3+3, 3+4, 4+4 rings), as ``ambdesign passive --study`` runs it."""
    from ambdesign.magnets.rings import study
    from ambdesign.spec import bundled_spec_path
    from ambdesign.spec.variants import study_variants

    params, variants = study_variants(bundled_spec_path(), [_RING_STUDY], label="fan.yaml (bundled)")
    result = study(variants, parameters=tuple(params), studied=("II",))
    radial = {
        p.label: next(b.radial_stiffness for b in p.bearings if b.name == "II") for p in result.points
    }
    t = "passive"
    rows = [
        equal(
            t,
            f"Bearing II radial stiffness with {label} rings (outer + inner)",
            "sec. 3 footnote",
            paper=_FOOTNOTE[label],
            value=radial[label],
            unit="N/m",
            tolerance=0.05,
            expect=None,
            reason="Modelling choice: the study varies the ring counts of the chosen geometry (rigid "
            "magnets, no iron); the paper's finite-element geometry is not published.",
            digits=5,
        )
        for label in ("3+3", "4+4")
        if label in radial
    ]
    order = [radial.get(k, math.nan) for k in ("3+3", "3+4", "4+4")]
    rows.append(
        claim(
            t,
            "Ring-count ordering: 3+3 < 3+4 < 4+4 in radial stiffness",
            "sec. 3 footnote",
            printed="33,450 < 38,000 < 44,510 N/m",
            holds=order[0] < order[1] < order[2],
            value_text=" < ".join(f"{x:,.0f}" for x in order) + " N/m",
            expect="agrees",
            reason=f"`ambdesign passive --study '{_RING_STUDY}'` on the bundled fan's chosen rings: the "
            "paper's ordering, which motivates its 3 + 4 compromise.",
        )
    )
    return rows


def _not_computed(topic: str, quantity: str, reason: str) -> Row:
    return Row(
        topic=topic,
        quantity=quantity,
        source="-",
        paper_text="-",
        value_text="-",
        status="not computed",
        expect=None,
        reason=reason,
        kind="claim",
    )


# --------------------------------------------------------------------------- actuator and budget

_F_B_PRINTED = 21.385


@provider(
    "actuator",
    title="Active bearing force law (eq. 6-7, 9)",
    modules=("ambdesign.axial.actuator:linearise",),
)
def _actuator_rows(design: Design, results: Any) -> list[Row]:
    from ambdesign.axial.actuator import linearise

    ab = design.active_bearing
    eta1 = dataclasses.replace(ab, leakage_factor=1.0, current_factor=1.0)
    lin = results["actuator"]
    lin1 = linearise(eta1)
    far = linearise(eta1, gap=design.rotor.bearing_gap)
    k_p = results["bearings"].axial_instability
    t = "actuator"
    return [
        equal(
            t,
            "Magnet bias force F_b at z0 = 0.2 mm, η = 1",
            "sec. 4.1",
            paper=_F_B_PRINTED,
            value=lin1.bias_force,
            unit="N",
            tolerance=5e-5,
            expect="agrees",
            reason="The printed 21.385 N follows from eq. 7 without the leakage correction.",
            digits=5,
        ),
        equal(
            t,
            f"Magnet bias force F_b at z0 = 0.2 mm, η = {ab.leakage_factor:g}",
            "sec. 4.1",
            paper=_F_B_PRINTED,
            value=lin.bias_force,
            unit="N",
            tolerance=5e-5,
            expect="differs",
            reason="Inconsistent printed parameter: the paper applies η = 0.946 to eq. 7 but prints F_b "
            "for η = 1; ambdesign uses η = 0.946 throughout (a modelling choice, the paper's stated one).",
            digits=5,
        ),
        equal(
            t,
            "Current gain k_i at z0 = 0.2 mm (eq. 9 numerator)",
            "eq. 9",
            paper=11.9,
            value=lin.current_gain,
            unit="N/A",
            tolerance=0.0042,
            expect="differs",
            reason="Inconsistent printed parameter: eq. 7 with the printed Table 2 values gives "
            f"{lin.current_gain:.3g} N/A (η = {ab.leakage_factor:g}) or {lin1.current_gain:.3g} (η = 1) "
            "at 0.2 mm; the leakage factor does not account for 30 %. Eq. 9 follows from a 0.5 mm gap "
            "(next rows).",
            digits=3,
        ),
        equal(
            t,
            "Axial instability k_s + k_p at z0 = 0.2 mm (eq. 9 denominator)",
            "eq. 9",
            paper=114_000.0,
            value=lin.negative_stiffness + k_p,
            unit="N/m",
            tolerance=0.0044,
            expect="differs",
            reason=f"k_s = {lin.negative_stiffness:,.0f} N/m at 0.2 mm plus Table 1's k_p = {k_p:,.0f} N/m; "
            "no choice of k_p or η brings both eq. 9 coefficients back at the nominal gap.",
            digits=4,
        ),
        equal(
            t,
            "Current gain k_i at a 0.5 mm gap, η = 1",
            "eq. 9",
            paper=11.9,
            value=far.current_gain,
            unit="N/A",
            tolerance=0.0042,
            expect="agrees",
            reason="Eq. 7 evaluated at 0.5 mm (the printed bearing gap, and the touchdown gap) with η = 1 "
            "reproduces eq. 9's gain: the paper's eq. 9 was most likely linearised there, not at z0 "
            "(printed to 3 significant figures).",
            digits=3,
        ),
        equal(
            t,
            "Axial instability k_s + k_p at a 0.5 mm gap, η = 1",
            "eq. 9",
            paper=114_000.0,
            value=far.negative_stiffness + k_p,
            unit="N/m",
            tolerance=0.0044,
            expect="agrees",
            reason="The same reading reproduces eq. 9's stiffness: two printed numbers from one round gap.",
            digits=4,
        ),
        *_fit_rows(design, results),
    ]


def _fit_rows(design: Design, results: Any) -> list[Row]:
    from ambdesign.analyses import ANALYSES

    if "actuator_fit" not in ANALYSES:
        return []
    fit = results["actuator_fit"].fit
    if fit is None:
        return []
    t = "actuator"
    return [
        equal(
            t,
            "Leakage factor η fitted to the force data",
            "sec. 4, Fig. 7",
            paper=0.946,
            value=fit.leakage_factor,
            unit="",
            tolerance=0.005,
            expect="agrees",
            reason="On the spec's force data, which are synthetic (eq. 6 with η = 0.946 and 1 % noise, "
            "the paper's FEM points are not published): a check of the fit, not independent evidence.",
        ),
        inequality(
            t,
            "Largest relative error of the fitted force law",
            "sec. 4, Fig. 7",
            limit=3.0,
            value=fit.max_error * 100.0,
            sense="below",
            unit="%",
            expect="agrees",
            printed="< 3 %",
            reason="Same synthetic data; the 1 % noise sets the residual.",
        ),
    ]


@provider("budget", title="Axial budget (sec. 4.1, 5)", modules=("ambdesign.axial.budget",))
def _budget_rows(design: Design, results: Any) -> list[Row]:
    b = results["budget"]
    lo, hi = b.target_gap_range
    lin = b.linearisation
    up = results["bearings"].axial_force  # net passive force, positive up
    cancelled = (lin.bias_force + design.rotor.mass * _g()) / up if up > 0 else math.nan
    t = "budget"
    return [
        claim(
            t,
            "Bias force and weight cancel most of the passive upward force",
            "sec. 4.1",
            printed="'cancel most of the upward force'",
            holds=cancelled > 0.5,
            value_text=f"{cancelled:.0%} of the {up:,.2f} N net upward passive force",
            expect="agrees",
            reason="F_b plus the weight against the passive bearings' upward force at z0 (Table 1 forces).",
        ),
        inequality(
            t,
            "Steady coil current holding the rotor at z0",
            "sec. 5, Fig. 12",
            limit=0.1,
            value=abs(b.steady_current),
            sense="below",
            unit="A",
            expect="differs",
            printed="< 0.1 A (measured)",
            reason=f"Modelling choice: with Table 1's forces the actuator must pull {b.required_pull:.2f} N, "
            f"{b.net_force_zero_current:.2f} N more than its magnet bias, which needs "
            f"{abs(b.steady_current):.3f} A at 0.2 mm. A few newtons of error in Table 1's finite-element "
            "forces (or the set-point the paper actually used) account for it; the paper says the "
            "current can be reduced by moving the gap (next row).",
        ),
        claim(
            t,
            "A slightly different nominal gap brings the steady current below 0.1 A",
            "sec. 5",
            printed="'can be further reduced by slightly modifying the nominal air gap'",
            holds=math.isfinite(lo) and math.isfinite(hi),
            value_text=f"steady current <= {b.target_current:g} A for z0 from {lo * 1e3:.3f} to "
            f"{hi * 1e3:.3f} mm ({b.target_gap_shift * 1e6:+.1f} µm)",
            expect="agrees",
            reason="The budget solved on the nonlinear force law, the passive forces moving with the gap.",
        ),
    ]


def _g() -> float:
    from scipy import constants

    return float(constants.g)


# --------------------------------------------------------------------------- plant


@provider("plant", title="Axial plant (eq. 8-10)", modules=("ambdesign.axial.plant",))
def _plant_rows(design: Design, results: Any) -> list[Row]:
    p = results["plant"]
    t = "plant"
    rows = [
        equal(
            t,
            "Static gain |G(0)| of the physics plant at z0",
            "eq. 9",
            paper=11.9 / 114_000.0,
            value=abs(p.physics_dcgain),
            unit="m/A",
            tolerance=0.006,
            expect="differs",
            printed="11.9 / 114,000 = 1.044e-4 m/A",
            reason="Follows from the k_i and k_s + k_p rows: eq. 9 was linearised at 0.5 mm, ambdesign "
            "linearises at the nominal 0.2 mm.",
        ),
        equal(
            t,
            "Unstable pole of the physics plant at z0",
            "eq. 9",
            paper=math.sqrt(114_000.0 / 0.2),
            value=p.physics_unstable_pole,
            unit="rad/s",
            tolerance=0.003,
            expect="differs",
            printed="√(114,000 / 0.2) = 755 rad/s",
            reason="As above (k_s at 0.2 mm is larger than at 0.5 mm).",
        ),
    ]
    if p.identified_dcgain is not None:
        rows += [
            equal(
                t,
                "Static gain |G(0)| of the identified model",
                "eq. 10",
                paper=10.0 / 100_000.0,
                value=abs(p.identified_dcgain),
                unit="m/A",
                tolerance=1e-6,
                expect="agrees",
                printed="10 / 100,000 = 1e-4 m/A (sign lost in extraction)",
                reason="The spec's eq. 10 as factors; the printed sign is lost, the plant module flips it "
                "to the physics convention (G(0) = +k_i / (k_s + k_p) > 0: z up, current adds pull) "
                "and says so.",
            ),
            equal(
                t,
                "Unstable pole of the identified model",
                "eq. 10",
                paper=math.sqrt(100_000.0 / 0.21),
                value=p.identified_unstable_pole,
                unit="rad/s",
                tolerance=1e-6,
                expect="agrees",
                printed="√(100,000 / 0.21) = 690 rad/s",
                reason="Reproduces eq. 10's factors.",
            ),
            claim(
                t,
                "The identified model differs only slightly from the physics model",
                "sec. 4.1",
                printed="'only differs slightly from the theoretical model'",
                holds=abs(p.gain_ratio - 1.0) < 0.1 and abs(p.pole_ratio - 1.0) < 0.1,
                value_text=f"gain ratio {p.gain_ratio:.3f}, pole ratio {p.pole_ratio:.3f} (physics at z0)",
                expect="differs",
                reason="True against the paper's own eq. 9 (gain 0.96, pole 0.91), not against eq. 8 at "
                "the nominal gap with the printed parameters (25 % in gain): see the eq. 9 rows.",
            ),
        ]
    return rows


# --------------------------------------------------------------------------- controller

_EQ12_NUM = (8.23e9, 1.358e13, 5.635e15, 1.602e17)
_EQ12_DEN = (1.0, 9224.0, 4.157e7, 1.147e11, 1.621e14, 0.0)


@provider("controller", title="LQG/LTR controller (eq. 12)", modules=("ambdesign.control.ltr",))
def _controller_rows(design: Design, results: Any) -> list[Row]:
    import numpy as np

    c = results["controller"]
    paper_zeros = np.sort(np.roots(_EQ12_NUM).real)
    paper_poles = np.roots(_EQ12_DEN)
    ours_zeros = np.sort(np.asarray(c.controller_zeros).real)
    ours_poles = np.asarray(c.controller_poles)
    t = "controller"

    def nearest(target: float, zeros: Any) -> float:
        return float(zeros[np.argmin(np.abs(zeros - target))])

    stable_pole = _stable_plant_pole(c)
    unstable = float(np.max(c.unstable_poles)) if len(c.unstable_poles) else math.nan
    has_int_paper = bool(np.any(np.abs(paper_poles) < 1e-9))
    has_int_ours = bool(np.any(np.abs(ours_poles) < 1e-6 * np.max(np.abs(ours_poles))))
    w = 2 * math.pi * c.crossover
    paper_k = abs(np.polyval(_EQ12_NUM, 1j * w) / np.polyval(_EQ12_DEN, 1j * w))
    ours_k = float(np.abs(np.interp(c.crossover, c.frequency, np.abs(c.controller_response))))
    return [
        claim(
            t,
            "Controller structure: integrator, 4 more poles, 3 zeros",
            "eq. 12",
            printed="s (4th order) in the denominator, 3rd-order numerator",
            holds=has_int_paper == has_int_ours and len(ours_poles) == 5 and len(ours_zeros) == 3,
            value_text=f"{len(ours_poles)} poles ({'one' if has_int_ours else 'none'} at s = 0), "
            f"{len(ours_zeros)} zeros",
            expect="agrees",
            reason="Integrator-augmented LQG/LTR on the third-order eq. 10 gives a fifth-order controller.",
        ),
        equal(
            t,
            "Controller zero at the plant's stable pole (LTR cancellation)",
            "eq. 12, eq. 10",
            paper=nearest(-stable_pole, paper_zeros),
            value=nearest(-stable_pole, ours_zeros),
            unit="rad/s",
            tolerance=0.05,
            expect="agrees",
            reason=f"LTR cancels the stable plant pole (-{stable_pole:.0f} rad/s, eq. 10); eq. 12's zero is "
            "a root of its printed 4-digit numerator and the paper's recovery weight is not printed "
            "(tolerance 5 %).",
        ),
        equal(
            t,
            "Controller zero at the mirrored unstable plant pole",
            "eq. 12, eq. 10",
            paper=nearest(-unstable, paper_zeros),
            value=nearest(-unstable, ours_zeros),
            unit="rad/s",
            tolerance=0.05,
            expect="agrees",
            reason=f"Cheap-control LQR places a zero at the mirror image of the unstable pole "
            f"(-{unstable:.0f} rad/s) as the recovery weight grows; the paper's finite q leaves it 3.5 % "
            "away (tolerance 5 %).",
        ),
        equal(
            t,
            "Third controller zero (sets the low-frequency loop shape)",
            "eq. 12",
            paper=float(paper_zeros[np.argmax(paper_zeros)]),
            value=float(ours_zeros[np.argmax(ours_zeros)]),
            unit="rad/s",
            tolerance=0.05,
            expect="differs",
            reason="Modelling choice: this zero depends on the fictitious-noise intensity and the recovery "
            "weight; the paper prints neither in SI, and ambdesign's recovery weight is the smallest "
            "meeting its recovery-error limit.",
        ),
        equal(
            t,
            "Fastest controller pole |s|",
            "eq. 12",
            paper=float(np.max(np.abs(paper_poles))),
            value=float(np.max(np.abs(ours_poles))),
            unit="rad/s",
            tolerance=0.05,
            expect="differs",
            reason="Modelling choice: the regulator poles move out as the recovery weight q grows; "
            f"ambdesign's automatic q = {c.recovery:.2g} is not the paper's (unprinted) one.",
        ),
        equal(
            t,
            f"Controller gain |K| at the achieved crossover ({c.crossover:.0f} Hz)",
            "eq. 12",
            paper=float(paper_k),
            value=ours_k,
            unit="A/m",
            tolerance=0.05,
            expect="differs",
            reason="Unstated units: eq. 12 has a small fraction of the gain that stabilises eq. 10 in SI "
            "(A per m), presumably a sensor or amplifier gain the paper does not state; a structural "
            "reference only.",
        ),
    ]


def _stable_plant_pole(c: Any) -> float:
    """Magnitude of the stable real pole of the design plant [rad/s] (eq. 10's s/942 + 1)."""
    import numpy as np

    poles = np.linalg.eigvals(c.plant.A)
    stable = poles[(poles.real < 0) & (np.abs(poles.imag) < 1e-9)]
    return float(np.abs(stable).max()) if stable.size else math.nan


# --------------------------------------------------------------------------- robust stability


@provider("robust", title="Robust stability (eq. 11, Fig. 9)", modules=("ambdesign.control.robust",))
def _robust_rows(design: Design, results: Any) -> list[Row]:
    t = "robust"
    data_note = ""
    if design.measured.frf is None and design.plant.structural_modes == () and PACKAGED_FRF.exists():
        from ambdesign.analyses import Results

        # as `--frf`: the spec names no response, the packaged synthetic one stands in
        design = dataclasses.replace(
            design, measured=dataclasses.replace(design.measured, frf=str(PACKAGED_FRF))
        )
        results = Results(design)
        data_note = " (run with --frf on the packaged fan-frf.csv: the spec names no response)"
    sweep = results["bandwidth_sweep"].sweep
    if sweep is None:
        return [
            Row(
                topic=t,
                quantity="Small-gain bandwidth story (50 Hz passes, 60 Hz fails)",
                source="sec. 4.2, Fig. 9",
                paper_text="50 Hz adopted, 60 Hz touches at 200 Hz",
                value_text="-",
                status="not computed",
                expect=None,
                reason="The spec names no measured frequency response and no structural modes.",
                kind="claim",
            )
        ]
    import numpy as np

    bw = np.asarray(sweep.bandwidths)

    def at(f: float) -> int:
        return int(np.argmin(np.abs(bw - f)))

    i50, i60 = at(50.0), at(60.0)
    return [
        claim(
            t,
            "Designated 50 Hz passes the small-gain test",
            "sec. 4.2, Fig. 9",
            printed="50 Hz adopted",
            holds=bool(sweep.passed[i50]),
            value_text=f"ratio {sweep.ratio[i50]:.3g} at {bw[i50]:g} Hz",
            expect="agrees",
            reason="On the synthetic measured response configs/fan-frf.csv (eq. 10 plus structural modes, "
            "its 200 Hz mode tuned to tell the paper's story: a consistency check of the tool, not "
            f"independent evidence){data_note}.",
        ),
        claim(
            t,
            "Designated 60 Hz fails the small-gain test",
            "sec. 4.2, Fig. 9",
            printed="the two curves intersect at 60 Hz",
            holds=not bool(sweep.passed[i60]),
            value_text=f"ratio {sweep.ratio[i60]:.3g} at {bw[i60]:g} Hz",
            expect="agrees",
            reason="Same data; the ratio falls through 1 between the two bandwidths.",
        ),
        equal(
            t,
            "Frequency where the 60 Hz design touches the error",
            "sec. 4.2, Fig. 9",
            paper=200.0,
            value=float(sweep.worst_frequency[i60]),
            unit="Hz",
            tolerance=0.1,
            expect="agrees",
            printed="the first structural mode, about 200 Hz",
            reason="The synthetic response carries its first structural mode near 200 Hz ('about').",
        ),
    ]


# --------------------------------------------------------------------------- lift-off and stiffness


@provider("liftoff", title="Lift-off (sec. 5, Fig. 11-12)", modules=("ambdesign.timedomain.liftoff",))
def _liftoff_rows(design: Design, results: Any) -> list[Row]:
    lo = results["liftoff"]
    t = "liftoff"
    if lo is None:
        return []
    return [
        inequality(
            t,
            "Lift-off settling time",
            "sec. 5, Fig. 11",
            limit=0.3,
            value=lo.settling_time,
            sense="below",
            unit="s",
            expect=None,
            printed="within 0.3 s",
            reason="Modelling choice: the reference trajectory's time constant and the settling band are "
            "assumed in the spec (the paper gives neither).",
        ),
        inequality(
            t,
            "Lift-off peak coil current",
            "sec. 5, Fig. 12",
            limit=2.5,
            value=lo.peak_current,
            sense="below",
            unit="A",
            expect=None,
            printed="< 2.5 A",
            reason="Modelling choice: depends on the assumed time constant, touchdown gap and amplifier "
            "limit, and on the controller's gain in SI (eq. 12's units are not stated).",
        ),
        inequality(
            t,
            "Steady current after lift-off",
            "sec. 5, Fig. 12",
            limit=0.1,
            value=abs(lo.steady_current),
            sense="below",
            unit="A",
            expect=None,
            printed="< 0.1 A",
            reason="Set by the static axial budget (Table 1 forces), see the budget rows.",
        ),
    ]


@provider(
    "disturbance",
    title="Disturbance rejection (sec. 5, Fig. 13)",
    modules=("ambdesign.timedomain.disturbance",),
)
def _disturbance_rows(design: Design, results: Any) -> list[Row]:
    d = results["disturbance"]
    t = "disturbance"
    return [
        claim(
            t,
            "Static axial stiffness above 1e7 N/m",
            "sec. 5, Fig. 13",
            printed="> 1e7 N/m",
            holds=d.static_unbounded or d.static_stiffness > 1e7,
            value_text=("unbounded at DC (integrator); " if d.static_unbounded else "")
            + f"{d.static_stiffness:.3g} N/m at {d.static_frequency:g} Hz"
            + (
                f", > 1e7 below {d.paper_stiffness_frequency:.3g} Hz"
                if d.paper_stiffness_frequency is not None
                else ""
            ),
            expect="agrees",
            reason="The integrator makes the static (DC) stiffness unbounded; the paper's measured value "
            "is a low-frequency reading of Figure 13.",
        ),
        claim(
            t,
            "Disturbance rejection nearly independent of speed (0, 2,000, 4,000 rpm)",
            "sec. 5, Fig. 13",
            printed="'fairly consistent' at the three speeds",
            holds=not d.speed_dependent,
            value_text="identical at every speed" if not d.speed_dependent else "speed-dependent",
            expect="agrees",
            reason="Modelling choice: the axial loop has no gyroscopic coupling, so the model predicts "
            "exactly the same curve; the measured small differences are outside the model.",
        ),
    ]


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
    lines += ["## Numbers of the paper ambdesign does not compute", ""]
    lines += [f"- {item}" for item in NOT_COMPUTED]
    return "\n".join(lines).rstrip() + "\n"


NOT_COMPUTED = (
    "Power at rated speed 14.7 % below the ball-bearing fan and 12 % below the passive-plus-thrust "
    "variant (sec. 5, Fig. 17): needs motor, windage and friction models.",
    "Axial vibration within a tenth of the gap while spinning (Fig. 14): the axial loop is modelled "
    "without a speed-dependent disturbance source.",
    "Radial vibration of the three systems compared (Fig. 16): measurements of other machines.",
    "The 750 rpm critical speed of the cited semi-active system (sec. 1): another machine.",
)
"""Paper numbers outside the tool's models, listed on the page so that its coverage is explicit."""


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")
