"""docs/mujoco.md: its Python examples run as written (they need mujoco, so they live here and
not in tests/test_docs_examples.py), and its figures name the settings the writer uses."""

from __future__ import annotations

import re
from pathlib import Path

from psm_model.mjcf import EQUALITY_SOLIMP, mjcf_text

PAGE = Path(__file__).resolve().parents[2] / "docs" / "mujoco.md"


def test_the_python_examples_run(mujoco, capsys):
    blocks = re.findall(r"^```python\n(.*?)^```", PAGE.read_text(), flags=re.DOTALL | re.MULTILINE)
    assert blocks
    for number, source in enumerate(blocks, start=1):
        exec(compile(source, f"docs/mujoco.md (python block {number})", "exec"), {"__name__": f"example_{number}"})  # noqa: S102
    assert "pitch_front_bar" in capsys.readouterr().out


def test_the_page_shows_the_written_constraint_settings():
    text = PAGE.read_text()
    solimp = " ".join(repr(v) for v in EQUALITY_SOLIMP)
    assert f'solimp="{solimp}"' in text and f'solimp="{solimp}"' in mjcf_text(params="rbe501")
    assert 'solref="0.002 1.0"' in text and 'solref="0.002 1.0"' in mjcf_text(params="rbe501")
