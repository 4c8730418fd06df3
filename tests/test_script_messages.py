"""The scripts without their data: one line naming what is missing and how to give it, exit 2.

Each script is run on a folder that holds none of its data: ``identification_figures.py`` with
``--logs`` an empty folder, and both from a copy in an empty folder (a checkout without
``../shared`` beside it), where their default paths do not exist. ``validation_report.py``'s
``--help`` names the folder it reads the references from.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from helpers import messages

ROOT = Path(__file__).resolve().parents[1]


def _run(script: Path, *args: str, cwd: Path, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(script), *args], cwd=cwd, capture_output=True, text=True, timeout=120,
                          env=env, stdin=subprocess.DEVNULL)


def _lone_checkout(tmp_path: Path, name: str) -> Path:
    """``name`` copied to ``<tmp>/checkout/scripts/``: nothing at ``<tmp>/shared``."""
    scripts = tmp_path / "checkout" / "scripts"
    scripts.mkdir(parents=True)
    return Path(shutil.copy(ROOT / "scripts" / name, scripts))


def _one_line(run: subprocess.CompletedProcess, prefix: str) -> str:
    text = messages(run.stderr)
    assert run.returncode == 2, (run.returncode, run.stdout, run.stderr)
    assert run.stdout == "", run.stdout
    assert len(text.splitlines()) == 1 and text.startswith(prefix) and "Traceback" not in text, text
    return text


@pytest.mark.parametrize("where", ["--logs", "default"])
def test_identification_figures_without_the_logs_names_logs(where, tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    figure = tmp_path / "figure.png"
    if where == "--logs":
        run = _run(ROOT / "scripts" / "identification_figures.py", "--logs", str(empty), "--figure", str(figure),
                   cwd=tmp_path)
        folder = empty
    else:
        run = _run(_lone_checkout(tmp_path, "identification_figures.py"), "--figure", str(figure), cwd=tmp_path)
        folder = tmp_path / "shared" / "reference" / "dvrk_logs"
    text = _one_line(run, "identification_figures.py: ")
    assert "--logs DIR" in text and str(folder) in text and "wpi_psm_excitation1_2018.csv" in text, text
    assert not figure.exists()


def test_render_readme_picture_without_meshes_names_the_ways_to_give_them(tmp_path):
    env = {key: value for key, value in os.environ.items() if key != "DVRK_MODEL_MESHES"}
    output = tmp_path / "picture.png"
    run = _run(_lone_checkout(tmp_path, "render_readme_picture.py"), "-o", str(output), cwd=tmp_path, env=env)
    text = _one_line(run, "render_readme_picture.py: ")
    assert "--meshes DIR" in text and "DVRK_MODEL_MESHES=DIR" in text and "--meshes none" in text, text
    assert str(tmp_path / "shared" / "reference" / "dvrk_model_meshes") in text, text
    assert not output.exists()


def test_render_readme_picture_on_an_empty_meshes_variable_names_it(tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    output = tmp_path / "picture.png"
    run = _run(ROOT / "scripts" / "render_readme_picture.py", "-o", str(output), cwd=tmp_path,
               env={**os.environ, "DVRK_MODEL_MESHES": str(empty)})
    text = _one_line(run, "render_readme_picture.py: ")
    assert "$DVRK_MODEL_MESHES" in text and str(empty) in text, text
    assert not output.exists()


def test_validation_report_help_names_where_it_looks_for_the_references():
    run = _run(ROOT / "scripts" / "validation_report.py", "--help", cwd=ROOT)
    assert run.returncode == 0, run.stderr
    help_text = " ".join(run.stdout.split())
    assert f"default: {ROOT.parent / 'shared' / 'reference'}," in help_text, help_text
