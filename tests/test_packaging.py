"""Packaging truth (issue 16): the wheel carries the bundled spec and data, the README's CI job runs as shown.

The wheel is built as a user builds it (``pip wheel . --no-deps``), but
without build isolation, with the build backend the ``test`` extra installs,
so that the suite needs no network; it is installed into a fresh
virtual environment, and the README's CI steps are run in it as written, with
the one install line pointed at the wheel instead of the repository URL.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import sysconfig
import tomllib
import venv
import zipfile
from pathlib import Path

import pytest
import yaml

import ambdesign

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"


@pytest.fixture(scope="module")
def wheel(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("wheel")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    proc = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", str(ROOT), "--no-deps", "--no-build-isolation",
         "-w", str(out), "-q"],
        capture_output=True, text=True, env=env, check=False, timeout=600,
    )
    assert proc.returncode == 0, proc.stderr
    (whl,) = out.glob("ambdesign-*.whl")
    return whl


def test_wheel_carries_the_bundled_spec_and_its_data(wheel: Path) -> None:
    names = set(zipfile.ZipFile(wheel).namelist())
    spec = yaml.safe_load(zipfile.ZipFile(wheel).read("ambdesign/data/fan.yaml"))
    # the data files the bundled spec names, beside it
    for data in (spec["measured"]["frf"], spec["measured"]["actuator_force"]):
        assert f"ambdesign/data/{data}" in names
    assert "ambdesign/py.typed" in names
    # every module of the source tree (the API package included)
    src = ROOT / "src"
    modules = {p.relative_to(src).as_posix() for p in (src / "ambdesign").rglob("*.py")}
    assert modules <= names, sorted(modules - names)
    meta = zipfile.ZipFile(wheel).read(
        next(n for n in names if n.endswith(".dist-info/entry_points.txt"))
    ).decode()
    assert "ambdesign = ambdesign.cli.app:main" in meta
    version = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]["version"]
    assert wheel.name.startswith(f"ambdesign-{version}-")
    assert version == ambdesign.__version__


def _ci_steps() -> list[str]:
    text = README.read_text(encoding="utf-8")
    m = re.search(r"## In CI\n.*?```yaml\n(.*?)```", text, flags=re.S)
    assert m, "README has no CI job under '## In CI'"
    job = yaml.safe_load(m.group(1))
    (steps,) = [j["steps"] for j in job["jobs"].values()]
    return [s["run"] for s in steps if "run" in s]


def test_readme_ci_job_installs_from_the_repository() -> None:
    install, *_ = _ci_steps()
    # not `pip install ambdesign`: the package is not on an index; the URL says it is a placeholder
    assert re.fullmatch(r'python -m pip install "ambdesign @ git\+\S+@v\d+\.\d+\.\d+"', install), install
    assert f"@v{ambdesign.__version__}" in install


def _see_this_interpreters_packages(python: Path) -> None:
    """Let a new virtual environment import the dependencies the running interpreter has.

    ``system_site_packages=True`` would give it the *base* interpreter's
    site-packages, not those of the virtual environment the suite runs in
    (where ``pip install -e ".[test]"`` put typer, numpy, ...), so on a fresh
    machine the nested environment had none of them. A ``.pth`` file in the new
    environment's own site-packages appends the running interpreter's
    site-packages folders instead, after its own, so the wheel installed there
    wins over any copy of ambdesign the outer environment has; plain path lines
    are not scanned for ``.pth`` files, so an editable install of the checkout
    is not picked up either.
    """
    own = subprocess.run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                         capture_output=True, text=True, check=True).stdout.strip()
    outer = dict.fromkeys(sysconfig.get_paths()[k] for k in ("purelib", "platlib"))
    Path(own, "_ambdesign_test_outer_site.pth").write_text(
        "".join(f"{p}\n" for p in outer if Path(p).is_dir()), encoding="utf-8"
    )


def test_readme_ci_job_runs_as_shown(wheel: Path, tmp_path: Path, fan_path: Path) -> None:
    """The README's steps, in a fresh environment, the install source swapped for the wheel."""
    env_dir = tmp_path / "venv"
    venv.create(env_dir, with_pip=True)
    bin_dir = env_dir / ("Scripts" if os.name == "nt" else "bin")
    _see_this_interpreters_packages(bin_dir / "python")
    work = tmp_path / "repo"
    (work / "specs").mkdir(parents=True)
    for f in fan_path.parent.glob("*.csv"):
        shutil.copy(f, work / "specs" / f.name)
    shutil.copy(fan_path, work / "specs" / "fan.yaml")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PATH"] = f"{bin_dir}{os.pathsep}{env['PATH']}"
    env["VIRTUAL_ENV"] = str(env_dir)
    install, *rest = _ci_steps()
    line = re.sub(r'"ambdesign @ [^"]+"', f'"{wheel}"', install) + " --no-deps -q"
    codes = []
    for step in [line, *rest]:
        proc = subprocess.run(step, shell=True, cwd=work, env=env, capture_output=True, text=True,
                              check=False, timeout=600)
        codes.append(proc.returncode)
        assert "Traceback" not in proc.stderr, proc.stderr
    assert codes[0] == 0
    found = subprocess.run([str(bin_dir / "python"), "-c", "import ambdesign; print(ambdesign.__file__)"],
                           env=env, capture_output=True, text=True, check=True).stdout
    assert str(env_dir) in found  # the wheel's copy, not the checkout's
    doc = json.loads((work / "gates.json").read_text(encoding="utf-8"))
    assert codes[1] == (0 if doc["passed"] else 1)  # the check step's exit code is the verdict
    assert (work / "gates.xml").read_text(encoding="utf-8").startswith("<?xml")


def test_pre_commit_hook_pins_the_release_tag() -> None:
    """`.pre-commit-hooks.yaml` tells users `rev: v<version>`: the tag docs/releasing.md makes."""
    hooks = (ROOT / ".pre-commit-hooks.yaml").read_text(encoding="utf-8")
    (rev,) = re.findall(r"rev: (\S+)", hooks)
    assert rev == f"v{ambdesign.__version__}"
    releasing = (ROOT / "docs" / "releasing.md").read_text(encoding="utf-8")
    assert f"git tag -a {rev}" in releasing
    assert (yaml.safe_load(hooks)[0]["entry"]) == "ambdesign check"
