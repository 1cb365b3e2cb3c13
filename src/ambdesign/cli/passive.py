"""``ambdesign passive``: passive ring bearings from their geometry, and parameter studies.

Prints a table like the paper's Table 1 for every passive bearing and their
total (computed from the ring geometry when the spec gives one, the stated
values otherwise, and their difference when both are given).

``--study PARAM=VALUES`` varies spec fields and prints and plots the
trade-off between radial stiffness and axial instability:

- ``PARAM`` is a dotted path into the spec; its first part may name a passive
  bearing (``II.rotor_stack.count``), otherwise it starts at the spec's root
  (``passive_bearings[1].stator_stack.inner_radius``). List items are ``[i]``.
- ``VALUES`` are comma-separated; each is a number (SI) or a quantity with
  units (``0.2 mm``).
- Several parameters varied together (zipped, not crossed) are joined by
  ``+`` on both sides: ``II.stator_stack.count+II.rotor_stack.count=3+3,3+4,4+4``
  is the paper's footnote study (outer + inner rings) in one call.
- Several ``--study`` options span the grid of all their combinations.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import typer

from ambdesign.cli.common import (
    FORCE_OPT,
    JSON_OPT,
    SPEC_ARG,
    STATE,
    console,
    fmt,
    info,
    load_design,
    spec_label,
)

if TYPE_CHECKING:
    from ambdesign.magnets.result import PassiveBearingResult
    from ambdesign.magnets.rings import PassiveStudy
    from ambdesign.model import Design, PassiveBearing

#: properties of Table 1, in its order: (field, label, display unit, factor from SI)
ROWS: tuple[tuple[str, str, str, float], ...] = (
    ("radial_stiffness", "radial stiffness", "N/m", 1.0),
    ("tilt_stiffness", "tilting stiffness about pivot", "N m/rad", 1.0),
    ("axial_instability", "axial instability", "N/m", 1.0),
    ("axial_force", "axial force (+ up)", "N", 1.0),
)
EXTRA_ROWS: tuple[tuple[str, str, str, float], ...] = (
    ("coupling", "force-tilt coupling", "N/rad", 1.0),
    ("tilt_centre", "coupling-free point e", "mm", 1e3),
    ("tilt_stiffness_centre", "tilting stiffness about e", "N m/rad", 1.0),
)

def register(app: typer.Typer) -> None:
    """Add ``passive`` to the app."""
    app.command("passive")(passive)


def passive(
    spec: Path = SPEC_ARG,
    *,
    method: str = typer.Option(
        "fast", "--method", help="fast (closed forms, ms) or reference (magpylib meshing, seconds)."
    ),
    pivot: str = typer.Option(
        "0 mm", "--pivot", help="Axial position of the tilt pivot in the rotor frame (O = 0)."
    ),
    studies: list[str] = typer.Option(
        None,
        "--study",
        metavar="PARAM=VALUES",
        help=(
            "Vary spec fields: 'II.rotor_stack.count=3,4'; zipped with '+': "
            "'II.stator_stack.count+II.rotor_stack.count=3+3,3+4,4+4'; repeat for a grid."
        ),
    ),
    json_out: str = JSON_OPT,
    plot: Path = typer.Option(
        None, "--plot", metavar="FILE", help="Trade-off figure (.png, .svg, .pdf)."
    ),
    force: bool = FORCE_OPT,
) -> None:
    """Passive bearings from their ring geometry (Table 1) and ring-count / geometry studies."""
    from ambdesign.errors import SpecError
    from ambdesign.magnets.rings import study as run_study
    from ambdesign.units import UnitError, to_si

    if method not in ("fast", "reference"):
        raise SpecError(f"--method: expected 'fast' or 'reference', instead received {method!r}")
    try:
        pivot_m = float(pivot) if _is_number(pivot) else to_si(pivot, "length")
    except UnitError as exc:
        raise SpecError(f"--pivot: {exc}") from None

    from ambdesign.io import check_outputs

    check_outputs(json_out, plot, force=force)
    design = load_design(spec)
    if method == "reference":
        info("magpylib reference: meshes are refined until two levels agree (seconds to minutes)")
    rows = _bearing_rows(design, method, pivot_m)
    study_result = None
    if studies:
        from ambdesign.cli.common import default_spec_path
        from ambdesign.spec.variants import study_variants

        path = spec if spec is not None else default_spec_path()
        params, variants = study_variants(
            path, studies, label=spec_label(spec), allow_data_outside=STATE.allow_data_outside
        )
        studied = tuple(sorted({p.split(".")[0] for p in params}))
        with_geometry = {b.name for _, _, bs in variants for b in bs if b.has_geometry}
        if not with_geometry:
            raise SpecError(
                "--study: expected passive bearings with ring geometry (rotor_rings and "
                "stator_rings, or rotor_stack and stator_stack, as the bundled fan gives them), "
                "instead received only stated values"
            )
        study_result = run_study(
            variants,
            parameters=tuple(params),
            studied=studied,
            method=method,  # type: ignore[arg-type]
            pivot=pivot_m,
        )

    if json_out != "-":
        _print_table(design, rows, spec, method, pivot_m)
        if study_result is not None:
            _print_study(study_result)
    if json_out is not None:
        from ambdesign.io import write_json

        doc: dict[str, Any] = {
            "spec": spec_label(spec),
            "design": design.name,
            "method": method,
            "pivot": pivot_m,
            "bearings": [r for r, _ in rows],
            "total": _total(rows),
        }
        if study_result is not None:
            doc["study"] = study_result.to_dict()
        write_json(json_out, doc, force=force)
    if plot is not None:
        from ambdesign.io import save_figure
        from ambdesign.plots.passive import plot_tradeoff

        fig = plot_tradeoff(
            study_result if study_result is not None else _nominal_study(rows), design=design
        )
        save_figure(fig, plot, force=force)
        info(f"wrote {plot}")


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _bearing_rows(
    design: Design, method: str, pivot: float
) -> list[tuple[dict[str, Any], PassiveBearingResult | None]]:
    """Per bearing: a JSON-ready dict (values, source, stated, difference) and the result.

    Progress per bearing on a terminal (the magpylib reference takes seconds to minutes each).
    """
    from ambdesign.cli.common import progress

    n_geometry = sum(1 for b in design.passive_bearings if b.has_geometry)
    with progress(f"passive bearings ({method})", total=n_geometry) as step:
        return _rows(design, method, pivot, step)


def _rows(
    design: Design, method: str, pivot: float, step: Any
) -> list[tuple[dict[str, Any], PassiveBearingResult | None]]:
    """The rows of :func:`_bearing_rows`; ``step(label)`` after each computed bearing (progress)."""
    from dataclasses import asdict

    from ambdesign.magnets.bearings import uses_geometry
    from ambdesign.magnets.rings import compute_bearing

    rows: list[tuple[dict[str, Any], PassiveBearingResult | None]] = []
    for b in design.passive_bearings:
        stated = asdict(b.stated) if b.stated is not None else None
        if b.has_geometry:
            step(f"bearing {b.name}", advance=0)
            r = compute_bearing(b, method=method, pivot=pivot)  # type: ignore[arg-type]
            step()
            values = r.to_dict()
            diff = (
                {k: (values[k] - v) / abs(v) if v else None for k, v in stated.items()}
                if stated is not None
                else None
            )
            if diff is not None and pivot != 0.0:
                diff["tilt_stiffness"] = None  # stated tilting stiffness is about O
            rows.append(
                ({"name": b.name, "source": "geometry", "values": values, "stated": stated,
                  "difference": diff, "rings": _ring_count(b),
                  "in_use": "geometry" if uses_geometry(b) else "stated"}, r)
            )
        else:
            assert stated is not None  # the spec requires geometry or stated values
            rows.append(
                ({"name": b.name, "source": "stated", "values": stated, "stated": stated,
                  "difference": None, "rings": None, "in_use": "stated"}, None)
            )
    return rows


def _ring_count(b: PassiveBearing) -> dict[str, int]:
    return {"rotor": len(b.rotor_rings), "stator": len(b.stator_rings)}


def _total(rows: list[tuple[dict[str, Any], Any]]) -> dict[str, float]:
    """Sums of the Table 1 properties over the passive bearings (tilt about the pivot)."""
    return {k: float(sum(r["values"][k] for r, _ in rows)) for k, *_ in ROWS}


def _print_table(
    design: Design,
    rows: list[tuple[dict[str, Any], Any]],
    spec: Path | None,
    method: str,
    pivot: float,
) -> None:
    from rich.markup import escape
    from rich.table import Table

    t = Table(
        title=(
            f"passive bearings of {escape(design.name)}  [dim]({escape(spec_label(spec))}, "
            f"method {method}, tilt about z = {fmt(pivot * 1e3)} mm)[/dim]"
        ),
        title_justify="left",
    )
    t.add_column("property", no_wrap=True)
    t.add_column("unit", no_wrap=True)
    for r, _ in rows:
        label = f"{r['name']}"
        if r["source"] == "geometry":
            n = r["rings"]
            t.add_column(
                f"{escape(label)}\ncomputed\n(rings: rotor {n['rotor']}, stator {n['stator']})",
                justify="right",
            )
            if r["stated"] is not None:
                t.add_column(f"{escape(label)}\nstated", justify="right")
                t.add_column(f"{escape(label)}\ndifference", justify="right")
        else:
            t.add_column(f"{escape(label)}\nstated", justify="right")
    t.add_column("total", justify="right")
    total = _total(rows)
    for key, name, unit, factor in ROWS + EXTRA_ROWS:
        cells = [name, unit]
        for r, _ in rows:
            v = r["values"].get(key)
            cells.append(fmt(None if v is None else v * factor))
            if r["source"] == "geometry" and r["stated"] is not None:
                s = r["stated"].get(key)
                d = r["difference"].get(key) if s is not None else None
                if key == "tilt_stiffness" and pivot != 0.0:
                    d = None  # stated values are about O
                cells.append(fmt(s))
                cells.append("-" if d is None else f"{100 * d:+.1f} %")
        cells.append(fmt(total[key]) if key in total else "")
        t.add_row(*cells)
    console().print(t)
    kept = [r["name"] for r, _ in rows if r["source"] == "geometry" and r["in_use"] == "stated"]
    if kept:
        console().print(
            f"[dim]the analyses (check, budget, campbell ...) use the stated values of "
            f"{escape(', '.join(kept))} (use: stated); the computed columns and their total are "
            "for comparison[/dim]",
            soft_wrap=True,
        )
    for r, _ in rows:
        s = r["stated"]
        if s is not None and s["radial_stiffness"]:
            res = (s["axial_instability"] - 2 * s["radial_stiffness"]) / s["axial_instability"]
            if abs(res) > 0.05:
                console().print(
                    f"[yellow]{escape(r['name'])}[/yellow]: stated axial instability "
                    f"{fmt(s['axial_instability'])} N/m breaks Earnshaw's 2 k_r = "
                    f"{fmt(2 * s['radial_stiffness'])} N/m by {100 * abs(res):.0f} % "
                    "(rigid magnets without iron obey it exactly)",
                    soft_wrap=True,
                )


def _print_study(st: PassiveStudy) -> None:
    from rich.markup import escape
    from rich.table import Table

    t = Table(
        title=f"study of {escape(', '.join(st.parameters))}", title_justify="left"
    )
    t.add_column("variant")
    t.add_column("bearing")
    for _, name, unit, _f in ROWS:
        t.add_column(f"{name}\n[{unit}]", justify="right")
    for p in st.points:
        for b in p.bearings:
            if st.studied and b.name not in st.studied and len(p.bearings) > 1:
                continue
            t.add_row(
                escape(p.label),
                escape(b.name),
                *(fmt(getattr(b, k) * f) for k, _, _, f in ROWS),
            )
    console().print(t)


def _nominal_study(rows: list[tuple[dict[str, Any], Any]]) -> PassiveStudy:
    """The design's own bearings as a one-point 'study' (for the plot without --study)."""
    from ambdesign.magnets.rings import PassiveStudy, StudyPoint

    results = tuple(r for _, r in rows if r is not None)
    return PassiveStudy(
        parameters=(), studied=tuple(b.name for b in results),
        points=(StudyPoint("nominal", {}, results),),
    )
