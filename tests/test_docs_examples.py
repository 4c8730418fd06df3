"""The Python examples in the README and docs/api.md run as written."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = ["README.md", "docs/api.md", "docs/index.md"]


def _python_blocks(page: str) -> list[str]:
    text = (ROOT / page).read_text()
    blocks = re.findall(r"^( *)```python\n(.*?)^\1```", text, flags=re.S | re.M)
    return [re.sub(rf"^{indent}", "", body, flags=re.M) for indent, body in blocks]


@pytest.mark.parametrize("page", PAGES)
def test_python_examples_run(page, capsys):
    blocks = _python_blocks(page)
    assert blocks, f"{page} has no python example"
    for number, source in enumerate(blocks, start=1):
        namespace: dict = {"__name__": f"example_{number}"}
        exec(compile(source, f"{page} (python block {number})", "exec"), namespace)
