"""The Python examples in the README and the docs run as written (docs/viewer.md's live example
waits for a browser, and its export is run by tests/viewer)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = ["README.md", "docs/api.md", "docs/index.md", "docs/model.md", "docs/poe.md", "docs/ik.md",
         "docs/dynamics.md"]


def _python_blocks(page: str) -> list[str]:
    text = (ROOT / page).read_text()
    blocks = re.findall(r"^( *)```python\n(.*?)^\1```", text, flags=re.S | re.M)
    return [re.sub(rf"^{indent}", "", body, flags=re.M) for indent, body in blocks]


@pytest.mark.parametrize("page", PAGES)
def test_python_examples_run(page, capsys, tmp_path, monkeypatch):
    from psm_model.cli.ik import main as psm_ik

    monkeypatch.chdir(tmp_path)  # the examples read the Quick start's crown_joints.csv
    assert psm_ik(["crown", "-o", "crown_joints.csv"]) == 0
    blocks = _python_blocks(page)
    assert blocks, f"{page} has no python example"
    for number, source in enumerate(blocks, start=1):
        namespace: dict = {"__name__": f"example_{number}"}
        exec(compile(source, f"{page} (python block {number})", "exec"), namespace)
