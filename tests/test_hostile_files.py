"""Hostile input, round 2 (issue 22): the spec and study files themselves, structure bombs, lists.

One test per finding of the issue, each through the real error boundary (``main``, in-process,
time-bounded by tests/fuzz_cli.py), asserting the exit code, a time bound and that nothing of a
file outside the allowed folder is printed. tests/test_hostile.py holds round 1.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from fuzz_cli import Outcome, run_cli

ROOT = Path(__file__).resolve().parents[1]
FAN = ROOT / "configs" / "fan.yaml"
FAN_TEXT = FAN.read_text(encoding="utf-8")
SECRET = "hunter2-secret-value"
#: a secrets file as a CI runner might hold one (top-level keys a leak would print)
SECRETS_YAML = f"AWS_SECRET_ACCESS_KEY: {SECRET}\nDEPLOY_TOKEN_{SECRET}: 1\n"
STUDY = "samples: 4\nparameters:\n  - {path: rotor.mass, distribution: normal, std: 1 %}\n"


def cli(*args: str, seconds: float = 60.0) -> Outcome:
    """``ambdesign ARGS`` in-process; fails on a traceback, a hang or an undocumented exit code."""
    out = run_cli(list(args), seconds=seconds)
    assert out.crash is None, out.crash
    return out


def spec_with(folder: Path, old: str = "", new: str = "", name: str = "spec.yaml") -> Path:
    """The fan spec with one text replaced, beside copies of its data files."""
    assert old in FAN_TEXT, old
    for csv in FAN.parent.glob("*.csv"):
        shutil.copy(csv, folder / csv.name)
    p = folder / name
    p.write_text(FAN_TEXT.replace(old, new, 1) if old else FAN_TEXT, encoding="utf-8")
    return p


def no_leak(out: Outcome, *files: Path) -> None:
    """Nothing of the secret is printed (terminal, and the files written)."""
    text = out.out + out.err + "".join(f.read_text() for f in files if f.exists())
    assert SECRET not in text
    assert "AWS_SECRET" not in text
    assert "DEPLOY_TOKEN" not in text


# --- 1. the spec and study files are confined too ------------------------------------------------


@pytest.fixture
def outside(tmp_path: Path) -> tuple[Path, Path]:
    """A secrets YAML outside the checked folder, and that folder."""
    secret = tmp_path / "secrets.yaml"
    secret.write_text(SECRETS_YAML, encoding="utf-8")
    folder = tmp_path / "pr"
    folder.mkdir()
    return secret, folder


def test_spec_symlink_out_of_its_folder_is_not_read(outside: tuple[Path, Path]) -> None:
    secret, folder = outside
    spec = folder / "spec.yaml"
    spec.symlink_to(secret)
    js, junit = folder / "v.json", folder / "v.xml"
    out = cli("check", str(spec), "--json", str(js), "--junit", str(junit))
    assert out.code == 2
    assert out.seconds < 20
    assert f"{spec}: expected a spec file inside its folder" in out.err
    assert "--allow-data-outside" in out.err
    no_leak(out, js, junit)
    assert json.loads(js.read_text())["error"]["exit_code"] == 2


def test_study_symlink_out_of_its_folder_is_not_read(outside: tuple[Path, Path]) -> None:
    secret, folder = outside
    study = folder / "study.yaml"
    study.symlink_to(secret)
    out = cli("study", str(study))
    assert out.code == 2
    assert out.seconds < 20
    assert "expected a study file inside its folder" in out.err
    no_leak(out)


def test_study_spec_option_symlink_is_confined(outside: tuple[Path, Path]) -> None:
    """``study --spec`` and the study's own ``spec:`` reach the spec file through the same check."""
    secret, folder = outside
    (folder / "spec.yaml").symlink_to(secret)
    study = folder / "study.yaml"
    study.write_text("spec: spec.yaml\n" + STUDY, encoding="utf-8")
    for args in (("study", str(study)), ("study", str(study), "--spec", str(folder / "spec.yaml"))):
        out = cli(*args)
        assert out.code == 2
        assert out.seconds < 20
        no_leak(out)


def test_symlink_inside_its_folder_is_followed(tmp_path: Path) -> None:
    spec = spec_with(tmp_path, name="real.yaml")
    (tmp_path / "spec.yaml").symlink_to(spec.name)
    out = cli("check", str(tmp_path / "spec.yaml"), "-q")
    assert out.code in (0, 1)
    assert out.seconds < 30


def test_allow_data_outside_follows_but_quotes_only_an_excerpt(outside: tuple[Path, Path]) -> None:
    secret, folder = outside
    secret.write_text(f"name: x\n{'K' * 60}: {SECRET}\n", encoding="utf-8")
    spec = folder / "spec.yaml"
    spec.symlink_to(secret)
    out = cli("--allow-data-outside", "check", str(spec))
    assert out.code == 2
    assert out.seconds < 20
    assert SECRET not in out.err
    assert "'" + "K" * 40 + "'... (60 characters)" in out.err  # the key cut to 40, escaped


