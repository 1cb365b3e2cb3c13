"""Layering and start-up hygiene (STYLE.md: one-way layers; heavy imports off the start-up path)."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "src" / "ambdesign"

#: consumers may use presentation and file-format libraries; everything else is model or calculator.
CONSUMERS = ("cli/", "plots/", "spec/", "io.py", "report/")
FORBIDDEN = {"typer", "rich", "yaml", "pydantic", "matplotlib", "click"}


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(a.name.split(".")[0] for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module.split(".")[0])
    return names


CALCULATORS = sorted(
    p for p in PKG.rglob("*.py") if not any(str(p.relative_to(PKG)).startswith(c) for c in CONSUMERS)
)


@pytest.mark.parametrize("path", CALCULATORS, ids=lambda p: str(p.relative_to(PKG)))
def test_calculators_do_not_import_presentation(path: Path) -> None:
    bad = _imports(path) & FORBIDDEN
    assert not bad, f"{path.relative_to(PKG)} imports {sorted(bad)}"


def _modules_after(code: str) -> set[str]:
    probe = f"import sys\n{code}\nprint(' '.join(sorted({{m.split('.')[0] for m in sys.modules}})))\n"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    return set(out.stdout.split())


def test_help_path_is_light() -> None:
    mods = _modules_after("from ambdesign.cli import app")
    assert not mods & {"numpy", "scipy", "matplotlib", "control", "magpylib", "pint", "pydantic"}


def test_check_path_avoids_heavy_libraries() -> None:
    mods = _modules_after(
        "from ambdesign.cli.app import main\n"
        "import contextlib, io\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    try:\n        main(['check'])\n    except SystemExit:\n        pass"
    )
    assert not mods & {"matplotlib", "control", "magpylib"}
