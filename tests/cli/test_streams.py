"""Data and messages never share a stream, and a write that fails is an error, as a shell user meets them.

The installed console scripts run under a shell with a standard descriptor closed (``2>&-``,
``>&-``) or stdout on /dev/full, the way a careless redirection does it.
"""

from __future__ import annotations

import shlex
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from psm_model.constants import PSM_JOINTS
from psm_model.io import write_csv

BIN = Path(sys.executable).parent


def _sh(command: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(["bash", "-c", command], capture_output=True, text=True, timeout=300, cwd=cwd)


@pytest.fixture(scope="module")
def joints(tmp_path_factory) -> Path:
    t = np.linspace(0.0, 1.0, 51)
    q = np.zeros((len(t), 7))
    q[:, 0] = 0.2 * np.sin(t)
    q[:, 2] = 0.12
    path = tmp_path_factory.mktemp("streams") / "j.csv"
    write_csv(path, ["t", *PSM_JOINTS], np.column_stack([t, q]))
    return path


def test_with_stderr_closed_the_csv_on_stdout_holds_the_efforts_only(joints, tmp_path):
    done = _sh(f"{shlex.quote(str(BIN / 'psm-id'))} {shlex.quote(str(joints))} 2>&- > tau.csv", tmp_path)
    assert done.returncode == 0, done
    lines = (tmp_path / "tau.csv").read_text().splitlines()
    assert lines[0].split(",")[0] == "t" and len(lines) == 52, lines[:3] + lines[-3:]
    rows = np.array([[float(x) for x in line.split(",")] for line in lines[1:]])  # every line a row of numbers
    assert rows.shape == (51, 8)


def test_with_stdout_closed_the_command_refuses_before_any_work(joints, tmp_path):
    done = _sh(f"{shlex.quote(str(BIN / 'psm-id'))} {shlex.quote(str(joints))} >&-", tmp_path)
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "stdout is closed" in done.stderr, done.stderr


@pytest.mark.parametrize("command", ["psm-urdf --list-tools", "psm-log --help", "psm-wrench --help",
                                     "psm-identify export wpi2018", "psm-ik crown", "psm-mjcf", "psm-view --help"])
def test_every_command_refuses_a_closed_stdout_before_any_work(command, tmp_path):
    program, *rest = command.split()
    done = _sh(f"{shlex.quote(str(BIN / program))} {' '.join(rest)} >&-", tmp_path)
    assert done.returncode == 2, done
    assert done.stderr.count("\n") == 1 and f"{program}: error: <stdout>: stdout is closed" in done.stderr, done.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == [], list(tmp_path.iterdir())


@pytest.mark.parametrize("arguments", ["--help", "--list-tools"])
def test_a_full_disk_on_stdout_is_an_error(arguments, tmp_path):
    done = _sh(f"{shlex.quote(str(BIN / 'psm-urdf'))} {arguments} > /dev/full", tmp_path)
    assert done.returncode == 2, done
    assert done.stderr == "psm-urdf: error: cannot write to stdout: No space left on device\n", done.stderr


def test_a_full_disk_on_stdout_for_the_data_is_an_error(joints, tmp_path):
    done = _sh(f"{shlex.quote(str(BIN / 'psm-id'))} {shlex.quote(str(joints))} > /dev/full", tmp_path)
    assert done.returncode == 2, done
    assert "No space left on device" in done.stderr and "Traceback" not in done.stderr, done.stderr