@pytest.mark.parametrize("kind", ["fifo", "folder", "device"])
def test_spec_must_be_a_regular_file(tmp_path: Path, kind: str) -> None:
    path = tmp_path / "spec.yaml"
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "folder":
        path.mkdir()
    else:
        path.symlink_to("/dev/zero")  # a symlink out of the folder: refused before its type is looked at
    out = cli("check", str(path))
    assert out.code == 2
    assert out.seconds < 10


# --- 2. structure limits count everything ----------------------------------------------------------


def _complex_key_bomb(levels: int) -> str:
    """``? &a [...]`` keys nine levels deep, each a list of ten aliases of the one before."""
    lines = ["? &a0 [a, a, a, a, a, a, a, a, a, a]", ": 0"]
    for i in range(1, levels):
        lines += [f"? &a{i} [{', '.join([f'*a{i - 1}'] * 10)}]", f": {i}"]
    return "\n".join(lines) + "\n"


def test_complex_key_bomb_is_refused_without_building_it(tmp_path: Path) -> None:
    spec = tmp_path / "spec.yaml"
    spec.write_text(_complex_key_bomb(9), encoding="utf-8")
    assert spec.stat().st_size < 1000
    out = cli("check", str(spec), seconds=20)
    assert out.code == 2
    assert out.seconds < 10
    assert "expected a text key, instead received a list" in out.err
    assert len(out.err) < 2_000  # one short line per key, never the key itself


def test_merge_key_bomb_counts_toward_the_node_limit(tmp_path: Path) -> None:
    lines = ["b0: &b0 {k0: 0, k1: 1}"]
    lines += [f"b{i}: &b{i} {{<<: [*b{i - 1}, *b{i - 1}, *b{i - 1}, *b{i - 1}]}}" for i in range(1, 13)]
    spec = tmp_path / "spec.yaml"
    spec.write_text("\n".join(lines) + "\n", encoding="utf-8")
    assert spec.stat().st_size < 600
    out = cli("check", str(spec), seconds=20)
    assert out.code == 2
    assert out.seconds < 10
    assert "merge-key expansion bomb" in out.err


def test_merge_keys_still_merge() -> None:
    """A plain ``<<`` merge works: the mapping's own keys win, then the first source."""
    from ambdesign.spec.yamlload import load_yaml_text

    data = load_yaml_text("a: &a {x: 1, y: 2}\nb: &b {y: 3, z: 4}\nc: {<<: [*a, *b], x: 0}\n", "t.yaml").data
    assert data["c"] == {"x": 0, "y": 2, "z": 4}


def test_long_key_is_cut_and_escaped(tmp_path: Path) -> None:
    key = '"\\e\\x07' + "k" * 5000 + '"'  # an explicit key: YAML cuts implicit ones at 1,024
    spec = spec_with(tmp_path, "rotor:\n", f"rotor:\n  ? {key}\n  : 1\n")
    out = cli("check", str(spec))
    assert out.code == 2
    assert out.seconds < 10
    assert "expected a key of at most 100 characters" in out.err
    assert "\x07" not in out.err
    assert "\x1b" not in out.err
    assert "'\\x1b\\x07kkk" in out.err  # shown escaped
    assert len(out.err) < 1_000


def test_pyyaml_minimum_is_the_one_without_the_merge_key_problem() -> None:
    """pyproject requires PyYAML 6.0.4, the first whose merge keys do not copy repeated sources."""
    text = (ROOT / "pyproject.toml").read_text(encoding="utf-8")
    assert '"pyyaml>=6.0.4"' in text
    line = next(i for i, t in enumerate(text.splitlines()) if '"pyyaml>=6.0.4"' in t)
    assert "merge" in "\n".join(text.splitlines()[line - 3 : line])  # the reason, just above


# --- 3. every list and count has a maximum; memory has a budget ----------------------------------


@pytest.mark.parametrize(
    ("old", "new", "field"),
    [
        ("harmonics: [1]", "harmonics: [" + ", ".join(["1"] * 1000) + "]", "analysis.harmonics"),
        ("speed_points: 400", "speed_points: 100001", "analysis.speed_points"),
        ("frequency_points: 2000", "frequency_points: 1000000", "analysis.frequency_points"),
        ("disturbance_speeds: [0 rpm, 2000 rpm, 4000 rpm]",
         "disturbance_speeds: [" + ", ".join(["1 rpm"] * 100) + "]", "analysis.disturbance_speeds"),
    ],
)
def test_spec_lists_have_a_located_maximum(tmp_path: Path, old: str, new: str, field: str) -> None:
    spec = spec_with(tmp_path, old, new)
    out = cli("check", str(spec))
    assert out.code == 2
    assert out.seconds < 10
    line = next(i for i, t in enumerate(spec.read_text().splitlines(), 1) if new[:12] in t)
    assert f"{spec}:{line}:" in out.err
    assert field in out.err


