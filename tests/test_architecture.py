"""Layering and start-up hygiene (STYLE.md: one-way layers; heavy imports off the start-up path).

The package layout is stated here once (and in ``ambdesign/__init__.py``'s
docstring): the ground floor, then the physics topics in the order of the
paper's sections, then the consumers. A module may import the ground floor,
its own package and the packages before its own, never one after it.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "src" / "ambdesign"

#: consumers may use presentation and file-format libraries; everything else is model or calculator.
CONSUMERS = ("cli/", "plots/", "spec/", "io.py", "report/", "study/", "design/")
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
    assert not mods & {"numpy", "scipy", "matplotlib", "control", "magpylib", "pint", "pydantic", "dask",
                       "distributed", "pyarrow"}


def test_check_path_avoids_heavy_libraries() -> None:
    mods = _modules_after(
        "from ambdesign.cli.app import main\n"
        "import contextlib, io\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    try:\n        main(['check'])\n    except SystemExit:\n        pass"
    )
    # not "dask" itself: pint imports dask.base when dask is installed and a unit string is parsed
    # with a cold unit cache (pint.compat); the study's cluster and Parquet code stay off this path
    assert not mods & {"matplotlib", "control", "magpylib", "distributed", "pyarrow"}


# --------------------------------------------------------------------------- the layout

#: packages in import order: each may import only itself and those before it.
LAYERS: tuple[str, ...] = (
    "",  # the ground floor: modules directly under ambdesign/
    "measured",
    "magnets",
    "rotor",
    "axial",
    "control",
    "timedomain",
    "gates",
    "spec",
    "study",
    "design",
    "plots",
    "report",
    "api",
    "cli",
)
GROUND_FLOOR = {"analyses", "constants", "display", "errors", "io", "limits", "lti", "model", "units"}
#: the package itself (version, public API facade) and ``python -m ambdesign`` stand outside the layers.
ENTRY_POINTS = {"ambdesign", "ambdesign.__main__"}
#: names of the package root that are plain constants: reading one is no dependency on the root's
#: lazily re-exported API (``ambdesign.api``, imported on first attribute access, PEP 562).
ROOT_CONSTANTS = {"__version__"}


def _module_name(path: Path) -> str:
    rel = path.relative_to(PKG.parent).with_suffix("")
    parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
    return ".".join(parts)


MODULES = {_module_name(p): p for p in sorted(PKG.rglob("*.py"))}


def _layer(module: str) -> int:
    parts = module.split(".")
    if len(parts) == 2 and parts[1] in GROUND_FLOOR:
        return 0
    return LAYERS.index(parts[1])


def _ambdesign_imports(path: Path, *, runtime_only: bool) -> set[str]:
    """ambdesign modules imported by ``path``, at module level or inside functions.

    ``from ambdesign.x import y`` counts as ``ambdesign.x.y`` when that is a module.
    ``runtime_only`` leaves out the ``if TYPE_CHECKING:`` imports (annotations only).
    """
    tree = ast.parse(path.read_text(encoding="utf-8"))
    if runtime_only:
        for node in ast.walk(tree):
            if isinstance(node, ast.If) and ast.unparse(node.test).endswith("TYPE_CHECKING"):
                node.body = []
    nodes = list(ast.walk(tree))
    found: set[str] = set()
    for node in nodes:
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.split(".")[0] == "ambdesign")
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            if node.module.split(".")[0] != "ambdesign":
                continue
            if node.module == "ambdesign" and {a.name for a in node.names} <= ROOT_CONSTANTS:
                continue  # a constant of the package root, which imports nothing when first imported
            for alias in node.names:
                sub = f"{node.module}.{alias.name}"
                found.add(sub if sub in MODULES else node.module)
    return found


def test_every_package_has_a_place_in_the_layers() -> None:
    packages = {m.split(".")[1] for m in MODULES if m.count(".") >= 1 and MODULES[m].name == "__init__.py"}
    assert packages <= set(LAYERS), f"packages without a layer: {sorted(packages - set(LAYERS))}"
    loose = {m.split(".")[1] for m in MODULES if m.count(".") == 1 and MODULES[m].name != "__init__.py"}
    assert loose - {"__main__"} == GROUND_FLOOR, "the ground floor is the modules directly under ambdesign/"


def test_at_most_a_dozen_modules_on_the_ground_floor() -> None:
    top = list(PKG.glob("*.py"))
    assert len(top) <= 12, sorted(p.name for p in top)


@pytest.mark.parametrize("module", sorted(m for m in MODULES if m not in ENTRY_POINTS))
def test_imports_go_down_the_layers(module: str) -> None:
    own = _layer(module)
    up = sorted(
        m
        for m in _ambdesign_imports(MODULES[module], runtime_only=False)
        if m not in ENTRY_POINTS and _layer(m) > own
    )
    assert not up, f"{module} (layer {LAYERS[own] or 'ground floor'}) imports {up} from a later layer"


def test_no_import_cycles_among_modules() -> None:
    """No module imports, directly or through others, one that imports it back (lazy imports count)."""
    graph = {
        m: {i for i in _ambdesign_imports(path, runtime_only=True) if i in MODULES}
        for m, path in MODULES.items()
    }
    # depth-first search with colours (1: on the stack, 2: done); report the first cycle found
    colour: dict[str, int] = {}
    stack: list[str] = []

    def visit(m: str) -> list[str] | None:
        colour[m] = 1
        stack.append(m)
        for n in sorted(graph[m]):
            if colour.get(n) == 1:
                return [*stack[stack.index(n) :], n]
            if n not in colour and (cycle := visit(n)) is not None:
                return cycle
        stack.pop()
        colour[m] = 2
        return None

    for m in sorted(graph):
        if m not in colour and (cycle := visit(m)) is not None:
            pytest.fail("import cycle: " + " -> ".join(cycle))


def test_cycle_detector_sees_a_cycle(tmp_path: Path) -> None:
    """The checker above would report a two-module cycle (a test that can fail)."""
    (tmp_path / "a.py").write_text("from ambdesign.b import x\n", encoding="utf-8")
    (tmp_path / "b.py").write_text("from ambdesign.a import y\n", encoding="utf-8")
    MODULES_BACKUP = dict(MODULES)
    try:
        MODULES["ambdesign.a"] = tmp_path / "a.py"
        MODULES["ambdesign.b"] = tmp_path / "b.py"
        with pytest.raises(pytest.fail.Exception, match="import cycle"):
            test_no_import_cycles_among_modules()
    finally:
        MODULES.clear()
        MODULES.update(MODULES_BACKUP)


MAX_LINES = 800


@pytest.mark.parametrize("path", sorted(PKG.rglob("*.py")), ids=lambda p: str(p.relative_to(PKG)))
def test_no_module_over_about_800_lines(path: Path) -> None:
    n = len(path.read_text(encoding="utf-8").splitlines())
    assert n <= MAX_LINES, f"{path.relative_to(PKG)} has {n} lines: split it along its seams"
