"""psm-view --html: in-process through main(argv), bad input, and once as the console script."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from helpers import assert_close

from psm_model.cli.view import main
from psm_model.errors import DimensionError
from psm_model.io import write_csv
from psm_model.viewer.scene import ARM_PATH, TARGET_PATH

from .support import decode_html_commands, sinusoidal_joints, write_joints


def _one_error_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("psm-view: error: "), err
    assert "Traceback" not in err
    return lines[0]


@pytest.fixture
def joints_csv(tmp_path):
    t, q = sinusoidal_joints(duration=1.5, rate=20.0)
    return write_joints(tmp_path / "joints.csv", t, q)


def test_html_export(joints_csv, tmp_path, capsys, full_psm):
    targets = tmp_path / "targets.csv"
    t, q = sinusoidal_joints(duration=1.5, rate=20.0)
    tip = full_psm.forward_kinematics(q)[:, :3, 3]
    write_csv(targets, ("t", "x", "y", "z"), np.column_stack([t, tip]))
    out = tmp_path / "arm.html"
    assert main([str(joints_csv), "--html", str(out), "--targets", str(targets), "--speed", "0.5", "--fps", "10"]) == 0
    captured = capsys.readouterr()
    assert captured.out == ""
    assert str(out) in captured.err
    commands = decode_html_commands(out.read_text())
    objects = {c["path"]: c for c in commands if c["type"] == "set_object"}
    assert f"{ARM_PATH}/back_bar_link_0" in objects
    position = objects[TARGET_PATH]["object"]["geometries"][0]["data"]["attributes"]["position"]
    assert_close(np.frombuffer(position["array"].data, dtype=np.float32).reshape(-1, 3), tip, 1e-7,
                 what="target path")
    (animation,) = [c for c in commands if c["type"] == "set_animation"]
    clip = animation["animations"][0]["clip"]
    last = clip["tracks"][0]["keys"][-1]["time"] / clip["fps"]
    assert_close(last, 1.5 / 0.5, 1e-12, what="playback duration at speed 0.5")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["arm.html", "joints.csv", "targets.csv"]


def test_simplified_model_and_no_jaw_column(tmp_path, capsys):
    t, q = sinusoidal_joints(duration=1.0, rate=10.0)
    joints = write_joints(tmp_path / "nojaw.csv", t, q, jaw=False)
    out = tmp_path / "simple.html"
    assert main([str(joints), "--html", str(out), "--model", "simplified", "--tool", "420006"]) == 0
    paths = {c["path"] for c in decode_html_commands(out.read_text()) if c["type"] == "set_object"}
    assert f"{ARM_PATH}/pitch_link_0" in paths and f"{ARM_PATH}/back_bar_link_0" not in paths


def test_outside_limits_is_shown_with_a_warning(tmp_path, capsys):
    t, q = sinusoidal_joints(duration=1.0, rate=10.0)
    q[4, 1] = 1.2  # pitch beyond 0.925 rad
    joints = write_joints(tmp_path / "wide.csv", t, q)
    assert main([str(joints), "--html", str(tmp_path / "wide.html")]) == 0
    (warning,) = [line for line in capsys.readouterr().err.splitlines() if "warning" in line]
    # the header is line 1, so sample 4 is line 6
    assert warning.startswith(f"psm-view: warning: {joints}:6: 1 of 11 samples are outside the joint limits")
    assert f"t = {t[4]:g} s (pitch = 1.2, limits -0.925025 .. 0.925025); shown as given" in warning


@pytest.mark.filterwarnings("error::RuntimeWarning")  # numpy warnings would raise
def test_absurd_insertion_is_refused_without_numpy_warnings(tmp_path, capsys):
    t, q = sinusoidal_joints(duration=1.0, rate=10.0)
    q[3, 2] = 1e300
    joints = write_joints(tmp_path / "far.csv", t, q)
    out = tmp_path / "far.html"
    assert main([str(joints), "--html", str(out)]) == 2
    line = _one_error_line(capsys.readouterr().err)
    # refused by the bound every joint log meets (psm_model.recordings.bounds), before the view's own check
    assert f"{joints}:5: the position of insertion is 1e+300, beyond 400 rad or m" in line, line
    assert not out.exists()


def test_frame_count_is_capped_before_any_work(joints_csv, tmp_path, capsys):
    from psm_model.viewer.timeline import MAX_FRAMES, animation_times, frame_count

    out = tmp_path / "many.html"
    # 7.5 s at --speed 0.01 (750 s of playback) and 200 fps: 150001 frames
    long_csv = write_joints(tmp_path / "long.csv", *sinusoidal_joints(duration=7.5, rate=2.0))
    assert main([str(long_csv), "--html", str(out), "--fps", "200", "--speed", "0.01"]) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert f"more than {MAX_FRAMES}: use a lower --fps" in line and "1.5e+05 animation frames" in line, line
    assert not out.exists()
    # a higher speed brings it under the cap; frame_count bounds the frames animation_times makes
    t = np.linspace(0.0, 1.5, 31)
    for fps, speed in ((30.0, 1.0), (1e5, 2.0), (7.0, 0.3)):
        count = len(animation_times(t, fps, speed)[0])
        assert count <= frame_count(t, fps, speed) <= count + 1, (fps, speed)
    with pytest.raises(DimensionError, match="more than 100000"):
        animation_times(t, 1e5)


@pytest.mark.parametrize("content, expected", [
    ("t,yaw,pitch,insertion,roll,wrist_pitch,wrist_yaw\n0,0,0,0.1,0,0,0\n1,0,x,0.1,0,0,0\n",
     "bad.csv:3:5: column 'pitch': not a number: 'x'"),
    ("t,yaw,pitch,insertion,roll,wrist_pitch,wrist_yaw\n0,0,0,0.1,0,0,0\n0,0,0,0.1,0,0,0\n",
     "bad.csv:3: t must increase strictly"),
    ("t,yaw,pitch,insertion,roll,wrist_pitch\n0,0,0,0.1,0,0\n", "bad.csv:1: missing column 'wrist_yaw'"),
    ("", "bad.csv: empty file"),
])
def test_bad_joints_file(tmp_path, capsys, content, expected):
    bad = tmp_path / "bad.csv"
    bad.write_text(content)
    out = tmp_path / "out.html"
    assert main([str(bad), "--html", str(out)]) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert expected in line, line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.csv"]


def test_bad_targets_and_options(joints_csv, tmp_path, capsys):
    out = tmp_path / "out.html"
    targets = tmp_path / "targets.csv"
    targets.write_text("t,x,y,z\n0,0,0,0\n1,0,0\n")
    assert main([str(joints_csv), "--html", str(out), "--targets", str(targets)]) == 2
    assert "targets.csv:3: short row" in _one_error_line(capsys.readouterr().err)
    assert main([str(tmp_path / "absent.csv"), "--html", str(out)]) == 2
    assert "absent.csv: no such file" in _one_error_line(capsys.readouterr().err)
    assert main([str(joints_csv), "--html", str(joints_csv / "under_a_file.html")]) == 2  # parent is a file
    _one_error_line(capsys.readouterr().err)
    for option in (["--speed", "0"], ["--speed", "fast"], ["--fps", "-3"], ["--model", "huge"]):
        with pytest.raises(SystemExit) as exit_info:
            main([str(joints_csv), "--html", str(out), *option])
        assert exit_info.value.code == 2
        _one_error_line(capsys.readouterr().err)
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["joints.csv", "targets.csv"]


def test_console_script(joints_csv, tmp_path):
    script = Path(sys.executable).with_name("psm-view")
    assert script.is_file(), f"console script missing: {script}"
    out = tmp_path / "arm.html"
    result = subprocess.run([str(script), str(joints_csv), "--html", str(out)], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stderr
    assert result.stdout == ""
    assert out.is_file() and out.stat().st_size > 100_000
    bad = subprocess.run([str(script), str(tmp_path / "absent.csv")], capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2
    _one_error_line(bad.stderr)


@pytest.mark.parametrize("case", ["input", "targets", "directory", "no folder", "stdout"])
def test_bad_html_path_is_refused_before_any_work(case, joints_csv, tmp_path, capsys):
    targets = tmp_path / "targets.csv"
    targets.write_text("t,x,y,z\n0,0,0,-0.1\n")
    html, fragment = {"input": (joints_csv, "--html names the same file as the joints file"),
                      "targets": (targets, "--html names the same file as the --targets file"),
                      "directory": (tmp_path, "is a directory"),
                      "no folder": (tmp_path / "no" / "a.html", "no such folder"),
                      "stdout": ("-", "--html needs a file name")}[case]
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    assert main([str(joints_csv), "--html", str(html), "--targets", str(targets)]) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert line.startswith(f"psm-view: error: {html}: ") and fragment in line, line
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before
