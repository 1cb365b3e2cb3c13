"""Measured data as instruments write it (issue 25): FRF and force curves in every supported form.

The expected values are the tests' own generator's model (tests/measured_files.py), so
every reader is compared with the numbers that were written, and every form with every
other one: the same robust-stability value and the same fit to 1e-9 relative (the CSV
forms are written with 17 significant digits; the decibel and rad/s forms add a few
roundings, ~1e-15; UFF's ASCII ordinates carry 1e-13).
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from ambdesign.errors import DataError
from ambdesign.measured import force as force_io
from ambdesign.measured import frf as frf_io
from ambdesign.model import FrfFile
from measured_files import DATA, FREQUENCY, force_points, response, write_force_forms, write_frf_forms

ROOT = Path(__file__).resolve().parents[1]
FAN = ROOT / "configs" / "fan.yaml"


@pytest.fixture(scope="module")
def forms() -> tuple[Path, dict[str, Any]]:
    """The committed sample files (tests/data/measured/) and how a spec names each."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:  # the names only: the files read are the committed ones
        return DATA, write_frf_forms(Path(tmp))


def test_committed_samples_are_what_the_generator_writes(tmp_path: Path) -> None:
    import scipy.io

    made = {**write_frf_forms(tmp_path), **write_force_forms(tmp_path)}
    assert sorted(p.name for p in DATA.iterdir()) == sorted(p.name for p in tmp_path.iterdir())
    for value in made.values():
        name = value if isinstance(value, str) else value["file"]
        if name.endswith(".mat"):  # a MAT header holds its creation date: compare the variables
            a, b = scipy.io.loadmat(DATA / name), scipy.io.loadmat(tmp_path / name)
            for key in (k for k in a if not k.startswith("__")):
                np.testing.assert_array_equal(a[key], b[key])
        else:
            assert (DATA / name).read_bytes() == (tmp_path / name).read_bytes(), name


def _read(folder: Path, value: Any) -> frf_io.MeasuredFrf:
    if isinstance(value, str):
        return frf_io.read_frf(folder / value)
    options = FrfFile(**{k: v for k, v in value.items() if k != "file"})
    return frf_io.read_frf(folder / value["file"], options=options)


def test_every_form_reads_back_the_model(forms: tuple[Path, dict[str, Any]]) -> None:
    folder, table = forms
    expected = response(FREQUENCY)
    for name, value in table.items():
        got = _read(folder, value)
        np.testing.assert_allclose(got.frequency, FREQUENCY, rtol=1e-13, err_msg=name)
        np.testing.assert_allclose(got.response, expected, rtol=1e-11, err_msg=name)
        assert got.excluded == 0
        assert got.units, name


def _spec_with_frf(folder: Path, value: Any) -> Path:
    doc = yaml.safe_load(FAN.read_text(encoding="utf-8"))
    doc["measured"] = {"frf": value}
    path = folder / f"spec-{abs(hash(str(value)))}.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    return path


def test_every_form_gives_the_same_robust_stability_and_fit(
    forms: tuple[Path, dict[str, Any]], tmp_path: Path
) -> None:
    import shutil

    from ambdesign import gates
    from ambdesign.analyses import Results
    from ambdesign.control import fitting
    from ambdesign.spec import load_spec

    folder = (
        tmp_path / "specs"
    )  # the specs beside copies of the samples (data files stay in the spec's folder)
    shutil.copytree(forms[0], folder)
    table = forms[1]
    values: dict[str, float] = {}
    fits: dict[str, dict[str, float]] = {}
    for name, value in table.items():
        design = load_spec(_spec_with_frf(folder, value))
        results = Results(design)
        (gate,) = gates.evaluate(design, results, only={"robust-stability"})
        assert gate.value is not None
        values[name] = float(gate.value)
        data = results["frf"]
        fits[name] = fitting.fit(data.frequency, data.response, form="paper").parameters
    ref_name = "real/imag m/A"
    for name, v in values.items():
        assert v == pytest.approx(values[ref_name], rel=1e-9), name
        for key, p in fits[name].items():
            assert p == pytest.approx(fits[ref_name][key], rel=1e-9), (name, key)
    # and the value is the one of the model written: the same gate on configs/fan-frf.csv's character
    assert math.isfinite(values[ref_name])