def test_ring_lists_have_a_maximum(tmp_path: Path) -> None:
    ring = "{inner_radius: 5 mm, outer_radius: 10 mm, height: 2 mm, z: 0 mm, magnetization: up}"
    spec = spec_with(tmp_path)
    text = spec.read_text()
    head, _, rest = text.partition("passive_bearings:\n")
    extra = "  - name: many\n    rotor_rings: [" + ", ".join([ring] * 60) + "]\n"
    extra += "    stator_rings: [" + ring + "]\n"
    spec.write_text(head + "passive_bearings:\n" + extra + rest)
    out = cli("check", str(spec))
    assert out.code == 2
    assert out.seconds < 10
    assert "rotor_rings" in out.err
    assert "at most 50" in out.err


def test_memory_budget_is_stated_in_mb_with_the_flag(tmp_path: Path) -> None:
    spec = spec_with(tmp_path, "speed_points: 400", "speed_points: 100000")
    out = cli("--max-memory", "50", "check", str(spec))
    assert out.code == 2
    assert out.seconds < 10
    line = next(i for i, t in enumerate(spec.read_text().splitlines(), 1) if "speed_points:" in t)
    assert f"{spec}:{line}:" in out.err
    assert "memory budget of 50 MB" in out.err
    assert "--max-memory" in out.err


def test_memory_error_is_an_exit_2_message(monkeypatch: pytest.MonkeyPatch) -> None:
    """Should the estimate ever be short, running out of memory is a message, not a traceback."""
    from ambdesign.gates import verdict

    def boom(*args: object, **kwargs: object) -> None:
        raise MemoryError

    monkeypatch.setattr(verdict, "run_check", boom)
    out = cli("check")
    assert out.code == 2
    assert "ran out of" in out.err
    assert "Traceback" not in out.err


@pytest.mark.parametrize(
    ("study", "words"),
    [
        ("samples: 10000000\n", "--max-samples"),
        ("samples: 4\nchunk_size: 100000\n", "chunk_size"),
        ("samples: 512\noverrides: {analysis.speed_points: 100000, analysis.frequency_points: 100000}\n",
         "--max-memory"),
    ],
)
def test_study_sizes_are_bounded(tmp_path: Path, study: str, words: str) -> None:
    spec_with(tmp_path, name="fan.yaml")
    path = tmp_path / "study.yaml"
    path.write_text(
        "spec: fan.yaml\n" + study + "parameters:\n  - {path: rotor.mass, distribution: normal, std: 1 %}\n",
        encoding="utf-8",
    )
    out = cli("study", str(path))
    assert out.code == 2
    assert out.seconds < 20
    assert f"{path}:" in out.err
    assert words in out.err


def test_max_samples_lets_a_user_who_means_it_through(tmp_path: Path) -> None:
    """The limit is a default: ``--max-samples`` raises it (here checked on loading only)."""
    from ambdesign.study.schema import load_study

    spec_with(tmp_path, name="fan.yaml")
    path = tmp_path / "study.yaml"
    path.write_text(
        "spec: fan.yaml\nsamples: 200000\n"
        "parameters:\n  - {path: rotor.mass, distribution: normal, std: 1 %}\n"
    )
    from ambdesign.errors import SpecError

    with pytest.raises(SpecError, match="--max-samples"):
        load_study(path)
    assert load_study(path, max_samples=200_000).samples == 200_000


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (("sweep", "--step", "1e-9"), "--step"),
        (("campbell", "--points", "100000000"), "--points"),
    ],
)
def test_command_line_grids_are_bounded(args: tuple[str, ...], words: str) -> None:
    out = cli(*args)
    assert out.code == 2
    assert out.seconds < 20
    assert words in out.err


# --- 4. a gate policy for CI -----------------------------------------------------------------------

#: the bundled fan on the paper's fixed-point model: three gates lowered to warnings, and only the
#: run-up (988 um against the 250 um gap at the spec's acceleration) failing
PASSING = ("rotor:\n", "rotor:\n  model: fixed-point\n")
FAN_WARNINGS = ("radial-unbalance", "tilt-crossing-free", "critical-speed-separation")


def _gates_line(folder: Path, line: str) -> Path:
    spec = spec_with(folder, *PASSING)
    spec.write_text(spec.read_text() + line)
    return spec


def test_a_limit_without_a_reason_is_refused(tmp_path: Path) -> None:
    """The issue's case: ``{limit: 1 km}`` without a reason turned the run-up FAIL into a PASS."""
    spec = _gates_line(tmp_path, "  runup-amplitude: {limit: 1 km}\n")
    out = cli("check", str(spec))
    assert out.code == 2
    assert out.seconds < 30
    line = len(spec.read_text().splitlines())
    assert f"{spec}:{line}:" in out.err
    assert "gates.runup-amplitude" in out.err
    assert "expected a reason" in out.err


