"""The design report as plain data: paragraphs, tables, figures, notes, sections.

A design review gets one document: the verdict and its gates, the spec with
units, then one section per analysis (stiffness bounds, Campbell diagram,
unbalance response, run-up, passive bearings, axial budget, plant,
controller, robust stability, lift-off, disturbance rejection). This module
only defines that document (:class:`Report`) and knows nothing of HTML or
Markdown: :mod:`ambdesign.report.sections` builds the sections,
:mod:`ambdesign.report.build` assembles the report, and the renderers
(:mod:`ambdesign.report.html`, :mod:`ambdesign.report.markdown`) turn it into
files.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

if TYPE_CHECKING:

    pass

"""rad/s -> rpm."""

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


# --------------------------------------------------------------------------- registry


"""Modules holding section functions, in report order (within one: order of definition)."""

"""Section id -> definition, in report order (the order of registration)."""


# --------------------------------------------------------------------------- building


# --------------------------------------------------------------------------- formatting helpers


# --------------------------------------------------------------------------- writing


"""Files of a report folder (figures go to ``figures/`` beside them)."""


