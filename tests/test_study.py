"""Design studies: yields against closed forms, one code path with ``check``, reproducibility.

Expected numbers come from closed forms of the stiffness bounds (paper eq. 1:
no radial resonance below rated speed while W_r < sqrt(k_r / m)) and the
distributions' CDFs (scipy.stats), never from a previous run.
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from ambdesign.cli.app import main
from ambdesign.errors import SpecError
from ambdesign.gates.verdict import run_check
from ambdesign.spec import bundled_spec_path, load_spec
from ambdesign.study.aggregate import combine, proportion, table_bytes
from ambdesign.study.backends import run_chunks
from ambdesign.study.evaluate import evaluate_chunk, variant_spec_text
from ambdesign.study.sampling import chunk_values
from ambdesign.study.schema import load_study

RPM = 2 * math.pi / 60
#: the fan's total radial stiffness: Table 1 (8,000 + 38,000 N/m) plus the active bearing's 1,000 N/m
K_R = 47_000.0


def _study(tmp_path: Path, text: str, name: str = "study.yaml") -> Path:
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


def _run(path: Path, **kw: object):  # type: ignore[no-untyped-def]
    s = load_study(path, **kw)  # type: ignore[arg-type]
    return combine(s, run_chunks(s))


@pytest.mark.parametrize("sampler", ["random", "sobol", "lhs"])
def test_rated_speed_yield_matches_closed_form(tmp_path: Path, sampler: str) -> None:
    # radial-resonance-free passes while m W_r^2 <= k_r: W_r <= sqrt(k_r / m) = 4,630 rpm for the fan
    # (m = 0.2 kg). Uniform 3,000-5,000 rpm: yield = (4,630 - 3,000) / 2,000 = 0.815.
    path = _study(
        tmp_path,
        f"""
overrides: {{rotor.model: fixed-point}}
samples: 1500
seed: 11
sampler: {sampler}
parameters:
  - {{path: rotor.rated_speed, distribution: uniform, low: 3000 rpm, high: 5000 rpm}}
gates: [radial-resonance-free]
""",
    )
    r = _run(path)
    w_c = math.sqrt(K_R / 0.2) / RPM
    expected = (w_c - 3000.0) / 2000.0
    y = r.overall()
    assert y.count == 1500
    assert y.low <= expected <= y.high
    assert r.gate_yield(0).value == y.value  # the only error gate
    # the samples lie in the range and pass exactly when below the closed-form critical speed
    speed = r.values[:, 0] / RPM
    assert speed.min() >= 3000
    assert speed.max() <= 5000
    np.testing.assert_array_equal(r.passed[:, 0] == 1.0, speed <= w_c)
    # the margin k_r / (m W^2) - 1 falls monotonically with speed: rank correlation exactly -1
    sens = r.sensitivity()[0]
    assert sens["rho"] == pytest.approx(-1.0)
    assert sens["drives"] == "radial-resonance-free"


def test_normal_mass_yield_is_normal_cdf(tmp_path: Path) -> None:
    # mass ~ N(250 g, 40 g): passes while m <= k_r / W_r^2 (4,000 rpm): P = Phi((m_max - 0.25) / 0.04)
    path = _study(
        tmp_path,
        """
overrides: {rotor.model: fixed-point}
samples: 2000
seed: 3
sampler: random
parameters:
  - {path: rotor.mass, distribution: normal, mean: 250 g, std: 40 g}
gates: [radial-resonance-free]
""",
    )
    r = _run(path)
    m_max = K_R / (4000 * RPM) ** 2
    expected = float(stats.norm.cdf((m_max - 0.25) / 0.04))
    y = r.overall()
    assert y.low <= expected <= y.high
    assert abs(y.value - expected) < 0.03  # sampling error: sqrt(p (1 - p) / n) = 0.011
    # the sample mean and std are the distribution's (4 standard errors)
    assert r.values[:, 0].mean() == pytest.approx(0.25, abs=4 * 0.04 / math.sqrt(2000))
    assert r.values[:, 0].std() == pytest.approx(0.04, rel=0.07)


def test_percent_std_is_relative_to_nominal(tmp_path: Path) -> None:
    path = _study(
        tmp_path,
        """