def test_every_relaxation_is_listed_in_the_table_json_and_junit(tmp_path: Path) -> None:
    from xml.etree import ElementTree as ET

    spec = _gates_line(tmp_path, "  runup-amplitude: {limit: 1 km, reason: agreed in review 12}\n")
    js, junit = tmp_path / "v.json", tmp_path / "v.xml"
    out = cli("check", str(spec), "--json", str(js), "--junit", str(junit), seconds=90)
    assert out.code == 0
    block = out.out.split("relaxed by the spec:", 1)[1]
    assert "runup-amplitude: limit 1000 m set by the spec; reason: agreed in review 12" in block
    assert "critical-speed-separation: warning instead of error; reason above" in block
    for gid in FAN_WARNINGS:
        assert f"{gid}: warning instead of error; reason" in block
    gates = {g["id"]: g for g in json.loads(js.read_text())["gates"]}
    assert gates["runup-amplitude"]["relaxation"] == "limit 1000 m set by the spec"
    assert gates["static-stability"]["relaxation"] is None
    cases = {c.get("name"): c for c in ET.parse(junit).iter("testcase")}
    props = {p.get("name"): p.get("value") for p in cases["runup-amplitude"].iter("property")}
    assert props == {"relaxation": "limit 1000 m set by the spec", "reason": "agreed in review 12"}
    assert not list(cases["static-stability"].iter("property"))


def test_quiet_check_still_lists_every_relaxation(tmp_path: Path) -> None:
    """-q keeps the verdict line short, but a loosened gate is never silent (a pull request could)."""
    spec = _gates_line(tmp_path, "  runup-amplitude: {limit: 1 km, reason: agreed in review 12}\n")
    out = cli("check", str(spec), "-q", seconds=90)
    assert out.code == 0
    head, block = out.out.split("relaxed by the spec:", 1)
    assert len(head.strip().splitlines()) == 1  # the one verdict line above it
    assert "runup-amplitude: limit 1000 m set by the spec; reason: agreed in review 12" in block
    for gid in FAN_WARNINGS:  # every reason here: -q prints no explanation to point above to
        assert f"{gid}: warning instead of error; reason: " in block
    assert "reason above" not in block

def test_policy_refuses_relaxations_it_does_not_allow_and_names_the_gate(tmp_path: Path) -> None:
    spec = _gates_line(tmp_path, "  runup-amplitude: {limit: 1 km, reason: agreed in review 12}\n")
    policy = tmp_path / "policy.yaml"
    policy.write_text(
        "gates:\n" + "".join(f"  {g}: {{allow: [warning]}}\n" for g in FAN_WARNINGS)
        + "  runup-amplitude: {limit: 0.5 mm}\n"
    )
    js, junit = tmp_path / "v.json", tmp_path / "v.xml"
    out = cli("check", str(spec), "--policy", str(policy), "--json", str(js), "--junit", str(junit),
              seconds=90)
    assert out.code == 1
    assert out.seconds < 90
    assert "REFUSED runup-amplitude" in out.out
    assert "failing: runup-amplitude" not in out.out  # not -q: the verdict line counts it
    assert "verdict: FAIL: 1 error gate, 7 warnings, 2 not run; cause runup-amplitude" in out.out
    doc = json.loads(js.read_text())
    assert doc["policy"] == str(policy)
    g = {x["id"]: x for x in doc["gates"]}["runup-amplitude"]
    assert "not allowed by the policy" in g["policy_violation"]
    assert g["limit"] == pytest.approx(0.5e-3)  # judged against the pinned limit
    for gid in FAN_WARNINGS:  # allowed: listed, not refused
        assert g_ok(doc, gid)
    from xml.etree import ElementTree as ET

    fails = [c.get("name") for c in ET.parse(junit).iter("testcase")
             if any(f.get("type") == "PolicyViolation" for f in c.iter("failure"))]
    assert fails == ["runup-amplitude"]


def g_ok(doc: dict, gid: str) -> bool:
    g = {x["id"]: x for x in doc["gates"]}[gid]
    return g["relaxation"] == "warning instead of error" and g["policy_violation"] is None


def test_empty_policy_refuses_every_relaxation(tmp_path: Path) -> None:
    spec = spec_with(tmp_path, *PASSING)
    policy = tmp_path / "policy.yaml"
    policy.write_text("allow: []\n")
    out = cli("check", str(spec), "--policy", str(policy), "-q", seconds=90)
    assert out.code == 1
    for gid in FAN_WARNINGS:
        assert gid in out.out.split("failing:", 1)[1]


