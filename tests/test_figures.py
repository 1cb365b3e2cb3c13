"""Every figure, drawn for passing and failing designs: what it draws, not its pixels.

The designs: the bundled fan (configs/fan.yaml, passing), the failing example
(configs/fan-unstable.yaml: its free rigid rotor is statically unstable),
tests/data/heavy_rings.yaml (a heavier, faster rotor
on three computed ring bearings: other magnitudes, other label positions),
and variants of the failing example that fail in other ways (:data:`VARIANTS`): its
``rotor.model: fixed-point`` reading (run-up over its limit), a slower
run-up, a controller sampled at 2 kHz (the sampled loop is unstable) and a
1 A coil current limit (lift-off saturates). Each figure is drawn as the
command draws it and checked with matplotlib's own geometry
(tests/figure_checks.py): no text outside the figure or overprinted, every
legend entry names something drawn in the style drawn, and the axes span
the data without cutting it off. The defects issues 16 and 21 listed are
then checked one by one against the results the figures draw.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from tests.figure_checks import draw, layout_problems, problems, texts, why_no_data

from ambdesign.analyses import Results
from ambdesign.model import Design
from ambdesign.spec import load_spec, load_spec_text
from ambdesign.spec.variants import set_path

ROOT = Path(__file__).resolve().parents[1]
FAN = ROOT / "configs" / "fan.yaml"
UNSTABLE = ROOT / "configs" / "fan-unstable.yaml"
HEAVY = Path(__file__).resolve().parent / "data" / "heavy_rings.yaml"
SPECS = {"fan": FAN, "unstable": UNSTABLE, "heavy": HEAVY}
RPM = 2 * math.pi / 60  # [rad/s] per rpm

#: failing variants of the fan: the spec edits, and the figures each one is for
VARIANTS: dict[str, tuple[dict[str, Any], tuple[str, ...]]] = {
    # runup-amplitude fails: 988 um against 500 um (issue 21)
    "fixed-point": ({"rotor.model": "fixed-point"}, ("campbell", "campbell-overlay", "unbalance", "runup")),
    "slow-runup": ({"rotor.model": "fixed-point", "runup.acceleration": "150 rad/s^2"}, ("runup",)),
    # the LQG/LTR controller of 50 Hz on a 2 kHz DSP: the sampled loop is unstable
    "sampled-2kHz": ({"controller.sample_rate": "2 kHz"}, ("loop", "sweep", "liftoff")),
    # 1 A cannot hold the rotor (the budget's steady current alone is 0.30 A; the lift-off needs ~2.4 A)
    "current-1A": ({"active_bearing.current_limit": "1 A"}, ("liftoff", "budget")),
}


def _variant(edits: dict[str, Any]) -> Design:
    data = yaml.safe_load(UNSTABLE.read_text(encoding="utf-8"))
    for path, value in edits.items():
        set_path(data, path, value)
    text = yaml.safe_dump(data, sort_keys=False)
    return load_spec_text(text, file="fan-variant.yaml", base=UNSTABLE.parent)


@pytest.fixture(scope="module")
def loaded() -> Iterator[dict[str, tuple[Design, Results]]]:
    out = {}
    for name, path in SPECS.items():
        d = load_spec(path)
        out[name] = (d, Results(d))
    for name, (edits, _figures) in VARIANTS.items():
        d = _variant(edits)
        out[name] = (d, Results(d))
    yield out
    _DRAWN.clear()


#: figures already built in this module: (function, id(design), id(results)) -> (design, results, figure)
_DRAWN: dict[tuple[str, int, int], tuple[Design, Results, Any]] = {}


def _shared(build: Callable[[Design, Results], Any]) -> Callable[[Design, Results], Any]:
    """Build each figure of one (design, results) pair once in this module.

    The checks read a figure's artists (and draw it on a canvas of their own), never change it,
    so the figure test_figure_draws_what_it_says checked is the one the defect tests read, instead
    of a second build of the same thing from the same results (about a third of the module's time).
    The entry holds the design and results themselves, so their ids are not reused while cached.
    """

    def shared(d: Design, r: Results) -> Any:
        key = (build.__name__, id(d), id(r))
        hit = _DRAWN.get(key)
        if hit is not None and hit[0] is d and hit[1] is r:
            return hit[2]
        fig = build(d, r)
        _DRAWN[key] = (d, r, fig)
        return fig

    shared.__doc__ = build.__doc__
    return shared


@_shared
def _campbell(d: Design, r: Results) -> Any:
    from ambdesign.plots.rotor import plot_campbell

    return plot_campbell(r["campbell"])


@_shared
def _campbell_overlay(d: Design, r: Results) -> Any:
    """`ambdesign campbell --tilt-stiffness 1,8,18.02` (the paper's Figure 4), as the command builds it."""
    from ambdesign.plots.rotor import plot_campbell
    from ambdesign.rotor.campbell import campbell_of_design

    return plot_campbell(
        campbell_of_design(d, r["bearings"], speed_max=None, points=None, tilt_stiffnesses=[1.0, 8.0, 18.02])
    )


@_shared
def _unbalance(d: Design, r: Results) -> Any:
    from ambdesign.plots.rotor import plot_unbalance

    return plot_unbalance(r["unbalance"])


@_shared
def _runup(d: Design, r: Results) -> Any:
    from ambdesign.plots.rotor import plot_runup

    return plot_runup(r["runup"])


@_shared
def _passive(d: Design, r: Results) -> Any:
    """`ambdesign passive --plot`: the design's own bearings."""
    from ambdesign.cli.passive import _bearing_rows, _nominal_study
    from ambdesign.plots.passive import plot_tradeoff

    return plot_tradeoff(_nominal_study(_bearing_rows(d, "fast", 0.0)), design=d)


@_shared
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


@_shared
def _actuator(d: Design, r: Results) -> Any:
    from ambdesign.axial import actuator as act
    from ambdesign.cli.axial import DEFAULT_CURRENTS, _gap_grid
    from ambdesign.plots.actuator import plot_force_curves

    curves = act.force_curves(d.active_bearing, np.array(DEFAULT_CURRENTS), _gap_grid(d, None))
    return plot_force_curves(curves)


@_shared
def _budget(d: Design, r: Results) -> Any:
    from ambdesign.axial.budget import budget_force_curves
    from ambdesign.plots.actuator import plot_force_curves

    b = r["budget"]
    return plot_force_curves(budget_force_curves(d, b), budget=b)


@_shared
def _loop(d: Design, r: Results) -> Any:
    from ambdesign.plots.control import plot_loop

    return plot_loop(r["controller"], sampled=r["sampled_loop"])  # as `ambdesign ltr --plot` draws it


@_shared
def _sweep(d: Design, r: Results) -> Any:
    from ambdesign.plots.control import plot_robust

    return plot_robust(r["bandwidth_sweep"].sweep, chosen=d.controller.bandwidth)


@_shared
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


@_shared
def _liftoff(d: Design, r: Results) -> Any:
    from ambdesign.plots.simulate import plot_liftoff

    return plot_liftoff(r["liftoff"], limits=_limits(d, ("liftoff-settling", "liftoff-peak-current",
                                                          "liftoff-steady-current")))


@_shared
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


CASES = [(spec, name) for spec in SPECS for name in FIGURES] + [
    (spec, name) for spec, (_edits, names) in VARIANTS.items() for name in names
]


@pytest.mark.parametrize(("spec", "name"), CASES)
def test_figure_draws_what_it_says(name: str, spec: str, loaded: dict[str, tuple[Design, Results]]) -> None:
    """Text inside, legends naming what is drawn in its style, axes spanning the data (figure_checks)."""
    d, r = loaded[spec]
    fig = FIGURES[name](d, r)
    assert texts(fig), "an empty figure"
    assert problems(fig) == []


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

    for spec in ("heavy", "fixed-point", "slow-runup"):
        d, r = loaded[spec]
        assert r["runup"].time.size
        fig = _runup(d, r)
        renderer = draw(fig)
        ax = fig.axes[0]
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


# --- the figure defects issue 21 listed, on failing designs, one by one -----------------------------

FanResults = dict[str, tuple[Design, Results]]


def _legend(ax: Any) -> list[str]:
    legend = ax.get_legend()
    return [] if legend is None else [t.get_text() for t in legend.get_texts()]


def _lines(ax: Any) -> dict[str, Any]:
    return {str(ln.get_label()): ln for ln in ax.get_lines() if not str(ln.get_label()).startswith("_")}


def test_unbalance_of_an_unstable_rotor_says_why_it_has_no_curve(loaded: FanResults) -> None:
    """The fan's free rotor diverges: no plane curve, no entry for one; the limit and the reason instead."""
    d, r = loaded["unstable"]
    assert not r["static_stability"].stable  # the premise: the failing example is statically unstable
    ax = _unbalance(d, r).axes[0]
    assert not [name for name in _lines(ax) if name.startswith(("plane", "translation"))]
    assert _legend(ax) == ["limit 250 um"]  # rotor.vibration_limit: 0.25 mm
    why = why_no_data(ax)
    assert "statically unstable" in why
    assert "no steady unbalance response" in why
    lo, hi = ax.get_ylim()
    assert lo < 250.0 < hi


def test_unbalance_draws_the_translation_of_o_once(loaded: FanResults) -> None:
    """A clearance plane at O (z = 0): its curve is the translation of O, drawn once and named so;
    without one (the fan's clearances are bearing II's ends) O's translation is its own dotted curve."""
    import dataclasses

    from ambdesign.model import Clearance

    d, r = loaded["fixed-point"]
    lines = _lines(_unbalance(d, r).axes[0])
    np.testing.assert_allclose(lines["translation of O"].get_ydata(), r["unbalance"].radial * 1e6, rtol=1e-9)
    planes = (Clearance("O", 0.0, 0.5e-3), *d.rotor.clearances)
    at_o = dataclasses.replace(d, rotor=dataclasses.replace(d.rotor, clearances=planes))
    r_o = Results(at_o)
    lines = _lines(_unbalance(at_o, r_o).axes[0])
    assert "translation of O" not in lines
    (o,) = [ln for name, ln in lines.items() if name.startswith("plane O")]
    assert "translation of O" in str(o.get_label())
    np.testing.assert_allclose(o.get_ydata(), r_o["unbalance"].radial * 1e6, rtol=1e-9)


def test_runup_of_an_unstable_rotor_spans_the_planned_ramp(loaded: FanResults) -> None:
    """No history: the axis runs over the ramp 4,000 rpm / 700 rad/s^2 = 0.598 s, not 1 s; limits labelled."""
    d, r = loaded["unstable"]
    ax = _runup(d, r).axes[0]
    assert ax.get_xlim() == pytest.approx((0.0, 4000 * RPM / 700.0))
    assert _legend(ax) == ["run-up limit 500 um", "steady limit 250 um"]  # 2 x and 1 x the 250 um
    assert not [name for name in _lines(ax) if name.startswith("plane")]
    assert "statically unstable" in why_no_data(ax)


@pytest.mark.parametrize("spec", ["fixed-point", "slow-runup"])
def test_runup_over_its_limit_draws_the_peak_inside_the_axes(spec: str, loaded: FanResults) -> None:
    d, r = loaded[spec]
    run = r["runup"]
    ax = _runup(d, r).axes[0]
    peak = float(run.displacement.max()) * 1e6  # the largest envelope value drawn [um]
    assert peak > 500.0  # fails runup-amplitude (988 um at 700 rad/s^2, issue 21)
    assert ax.get_ylim()[1] > peak
    (label,) = [t.get_text() for t in ax.texts if t.get_text().startswith("peak")]
    assert f"peak {peak:,.0f} um (over the limit)" in label
    assert ax.get_xlim() == pytest.approx((0.0, float(run.time[-1])))


def _growing(campbell: Any) -> list[tuple[Any, Any]]:
    """(speed index mask, frequency [rpm]) of each branch where it grows: Re(lambda) > 0 <=> damping < 0."""
    return [(b.damping_ratio < -1e-12, b.frequency * 60 / (2 * math.pi)) for b in campbell.branches]


def test_campbell_of_an_unstable_rotor_says_so_and_marks_the_growing_modes(loaded: FanResults) -> None:
    d, r = loaded["unstable"]
    c = r["campbell"]
    ax = _campbell(d, r).axes[0]
    assert "UNSTABLE" in ax.get_title()
    assert "no critical speeds" in ax.get_title()
    legend = ax.get_legend()
    entries = dict(zip(_legend(ax), legend.legend_handles, strict=True))
    divergent = [t for t in entries if "divergent" in t]
    assert divergent == ["conical divergent pair (real at 0 rpm)"]  # one entry, not two alike
    assert entries[divergent[0]].get_linestyle() == ":"
    # the red band: every speed at which some branch grows carries a band point at that frequency
    from ambdesign.plots.rotor import UNSTABLE_COLOUR

    bands = [ln for ln in ax.get_lines() if ln.get_color() == UNSTABLE_COLOUR]
    assert bands
    band_y = np.array([ln.get_ydata() for ln in bands], dtype=float)
    for grow, f in _growing(c):
        for k in np.flatnonzero(grow):
            assert np.any(np.isclose(band_y[:, k], f[k], rtol=1e-12)), k
    assert "growing at that speed (damping < 0)" in entries
    assert not [t for t in ax.texts if "rpm" in t.get_text()]  # no critical speed is labelled


def test_campbell_of_a_stable_rotor_has_no_warning(loaded: FanResults) -> None:
    d, r = loaded["fixed-point"]
    ax = _campbell(d, r).axes[0]
    assert "UNSTABLE" not in ax.get_title()
    assert not [t for t in _legend(ax) if "growing" in t or "divergent" in t]
    assert any(t.get_text().startswith("3,201 rpm") for t in ax.texts)  # the paper's tilt crossing


@pytest.mark.parametrize("spec", ["unstable", "fixed-point"])
def test_overlay_shows_every_tilt_stiffness(spec: str, loaded: FanResults) -> None:
    """Figure 4: coinciding curves nest (the first widest, underneath); colours keyed apart from styles.

    On the fan the k_t = 1 and 8 N m/rad conical branches coincide over the whole range
    (both divergent below 5,000 rpm): drawn alike, the second hid the first.
    """
    from matplotlib.colors import to_rgb
    from matplotlib.patches import Rectangle

    d, r = loaded[spec]
    ax = _campbell_overlay(d, r).axes[0]
    entries = dict(zip(_legend(ax), ax.get_legend().legend_handles, strict=True))
    keys = [t for t in entries if ", k_t = " in t and t.split(",")[0] in ("tilt", "conical")]
    assert [t.split("k_t = ")[1].split(" N")[0] for t in keys] == ["1", "8", "18.02"]
    assert all(isinstance(entries[t], Rectangle) for t in keys)  # a colour, not a line style
    nested = []
    for t in keys:
        colour = to_rgb(entries[t].get_facecolor())
        drawn = [ln for ln in ax.get_lines() if to_rgb(ln.get_color()) == colour and len(ln.get_xdata()) > 1]
        assert drawn, t
        nested.append((max(ln.get_linewidth() for ln in drawn), -min(ln.get_zorder() for ln in drawn)))
    assert nested == sorted(nested, reverse=True)  # k_t = 1 widest and lowest
    assert len({w for w, _ in nested}) == 3
    # each whirl-direction key is listed exactly when a branch is drawn in that style
    branch_styles = {ln.get_linestyle() for ln in ax.get_lines()
                     if len(ln.get_xdata()) > 1 and ln.get_color() != "black"}
    keyed = {"forward whirl": "-", "backward whirl": "--", "divergent (real at 0 rpm)": ":"}
    for text, style in keyed.items():
        assert (text in entries) == (style in branch_styles), text
    for t in keys:
        assert t.endswith("(unstable)") == (spec == "unstable"), t  # unstable at every k_t drawn


def test_loop_legends_beside_the_data_and_the_phase_spans_it(loaded: FanResults) -> None:
    from tests.figure_checks import clipped

    for spec in ("fan", "sampled-2kHz"):
        d, r = loaded[spec]
        fig = _loop(d, r)
        renderer = draw(fig)
        mag, ph = fig.axes[0], fig.axes[1]
        for ax in (mag, ph):
            assert not ax.get_legend().get_window_extent(renderer).overlaps(ax.get_window_extent(renderer))
            assert clipped(ax, renderer) == []
        lo, hi = ph.get_ylim()
        assert -360.0 <= lo < -180.0 < hi <= 0.0  # not -700 deg: wrapped, and -180 deg in view
        if spec == "sampled-2kHz":
            assert not r["sampled_loop"].stable
            assert "sampled loop at 2 kHz UNSTABLE" in mag.get_title()
        else:
            assert "UNSTABLE" not in mag.get_title()


def test_sweep_says_which_test_a_design_fails(loaded: FanResults) -> None:
    """10 Hz passes the small-gain test (ratio 1.16) and fails the sampled gain margin (1.97 < 2)."""
    d, r = loaded["fan"]
    sweep = r["bandwidth_sweep"].sweep
    fig = _sweep(d, r)
    main, panel = fig.axes[0], fig.axes[1]
    labels = [t for t in _lines(main) if t.startswith("1/|K S|")]
    i10 = int(np.flatnonzero(sweep.bandwidths == 10.0)[0])
    assert sweep.ratio[i10] > 1.0
    gm = float(sweep.sampled.gain_margin[i10])
    assert gm < 2.0  # the gain-margin gate's default limit (docs/gates.md)
    assert f"1/|K S|, f_b = 10 Hz (fails: sampled gain margin {gm:.2f} < 2)" in labels
    for text in labels:
        b = float(text.split("f_b = ")[1].split(" Hz")[0])
        i = int(np.flatnonzero(sweep.bandwidths == b)[0])
        assert text.endswith("(passes)") == bool(sweep.passed[i]), text
        assert ("small-gain" in text) == (not sweep.ratio[i] > 1.0), text
    # the second panel: every swept design, 55 Hz above the limit and passing, 56 Hz below it
    points = {str(ln.get_label()): ln for ln in panel.get_lines()}
    passing = points["passes"]
    assert len(passing.get_xdata()) == int(np.count_nonzero(sweep.passed))
    assert 55.0 in passing.get_xdata()
    fails = points["fails the small-gain test"]
    assert 56.0 in fails.get_xdata()
    np.testing.assert_allclose(fails.get_ydata(), sweep.ratio[~(sweep.ratio > 1.0)])
    assert 10.0 in points["passes small-gain, fails a sampled-loop gate"].get_xdata()


def _saturated(result: Any, limit: float) -> float:
    """Time [s] with |command| beyond ``limit``, counted sample by sample from the record."""
    t = np.asarray(result.time)
    over = np.abs(np.asarray(result.current_command)) > limit
    return float(np.count_nonzero(over) * (t[1] - t[0]))


def test_liftoff_marks_the_time_at_the_current_limit(loaded: FanResults) -> None:
    """1 A (the spec's active_bearing.current_limit) cannot lift the fan: the time at the limit is shaded."""
    d, r = loaded["current-1A"]
    lift = r["liftoff"]
    assert d.active_bearing.current_limit == 1.0
    fig = _liftoff(d, r)
    cur = fig.axes[1]
    total = _saturated(lift, 1.0)
    assert total > 0.4  # held at the limit for most of the 0.5 s
    assert f"at the limit {total * 1e3:,.0f} ms\n(command beyond ±1 A)" in _legend(cur)
    spans = [p for p in cur.patches if "at the limit" in str(p.get_label())] or [
        c for c in cur.collections if "at the limit" in str(c.get_label())]
    assert spans
    assert float(np.min(lift.current)) >= 0.0  # the current never reverses, so no -1 A line
    lines = _lines(cur)
    np.testing.assert_allclose(lines["coil current limit ±1 A"].get_ydata(), [1.0, 1.0])
    assert cur.get_ylim()[0] > -0.5
    assert "not settled" in fig.axes[0].get_title()


def test_liftoff_of_the_fan_has_no_saturation_and_no_empty_half(loaded: FanResults) -> None:
    d, r = loaded["fan"]
    lift = r["liftoff"]
    total = _saturated(lift, 3.0)  # active_bearing.current_limit: 3 A
    assert total == 0.0
    cur = _liftoff(d, r).axes[1]
    assert not [t for t in _legend(cur) if "at the limit" in t]
    lo, hi = cur.get_ylim()
    assert lo > -0.5  # 0 to 2.4 A and the 3 A limit, not -3 to 3 A
    assert hi < 3.5


def test_study_figures_draw_only_what_is_there(tmp_path: Path) -> None:
    """A tolerance study where no sample passes has no 'passes' entry; a grid has no error bars."""
    from ambdesign.plots.study import plot_exploration, plot_margin, plot_yields
    from ambdesign.study.aggregate import combine
    from ambdesign.study.backends import run_chunks
    from ambdesign.study.schema import load_study

    def run(text: str) -> Any:
        p = tmp_path / "study.yaml"
        p.write_text(text, encoding="utf-8")
        s = load_study(p)
        return combine(s, run_chunks(s))

    # radial-resonance-free fails above sqrt(k_r / m) = 4,630 rpm (k_r 47,000 N/m, m 0.2 kg: paper eq. 1)
    none = run("""
overrides: {rotor.model: fixed-point}
samples: 16
sampler: random
parameters:
  - {path: rotor.rated_speed, distribution: uniform, low: 4700 rpm, high: 5000 rpm}
gates: [radial-resonance-free]
""")
    assert not none.sample_passed.any()
    fig = plot_margin(none)
    ax = fig.axes[0]
    assert _legend(ax) == ["fails (16)"]
    assert "none of 16 passes" in ax.get_title()
    assert problems(fig) == []
    grid = run("""
overrides: {rotor.model: fixed-point}
grid:
  - {path: rotor.rated_speed, range: [3000 rpm, 5000 rpm], points: 5}
  - {path: rotor.mass, range: [150 g, 250 g], points: 3}
gates: [radial-resonance-free]
""")
    ax = plot_yields(grid).axes[0]
    assert not ax.containers[1:]  # the bars only: no error-bar container on a deterministic grid
    assert "grid points passing" in ax.get_xlabel()
    assert "interval" not in ax.get_xlabel()
    fig = plot_exploration(grid)
    drawn = {t.rsplit(" (", 1)[0] for t in _legend(fig.axes[0])}  # without the count
    n_ok = int(np.count_nonzero(grid.sample_passed))
    assert drawn == ({"feasible (every error gate)"} if n_ok else set()) | (
        {"infeasible"} if n_ok < len(grid.sample_passed) else set())
    assert problems(fig) == []
