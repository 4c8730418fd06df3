"""docs/mujoco.md: its Python examples run as written (they need mujoco, so they live here and
not in tests/test_docs_examples.py), and its figures name the settings the writer uses."""

from __future__ import annotations

from pathlib import Path

from helpers import python_blocks
from psm_model.mjcf import EQUALITY_SOLIMP, mjcf_text

PAGE = Path(__file__).resolve().parents[2] / "docs" / "mujoco.md"


def test_the_python_examples_run(mujoco, capsys):
    blocks = python_blocks(PAGE)
    assert sum(reason is None for reason, _ in blocks) >= 1
    for number, (reason, source) in enumerate(blocks, start=1):
        if reason is not None:  # the viewer window, mink (a compiled wheel outside the extras)
            continue
        exec(compile(source, f"docs/mujoco.md (python block {number})", "exec"), {"__name__": f"example_{number}"})  # noqa: S102
    assert "pitch_front_bar" in capsys.readouterr().out


def test_the_page_shows_the_written_constraint_settings():
    text = PAGE.read_text()
    solimp = " ".join(repr(v) for v in EQUALITY_SOLIMP)
    assert f'solimp="{solimp}"' in text and f'solimp="{solimp}"' in mjcf_text(params="rbe501")
    assert 'solref="0.002 1.0"' in text and 'solref="0.002 1.0"' in mjcf_text(params="rbe501")