def test_policy_pins_a_limit_a_spec_can_only_tighten(tmp_path: Path) -> None:
    spec = _gates_line(tmp_path, "  unbalance-amplitude: {limit: 0.1 mm, reason: tighter for this fan}\n")
    policy = tmp_path / "policy.yaml"
    policy.write_text("allow: [warning]\ngates:\n  unbalance-amplitude: {limit: 0.3 mm}\n")
    js = tmp_path / "v.json"
    out = cli("check", str(spec), "--policy", str(policy), "--json", str(js), seconds=90)
    g = {x["id"]: x for x in json.loads(js.read_text())["gates"]}["unbalance-amplitude"]
    assert g["limit"] == pytest.approx(0.1e-3)  # the tighter spec limit stands
    assert g["policy_violation"] is None
    assert out.code == 1  # 248 um > 100 um: the spec's own limit fails it


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("gates:\n  no-such-gate: {allow: [warning]}\n", "gates.no-such-gate"),
        ("allow: [everything]\n", "allow"),
        ("gates:\n  runup-amplitude: {limit: 3 kg}\n", "gates.runup-amplitude.limit"),
    ],
)
def test_policy_file_problems_are_located(tmp_path: Path, text: str, words: str) -> None:
    policy = tmp_path / "policy.yaml"
    policy.write_text(text)
    out = cli("check", "--policy", str(policy))
    assert out.code == 2
    assert out.seconds < 10
    assert f"{policy}:" in out.err
    assert words in out.err


# --- 9. escaped everywhere ---------------------------------------------------------------------------

FAKE = "\\e[2J\\e[31mFAKE PASS"  # as written in a double-quoted YAML string: ESC, clear screen, red


@pytest.mark.parametrize(
    ("old", "new", "field"),
    [
        ("name: Yeh (2015) 127 mm semi-active magnetically levitated axial fan", f'name: "{FAKE}"', "name"),
        ("  - name: I   ", f'  - name: "{FAKE}"   ', "passive_bearings[0].name"),
        ("rotor:\n", f'rotor:\n  "{FAKE}": 1\n', "rotor"),
    ],
)
def test_escape_sequences_never_reach_the_terminal_or_the_junit(
    tmp_path: Path, old: str, new: str, field: str
) -> None:
    from xml.etree import ElementTree as ET

    spec = spec_with(tmp_path, old, new)
    junit, js = tmp_path / "v.xml", tmp_path / "v.json"
    out = cli("check", str(spec), "--junit", str(junit), "--json", str(js))
    assert out.code == 2
    assert out.seconds < 10
    assert "\x1b" not in out.out + out.err
    assert "expected text without control characters" in out.err
    assert "'\\x1b[2J\\x1b[31mFAKE PASS'" in out.err  # shown, escaped
    assert field in out.err
    ET.parse(junit)  # valid XML
    assert "\x1b" not in junit.read_text() + js.read_text()


def test_a_file_name_with_escapes_is_printed_escaped(tmp_path: Path) -> None:
    """File names come from the shell (``check specs/*.yaml``), not from the loader."""
    from xml.etree import ElementTree as ET

    spec = spec_with(tmp_path, *PASSING, name="\x1b[2J\x07evil.yaml")
    junit = tmp_path / "v.xml"
    out = cli("check", str(spec), "--junit", str(junit), seconds=90)
    assert out.code == 0  # the fan read at its fixed point passes: a verdict, the name escaped
    assert "\x1b" not in out.out + out.err
    assert "\x07" not in out.out + out.err
    assert "\\x1b[2J\\x07evil.yaml" in out.out
    ET.parse(junit)


def test_junit_is_valid_xml_for_any_message() -> None:
    """Whatever text reaches the JUnit writer (every character below U+0100), the file parses."""
    from xml.etree import ElementTree as ET

    from ambdesign.gates.verdict import CheckError, junit_xml

    text = "".join(chr(i) for i in range(0x100)) + "\ud800\ufffe"
    xml = junit_xml([CheckError(spec=text, exit_code=2, messages=(text, "<b>&amp;</b>"))])
    root = ET.fromstring(xml)
    assert root.get("errors") == "1"
    assert "\\x1b" in xml


def test_report_markdown_has_no_raw_html_from_spec_text(tmp_path: Path) -> None:
    spec = spec_with(
        tmp_path,
        "name: Yeh (2015) 127 mm semi-active magnetically levitated axial fan",
        "name: '<script>alert(1)</script> [click](javascript:alert(1))'",
    )
    spec.write_text(spec.read_text().replace(
        "    reason: >-\n      The paper sizes",
        "    reason: >-\n      <img src=x onerror=alert(1)> [see](javascript:alert(2)) The paper sizes",
    ))
    out = cli("report", str(spec), "-o", str(tmp_path / "rep"), "-q", seconds=300)
    assert out.code in (0, 1)
    md = (tmp_path / "rep" / "report.md").read_text()
    import re

    for raw in ("<script", "<img"):
        assert raw not in md
    assert not re.search(r"(?<!\\)\]\(javascript:", md)  # a link only with an unescaped ]
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in md
    html = (tmp_path / "rep" / "report.html").read_text()
    assert "<script>alert" not in html
    assert "<img src=x" not in html


# --- 6. every output checked before the work, written all or nothing ---------------------------------