samples: 4
parameters:
  - {path: rotor.mass, distribution: normal, std: 2 %}
  - {path: "passive_bearings[II].stated.radial_stiffness", distribution: uniform, low: -5 %, high: +5 %}
  - {path: I.stated.tilt_stiffness, distribution: triangular, low: 16 N*m/rad, high: 17 N*m/rad}
gates: [radial-resonance-free]
""",
    )
    s = load_study(path)
    mass, k2, kt = s.parameters
    assert mass.args == pytest.approx((0.2, 0.004))  # fan.yaml: 0.2 kg; 2 % of it
    assert k2.loc == ("passive_bearings", 1, "stated", "radial_stiffness")
    assert k2.args == pytest.approx((38000 * 0.95, 38000 * 1.05))  # Table 1: 38,000 N/m
    assert kt.loc == ("passive_bearings", 0, "stated", "tilt_stiffness")
    assert kt.args == pytest.approx((16.0, 16.62, 17.0))  # mode: the nominal (Table 1: 16.62)


def test_sample_gives_the_gates_of_check(tmp_path: Path) -> None:
    """One code path: a study sample's gates equal ``check`` on a spec written with its values."""
    data = bundled_spec_path().parent
    for name in ("fan-frf.csv", "actuator-force.csv"):
        shutil.copy(data / name, tmp_path / name)
    shutil.copy(bundled_spec_path(), tmp_path / "fan.yaml")
    path = _study(
        tmp_path,
        """
spec: fan.yaml
overrides: {rotor.model: fixed-point}
samples: 3
seed: 5
chunk_size: 2
parameters:
  - {path: rotor.mass, distribution: normal, std: 3 %}
  - {path: active_bearing.nominal_gap, distribution: normal, std: 10 um}
  - {path: "passive_bearings[II].stated.radial_stiffness", distribution: uniform, low: -6 %, high: 6 %}
""",
    )
    s = load_study(path)
    r = combine(s, run_chunks(s))
    i = 2  # in the second chunk
    values = chunk_values(s, 1)[0]
    np.testing.assert_array_equal(values, r.values[i])
    spec = tmp_path / "variant.yaml"
    spec.write_text(variant_spec_text(s, values), encoding="utf-8")
    outcome = run_check(load_spec(spec), spec_label="variant", only=set(s.gates))
    from ambdesign.gates import definitions

    expected = [g for g, d in definitions().items() if d.fn.__module__ != "ambdesign.gates.liftoff"]
    assert [g.id for g in outcome.gates] == list(s.gates) == expected  # all but the time-domain gates
    ran = np.array([g.ran for g in outcome.gates])
    assert np.isfinite(r.value[i][ran]).all()
    assert set(np.array(s.gates)[~ran]) == {"rigid-body-validity", "shaft-mass-properties"}  # no rotor.shaft
    for g in outcome.gates:
        j = s.gates.index(g.id)
        if not g.ran:  # not evaluated: does not apply to the sample (NaN), as it never blocks check
            assert np.isnan(r.passed[i, j]), g.id
            continue
        assert r.value[i, j] == pytest.approx(g.value, rel=1e-12, abs=1e-300), g.id
        assert r.margin[i, j] == pytest.approx(g.score, rel=1e-12, abs=1e-300), g.id
        assert r.passed[i, j] == (1.0 if g.passed else 0.0), g.id