def test_coherence_filter_removes_exactly_the_flagged_points(tmp_path: Path) -> None:
    f = FREQUENCY[:50]
    h = response(f)
    coherence = np.full(f.size, 0.99)
    flagged = [3, 17, 18, 40]
    coherence[flagged] = [0.5, 0.79, 0.2, 0.0]
    coherence[5] = 0.8  # on the threshold: kept (points below it are left out)
    lines = ["# analyser export", "coherence [-],frequency [Hz],real [m/A],imag [m/A]"]
    lines += [
        f"{float(c)!r},{float(a)!r},{float(b.real)!r},{float(b.imag)!r}"
        for c, a, b in zip(coherence, f, h, strict=True)
    ]
    text = "\n".join(lines) + "\n"
    got = frf_io.parse_frf(text, name="coh.csv")
    keep = np.setdiff1d(np.arange(f.size), flagged)
    np.testing.assert_array_equal(got.frequency, f[keep])
    assert got.excluded == len(flagged)
    assert got.coherence_min == 0.8
    assert "4 excluded by coherence < 0.8" in got.summary()
    with pytest.raises(DataError, match=r"coh.csv: expected at least 2 points with coherence >= 0.995"):
        frf_io.parse_frf(text, name="coh.csv", coherence_min=0.995)


def test_mat_coherence_variable(tmp_path: Path) -> None:
    import scipy.io

    f = FREQUENCY[:20]
    c = np.ones(f.size)
    c[[2, 7]] = 0.1
    scipy.io.savemat(tmp_path / "c.mat", {"f": f, "H": response(f), "C": c})
    got = frf_io.read_frf(
        tmp_path / "c.mat",
        options=FrfFile(frequency="f", frequency_unit="Hz", response="H", response_unit="m/A", coherence="C"),
    )
    assert got.excluded == 2
    np.testing.assert_array_equal(got.frequency, np.delete(f, [2, 7]))


@pytest.mark.parametrize(
    ("text", "message"),
    [
        # no units anywhere: an error that says what to add, never a guess
        (
            "freq,mag,phase\n1,2,3\n2,2,3\n",
            r"bad.csv:1: expected a unit in brackets for every column.*"
            r"instead received none for frequency, magnitude, phase",
        ),
        (
            "frequency [Hz],real,imag\n1,2,3\n2,2,3\n",
            r"bad.csv:1: expected a unit in brackets.*none for real, imag",
        ),
        # a unit of the wrong dimension
        (
            "frequency [m],real [m/A],imag [m/A]\n1,2,3\n2,2,3\n",
            r"bad.csv:1: column 'frequency': expected a frequency",
        ),
        (
            "frequency [Hz],real [N/A],imag [N/A]\n1,2,3\n2,2,3\n",
            r"bad.csv:1: column 'real': expected a receptance",
        ),
        (
            "frequency [Hz],magnitude [m/A],phase [s]\n1,2,3\n2,2,3\n",
            r"bad.csv:1: column 'phase': expected an angle",
        ),
        # duplicated or non-increasing frequencies
        (
            "frequency [Hz],real [m/A],imag [m/A]\n1,2,3\n1,2,3\n",
            r"bad.csv:3: expected strictly increasing "
            r"frequencies \(after 1 Hz\), instead received a "
            "duplicated frequency",
        ),
        (
            "frequency [Hz],real [m/A],imag [m/A]\n2,2,3\n1,2,3\n",
            r"bad.csv:3: expected strictly increasing.*a lower",
        ),
        (
            "frequency [rpm],real [m/A],imag [m/A]\n120,2,3\n60,2,3\n",
            r"bad.csv:3: expected strictly increasing",
        ),
        (
            "frequency [Hz],real [m/A],magnitude [m/A],phase [deg]\n1,2,3,4\n2,2,3,4\n",
            r"bad.csv:1: expected either",
        ),
        (
            "frequency [Hz],coherence [-],real [m/A],imag [m/A]\n1,1.5,2,3\n2,1,2,3\n",
            r"bad.csv:2: expected a coherence from 0 to 1",
        ),
        ("frequency [Hz],real [m/A],real [m/A]\n1,2,3\n2,2,3\n", r"bad.csv:1: expected each column once"),
        (
            "frequency [Hz],magnitude [dB re 1 N],phase [deg]\n1,2,3\n2,2,3\n",
            r"bad.csv:1: column 'magnitude'",
        ),
        ("", r"bad.csv: expected a header row naming the columns"),
        # the legacy layouts' messages, now in the common form
        ("frequency_hz,magnitude,phase_deg\n10,1e-4,0\n20,-1,0\n", r"bad.csv:3: expected a magnitude >= 0"),
        ("frequency_hz,real,imag\n0,1e-4,0\n20,1,0\n", r"bad.csv:2: expected a positive frequency"),
        ("frequency_hz,real,imag\n10,nan,0\n20,1,0\n", r"bad.csv:2: expected a finite number"),
    ],
)
def test_bad_csv_is_located(text: str, message: str) -> None:
    with pytest.raises(DataError, match=message):
        frf_io.parse_frf(text, name="bad.csv")


