"""psm-ik end to end: outputs checked through Pinocchio FK, options, plots, bad input, exit codes.

``main(argv)`` runs in-process (capsys); two tests run the installed console script.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from helpers import assert_close
from psm_model import load_model, trajectory
from psm_model.cli.ik import main
from psm_model.constants import ARM_JOINTS
from psm_model.io import read_joint_trajectory, read_table, write_csv

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
HEADER = "t," + ",".join(ARM_JOINTS)


def _fk(psm, joints):
    return psm.forward_kinematics(joints.q)


def _write_targets(path: Path, with_orientation: bool, count=30, rng=None):
    psm = load_model("simplified", params="rbe501")
    rng = rng or np.random.default_rng(7)
    q = psm.random_configuration(rng, count)
    q[:, 2] = rng.uniform(0.08, 0.2, count)  # reachable with either tool
    poses = psm.forward_kinematics(q)
    columns = [np.arange(count) * 0.1, poses[:, :3, 3]]
    header = ["t", "x", "y", "z"]
    if with_orientation:
        columns.append(Rotation.from_matrix(poses[:, :3, :3]).as_quat())
        header += ["qx", "qy", "qz", "qw"]
    write_csv(path, header, np.column_stack(columns))
    return poses


def test_crown_to_a_file_matches_the_crown_through_pinocchio_fk(tmp_path, capsys, full_psm):
    out = tmp_path / "crown.csv"
    assert main(["crown", "-o", str(out)]) == 0
    captured = capsys.readouterr()
    assert captured.err == ""
    summary = captured.out.strip()
    assert summary.startswith("psm-ik: crown (default): 200 samples, closed-form pose IK, worst residual")
    assert "Pinocchio FK" in summary and summary.endswith(f"wrote {out}")
    assert out.read_text().splitlines()[0] == HEADER
    joints = read_joint_trajectory(out)
    path = trajectory.crown()
    assert_close(joints.t, path.t, atol=0, what="times")
    achieved = _fk(full_psm, joints)
    assert_close(achieved[:, :3, 3], path.position, atol=1e-12, what="crown positions through FK")
    assert_close(achieved[:, :3, :3], path.rotation, atol=1e-12, what="crown orientations through FK")


def test_without_output_the_csv_goes_to_stdout_and_the_summary_to_stderr(capsys, tmp_path, full_psm):
    assert main(["line", "--samples", "7", "--duration", "2", "--tool", "400006", "--model", "simplified"]) == 0
    captured = capsys.readouterr()
    lines = captured.out.splitlines()
    assert lines[0] == HEADER and len(lines) == 8
    assert captured.err.count("\n") == 1 and "line: 7 samples" in captured.err
    (tmp_path / "stdout.csv").write_text(captured.out)
    joints = read_joint_trajectory(tmp_path / "stdout.csv")
    assert_close(joints.t, np.linspace(0, 2, 7), atol=1e-15, what="line times")
    assert_close(_fk(full_psm, joints)[:, :3, 3], trajectory.line(samples=7, duration=2).position, atol=1e-12,
                 what="line through FK")


@pytest.mark.parametrize("target", ["crown", "circle", "line"])
def test_iterative_method_and_plot(tmp_path, capsys, target, full_psm):
    out, png = tmp_path / "q.csv", tmp_path / "ik.png"
    assert main([target, "--method", "iterative", "--samples", "40", "-o", str(out), "--plot", str(png)]) == 0
    summary = capsys.readouterr().out
    assert "iterative pose IK" in summary and "iterations per sample" in summary
    assert png.read_bytes().startswith(PNG_MAGIC)
    assert png.stat().st_size > 20000
    path = trajectory.PATHS[target](samples=40)
    achieved = _fk(full_psm, read_joint_trajectory(out))
    assert_close(achieved[:, :3, 3], path.position, atol=1e-9, what="iterative positions through FK")


def test_pose_csv_uses_the_closed_form_and_position_csv_the_iterative(tmp_path, capsys, full_psm):
    poses_file, points_file = tmp_path / "poses.csv", tmp_path / "points.csv"
    poses = _write_targets(poses_file, with_orientation=True)
    _write_targets(points_file, with_orientation=False)
    out = tmp_path / "out.csv"
    assert main([str(poses_file), "-o", str(out), "--jaw", "0.25"]) == 0
    assert "closed-form pose IK" in capsys.readouterr().out
    table = read_table(out, ("t",) + ARM_JOINTS, ("jaw",))
    assert table.header == ["t", *ARM_JOINTS, "jaw"]
    assert_close(table.columns["jaw"], 0.25, atol=0, what="jaw column")
    achieved = _fk(full_psm, read_joint_trajectory(out))
    assert_close(achieved, poses, atol=1e-12, what="CSV poses through FK")
    assert main([str(points_file), "-o", str(out)]) == 0
    assert "iterative position IK" in capsys.readouterr().out
    assert_close(_fk(full_psm, read_joint_trajectory(out))[:, :3, 3], poses[:, :3, 3], atol=1e-9,
                 what="CSV positions through FK")
    assert main([str(points_file), "-o", str(out), "--method", "closed-form"]) == 0
    assert "closed-form position IK" in capsys.readouterr().out
    assert_close(_fk(full_psm, read_joint_trajectory(out))[:, :3, 3], poses[:, :3, 3], atol=1e-12,
                 what="closed-form positions through FK")
    assert main([str(poses_file), "-o", str(out), "--position-only", "--tool", "420006"]) == 0
    assert "iterative position IK" in capsys.readouterr().out
    assert_close(_fk(load_model("full", tool="420006", params="rbe501"), read_joint_trajectory(out))[:, :3, 3], poses[:, :3, 3],
                 atol=1e-9, what="tool 420006, position only")


@pytest.mark.parametrize("content,where,message", [
    ("t,x,y\n0,0,0\n", ":1:", "missing column 'z'"),
    ("t,x,y,z\n0,0.01,0.02,-0.1\n1,0.02,abc,-0.1\n", ":3:", "not a number"),
    ("t,x,y,z\n0,0.01,nan,-0.1\n", ":2:", "not finite"),
    ("t,x,y,z\n0,0.01,inf,-0.1\n", ":2:", "not finite"),
    ("", "", "empty file"),
    ("t,x,y,z\n0,0.01,0.02,-0.1\n1,0.02,0.02\n", ":3:", "short row"),
    ("t,x,y,z,qx,qy,qz\n0,0,0,-0.1,0,0,0\n", ":1:", "qw"),
])
def test_malformed_csv_exits_2_with_one_line_and_no_output(tmp_path, capsys, content, where, message):
    bad = tmp_path / "bad.csv"
    bad.write_text(content)
    out, png = tmp_path / "out.csv", tmp_path / "out.png"
    assert main([str(bad), "-o", str(out), "--plot", str(png)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"psm-ik: error: {bad}{where}"), err
    assert message in err and "Traceback" not in err
    assert not out.exists() and not png.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.csv"]


def test_unreachable_targets_exit_3_naming_the_rows_and_write_nothing(tmp_path, capsys):
    out, png = tmp_path / "out.csv", tmp_path / "out.png"
    assert main(["crown", "--preset", "report", "-o", str(out), "--plot", str(png)]) == 3
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert err.startswith("psm-ik: error: 15 of 200 targets unreachable: sample 64: t=3.21608 s: needs pitch 0.958")
    assert "(and 10 more)" in err
    assert list(tmp_path.iterdir()) == []
    targets = tmp_path / "near.csv"
    targets.write_text("t,x,y,z\n0,0.0,0.0,-0.1\n1,0.0,0.0004,-0.0005\n2,0.0,0.0,-0.5\n")
    assert main([str(targets), "-o", str(out)]) == 3
    err = capsys.readouterr().err
    assert "2 of 3 targets unreachable: sample 1: line 3, t=1 s: target 0.64 mm from the RCM" in err
    assert "sample 2: line 4, t=2 s: not converged" in err and "insertion at its limit" in err
    assert main([str(targets), "-o", str(out), "--method", "closed-form"]) == 3
    assert "sample 2: line 4, t=2 s: needs insertion 0.4963 m outside 0..0.24" in capsys.readouterr().err
    assert not out.exists()


@pytest.mark.parametrize("argv,message", [
    (["crown", "--method", "newton"], "invalid choice: 'newton' (choose from 'closed-form', 'iterative')"),
    (["crown", "--tool", "999"], "unknown tool '999'; valid choices: 400001, 400003, 400006,"),
    (["crown", "--preset", "huge"], "invalid choice: 'huge' (choose from 'default', 'report')"),
    (["crown", "--bogus"], "unrecognized arguments: --bogus"),
    (["crown", "--samples", "many"], "argument --samples: not an integer: 'many'"),
])
def test_bad_options_exit_2_with_the_valid_choices(capsys, argv, message):
    with pytest.raises(SystemExit) as caught:
        main(argv)
    assert caught.value.code == 2
    assert message in capsys.readouterr().err


@pytest.mark.parametrize("argv,message", [
    (["TARGETS.csv", "--samples", "5"], "--samples applies to the generated paths"),
    (["circle", "--preset", "report"], "unknown option for circle '--preset'"),
    (["line", "--timing", "uniform"], "unknown option for line '--timing'"),
    (["crown", "--samples", "1"], "--samples: must be an integer from 2 to 1,000,000: '1'"),
    (["crown", "--duration", "-1"], "--duration: must lie in [0.001, 1e+06] s: '-1'"),
    (["line", "--duration", "0"], "--duration: must lie in [0.001, 1e+06] s: '0'"),
    (["crown", "--samples", "1000001"], "from 2 to 1,000,000: '1000001'"),
    (["crown", "--jaw", "100"], "--jaw 100 is outside the jaw limits -0.698132 .. 1.39626 rad"),
    (["crown", "--jaw", "nan"], "--jaw: not finite: 'nan'"),
    (["crown", "--tolerance", "0"], "--tolerance: must lie in [1e-15, 0.001]: '0'"),
    (["crown", "--max-iterations", "0"], "--max-iterations: must be an integer from 1 to 10,000: '0'"),
    (["missing.csv"], "missing.csv: no such file"),
    # numbers that once overflowed inside the path generator or the solver (tracebacks)
    (["crown", "--duration", "1e308"], "--duration: must lie in [0.001, 1e+06] s: '1e308'"),
    (["crown", "--duration", "1e-320"], "--duration: must lie in [0.001, 1e+06] s: '1e-320'"),
    (["crown", "--position-only", "--tolerance", "1e300"], "--tolerance: must lie in [1e-15, 0.001]: '1e300'"),
    (["crown", "--max-iterations", "1" + "0" * 30], "--max-iterations: not an integer"),
])
def test_bad_values_exit_2_with_one_line(tmp_path, capsys, argv, message):
    try:
        code = main(argv + ["-o", str(tmp_path / "out.csv")])
    except SystemExit as stop:  # argparse's errors
        code = stop.code
    assert code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err, err
    assert list(tmp_path.iterdir()) == []


def _installed_script() -> str:
    return str(Path(sys.executable).with_name("psm-ik"))


def test_installed_script_writes_the_crown(tmp_path, full_psm):
    out = tmp_path / "joints.csv"
    run = subprocess.run([_installed_script(), "crown", "-o", str(out), "--samples", "50"],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    assert "crown (default): 50 samples" in run.stdout
    achieved = _fk(full_psm, read_joint_trajectory(out))
    assert_close(achieved[:, :3, 3], trajectory.crown(samples=50).position, atol=1e-12, what="script output FK")
    piped = subprocess.run([_installed_script(), "circle", "--samples", "300", "--method", "iterative"],
                           capture_output=True, text=True, timeout=120)
    assert piped.returncode == 0
    assert "\r" not in piped.stderr  # no progress display when not on a terminal
    assert piped.stdout.splitlines()[0] == HEADER and len(piped.stdout.splitlines()) == 301


def test_installed_script_bad_csv_has_no_traceback(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("t,x,y,z\n0,1,2\n")
    run = subprocess.run([_installed_script(), str(bad), "-o", str(tmp_path / "o.csv")],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 2
    assert run.stderr == f"psm-ik: error: {bad}:2: short row: 3 values, the header has 4\n"
    assert run.stdout == "" and not (tmp_path / "o.csv").exists()
    unreachable = subprocess.run([_installed_script(), "crown", "--preset", "report"],
                                 capture_output=True, text=True, timeout=120)
    assert unreachable.returncode == 3 and unreachable.stdout == ""
    assert unreachable.stderr.startswith("psm-ik: error: 15 of 200 targets unreachable")


def test_progress_is_shown_on_a_terminal(tmp_path):
    import os
    import pty

    leader, follower = pty.openpty()
    try:
        run = subprocess.run([_installed_script(), "circle", "--samples", "300", "--method", "iterative",
                              "-o", str(tmp_path / "q.csv")], stderr=follower, stdout=subprocess.PIPE, timeout=120)
        os.close(follower)
        follower = None
        chunks = []
        while True:
            try:
                chunk = os.read(leader, 65536)
            except OSError:  # EIO once the terminal has no writer left
                break
            if not chunk:
                break
            chunks.append(chunk)
    finally:
        if follower is not None:
            os.close(follower)
        os.close(leader)
    terminal = b"".join(chunks).decode()
    assert run.returncode == 0
    assert "\rpsm-ik: 300/300 samples" in terminal
    assert "circle: 300 samples" in run.stdout.decode()


def _one_error(err: str) -> str:
    assert err.count("\n") == 1 and err.startswith("psm-ik: error: ") and "Traceback" not in err, err
    return err.strip()


@pytest.mark.filterwarnings("error::RuntimeWarning")  # numpy warnings would raise
def test_a_quaternion_with_huge_entries_is_normalised(tmp_path, capsys, full_psm):
    pose = full_psm.forward_kinematics(np.array([0.1, -0.2, 0.12, 0.3, 0.2, -0.1, 0.0]))
    unit = Rotation.from_matrix(pose[:3, :3]).as_quat()
    huge = unit / np.abs(unit).max() * 1.5e308
    with np.errstate(over="ignore"):
        assert np.isinf(np.sqrt(np.sum(huge ** 2))), "its norm overflows a double"
    targets = tmp_path / "big.csv"
    targets.write_text("t,x,y,z,qx,qy,qz,qw\n0,0,0,-0.1,1e200,0,0,1\n"
                       f"1,{','.join(repr(float(c)) for c in [*pose[:3, 3], *huge])}\n")
    out = tmp_path / "q.csv"
    assert main([str(targets), "-o", str(out)]) == 0, capsys.readouterr().err
    achieved = _fk(full_psm, read_joint_trajectory(out))
    expected = np.stack([Rotation.from_quat([1.0, 0, 0, 0]).as_matrix(), pose[:3, :3]])
    assert_close(achieved[:, :3, :3], expected, atol=1e-12, what="orientations of the huge quaternions through FK")
    assert_close(achieved[:, :3, 3], [[0, 0, -0.1], pose[:3, 3]], atol=1e-12, what="positions through FK")
    targets.write_text("t,x,y,z,qx,qy,qz,qw\n0,0,0,-0.1,1e200,0,0,1\n1,0,0,-0.1,0,0,0,0\n")
    assert main([str(targets), "-o", str(out)]) == 2
    assert _one_error(capsys.readouterr().err) == f"psm-ik: error: {targets}:3: zero quaternion"


@pytest.mark.filterwarnings("error::RuntimeWarning")  # numpy warnings would raise
@pytest.mark.parametrize("method", ["iterative", "closed-form"])
def test_absurd_targets_are_unreachable_without_numpy_warnings(method, tmp_path, capsys):
    targets = tmp_path / "far.csv"
    targets.write_text("t,x,y,z\n0,0,0,-0.1\n1,1e300,0,-0.1\n")
    assert main([str(targets), "-o", str(tmp_path / "q.csv"), "--method", method]) == 3
    line = _one_error(capsys.readouterr().err)
    assert "1 of 2 targets unreachable: sample 1: line 3, t=1 s" in line, line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["far.csv"]


@pytest.mark.parametrize("argv, named, fragment", [
    (["crown", "-o", "a", "--plot", "a"], "a", "--plot names the same file as -o"),
    (["crown", "-o", "./a", "--plot", "sub/../a"], "sub/../a", "--plot names the same file as -o"),
    (["t.csv", "-o", "t.csv"], "t.csv", "-o names the same file as the targets file"),
    (["crown", "--plot", "-"], "-", "--plot needs a file name"),
    (["crown", "-o", "-"], "-", "leave -o out to write to stdout"),
    (["crown", "-o", "."], ".", "is a directory"),
    (["crown", "-o", "t.csv/x.csv"], "t.csv/x.csv", "is not a folder"),
    (["crown", "--plot", "no/x.png"], "no/x.png", "no such folder 'no'"),
])
def test_bad_output_paths_exit_2_before_any_work(argv, named, fragment, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "sub").mkdir()
    (tmp_path / "t.csv").write_text("t,x,y,z\n0,0,0,-0.1\n")
    assert main(argv) == 2
    captured = capsys.readouterr()
    line = _one_error(captured.err)
    assert captured.out == "" and line.startswith(f"psm-ik: error: {named}: ") and fragment in line, line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sub", "t.csv"]
    assert (tmp_path / "t.csv").read_text() == "t,x,y,z\n0,0,0,-0.1\n"


def test_max_iterations_help_counts_the_retries(capsys):
    from psm_model.ik import IterativeOptions

    with pytest.raises(SystemExit):
        main(["--help"])
    text = " ".join(capsys.readouterr().out.split())
    restarts = IterativeOptions().restarts
    assert restarts >= 1
    assert f"iteration cap per attempt, at most 10,000; a sample that fails is retried from up to {restarts} more " \
           "seeds" in text
    docs = " ".join((Path(__file__).resolve().parents[2] / "docs" / "cli.md").read_text().split())
    assert f"iteration cap per attempt, 1 to 10,000 (default 100); a sample that fails is retried from up to " \
           f"{restarts} more seeds" in docs
    assert f"up to {restarts + 1} times this many iterations" in docs