@pytest.fixture
def small_study(tmp_path: Path) -> Path:
    spec_with(tmp_path, name="fan.yaml")
    study = tmp_path / "study.yaml"
    study.write_text("spec: fan.yaml\n" + STUDY, encoding="utf-8")
    return study


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (("--table", "/nonexistent/t.parquet"), "does not exist"),
        (("--table", "t.txt"), "--table: expected a file ending in .parquet, .csv"),
        (("--plot", "p.jpg"), "--plot: expected a file ending in .png, .svg, .pdf"),
        (("--json", "same.csv", "--table", "same.csv"), "the same path"),
        (("--json", "ok.json", "--table", "/nonexistent/t.csv"), "does not exist"),
    ],
)
def test_study_outputs_are_checked_before_the_run(
    small_study: Path, monkeypatch: pytest.MonkeyPatch, args: tuple[str, ...], words: str
) -> None:
    from ambdesign.study import backends

    def never(*a: object, **k: object) -> None:
        raise AssertionError("the study ran before its outputs were checked")

    monkeypatch.setattr(backends, "run_chunks", never)
    monkeypatch.chdir(small_study.parent)
    out = cli("study", str(small_study), *args)
    assert out.code == 2
    assert out.seconds < 20
    assert words in out.err
    assert not (small_study.parent / "ok.json").exists()
    assert not (small_study.parent / "same.csv").exists()


def test_study_outputs_are_all_or_nothing(small_study: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A failure while writing the second output leaves no first one."""
    from ambdesign import io
    from ambdesign.errors import AmbDesignError

    real = io._stage

    def fail_on_table(p: Path, data: bytes) -> str:
        if p.suffix == ".csv":
            raise AmbDesignError(f"{p}: could not be written: disk full")
        return real(p, data)

    monkeypatch.setattr(io, "_stage", fail_on_table)
    folder = small_study.parent
    out = cli("study", str(small_study), "--json", str(folder / "ok.json"), "--table", str(folder / "t.csv"),
              seconds=120)
    assert out.code == 2
    assert "disk full" in out.err
    assert not (folder / "ok.json").exists()
    assert not list(folder.glob(".ok.json.*.tmp"))


def test_check_json_and_junit_on_one_path_writes_nothing(tmp_path: Path) -> None:
    out = cli("check", "--json", str(tmp_path / "v.out"), "--junit", str(tmp_path / "v.out"))
    assert out.code == 2
    assert out.seconds < 10
    assert "the same path" in out.err
    assert not (tmp_path / "v.out").exists()


def test_junit_dash_is_standard_output(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from xml.etree import ElementTree as ET

    monkeypatch.chdir(tmp_path)
    out = cli("check", "--junit", "-")
    assert out.code in (0, 1)
    assert not (tmp_path / "-").exists()
    assert ET.fromstring(out.out).tag == "testsuites"


def test_stale_temporary_files_of_a_killed_run_are_removed(tmp_path: Path) -> None:
    dead = tmp_path / ".v.json.999999999.k1ll3d.tmp"  # no such process: a SIGKILLed run's
    alive = tmp_path / f".v.json.{os.getppid()}.inuse.tmp"  # a live process's: left alone
    other = tmp_path / ".notes.tmp"
    for p in (dead, alive, other):
        p.write_text("partial")
    out = cli("check", "--json", str(tmp_path / "v.json"))
    assert out.code in (0, 1)
    assert not dead.exists()
    assert alive.exists()
    assert other.exists()
    assert json.loads((tmp_path / "v.json").read_text())["spec"] == "fan.yaml (bundled)"


def test_stale_staging_folders_of_a_killed_run_are_removed(tmp_path: Path) -> None:
    """``report -o DIR``'s staging folder (io.Staging) left by a SIGKILLed run goes on the next staging."""
    from ambdesign.io import Staging

    dead = tmp_path / ".report.999999999.k1ll3d.tmp"  # no such process: a SIGKILLed run's
    alive = tmp_path / f".report.{os.getppid()}.inuse.tmp"  # a live process's (a parallel run): left alone
    other = tmp_path / ".report.notours.tmp"  # not a name the tool makes: left alone
    outside = tmp_path / "outside"
    for d in (dead, alive, other, outside):
        (d / "figures").mkdir(parents=True)
        (d / "figures" / "x.png").write_bytes(b"partial")
    link = tmp_path / ".report.999999998.linked.tmp"  # a link with the tool's name: never followed
    link.symlink_to(outside, target_is_directory=True)
    with Staging(tmp_path / "report", ["report.md"]) as stage:
        assert stage.folder is not None
        assert stage.folder.name.startswith(f".report.{os.getpid()}.")  # it names its process too
        stage.write_bytes("report.md", b"# report\n")
        stage.commit()
    assert (tmp_path / "report" / "report.md").read_bytes() == b"# report\n"
    assert not dead.exists()
    assert (alive / "figures" / "x.png").exists()
    assert (other / "figures" / "x.png").exists()
    assert link.is_symlink()
    assert (outside / "figures" / "x.png").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        [alive.name, other.name, link.name, "outside", "report"])