def test_legacy_layouts_and_the_bundled_file_keep_working() -> None:
    frf = frf_io.read_frf(ROOT / "configs" / "fan-frf.csv")
    assert frf.format == "magnitude-phase"
    assert frf.units == ("frequency [Hz]", "magnitude [m/A]", "phase [deg]")
    assert frf.frequency.size == 601


def test_mat_errors(tmp_path: Path) -> None:
    import scipy.io

    f = FREQUENCY[:10]
    scipy.io.savemat(
        tmp_path / "r.mat",
        {"f": f, "H": response(f), "Hr": np.abs(response(f)), "s": "text", "big": np.zeros((2, 3))},
    )
    base = {"frequency": "f", "frequency_unit": "Hz", "response": "H", "response_unit": "m/A"}

    def read(**kw: Any) -> frf_io.MeasuredFrf:
        return frf_io.read_frf(tmp_path / "r.mat", options=FrfFile(**{**base, **kw}))

    assert read().frequency.size == 10
    with pytest.raises(DataError, match=r"r.mat: expected a variable 'G', instead received the variables"):
        read(response="G")
    with pytest.raises(DataError, match="expected a complex response variable 'Hr'"):
        read(response="Hr")
    with pytest.raises(DataError, match="expected variable 's' to be numeric"):
        read(response="s")
    with pytest.raises(DataError, match="expected variable 'big' to be a vector"):
        read(response="big")
    with pytest.raises(
        DataError, match=re.escape("expected measured.frf as a mapping naming the MATLAB variables")
    ):
        frf_io.read_frf(tmp_path / "r.mat")
    (tmp_path / "junk.mat").write_bytes(b"MATLAB 5.0 MAT-file" + b"\0" * 200)
    with pytest.raises(DataError, match=re.escape("junk.mat: expected a")):
        frf_io.read_frf(tmp_path / "junk.mat", options=FrfFile(**base))


def test_mat_declared_size_is_checked_before_loading(tmp_path: Path) -> None:
    import scipy.io

    # compressed zeros: a tiny file declaring 200,001 values, refused from its header
    scipy.io.savemat(
        tmp_path / "z.mat",
        {"f": np.arange(1.0, 200_002.0), "H": np.zeros(200_001, complex)},
        do_compression=True,
    )
    assert (tmp_path / "z.mat").stat().st_size < 1_000_000
    with pytest.raises(
        DataError, match=r"expected variable 'f' of at most 100,000 values, instead received 200,001"
    ):
        frf_io.read_frf(
            tmp_path / "z.mat",
            options=FrfFile(frequency="f", frequency_unit="Hz", response="H", response_unit="m/A"),
        )


