"""Every figure, drawn for the bundled fan and for a second, different design, without layout defects.

The second design (tests/data/heavy_rings.yaml) is a heavier, faster rotor on
three computed ring bearings: other magnitudes, other label positions. Each
figure is drawn as the command draws it and checked with matplotlib's own
text extents (tests/figure_checks.py): no text outside the figure, no
annotation outside its axes, no two annotations on top of each other. The
defects issue 16 listed are checked one by one below.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from tests.figure_checks import layout_problems, texts

from ambdesign.analyses import Results
from ambdesign.model import Design
from ambdesign.spec import load_spec

ROOT = Path(__file__).resolve().parents[1]
HEAVY = Path(__file__).resolve().parent / "data" / "heavy_rings.yaml"
SPECS = {"fan": ROOT / "configs" / "fan.yaml", "heavy": HEAVY}


@pytest.fixture(scope="module")
def loaded() -> dict[str, tuple[Design, Results]]:
    out = {}
    for name, path in SPECS.items():
        d = load_spec(path)
        out[name] = (d, Results(d))
    return out


def _campbell(d: Design, r: Results) -> Any:
    from ambdesign.plots.rotor import plot_campbell

    return plot_campbell(r["campbell"])


def _campbell_overlay(d: Design, r: Results) -> Any:
    """`ambdesign campbell --tilt-stiffness 1,8,18.02` (the paper's Figure 4), as the command builds it."""
    from ambdesign.plots.rotor import plot_campbell
    from ambdesign.rotor.campbell import campbell_of_design

    return plot_campbell(
        campbell_of_design(d, r["bearings"], speed_max=None, points=None, tilt_stiffnesses=[1.0, 8.0, 18.02])
    )


def _unbalance(d: Design, r: Results) -> Any:
    from ambdesign.plots.rotor import plot_unbalance

    return plot_unbalance(r["unbalance"])


def _runup(d: Design, r: Results) -> Any:
    from ambdesign.plots.rotor import plot_runup

    return plot_runup(r["runup"])


def _passive(d: Design, r: Results) -> Any:
    """`ambdesign passive --plot`: the design's own bearings."""
    from ambdesign.cli.passive import _bearing_rows, _nominal_study
    from ambdesign.plots.passive import plot_tradeoff

    return plot_tradeoff(_nominal_study(_bearing_rows(d, "fast", 0.0)), design=d)


def _study(d: Design, r: Results) -> Any:
    """`ambdesign passive --study` on a grid of two parameters (no sequence: no line)."""
    from ambdesign.magnets.rings import study
    from ambdesign.plots.passive import plot_tradeoff
    from ambdesign.spec.variants import study_variants

    path = d.source
    assert path is not None
    opts = ["II.stator_stack.count+II.rotor_stack.count=3+3,3+4,4+4", "II.rotor_stack.height=2 mm,2.5 mm"]
    params, variants = study_variants(Path(path), opts)
    res = study(variants, parameters=tuple(params), studied=("II",), method="fast", pivot=0.0)
    return plot_tradeoff(res, design=d)


def _actuator(d: Design, r: Results) -> Any:
    from ambdesign.axial import actuator as act
    from ambdesign.cli.axial import DEFAULT_CURRENTS, _gap_grid
    from ambdesign.plots.actuator import plot_force_curves

    curves = act.force_curves(d.active_bearing, np.array(DEFAULT_CURRENTS), _gap_grid(d, None))
    return plot_force_curves(curves)


def _budget(d: Design, r: Results) -> Any:
    from ambdesign.axial.budget import budget_force_curves
    from ambdesign.plots.actuator import plot_force_curves

    b = r["budget"]
    return plot_force_curves(budget_force_curves(d, b), budget=b)


def _loop(d: Design, r: Results) -> Any:
    from ambdesign.plots.control import plot_loop

    return plot_loop(r["controller"], sampled=r["sampled_loop"])  # as `ambdesign ltr --plot` draws it


def _sweep(d: Design, r: Results) -> Any:
    from ambdesign.plots.control import plot_robust

    return plot_robust(r["bandwidth_sweep"].sweep, chosen=d.controller.bandwidth)


def _fit(d: Design, r: Results) -> Any:
    """`ambdesign fit` on the design's response: the fan's measured FRF; the heavy plant with its modes."""
    from ambdesign.control import fitting
    from ambdesign.control.robust import modelling_error
    from ambdesign.plots.control import plot_fit

    frf = r["frf"]
    if frf.available:
        f, h = frf.frequency, frf.response
    else:  # the plant with its structural modes, as a measurement of it would read
        err = modelling_error(d, r["plant"].nominal, None)
        assert err is not None
        f, h = err.frequency, err.true
    return plot_fit(fitting.fit(f, h, form="paper"))


def _liftoff(d: Design, r: Results) -> Any:
    from ambdesign.plots.simulate import plot_liftoff

    return plot_liftoff(r["liftoff"], limits=_limits(d, ("liftoff-settling", "liftoff-peak-current",
                                                          "liftoff-steady-current")))


def _disturbance(d: Design, r: Results) -> Any:
    from ambdesign.plots.simulate import plot_stiffness

    return plot_stiffness(r["disturbance"], limits=_limits(d, ("static-stiffness",)))


def _limits(d: Design, ids: tuple[str, ...]) -> Any:
    from ambdesign.plots.limits import reference_limits

    return reference_limits(d, ids)


FIGURES: dict[str, Callable[[Design, Results], Any]] = {
    "campbell": _campbell,
    "campbell-overlay": _campbell_overlay,
    "unbalance": _unbalance,
    "runup": _runup,
    "passive": _passive,
    "passive-study": _study,
    "actuator": _actuator,
    "budget": _budget,
    "loop": _loop,
    "sweep": _sweep,
    "fit": _fit,
    "liftoff": _liftoff,
    "disturbance": _disturbance,
}


@pytest.mark.parametrize("spec", list(SPECS))
@pytest.mark.parametrize("name", list(FIGURES))
def test_figure_text_stays_inside(name: str, spec: str, loaded: dict[str, tuple[Design, Results]]) -> None:
    d, r = loaded[spec]
    fig = FIGURES[name](d, r)
    assert texts(fig), "an empty figure"
    assert layout_problems(fig) == []


# --- the defects issue 16 listed, one by one ---------------------------------------------------


def test_passive_plot_shows_the_finding(loaded: dict[str, tuple[Design, Results]]) -> None:
    """Table 1's bearing I: k_p = 26,300 N/m, 2 k_r = 16,000 N/m: (26,300 - 16,000) / 26,300 = +39 %."""
    d, r = loaded["fan"]
    shown = texts(_passive(d, r))
    assert "I stated: k_p +39% from 2 k_r" in shown
    assert "II stated: k_p -2% from 2 k_r" in shown  # (74,400 - 76,000) / 74,400


def test_passive_plot_with_stated_only_bearings(tmp_path: Path, fan_path: Path, write_spec: Any) -> None:
    """Must show: `ambdesign passive SPEC --plot p.png` on stated-only bearings draws a figure.

    It ended in ``ValueError: min() arg is an empty sequence``.
    """
    import subprocess
    import sys

    import yaml

    data = yaml.safe_load(fan_path.read_text(encoding="utf-8"))
    for b in data["passive_bearings"]:
        for key in ("rotor_rings", "stator_rings", "rotor_stack", "stator_stack", "use", "remanence"):
            b.pop(key, None)
    spec = write_spec(tmp_path, yaml.safe_dump(data, sort_keys=False))
    out = tmp_path / "p.png"
    proc = subprocess.run([sys.executable, "-m", "ambdesign", "passive", str(spec), "--plot", str(out)],
                          capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    from ambdesign.cli.passive import _bearing_rows, _nominal_study
    from ambdesign.plots.passive import plot_tradeoff

    d = load_spec(spec)
    fig = plot_tradeoff(_nominal_study(_bearing_rows(d, "fast", 0.0)), design=d)
    assert "I stated: k_p +39% from 2 k_r" in texts(fig)
    assert layout_problems(fig) == []


def test_grid_study_draws_no_line(loaded: dict[str, tuple[Design, Results]]) -> None:
    d, r = loaded["fan"]
    fig = _study(d, r)
    (series,) = [ln for ln in fig.axes[0].get_lines() if ln.get_label() == "bearing II (rings)"]
    assert series.get_linestyle() == "None"  # six grid points are no sequence
    assert len(series.get_xdata()) == 6


def test_runup_peak_label_is_clear_of_the_limit_lines(loaded: dict[str, tuple[Design, Results]]) -> None:
    from matplotlib.path import Path as MplPath
    from tests.figure_checks import layout_problems as draw  # draws the figure

    for spec in SPECS:
        d, r = loaded[spec]
        if not r["runup"].time.size:  # an unstable rotor has no run-up (the figure says so instead)
            continue
        fig = _runup(d, r)
        draw(fig)
        ax = fig.axes[0]
        renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
        (label,) = [t for t in ax.texts if t.get_text().startswith("peak")]
        box = label.get_window_extent(renderer)
        for ln in ax.get_lines():
            if "limit" in str(ln.get_label()):
                path = MplPath(ln.get_transform().transform(ln.get_xydata()))
                assert not path.intersects_bbox(box, filled=False), (spec, ln.get_label())


def test_campbell_legend_names_the_shading(loaded: dict[str, tuple[Design, Results]]) -> None:
    for spec in SPECS:
        d, r = loaded[spec]
        for fig in (_campbell(d, r), _campbell_overlay(d, r)):
            legend = fig.axes[0].get_legend()
            assert "operating range" in [t.get_text() for t in legend.get_texts()]


def test_paper_limits_only_on_the_papers_fan(loaded: dict[str, tuple[Design, Results]]) -> None:
    """The paper's 0.3 s, 2.5 A, 0.1 A and 1e7 N/m (sec. 5) are drawn for the fan only."""
    fan = texts(_liftoff(*loaded["fan"])) + texts(_disturbance(*loaded["fan"]))
    assert {"paper: within 0.3 s", "paper: peak < 2.5 A", "paper: steady < 0.1 A",
            "paper: static > 1e+07 N/m"} <= set(fan)
    heavy = texts(_liftoff(*loaded["heavy"])) + texts(_disturbance(*loaded["heavy"]))
    assert not [t for t in heavy if t.startswith("paper:")]


def test_spec_limits_are_drawn_as_the_specs(loaded: dict[str, tuple[Design, Results]]) -> None:
    import dataclasses

    from ambdesign.model import GateConfig

    d, r = loaded["heavy"]
    d2 = dataclasses.replace(d, gates={**d.gates, "liftoff-peak-current": GateConfig(limit=3.0, reason="x")})
    assert "spec: peak < 3 A" in texts(_liftoff(d2, r))


def test_disturbance_title_names_stiffness(loaded: dict[str, tuple[Design, Results]]) -> None:
    fig = _disturbance(*loaded["fan"])
    ax = fig.axes[0]
    assert "stiffness" in ax.get_title()
    assert "compliance" not in ax.get_title()
    assert "stiffness" in ax.get_ylabel()


def test_sweep_zoom_has_a_quantity_and_separates_the_decisive_designs(
    loaded: dict[str, tuple[Design, Results]],
) -> None:
    """The zoom shows the small-gain ratio: 55 Hz above 1, 56 Hz below (the fan's largest passing: 55 Hz)."""
    d, r = loaded["fan"]
    fig = _sweep(d, r)
    main, zoom = fig.axes[0], fig.axes[1]
    assert "small-gain ratio" in zoom.get_ylabel()
    sweep = r["bandwidth_sweep"].sweep
    assert sweep.largest_passing == 55.0
    colour = {str(ln.get_label()): ln.get_color() for ln in main.get_lines()}
    by_colour = {ln.get_color(): ln for ln in zoom.get_lines() if not str(ln.get_label()).startswith("limit")}
    z55 = by_colour[colour["1/|K S|, f_b = 55 Hz (passes)"]]
    z56 = by_colour[colour["1/|K S|, f_b = 56 Hz (fails)"]]
    assert min(z55.get_ydata()) > 1.0 > min(z56.get_ydata())
