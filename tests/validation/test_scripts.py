"""The scripts in scripts/ are thin commands over the public API.

Each has ``get_argument_parser()`` apart from ``main(argv=None)`` and a ``--check`` mode; none
puts anything on ``sys.path``, imports from tests/ or imports a private psm_model module; no
file in scripts/, psm_model/ or docs/ refers to the project's own issue numbers.
"""

from __future__ import annotations

import ast
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import REPO_ROOT

SCRIPTS = sorted((REPO_ROOT / "scripts").glob("*.py"))
pytestmark = pytest.mark.skipif(not SCRIPTS, reason="scripts/ not present (not a source checkout)")


def _imports(tree: ast.AST) -> set[str]:
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom):
            names.add(node.module or "")
    return names


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda path: path.name)
def test_a_script_is_a_thin_command(script):
    source = script.read_text()
    tree = ast.parse(source)
    functions = {node.name: node for node in tree.body if isinstance(node, ast.FunctionDef)}
    assert "get_argument_parser" in functions, f"{script.name}: no get_argument_parser()"
    arguments = functions["main"].args
    assert [a.arg for a in arguments.args] == ["argv"] and len(arguments.defaults) == 1, \
        f"{script.name}: main(argv=None)"
    assert '"--check"' in source, f"{script.name}: no --check mode"
    assert "sys.path" not in source, f"{script.name} changes sys.path"
    private = [name for name in _imports(tree) if name.startswith("psm_model") and
               any(part.startswith("_") for part in name.split("."))]
    assert not private, f"{script.name} imports private modules: {private}"
    local = [name for name in _imports(tree) if name.split(".")[0] in {"tests", "helpers", "conftest", "dh_reference",
                                                                        "reduced_reference", "poe"}]
    assert not local, f"{script.name} imports test helpers: {local}"


def test_no_issue_numbers_in_code_or_docs():
    # the word issue(s) or issue- followed by a number, or a hash and a number (not a quoted colour, and not
    # another project's owner/name#number)
    pattern = re.compile(r"\bissues? ?#?\d+\b|\bissue-\d+\b|(?<![\w/&\"'])#\d{1,4}\b", re.IGNORECASE)
    found = []
    for folder, suffixes in (("scripts", ".py"), ("psm_model", ".py"), ("docs", ".md"), ("tests", ".py")):
        for path in sorted((REPO_ROOT / folder).rglob(f"*{suffixes}")):
            if path == Path(__file__):
                continue
            for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
                for match in pattern.finditer(line):
                    # other projects' issues are named with their repository: owner/name#1234
                    if "pinocchio" in line[max(0, match.start() - 40):match.start()].lower():
                        continue
                    found.append(f"{path.relative_to(REPO_ROOT)}:{number}: {line.strip()[:100]}")
    for name in ("README.md",):
        for number, line in enumerate((REPO_ROOT / name).read_text().splitlines(), 1):
            if pattern.search(line):
                found.append(f"{name}:{number}: {line.strip()[:100]}")
    assert not found, "issue numbers in code or docs:\n" + "\n".join(found)


@pytest.mark.skipif(shutil.which("chromium") is None, reason="no chromium on PATH")
def test_render_readme_picture_check_renders_and_writes_nothing(tmp_path):
    output = tmp_path / "picture.png"
    done = subprocess.run([sys.executable, str(REPO_ROOT / "scripts" / "render_readme_picture.py"), "--check",
                           "--meshes", "none", "--size", "320x200", "-o", str(output)],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert "rendered a 320 x 200 PNG" in done.stdout and not output.exists()


def test_identification_figures_check_accepts_the_page(tmp_path):
    from conftest import SHARED_REFERENCE

    logs = SHARED_REFERENCE / "dvrk_logs"
    if not (logs / "wpi_psm_excitation1_2018.csv").is_file():
        pytest.skip(f"the dVRK logs are not in {logs}")
    figure = tmp_path / "figure.png"
    done = subprocess.run([sys.executable, str(REPO_ROOT / "scripts" / "identification_figures.py"), "--check",
                           "--logs", str(logs), "--figure", str(figure)], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert "holds the 4 tables" in done.stdout and not figure.exists()