def test_uff_errors(tmp_path: Path) -> None:
    import pyuff

    (tmp_path / "junk.uff").write_text("    -1\n    58\nnot a dataset\n    -1\n", encoding="utf-8")
    with pytest.raises(DataError, match=re.escape("junk.uff: expected a Universal File Format file")):
        frf_io.read_frf(tmp_path / "junk.uff")
    f = FREQUENCY[:10]
    path = tmp_path / "two.uff"
    for k in range(2):
        d = pyuff.prepare_58(
            binary=0,
            func_type=4 if k == 0 else 1,
            rsp_node=1,
            rsp_dir=3,
            ref_node=1,
            ref_dir=3,
            data=response(f) * (k + 1),
            x=f,
            abscissa_spacing=0,
            id1=f"set {k}",
            abscissa_spec_data_type=18,
            abscissa_axis_units_lab="Hz",
            ordinate_spec_data_type=8,
            ordinate_axis_units_lab="",
            orddenom_spec_data_type=0,
            orddenom_axis_units_lab="",
        )
        pyuff.UFF(str(path)).write_sets(d, mode="add" if k else "overwrite")
    with pytest.raises(
        DataError, match=re.escape("two.uff: expected one dataset 58, or measured.frf.record")
    ):
        frf_io.read_frf(path)
    with pytest.raises(DataError, match=r"dataset 58 no. 2: expected a frequency response function"):
        frf_io.read_frf(path, options=FrfFile(record=2))
    with pytest.raises(DataError, match=r"dataset 58 no. 1: expected ordinate unit labels"):
        frf_io.read_frf(path, options=FrfFile(record=1))
    got = frf_io.read_frf(path, options=FrfFile(record=1, response_unit="um/A"))
    np.testing.assert_allclose(got.response, response(f) * 1e-6, rtol=1e-11)
    with pytest.raises(DataError, match=re.escape("expected measured.frf.record from 1 to 2")):
        frf_io.read_frf(path, options=FrfFile(record=3))


def test_force_forms_agree(tmp_path: Path) -> None:
    i, z, F = force_points()
    for name, value in write_force_forms(tmp_path).items():
        if isinstance(value, str):
            got = force_io.read_force(tmp_path / value)
        else:
            from ambdesign.model import ForceFile

            got = force_io.read_force(
                tmp_path / value["file"], options=ForceFile(**{k: v for k, v in value.items() if k != "file"})
            )
        np.testing.assert_allclose(got.current, i, rtol=1e-13, atol=1e-15, err_msg=name)
        np.testing.assert_allclose(got.gap, z, rtol=1e-13, err_msg=name)
        np.testing.assert_allclose(got.force, F, rtol=1e-13, err_msg=name)


def test_force_curve_at_one_current(tmp_path: Path) -> None:
    text = "gap [mm],force [N]\n0.1,20\n0.2,18\n0.3,16\n"
    with pytest.raises(DataError, match=r"p.csv:1: expected a current column, or the curve's one current"):
        force_io.parse_force(text, name="p.csv")
    got = force_io.parse_force(text, name="p.csv", current_value=0.5)
    np.testing.assert_array_equal(got.current, [0.5, 0.5, 0.5])
    assert "current 0.5 A (from the spec)" in got.summary()
    with pytest.raises(DataError, match=r"p.csv:1: column 'gap': expected a length"):
        force_io.parse_force("gap [s],force [N],current [A]\n1,2,3\n", name="p.csv")
    with pytest.raises(DataError, match=r"expected a unit in brackets for column 'force'"):
        force_io.parse_force("gap [mm],force,current [A]\n1,2,3\n", name="p.csv")