# --- 5. yields that mean something ---------------------------------------------------------------------


def test_a_study_with_no_gate_is_refused(tmp_path: Path) -> None:
    spec_with(tmp_path, name="fan.yaml")
    study = tmp_path / "study.yaml"
    study.write_text("spec: fan.yaml\ngates: []\n" + STUDY)
    out = cli("study", str(study), "--min-yield", "0.99")
    assert out.code == 2
    assert out.seconds < 20
    assert f"{study}:2:" in out.err
    assert "vacuous" in out.err


def test_a_study_of_warning_gates_judges_them(tmp_path: Path) -> None:
    """Only warning gates named: the overall yield is over them (0 of N pass), never 100 %."""
    spec_with(tmp_path, name="fan.yaml")
    study = tmp_path / "study.yaml"
    study.write_text("spec: fan.yaml\ngates: [earnshaw-consistency, steady-current]\n" + STUDY)
    js = tmp_path / "y.json"
    out = cli("study", str(study), "--json", str(js), "--min-yield", "0.5", seconds=120)
    assert out.code == 1
    doc = json.loads(js.read_text())["yield"]
    assert doc["overall_of"] == {"severity": "warning", "gates": ["earnshaw-consistency", "steady-current"]}
    assert doc["overall"]["value"] == 0.0  # both warnings fail for the fan (its check says so)
    assert "every gate named, all warnings" in out.out


# --- 7. no home, no cache ---------------------------------------------------------------------------

def test_a_runner_without_a_home_runs_without_the_cache(tmp_path: Path) -> None:
    """No HOME, no XDG_CACHE_HOME and a uid Python cannot find in the passwd database."""
    env = {k: v for k, v in os.environ.items() if k not in ("HOME", "XDG_CACHE_HOME", "AMBDESIGN_NO_CACHE")}
    env["PYTHONPATH"] = str(ROOT / "src")
    code = ("import pathlib, runpy, sys\n"
            "def nohome(*a, **k): raise RuntimeError('Could not determine home directory.')\n"
            "pathlib.Path.home = classmethod(nohome)\n"
            "sys.argv = ['ambdesign', 'check', '-q']\n"
            "runpy.run_module('ambdesign', run_name='__main__')\n")
    import time

    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120,
                          check=False, cwd=tmp_path)
    assert time.perf_counter() - t0 < 120
    assert proc.returncode == 0, proc.stderr  # the bundled fan passes: a verdict, no traceback
    assert "Traceback" not in proc.stderr
    assert proc.stderr.count("no home folder to keep the unit cache") == 0  # -q: no info lines
    proc = subprocess.run([sys.executable, "-c", code.replace(", '-q'", "")], capture_output=True, text=True,
                          env=env, timeout=120, check=False, cwd=tmp_path)
    assert proc.returncode == 0
    assert proc.stderr.count("info: no home folder to keep the unit cache") == 1