def test_same_seed_same_json_bytes(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    text = """
samples: 40
seed: {seed}
chunk_size: 16
parameters:
  - {{path: rotor.mass, distribution: normal, std: 2 %}}
  - {{path: active_bearing.nominal_gap, distribution: uniform, low: 0.19 mm, high: 0.21 mm}}
gates: [radial-resonance-free, tilt-stability, actuator-direction, current-headroom]
"""
    path = _study(tmp_path, text.format(seed=7))
    other = _study(tmp_path, text.format(seed=8), "other.yaml")
    outs = []
    for k, p in enumerate((path, path, other)):
        with pytest.raises(SystemExit) as e:
            main(["study", str(p), "--json", str(tmp_path / f"{k}.json")])
        assert e.value.code == 0
        outs.append((tmp_path / f"{k}.json").read_bytes())
    assert outs[0] == outs[1]
    assert outs[0] != outs[2]  # the seed matters
    import json

    doc = json.loads(outs[0])
    assert doc["samples"] == 40
    assert set(doc["yield"]["overall"]) >= {"value", "low", "high"}
    assert set(doc["yield"]["gates"]) == {
        "radial-resonance-free",
        "tilt-stability",
        "actuator-direction",
        "current-headroom",
    }


def test_min_yield_gates_on_lower_bound(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = _study(
        tmp_path,
        """
overrides: {rotor.model: fixed-point}
samples: 200
sampler: random
parameters:
  - {path: rotor.rated_speed, distribution: uniform, low: 3000 rpm, high: 5000 rpm}
gates: [radial-resonance-free]
""",
    )
    s = load_study(path)
    y = combine(s, run_chunks(s)).overall()
    for threshold, code in ((y.low - 0.01, 0), (y.low + 0.01, 1)):
        with pytest.raises(SystemExit) as e:
            main(["study", str(path), "--min-yield", f"{threshold:.4f}"])
        assert e.value.code == code


def test_wilson_interval_closed_form() -> None:
    # Wilson (1927): (p + z^2/2n -+ z sqrt(p(1-p)/n + z^2/4n^2)) / (1 + z^2/n)
    n, k, z = 50, 45, stats.norm.ppf(0.975)
    p = k / n
    centre = (p + z**2 / (2 * n)) / (1 + z**2 / n)
    half = z * math.sqrt(p * (1 - p) / n + z**2 / (4 * n**2)) / (1 + z**2 / n)
    y = proportion(k, n, confidence=0.95)
    assert y.low == pytest.approx(centre - half, rel=1e-12)
    assert y.high == pytest.approx(centre + half, rel=1e-12)
    exact = proportion(k, n, confidence=0.95, method="exact")
    # Clopper-Pearson: beta quantiles
    assert exact.low == pytest.approx(stats.beta.ppf(0.025, k, n - k + 1), rel=1e-9)


def test_exploration_grid_and_table(tmp_path: Path) -> None:
    path = _study(
        tmp_path,
        """
overrides: {rotor.model: fixed-point}
grid:
  - {path: rotor.rated_speed, range: [3000 rpm, 5000 rpm], points: 5}
  - {path: rotor.mass, levels: [0.15 kg, 200 g, 0.25]}
gates: [radial-resonance-free, tilt-stability]
objectives:
  - {of: rotor.rated_speed, goal: max}
  - {of: rotor.mass, goal: max}
""",
    )
    s = load_study(path)
    r = combine(s, run_chunks(s))
    assert len(r.index) == 15
    speed, mass = r.values[:, 0], r.values[:, 1]
    np.testing.assert_array_equal(r.sample_passed, mass * speed**2 <= K_R)  # eq. 1, every grid point
    front = r.pareto()
    # feasible points not dominated in (speed, mass): the fastest feasible speed of each mass
    for m in (0.15, 0.2, 0.25):
        ok = r.sample_passed & np.isclose(mass, m)
        if ok.any():
            assert front[np.flatnonzero(ok)[np.argmax(speed[ok])]] or any(
                front & (mass > m) & (speed >= speed[ok].max())
            )
    csv = table_bytes(r, ".csv").decode().splitlines()
    assert csv[0].startswith("sample,rotor.rated_speed,rotor.mass,radial-resonance-free.value")
    assert len(csv) == 16


def test_invalid_variant_fails_with_the_spec_message(tmp_path: Path) -> None:
    # a normal gap of 0.2 mm +- 0.2 mm goes negative in about 16 % of samples: no evidence, counted failing
    path = _study(
        tmp_path,
        """
samples: 64
sampler: random
parameters:
  - {path: active_bearing.nominal_gap, distribution: normal, std: 100 %}
gates: [actuator-direction]
""",
    )
    s = load_study(path)
    r = combine(s, [evaluate_chunk(s, k) for k in range(s.chunks)])
    bad = r.values[:, 0] <= 0
    assert bad.any()
    assert all("nominal_gap" in r.errors[i] for i in np.flatnonzero(bad))
    assert not r.sample_passed[bad].any()


@pytest.mark.parametrize(
    ("text", "where"),
    [
        (
            "samples: 4\nparameters:\n  - {path: rotor.masss, distribution: normal, std: 1 %}\n",
            "study.yaml:3:12 parameters[0].path: expected a field present in the spec",
        ),
        (
            "samples: 4\nparameters:\n  - {path: rotor.mass, distribution: normal}\n",
            "study.yaml:3:5 parameters[0]: expected std for a normal distribution",
        ),
        (
            "samples: 4\nparameters:\n  - {path: rotor.mass, distribution: normal, std: 3 mm}\n",
            "study.yaml:3:5 parameters[0]: std: expected a mass",
        ),
        (
            "samples: 4\nsampler: halton\nparameters:\n"
            "  - {path: rotor.mass, distribution: normal, std: 1 %}",
            "study.yaml:2:10 sampler: expected 'random', 'sobol' or 'lhs'",
        ),
        (
            "samples: 4\nparameters:\n  - {path: rotor.mass, distribution: normal, std: 1 %}\n"
            "gates: [tilt-stabilty]\n",
            "study.yaml:4:9 gates[0]: expected a gate id, instead received 'tilt-stabilty'; did you mean",
        ),
        (
            "samples: 4\nseeds: 3\nparameters:\n  - {path: rotor.mass, distribution: normal, std: 1 %}\n",
            "study.yaml:2:1 seeds: expected one of",
        ),
        (
            "samples: 4\nparameters:\n  - {path: passive_bearings, distribution: normal, std: 1 %}\n",
            "study.yaml:3:12 parameters[0].path: expected a path to a numeric field",
        ),
    ],
)
def test_study_file_errors_are_located(
    tmp_path: Path, text: str, where: str, capsys: pytest.CaptureFixture[str]
) -> None:
    path = _study(tmp_path, text)
    with pytest.raises(SpecError) as e:
        load_study(path, display="study.yaml")
    assert any(str(p).startswith(where) for p in e.value.problems), [str(p) for p in e.value.problems]
    with pytest.raises(SystemExit) as ex:
        main(["study", str(path)])
    assert ex.value.code == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert "error:" in err


def test_outputs_refused_before_the_run_and_written_whole(tmp_path: Path) -> None:
    path = _study(
        tmp_path,
        """
samples: 8
parameters:
  - {path: rotor.mass, distribution: normal, std: 2 %}
gates: [radial-resonance-free]
""",
    )
    (tmp_path / "t.csv").write_text("keep", encoding="utf-8")
    with pytest.raises(SystemExit) as e:
        main(["study", str(path), "--table", str(tmp_path / "t.csv"), "--json", str(tmp_path / "j.json")])
    assert e.value.code == 2
    assert (tmp_path / "t.csv").read_text(encoding="utf-8") == "keep"
    assert not (tmp_path / "j.json").exists()
    with pytest.raises(SystemExit) as e:
        main(["study", str(path), "--table", str(tmp_path / "t.parquet"), "--plot", str(tmp_path / "s.png")])
    assert e.value.code == 0
    import pyarrow.parquet as pq

    t = pq.read_table(tmp_path / "t.parquet")
    assert t.num_rows == 8
    assert "radial-resonance-free.margin" in t.column_names
    assert (tmp_path / "s.png").stat().st_size > 0
    assert not list(tmp_path.glob(".*.tmp"))


def test_interrupt_leaves_no_output(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = _study(
        tmp_path,
        """
samples: 8
chunk_size: 2
parameters:
  - {path: rotor.mass, distribution: normal, std: 2 %}
gates: [radial-resonance-free]
""",
    )
    from ambdesign.study import backends

    real = backends.evaluate_chunk

    def interrupted(study, k):  # type: ignore[no-untyped-def]
        if k == 2:
            raise KeyboardInterrupt
        return real(study, k)

    monkeypatch.setattr(backends, "evaluate_chunk", interrupted)
    with pytest.raises(SystemExit) as e:
        main(["study", str(path), "--json", str(tmp_path / "j.json"), "--table", str(tmp_path / "t.csv")])
    assert e.value.code == 130
    assert list(tmp_path.iterdir()) == [path]


@pytest.mark.slow
def test_local_cluster_gives_the_in_process_table(tmp_path: Path) -> None:
    """Two worker processes (a real dask LocalCluster) give the in-process table, sample for sample."""
    path = _study(
        tmp_path,
        """
samples: 24
seed: 9
chunk_size: 5
parameters:
  - {path: rotor.mass, distribution: normal, std: 2 %}
  - {path: active_bearing.nominal_gap, distribution: normal, std: 8 um}
  - {path: active_bearing.remanence, distribution: uniform, low: -3 %, high: 3 %}
gates: [radial-resonance-free, tilt-crossing-free, actuator-direction, current-headroom, zero-current-gap]
""",
    )
    s = load_study(path)
    local = combine(s, run_chunks(s))
    seen: list[int] = []
    dist = combine(s, run_chunks(s, workers=2, progress=lambda done, total: seen.append(done)))
    assert table_bytes(local, ".csv") == table_bytes(dist, ".csv")
    assert seen == list(range(1, s.chunks + 1))


def test_local_cluster_starts_while_the_default_dashboard_port_is_taken() -> None:
    """Another cluster on port 8787 (a second study, another user's) must not stop this one.

    Seen in the suite while another test run held 8787: Dask's "port in use" UserWarning,
    an error under the CLI's warning filter and the suite's, failed the cluster's start.
    """
    import socket

    from dask.distributed import Client

    from ambdesign.study.backends import local_cluster

    holder = socket.socket()
    try:
        holder.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            holder.bind(("0.0.0.0", 8787))
            holder.listen()
        except OSError:
            pass  # someone else holds it already: the same condition
        with local_cluster(1) as cluster, Client(cluster) as client:
            assert client.submit(sum, [1, 2]).result() == 3
    finally:
        holder.close()


def test_local_cluster_workers_run_one_thread_with_glibcs_malloc_defaults() -> None:
    """The workers `--workers` starts: one BLAS/OpenMP thread and no MALLOC_TRIM_THRESHOLD_ (20 % slower)."""
    import os

    from dask.distributed import Client

    from ambdesign.study.backends import local_cluster

    names = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MALLOC_TRIM_THRESHOLD_")
    with local_cluster(1) as cluster, Client(cluster) as client:
        (env,) = client.run(lambda: {k: os.environ.get(k) for k in names}).values()
    assert env == {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MALLOC_TRIM_THRESHOLD_": None}


def _small_result(tmp_path: Path):  # type: ignore[no-untyped-def]
    path = _study(tmp_path, """
overrides: {rotor.model: fixed-point}
samples: 64
sampler: random
parameters:
  - {path: rotor.rated_speed, distribution: uniform, low: 3000 rpm, high: 5000 rpm}
  - {path: rotor.mass, distribution: normal, std: 2 %}
gates: [radial-resonance-free, tilt-stability, radial-unbalance]
""")
    return _run(path)


def test_plots_show_the_yields_and_margins(tmp_path: Path) -> None:
    from ambdesign.plots.study import plot_margin, plot_yields

    r = _small_result(tmp_path)
    ax = plot_yields(r).axes[0]
    widths = [p.get_width() for p in ax.patches]
    expected = [r.gate_yield(j).value * 100 for j in range(3)] + [r.overall().value * 100]
    assert widths == pytest.approx(expected)
    ax = plot_margin(r).axes[0]
    # the rated speed drives the margin (m W^2 against k_r): it is the x axis
    assert "rotor.rated_speed [rpm]" in ax.get_xlabel()
    xs = np.concatenate([c.get_offsets()[:, 0] for c in ax.collections])
    assert sorted(xs) == pytest.approx(sorted(r.values[:, 0] / RPM))


def test_report_has_the_study_section(tmp_path: Path) -> None:
    from ambdesign.report.build import build_report
    from ambdesign.report.markdown import render_markdown

    r = _small_result(tmp_path)
    doc = build_report(load_spec(bundled_spec_path()), spec_label="fan", generated="2026-01-01T00:00:00Z",
                       only=["verdict", "study"], study=r)
    sec = doc.sections[-1]
    assert sec.id == "study"
    o = r.overall()
    assert f"{o.value:.2%}" in sec.summary
    yields = next(b for b in sec.blocks if getattr(b, "caption", "") == "Yield per gate")
    assert [row[0] for row in yields.rows] == [*r.study.gates, "overall (error gates)"]  # type: ignore[attr-defined]
    assert len(sec.figures) == 1
    md, files = render_markdown(doc)
    assert "## Tolerance study" in md
    assert "figures/study-yield.png" in files


@pytest.mark.slow  # waits out the client's 5 s connection timeout
def test_unreachable_scheduler_is_a_located_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = _study(tmp_path, """
samples: 2
parameters:
  - {path: rotor.mass, distribution: normal, std: 2 %}
gates: [radial-resonance-free]
""")
    with pytest.raises(SystemExit) as e:
        main(["study", str(path), "--scheduler", "tcp://127.0.0.1:9", "--json", str(tmp_path / "j.json")])
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert "--scheduler: expected a reachable Dask scheduler" in err
    assert "Traceback" not in err
    assert not (tmp_path / "j.json").exists()


def test_gate_failing_without_a_value_counts_as_failing(tmp_path: Path) -> None:
    # the failing example (configs/fan-unstable.yaml) as a free rigid body is statically unstable
    # (static-stability fails), so the radial gates fail "rotor unstable" with no value: no evidence
    # of a pass, the worst margin is -inf
    path = _study(tmp_path, """
samples: 8
parameters:
  - {path: rotor.rated_speed, distribution: uniform, low: 3000 rpm, high: 5000 rpm}
gates: [radial-resonance-free]
""")
    r = _run(path, spec=Path(__file__).resolve().parents[1] / "configs" / "fan-unstable.yaml")
    assert np.isnan(r.value[:, 0]).all()
    assert (r.passed[:, 0] == 0.0).all()
    assert r.overall().passed == 0
    assert np.isneginf(r.worst_margin).all()
    assert r.worst(1)[0]["gate"] == "radial-resonance-free"


def test_variants_with_one_plant_share_one_controller_design(fan_design) -> None:  # type: ignore[no-untyped-def]
    """The controller's batch entry point designs once per distinct (plant, settings, grid)."""
    import dataclasses as dc

    from ambdesign.analyses import Results, compute_batch

    heavier = dc.replace(fan_design, rotor=dc.replace(fan_design.rotor, mass=0.21))
    faster = dc.replace(fan_design, controller=dc.replace(fan_design.controller, bandwidth=40.0))
    batch = [Results(d) for d in (fan_design, heavier, faster)]
    compute_batch(batch, ["controller"])
    a, b, c = (r["controller"] for r in batch)
    assert a is b  # the identified plant (eq. 10) does not depend on the rotor's mass
    assert c is not a
    # and each equals what check computes for that design on its own
    for r, d in zip(batch, (fan_design, heavier, faster), strict=True):
        alone = Results(d)["controller"]
        assert alone.bandwidth == r["controller"].bandwidth
        np.testing.assert_array_equal(alone.discrete.A, r["controller"].discrete.A)


def test_percent_location_of_a_negative_nominal_keeps_low_below(tmp_path: Path) -> None:
    """``low: -5 %`` is 5 % of the nominal's size below it, also for a negative axial force."""
    path = _study(
        tmp_path,
        """
samples: 4
parameters:
  - {path: "passive_bearings[II].stated.axial_force", distribution: uniform, low: -5 %, high: 5 %}
gates: [radial-resonance-free]
""",
    )
    (force,) = load_study(path).parameters
    assert force.nominal < 0
    assert force.args == pytest.approx((force.nominal * 1.05, force.nominal * 0.95))
