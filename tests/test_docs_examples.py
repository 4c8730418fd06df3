"""Every Python example of the README and the docs runs as written.

Each page's fenced ``python`` blocks run in order, in one namespace per block, in a folder that
holds the Quick start's ``crown_joints.csv`` (and ``j.csv``, the docs' name for a joints file). A
block that cannot run here (it waits for a browser, or is a template) is preceded by the line
``<!-- not run: REASON -->``, and a test keeps those few named and explained.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from helpers import python_blocks

ROOT = Path(__file__).resolve().parents[1]
PAGES = ["README.md"] + sorted(str(p.relative_to(ROOT)) for p in (ROOT / "docs").glob("*.md"))
def _blocks(page: str) -> list[tuple[str | None, str]]:
    """(reason it is not run or None, source) of each python block of ``page``."""
    return python_blocks(ROOT / page)


PAGES_WITH_PYTHON = [page for page in PAGES if _blocks(page)]


@pytest.mark.parametrize("page", PAGES_WITH_PYTHON)
def test_python_examples_run(page, capsys, tmp_path, monkeypatch):
    from psm_model.cli.ik import main as psm_ik

    monkeypatch.chdir(tmp_path)
    assert psm_ik(["crown", "-o", "crown_joints.csv"]) == 0
    shutil.copy("crown_joints.csv", "j.csv")
    for number, (skipped, source) in enumerate(_blocks(page), start=1):
        if skipped is not None:
            continue
        namespace: dict = {"__name__": f"example_{number}"}
        exec(compile(source, f"{page} (python block {number})", "exec"), namespace)


def test_the_blocks_not_run_are_few_and_say_why():
    skipped = [(page, reason) for page in PAGES for reason, _ in _blocks(page) if reason is not None]
    assert all(len(reason) > 20 for _, reason in skipped), skipped
    assert len(skipped) <= 3, skipped
    assert len(PAGES_WITH_PYTHON) >= 8, PAGES_WITH_PYTHON