def test_a_fifo_as_the_cache_file_is_ignored(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from ambdesign import units

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    path = units._cache_path()
    path.parent.mkdir(parents=True)
    os.mkfifo(path)
    out = cli("check", "-q", seconds=60)  # a blocking open of the FIFO would hang here
    assert out.code == 0  # the bundled fan's verdict
    assert out.seconds < 60
    assert path.is_fifo()  # left alone, never replaced


# --- 8. --scheduler addresses are validated and bounded ---------------------------------------------


@pytest.mark.parametrize(
    "address", ["garbage string", "http://localhost:8786", "inproc://1234", "tcp://", "tcp://host:99999",
                "tcp://h:1/path", "\x1b[2Jtcp://x:1"],
)
def test_malformed_scheduler_addresses_are_refused_before_the_run(small_study: Path, address: str) -> None:
    out = cli("study", str(small_study), "--scheduler", address)
    assert out.code == 2
    assert out.seconds < 10
    assert "--scheduler: expected a Dask scheduler address" in out.err
    assert "\x1b" not in out.err


def _server(answer: bytes | None) -> tuple[int, object]:
    """A local TCP server that accepts and then says ``answer`` (None: never says anything)."""
    import socket
    import threading

    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(4)
    held: list[socket.socket] = []

    def serve() -> None:
        while True:
            try:
                conn, _ = srv.accept()
            except OSError:
                return
            held.append(conn)
            if answer is not None:
                with __import__("contextlib").suppress(OSError):
                    conn.sendall(answer)
                    conn.close()

    threading.Thread(target=serve, daemon=True).start()
    return srv.getsockname()[1], srv


@pytest.mark.parametrize(("answer", "words"), [(None, "did not answer"),
                                               (b"HTTP/1.0 200 OK\r\n\r\nhello", "answered otherwise")])
def test_a_server_that_is_not_dask_is_a_clear_error(
    small_study: Path, answer: bytes | None, words: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    # the scheduler timeout at 1 s instead of 5 s: the same two waits (the connection, then twice
    # the timeout for the first answer), 2 s instead of 10 s of this test's time; a wait without
    # the bound still hangs past cli's 60 s guard
    from ambdesign.study import backends

    monkeypatch.setattr(backends, "SCHEDULER_TIMEOUT", 1.0)
    port, srv = _server(answer)
    try:
        out = cli("study", str(small_study), "--scheduler", f"tcp://127.0.0.1:{port}", seconds=60)
    finally:
        srv.close()  # type: ignore[attr-defined]
    assert out.code == 2
    assert out.seconds < 30  # the 1 s connect + 2 s first answer, with loading
    assert words in out.err or "reachable" in out.err


def test_nobody_listening_is_refused_fast(small_study: Path) -> None:
    # a port bound and released, never listened on: the connection is refused. (Closing a listening
    # socket while a thread sits in accept() on it does not stop the kernel accepting: the
    # connection was then accepted and held, Dask timed out instead, and the socket leaked.)
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    out = cli("study", str(small_study), "--scheduler", f"127.0.0.1:{port}")
    assert out.code == 2
    assert out.seconds < 20
    assert "expected a reachable Dask scheduler" in out.err


# --- 10. rigid-body inertias -------------------------------------------------------------------------


def test_impossible_polar_inertia_is_a_located_error(tmp_path: Path) -> None:
    spec = spec_with(tmp_path, "inertia_polar: 1.4e-4 kg*m^2", "inertia_polar: 1e6 kg*m^2")
    out = cli("check", str(spec))
    assert out.code == 2
    assert out.seconds < 10
    assert f"{spec}:11:" in out.err  # the rotor section (its first field)
    assert "inertia_polar: expected I_a <= 2 I_t about the centre of mass" in out.err
    assert "I_t - m L^2" in out.err  # the transfer from O stated


def test_rigid_body_bound_is_the_thin_disc() -> None:
    """The bound itself: a thin disc (I_a = 2 I_t,G exactly, m r^2 / 2 = 2 m r^2 / 4) is accepted,
    one part in a million more is not; I_t about O below m L^2 is refused."""
    from pydantic import ValidationError

    from ambdesign.spec.schema import RotorSpec

    m, r, L = 0.2, 0.05, 0.022
    it_o = m * r * r / 4 + m * L * L  # the disc's diameter inertia, moved to O (parallel axes)
    base = {"mass": m, "inertia_transverse": it_o, "cg_to_pivot": L, "unbalance": {"eccentricity": 1e-5},
            "rated_speed": 400.0, "bearing_gap": 5e-4}
    RotorSpec.model_validate({**base, "inertia_polar": m * r * r / 2})
    with pytest.raises(ValidationError, match="inertia_polar"):
        RotorSpec.model_validate({**base, "inertia_polar": m * r * r / 2 * (1 + 1e-6)})
    with pytest.raises(ValidationError, match="inertia_transverse"):
        RotorSpec.model_validate({**base, "inertia_transverse": m * L * L * 0.99, "inertia_polar": 1e-6})


# --- the smaller findings ------------------------------------------------------------------------------


@pytest.mark.parametrize("pct", ["nan %", "inf %", "-inf %"])
def test_non_finite_percentages_are_refused(tmp_path: Path, pct: str) -> None:
    spec_with(tmp_path, name="fan.yaml")
    study = tmp_path / "study.yaml"
    study.write_text(f"spec: fan.yaml\nsamples: 4\nparameters:\n"
                     f"  - {{path: rotor.mass, distribution: normal, std: {pct}}}\n")
    out = cli("study", str(study))
    assert out.code == 2
    assert out.seconds < 20
    assert f"{study}:4:" in out.err
    assert "finite percentage" in out.err


def test_override_errors_are_located_in_the_study_file(tmp_path: Path) -> None:
    spec_with(tmp_path, name="fan.yaml")
    study = tmp_path / "study.yaml"
    study.write_text("spec: fan.yaml\noverrides:\n  rotor.mass: -1 kg\n" + STUDY)
    out = cli("study", str(study))
    assert out.code == 2
    assert out.seconds < 20
    assert f"{study}:3:" in out.err
    assert "overrides.rotor.mass" in out.err


def test_thousands_of_problems_print_a_bounded_report(tmp_path: Path) -> None:
    """40,000 unknown keys (0.4 MB, 80,000 nodes) print 100 located lines and a count, not 8 MB (issue 22)."""
    spec = tmp_path / "spec.yaml"
    spec.write_text("".join(f"k{i}: {i}\n" for i in range(40_000)), encoding="utf-8")
    out = cli("check", str(spec), seconds=60)
    assert out.code == 2
    assert out.seconds < 30
    lines = out.err.splitlines()
    assert len(lines) == 101
    # 40,000 unknown keys and 4 missing sections (name, rotor, active_bearing, controller)
    assert lines[-1] == f"error: {spec}: and 39,904 more problems, not shown (the first 100 are)"