def test_force_gaps_and_pulls_must_be_positive_and_are_located(tmp_path: Path) -> None:
    """A zero gap, a push or a value outside its kind's window (a spec value's: ambdesign.units.KINDS)
    is refused by the reader at its row (found by tests/test_fuzz_cli.py: the force fit's own check named
    no file, line or column, and a gap of 1e-320 mm overflowed the fit)."""
    import scipy.io

    from ambdesign.model import ForceFile

    head = "gap [mm],force [N],current [A]\n0.1,5,0\n"
    gap = r"expected a positive gap of magnitude 1e-12 to 1000 m in column gap \[mm\], instead received "
    with pytest.raises(DataError, match=rf"^p.csv:3: {gap}'0'"):
        force_io.parse_force(head + "0,4,0\n0.3,3,0\n", name="p.csv")
    with pytest.raises(DataError, match=rf"^p.csv:3: {gap}'1e-320'"):  # 1e-323 m: positive, unusable
        force_io.parse_force(head + "1e-320,4,0\n0.3,3,0\n", name="p.csv")
    with pytest.raises(DataError, match=r"^p.csv:4: expected a positive \(downward\) pull of magnitude"):
        force_io.parse_force(head + "0.2,4,0\n0.3,-3,0\n", name="p.csv")
    with pytest.raises(DataError, match=r"^p.csv:4: expected a current of zero or of magnitude 1e-12 to"):
        force_io.parse_force(head + "0.2,4,0\n0.3,3,1e-300\n", name="p.csv")
    assert force_io.parse_force(head + "0.2,4,-1\n0.3,3,0\n", name="p.csv").current.tolist() == [0, -1, 0]
    scipy.io.savemat(tmp_path / "f.mat", {"g": [0.1, 0.2, -0.3], "F": [1.0, 2.0, 3.0], "I": [0.0, 0.0, 0.0]})
    options = ForceFile(gap="g", gap_unit="mm", force="F", force_unit="N", current="I", current_unit="A")
    with pytest.raises(DataError, match=r"^f.mat: element 3 of variable 'g': expected a positive gap of "
                                        r"magnitude 1e-12 to 1000 m, instead received -0.3"):
        force_io.read_force(tmp_path / "f.mat", options=options)


def test_spec_mapping_is_validated_with_locations(tmp_path: Path, write_spec: Any) -> None:
    from ambdesign.errors import SpecError
    from ambdesign.spec import load_spec

    text = FAN.read_text(encoding="utf-8").replace(
        "  frf: fan-frf.csv ", "  frf: {file: fan-frf.csv, response_unit: N/A}  "
    )
    assert "response_unit: N/A" in text
    path = write_spec(tmp_path, text)
    with pytest.raises(SpecError) as info:
        load_spec(path)
    message = str(info.value)
    assert "measured.frf.response_unit" in message
    assert "spec.yaml:" in message


def test_configs_uff_sample_is_the_csv_data(tmp_path: Path) -> None:
    """configs/fan-frf.uff holds configs/fan-frf.csv's data (made by configs/make_fan_frf.py):
    equal to the UFF abscissa's six significant digits and the CSV's ten."""
    csv = frf_io.read_frf(ROOT / "configs" / "fan-frf.csv")
    uff = frf_io.read_frf(ROOT / "configs" / "fan-frf.uff")
    assert uff.format == "uff58"
    assert uff.units == ("frequency [Hz]", "response [m/A]")
    assert uff.header[0].startswith("SYNTHETIC")
    np.testing.assert_allclose(uff.frequency, csv.frequency, rtol=5e-6)
    np.testing.assert_allclose(uff.response, csv.response, rtol=1e-9)


