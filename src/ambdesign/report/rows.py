"""The rows of the validation page: what a row holds and how topics register theirs.

Each :class:`Row` holds the paper's value as printed, where it is printed,
ambdesign's value, the relative difference, whether they agree at the
tolerance the printed figure supports, and the reason for every difference.
Rows are grouped by topic providers registered with :func:`provider` (in
:mod:`ambdesign.report.rows_rotor`, ``rows_axial``, ``rows_control``).
"""

from __future__ import annotations

import dataclasses
import importlib
import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass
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
    expect : {"agrees", "differs"}
        What the page claims. Every row claims one, so every row can fail.
    reason : str
        Why the row differs, or on what basis it agrees.
    bounds : (float, float) or None
        For a row expected to differ: the range its difference must stay in,
        from its reason (an explained difference that drifts outside it is no
        longer explained). ``equal`` rows bound the relative difference
        (value - paper) / |paper|; ``above``, ``below``, ``within`` and
        ``claim`` rows bound the value(s) [unit]. None for rows expected to agree.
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
    values : tuple of float or None
        The values of a ``within`` row [unit].
    """

    topic: str
    quantity: str
    source: str
    paper_text: str
    value_text: str
    status: Status
    expect: Expect
    reason: str
    paper: float | None = None
    value: float | None = None
    unit: str = ""
    tolerance: float | None = None
    kind: Kind = "equal"
    bounds: tuple[float, float] | None = None
    values: tuple[float | None, ...] = ()

    def __post_init__(self) -> None:
        if self.expect not in ("agrees", "differs"):
            raise ValueError(
                f"{self.quantity}: expected expect 'agrees' or 'differs', instead received {self.expect!r}"
            )
        if self.expect == "differs":
            if self.bounds is None:
                raise ValueError(f"{self.quantity}: a row expected to differ needs its difference's bounds")
            if not self.bounds[0] < self.bounds[1]:
                raise ValueError(
                    f"{self.quantity}: expected bounds (low, high) with low < high, "
                    f"instead received {self.bounds!r}"
                )
        elif self.bounds is not None:
            raise ValueError(f"{self.quantity}: a row expected to agree takes no bounds")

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
    def bounded_quantities(self) -> tuple[float | None, ...]:
        """What :attr:`bounds` applies to: the relative difference of an ``equal`` row, else the value(s)."""
        if self.kind == "equal":
            return (self.relative_difference,)
        if self.kind == "within":
            return self.values
        return (self.value,)

    @property
    def within_bounds(self) -> bool:
        """True when a row expected to differ differs by no more than its reason allows."""
        if self.bounds is None:
            return False
        low, high = self.bounds
        qs = self.bounded_quantities
        return bool(qs) and all(q is not None and low <= q <= high for q in qs)

    @property
    def bounds_text(self) -> str:
        """The expectation for the page: ``agrees``, or ``differs`` with its bounds."""
        if self.bounds is None:
            return self.expect
        low, high = self.bounds
        if self.kind == "equal":
            return f"differs by {_pct(low)} to {_pct(high)}"
        unit = f" {self.unit}" if self.unit else ""
        return f"differs, {low:,.4g} to {high:,.4g}{unit}"

    @property
    def as_expected(self) -> bool:
        """True when the status is what the page claims and a difference stays within its bounds."""
        if self.status != self.expect:
            return False
        return self.expect == "agrees" or self.within_bounds

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        d = dataclasses.asdict(self)
        d["relative_difference"] = self.relative_difference
        return d


def _num(x: float, digits: int) -> str:
    return fmt(x, digits)


def _pct(x: float) -> str:
    pct = 100.0 * x
    return f"{pct:+,.0f}%" if abs(pct) >= 1000 else f"{pct:+.3g}%"


def equal(
    topic: str,
    quantity: str,
    source: str,
    *,
    paper: float,
    value: float,
    unit: str,
    tolerance: float,
    expect: Expect,
    reason: str,
    bounds: tuple[float, float] | None = None,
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
        bounds=bounds,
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
    expect: Expect,
    reason: str,
    bounds: tuple[float, float] | None = None,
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
        bounds=bounds,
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
    expect: Expect,
    reason: str,
    bounds: tuple[float, float] | None = None,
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
        values=tuple(vals),
        bounds=bounds,
    )


def claim(
    topic: str,
    quantity: str,
    source: str,
    *,
    printed: str,
    holds: bool,
    value_text: str,
    expect: Expect,
    reason: str,
    bounds: tuple[float, float] | None = None,
    value: float | None = None,
    unit: str = "",
) -> Row:
    """A row for a statement of the paper that ambdesign confirms or not.

    ``value`` (in ``unit``) is the number the claim turns on, which ``bounds`` limits when the claim
    is expected to fail.
    """
    return Row(
        topic=topic,
        quantity=quantity,
        source=source,
        paper_text=printed,
        value_text=value_text,
        status="agrees" if holds else "differs",
        expect=expect,
        reason=reason,
        value=value,
        unit=unit,
        kind="claim",
        bounds=bounds,
    )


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
