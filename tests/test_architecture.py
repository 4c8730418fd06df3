"""The house stays as drawn: every import of the package runs down the layers of docs/architecture.md.

Each module belongs to one layer (by its dotted name's longest prefix in LAYERS); a module may
import its own layer and the layers below, never one above, and the import graph of the modules
has no cycle. ``psm_model/__init__.py`` (a lazy facade over the whole API) imports nothing at run
time and stands apart. The imports are read from the source (``ast``), top-level and inside
functions alike, so a lazy import cannot hide an arrow back up.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from conftest import REPO_ROOT

PACKAGE = REPO_ROOT / "psm_model"

#: Layers, lowest first; a module is in the layer of its longest listed prefix.
LAYERS: tuple[tuple[str, ...], ...] = (
    ("psm_model.errors", "psm_model.constants", "psm_model._arrays", "psm_model._files", "psm_model._fast_csv", "psm_model.lie",
     "psm_model.mimic", "psm_model.derivatives", "psm_model.trajectory"),
    # the actuation model sits beside the descriptions: a parameter set's actuation section is one
    ("psm_model.description", "psm_model.io", "psm_model.recordings", "psm_model.actuation"),
    ("psm_model.mjcf", "psm_model.mjcf_scene"),
    ("psm_model.backends",),
    ("psm_model.ik", "psm_model.inverse_dynamics", "psm_model.simulation"),
    ("psm_model.identification", "psm_model.wrench"),
    ("psm_model.validation",),
    ("psm_model.viewer",),
    ("psm_model.cli",),
)


#: The arrows back up that are allowed, each with its reason (keep this short).
EXCEPTIONS: set[tuple[str, str]] = set()


def _modules() -> dict[str, Path]:
    modules = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(REPO_ROOT).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        modules[name] = path
    return modules


MODULES = _modules()


def _layer(module: str) -> int:
    best, depth = -1, -1
    for index, prefixes in enumerate(LAYERS):
        for prefix in prefixes:
            if (module == prefix or module.startswith(prefix + ".")) and len(prefix) > depth:
                best, depth = index, len(prefix)
    return best


def _imports(module: str) -> set[str]:
    """The package modules that ``module`` imports (``from a import b`` counts ``a.b`` if a module)."""
    tree = ast.parse(MODULES[module].read_text())
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            # ``from a import b``: the module a.b when there is one, else (a name defined in a) a itself
            names = [f"{node.module}.{alias.name}" if f"{node.module}.{alias.name}" in MODULES else node.module
                     for alias in node.names]
        else:
            continue
        for name in names:
            while name and name not in MODULES:
                name = name.rpartition(".")[0]
            if name and name != module:
                found.add(name)
    return found


GRAPH = {module: _imports(module) for module in MODULES if module != "psm_model"}


def test_every_module_has_a_layer():
    missing = [module for module in GRAPH if _layer(module) < 0]
    assert not missing, f"modules in no layer of LAYERS (add them, and to docs/architecture.md): {missing}"


def test_the_package_facade_imports_nothing_at_run_time():
    tree = ast.parse(MODULES["psm_model"].read_text())
    top = [node for node in tree.body if isinstance(node, (ast.Import, ast.ImportFrom))]
    assert all(not (isinstance(n, ast.ImportFrom) and (n.module or "").startswith("psm_model")) for n in top)


@pytest.mark.parametrize("module", sorted(GRAPH))
def test_imports_run_down_the_layers(module):
    upward = sorted(target for target in GRAPH[module]
                    if target != "psm_model" and _layer(target) > _layer(module) and (module, target) not in EXCEPTIONS)
    assert not upward, (f"{module} (layer {_layer(module)}) imports from above: "
                        + ", ".join(f"{t} (layer {_layer(t)})" for t in upward))
    assert "psm_model" not in GRAPH[module], f"{module} imports the package facade; import the defining module"


def test_the_import_graph_has_no_cycle():
    graph = {module: {t for t in targets if (module, t) not in EXCEPTIONS} for module, targets in GRAPH.items()}
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(module: str) -> list[str] | None:
        state[module] = 1
        stack.append(module)
        for target in sorted(graph.get(module, ())):
            if state.get(target) == 1:
                return stack[stack.index(target):] + [target]
            if target not in state:
                cycle = visit(target)
                if cycle:
                    return cycle
        stack.pop()
        state[module] = 2
        return None

    for module in sorted(graph):
        if module not in state:
            cycle = visit(module)
            assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_the_checker_sees_an_arrow_back_up(tmp_path):
    # the check itself: a lazy import of the CLI from the ground floor is reported
    source = "def f():\n    from psm_model.cli import _common\n"
    tree = ast.parse(source)
    node = next(n for n in ast.walk(tree) if isinstance(n, ast.ImportFrom))
    assert _layer(node.module) > _layer("psm_model.errors")


#: The longest a library function may run [lines, its docstring included], and the ones allowed
#: beyond it, each with its reason (none today).
MAX_FUNCTION_LINES = 60
LONG_FUNCTIONS: dict[str, str] = {}


def long_functions(package: Path) -> dict[str, int]:
    """``path:line name`` -> length [lines] of every function or method in ``package`` over the limit."""
    found = {}
    for path in sorted(package.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                length = node.end_lineno - node.lineno + 1
                if length > MAX_FUNCTION_LINES:
                    found[f"{path.relative_to(package.parent)}:{node.lineno} {node.name}"] = length
    return found


def test_no_library_function_runs_over_the_limit():
    over = {where: n for where, n in long_functions(PACKAGE).items() if where.split()[-1] not in LONG_FUNCTIONS}
    assert not over, f"library functions over {MAX_FUNCTION_LINES} lines (split them into named steps): {over}"


def test_the_length_check_sees_a_long_function(tmp_path):
    package = tmp_path / "pkg"
    package.mkdir()
    body = "\n".join(f"    x{k} = {k}" for k in range(MAX_FUNCTION_LINES))
    (package / "m.py").write_text(f"def short():\n    return 1\n\n\ndef long():\n{body}\n    return x0\n")
    assert long_functions(package) == {"pkg/m.py:5 long": MAX_FUNCTION_LINES + 2}