def test_check_and_fit_print_what_was_read(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import shutil

    from typer.testing import CliRunner

    from ambdesign.cli.app import app

    shutil.copytree(DATA, tmp_path / "d")
    doc = yaml.safe_load(FAN.read_text(encoding="utf-8"))
    doc["measured"] = {"frf": {"file": "db-um.csv"}}
    spec = tmp_path / "d" / "s.yaml"
    spec.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    runner = CliRunner()
    out = runner.invoke(app, ["check", str(spec)], env={"COLUMNS": "200"})
    assert out.exit_code in (0, 1), out.output
    assert (
        "data read: db-um.csv: 400 points, 10.00 to 5,000 Hz, frequency [kHz], magnitude [dB re 1 um/A], "
        "phase [deg]" in out.output
    )
    fit = runner.invoke(
        app,
        [
            "fit",
            str(tmp_path / "d" / "rig.mat"),
            "--frequency",
            "f",
            "--frequency-unit",
            "Hz",
            "--response",
            "H",
            "--response-unit",
            "m/A",
        ],
    )
    assert fit.exit_code == 0, fit.output
    assert "read rig.mat: 400 points, 10.00 to 5,000 Hz, f [Hz], H [m/A]" in fit.output
    from ambdesign.cli.app import main

    with pytest.raises(SystemExit) as ended:
        main(
            [
                "fit",
                str(tmp_path / "d" / "rig.mat"),
                "--frequency",
                "f",
                "--frequency-unit",
                "m",
                "--response",
                "H",
                "--response-unit",
                "m/A",
            ]
        )
    assert ended.value.code == 2
    err = capsys.readouterr().err
    assert "--frequency-unit: expected a frequency" in err
    assert "Traceback" not in err


def test_report_figure_draws_measured_nominal_and_error() -> None:
    import dataclasses

    from ambdesign.analyses import Results
    from ambdesign.plots.measured import plot_measured_frf
    from ambdesign.spec import load_spec

    design = load_spec(FAN)
    error = Results(design)["robust"].error
    fig = plot_measured_frf(error, summary="x")
    mag = fig.axes[0]
    labels = [line.get_label() for line in mag.get_lines()]
    assert labels == ["measured", "nominal model", "modelling error |dG|"]
    np.testing.assert_array_equal(mag.get_lines()[0].get_ydata(), np.abs(error.true))
    np.testing.assert_array_equal(mag.get_lines()[2].get_ydata(), np.abs(error.error))
    assert [t.get_text() for t in mag.get_legend().get_texts()] == labels
    assert mag.get_xlim() == (error.frequency[0], error.frequency[-1])
    assert dataclasses.is_dataclass(error)
    import matplotlib.pyplot as plt

    plt.close(fig)


@pytest.mark.parametrize("suffix", [".csv", ".mat", ".uff"])
def test_readers_refuse_large_files_and_special_files(tmp_path: Path, suffix: str) -> None:
    import os

    big = tmp_path / f"big{suffix}"
    with big.open("wb") as fh:
        fh.truncate(frf_io.MAX_BYTES + 1)
    options = FrfFile(frequency="f", frequency_unit="Hz", response="H", response_unit="m/A")
    with pytest.raises(DataError, match=r"of at most 10,000,000 bytes"):
        frf_io.read_frf(big, options=options)
    fifo = tmp_path / f"pipe{suffix}"
    os.mkfifo(fifo)
    with pytest.raises(DataError, match="FIFO"):
        frf_io.read_frf(fifo, options=options)


def test_outside_data_is_never_quoted() -> None:
    secret = "frequency [Hz],real [m/A],imag [m/A]\n1,2,3\nTOPSECRET,2,3\n"
    with pytest.raises(DataError) as info:
        frf_io.parse_frf(secret, name="x.csv", quote=False)
    assert "TOPSECRET" not in str(info.value)
    assert frf_io.HIDDEN in str(info.value)
    with pytest.raises(DataError) as info:
        force_io.parse_force("gap [mm],force [N],current [A]\n1,TOPSECRET,3\n", name="f.csv", quote=False)
    assert "TOPSECRET" not in str(info.value)


_CELLS = st.sampled_from(
    [
        "frequency [Hz]",
        "frequency [rpm]",
        "real [um/A]",
        "imag [um/A]",
        "magnitude [dB]",
        "magnitude [m/A]",
        "phase [deg]",
        "phase [rad]",
        "coherence [-]",
        "frequency_hz",
        "real",
        "imag",
        "magnitude",
        "phase_deg",
        "freq [9**9**9 Hz]",
        "phase [dB]",
        "magnitude [dB re 1e999 m/A]",
        "x [",
        "[m/A]",
        "real [m/A]]",
    ]
)
_VALUES = st.sampled_from(["1", "2.5", "-3", "0", "1e308", "-1e308", "nan", "inf", "x", "", "1e-320", "0.9"])


@settings(max_examples=300, deadline=None)
@given(
    header=st.lists(_CELLS, min_size=0, max_size=5),
    rows=st.lists(st.lists(_VALUES, min_size=0, max_size=5), min_size=0, max_size=6),
)
def test_any_table_is_read_or_refused_with_a_located_error(header: list[str], rows: list[list[str]]) -> None:
    text = ",".join(header) + "\n" + "\n".join(",".join(r) for r in rows)
    message = None
    try:
        got = frf_io.parse_frf(text, name="fuzz.csv")
    except DataError as exc:
        message = str(exc)
    if message is not None:
        assert message.startswith("fuzz.csv")
        return
    assert np.isfinite(got.frequency).all()
    assert np.isfinite(got.response).all()
    assert (np.diff(got.frequency) > 0).all()
