"""What a new user types wrong gets one short line that says what to do instead."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from psm_model.cli.id import main as psm_id
from psm_model.constants import PSM_JOINTS
from psm_model.description.params import resolve_parameter_set
from psm_model.io import write_csv

BIN = Path(sys.executable).parent


@pytest.fixture()
def joints(tmp_path) -> Path:
    t = np.linspace(0.0, 1.0, 11)
    q = np.zeros((len(t), 7))
    q[:, 2] = 0.1
    path = tmp_path / "j.csv"
    write_csv(path, ["t", *PSM_JOINTS], np.column_stack([t, q]))
    return path


def _usage_error(capsys, argv) -> str:
    with pytest.raises(SystemExit) as raised:
        psm_id([str(a) for a in argv])
    assert raised.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    return err


def test_a_mistyped_tool_gets_the_close_parts(joints, capsys):
    err = _usage_error(capsys, [joints, "--tool", "40006"])
    assert "unknown tool '40006'; did you mean " in err and "400006" in err.split("valid choices")[0], err


def test_a_runaway_value_is_not_echoed_whole(joints, capsys):
    err = _usage_error(capsys, [joints, "--model", "x" * 100_000])
    assert len(err) < 400 and "characters)" in err and "x" * 100 not in err, err[:500]


@pytest.mark.parametrize("separator, name", [(";", "semicolons"), ("\t", "tabs")])
def test_another_separator_is_named(joints, tmp_path, capsys, separator, name):
    other = tmp_path / "other.csv"
    other.write_text(joints.read_text().replace(",", separator))
    assert psm_id([str(other)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"separated by {name}" in err and "comma-separated" in err, err


def test_params_dash_reads_standard_input(joints, tmp_path):
    text = resolve_parameter_set("rbe501").read_text()
    for stdin in (text, None):  # a pipe, and a file redirected to stdin
        kwargs = {"input": text} if stdin is not None else {"stdin": open(resolve_parameter_set("rbe501"))}
        done = subprocess.run([str(BIN / "psm-id"), str(joints), "--params", "-", "-o", str(tmp_path / "tau.csv")],
                              capture_output=True, text=True, timeout=300, **kwargs)
        assert done.returncode == 0, done.stderr
    reference = subprocess.run([str(BIN / "psm-id"), str(joints), "--params", "rbe501"], capture_output=True,
                               text=True, timeout=300)
    assert (tmp_path / "tau.csv").read_text() == reference.stdout


def test_a_file_name_that_starts_with_a_dash_after_double_dash(joints, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "-j.csv").write_text(joints.read_text())
    assert psm_id(["-o", "tau.csv", "--", "-j.csv"]) == 0
    assert (tmp_path / "tau.csv").read_text().startswith("t,yaw")


@pytest.mark.parametrize("program", ["psm-view", "psm-urdf", "psm-mjcf"])
def test_a_file_after_meshes_is_not_taken_for_the_folder(joints, program):
    done = subprocess.run([str(BIN / program), "--meshes", str(joints)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 2 and done.stderr.count("\n") == 1, done.stderr
    assert "is a file, not a meshes folder; put the file before the option" in done.stderr, done.stderr


@pytest.mark.parametrize("option, value", [("--source", "a\x07b"), ("--source", "x" * 600), ("--name", "x" * 300),
                                           ("--name", "two words")])
def test_identify_fit_refuses_bad_labels_before_reading_anything(tmp_path, capsys, option, value):
    from psm_model.cli.identify import main as psm_identify

    with pytest.raises(SystemExit) as raised:  # a usage error: the log (which does not exist) is never read
        psm_identify(["fit", str(tmp_path / "missing.csv"), "-o", str(tmp_path / "set.yaml"), option, value])
    assert raised.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"argument {option}" in err and len(err) < 300, err


def test_a_xacro_given_as_a_urdf_is_one_line_without_urdfdom_errors(joints, tmp_path):
    from psm_model.description import urdf_directory

    done = subprocess.run([str(BIN / "psm-view"), str(joints), "--urdf", str(urdf_directory() / "psm.urdf.xacro"),
                           "--html", str(tmp_path / "v.html")], capture_output=True, text=True, timeout=120)
    assert done.returncode == 2 and done.stderr.count("\n") == 1, done.stderr
    assert "a xacro file, not a URDF: render it first" in done.stderr and not (tmp_path / "v.html").exists()


def test_an_iterative_ik_run_bounded_by_hours_is_refused_before_any_work(tmp_path, capsys):
    from psm_model.cli.ik import MAX_WORK
    from psm_model.cli.ik import main as psm_ik

    out = tmp_path / "q.csv"
    assert psm_ik(["circle", "--position-only", "--samples", "100000", "--max-iterations", "10000", "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"more than the {MAX_WORK:,} psm-ik accepts" in err and "h)" in err, err
    assert not out.exists()
    # the closed form does not iterate: the same bound does not apply to it
    assert psm_ik(["circle", "--samples", "2000", "--max-iterations", "10000", "-o", str(out)]) == 0
