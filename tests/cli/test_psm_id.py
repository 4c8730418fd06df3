"""psm-id end to end: efforts against the reduced mimic-free tree, options, outputs, bad input.

``main(argv)`` runs in-process (capsys); two tests run the installed console script. The
reference efforts come from the same URDF loaded with every joint independent and reduced by
G built from its ``<mimic>`` tags (tests/reduced_reference.py).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from helpers import assert_close, messages
from reduced_reference import ReducedReference

from psm_model.cli.id import main
from psm_model.derivatives import spline_rates
from psm_model.constants import ARM_JOINTS, PSM_JOINTS
from psm_model.io import read_table, write_csv

AMPLITUDE = np.array([0.5, 0.4, 0.05, 1.0, 0.8, 0.8, 0.5])
OMEGA = np.array([1.3, 2.1, 0.7, 3.0, 2.5, 1.9, 1.1])
CENTRE = np.array([0.0, 0.0, 0.12, 0.0, 0.0, 0.0, 0.5])


def sinusoid(duration=1.0, dt=0.01):
    t = np.arange(0.0, duration + dt / 2, dt)
    phase = OMEGA * t[:, None] + 0.3
    return (t, CENTRE + AMPLITUDE * np.sin(phase), AMPLITUDE * OMEGA * np.cos(phase),
            -AMPLITUDE * OMEGA ** 2 * np.sin(phase))


def write_joints(path, jaw=True, rates=False, duration=1.0):
    t, q, v, a = sinusoid(duration)
    joints = PSM_JOINTS if jaw else ARM_JOINTS
    n = len(joints)
    header = ["t", *joints]
    data = [t[:, None], q[:, :n]]
    if rates:
        header += [f"{j}_vel" for j in joints] + [f"{j}_acc" for j in joints]
        data += [v[:, :n], a[:, :n]]
    write_csv(path, header, np.hstack(data))
    return path


def read_efforts(path):
    table = read_table(path, ("t",) + ARM_JOINTS, ("jaw",))
    joints = [j for j in PSM_JOINTS if j in table.columns]
    return table.header, table.columns["t"], table.stack(joints)


def reference_efforts(psm, q, v, a, gravity=(0.0, 0.0, -9.81)):
    reference = ReducedReference(psm.urdf_path, psm.joint_names, gravity=gravity)
    return np.array([reference.rnea(qk, vk, ak) for qk, vk, ak in zip(q, v, a)])


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, messages(err)  # piped progress lines aside


@pytest.mark.parametrize("model", ["full", "simplified"])
def test_efforts_equal_reduced_full_tree_with_rate_columns(model, psm_loader, tmp_path, capsys):
    joints = write_joints(tmp_path / "j.csv", rates=True)
    # the report's set, as the reference tree (psm_loader) has it
    code, out, err = run(capsys, joints, "-o", tmp_path / "tau.csv", "--model", model, "--params", "rbe501")
    assert code == 0, err
    header, t, tau = read_efforts(tmp_path / "tau.csv")
    assert header == ["t", *PSM_JOINTS]
    t_in, q, v, a = sinusoid()
    assert_close(t, t_in, atol=0, what="times")
    assert_close(tau, reference_efforts(psm_loader(model, "400006"), q, v, a), atol=1e-10, rtol=1e-10,
                 what=f"{model} efforts")
    assert out.count("\n") == 1 + 1 and "101 samples" in out and "peak/RMS" in out  # summary + "wrote"


def test_efforts_without_rate_columns_use_the_spline(full_psm, tmp_path, capsys):
    joints = write_joints(tmp_path / "j.csv", jaw=False)
    code, out, err = run(capsys, joints, "--params", "rbe501")  # CSV on stdout, summary on stderr
    assert code == 0, err
    (tmp_path / "tau.csv").write_text(out)
    header, t, tau = read_efforts(tmp_path / "tau.csv")
    assert header == ["t", *ARM_JOINTS], "no jaw column in, none out"
    t_in, q, v_true, a_true = sinusoid()
    q[:, 6] = 0.0
    v, a = spline_rates(t_in, q)
    expected = reference_efforts(full_psm, q, v, a)
    assert_close(tau, expected[:, :6], atol=1e-10, rtol=1e-10, what="efforts with spline rates")
    # and close to the efforts at the analytic rates (the spline's error, docs/dynamics.md)
    v_true[:, 6] = a_true[:, 6] = 0.0
    assert_close(tau, reference_efforts(full_psm, q, v_true, a_true)[:, :6], atol=1e-5, what="vs analytic rates")
    assert err.count("\n") == 2 and "101 samples" in err and "parameter set rbe501" in err


def test_full_precision_output(tmp_path, capsys):
    joints = write_joints(tmp_path / "j.csv")
    run(capsys, joints, "-o", tmp_path / "tau.csv")
    lines = (tmp_path / "tau.csv").read_text().splitlines()
    values = lines[5].split(",")
    assert len(values) == 8
    assert all(float(repr(float(x))) == float(x) and len(x) >= 15 for x in values[1:]), values


def test_gravity_only_and_gravity_vector(full_psm, tmp_path, capsys):
    joints = write_joints(tmp_path / "j.csv", rates=True)
    _, q, _, _ = sinusoid()
    zero = np.zeros_like(q)
    code, _, err = run(capsys, joints, "--gravity-only", "--params", "rbe501", "-o", tmp_path / "g.csv")
    assert code == 0, err
    gravity = read_efforts(tmp_path / "g.csv")[2]
    assert_close(gravity, reference_efforts(full_psm, q, zero, zero), atol=1e-10, rtol=1e-10, what="g(q)")
    assert np.abs(gravity).max() > 0.1
    run(capsys, joints, "--gravity-only", "--params", "rbe501", "--gravity", "0", "0", "9.81", "-o", tmp_path / "up.csv")
    assert_close(read_efforts(tmp_path / "up.csv")[2], -gravity, atol=1e-12, rtol=1e-12, what="reversed gravity")
    run(capsys, joints, "--gravity-only", "--params", "rbe501", "--gravity", "0", "0", "0", "-o", tmp_path / "none.csv")
    assert_close(read_efforts(tmp_path / "none.csv")[2], 0.0, atol=0, what="no gravity")
    sideways = (1.5, -4.0, 2.0)
    run(capsys, joints, "--params", "rbe501", "--gravity", *sideways, "-o", tmp_path / "side.csv")
    t, q, v, a = sinusoid()
    assert_close(read_efforts(tmp_path / "side.csv")[2], reference_efforts(full_psm, q, v, a, gravity=sideways),
                 atol=1e-10, rtol=1e-10, what="full efforts, sideways gravity")


@pytest.mark.parametrize("model", ["full", "simplified"])
def test_poe_backend_agrees(model, tmp_path, capsys):
    joints = write_joints(tmp_path / "j.csv")
    for backend in ("pinocchio", "poe"):
        code, _, err = run(capsys, joints, "--backend", backend, "--model", model, "--gravity", "0", "3", "-9",
                           "-o", tmp_path / f"{backend}.csv")
        assert code == 0, err
    pin_tau = read_efforts(tmp_path / "pinocchio.csv")[2]
    poe_tau = read_efforts(tmp_path / "poe.csv")[2]
    assert_close(poe_tau, pin_tau, atol=1e-8 * np.abs(pin_tau).max(), rtol=1e-8, what=f"{model}: poe vs pinocchio")


#: Computed-torque tip error bounds [m, rad] per plant: the model's RK4 plant tracks within 1e-6;
#: MuJoCo holds each effort over its step (and its loop is a soft constraint): 2e-5 m, 1e-4 rad.
TIP_BOUNDS = {"model": (1e-6, 1e-6), "mujoco": (2e-5, 1e-4)}


def test_simulate_report_and_plot(tmp_path, capsys):
    joints = write_joints(tmp_path / "j.csv", duration=2.0)
    # the tracking bounds hold for the report's set (the identified arm's hard friction and
    # light wrist track to about 8e-5 m in MuJoCo: docs/identification.md)
    code, out, err = run(capsys, joints, "-o", tmp_path / "tau.csv", "--simulate", tmp_path / "r.json",
                         "--plot", tmp_path / "t.png", "--params", "rbe501")
    assert code == 0, err
    report = json.loads((tmp_path / "r.json").read_text())
    assert report["samples"] == 201 and report["integrator"]["max_step_s"] == 1e-3
    assert report["integrator"]["steps"] == 2000
    ct, ff = report["computed_torque"], report["feedforward"]
    assert ct["tip_position_error_max_m"] < TIP_BOUNDS[report["engine"]][0], ct
    assert 0 <= ct["tip_position_error_rms_m"] <= ct["tip_position_error_max_m"]
    assert set(ct["joint_error_max"]) == set(PSM_JOINTS)
    assert ct["kp_per_s2"] == [1e4] * 7 and ct["kd_per_s"] == [200.0] * 7
    assert ff["tip_position_error_max_m"] > ct["tip_position_error_max_m"], "open loop drifts under gravity"
    assert "feedforward:" in out and "computed_torque:" in out
    assert (tmp_path / "t.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["j.csv", "r.json", "t.png", "tau.csv"]


def test_gains_and_step_options(tmp_path, capsys):
    joints = write_joints(tmp_path / "j.csv", duration=0.2)
    kp = [2e4, 1e4, 1e4, 3e4, 1e4, 1e4, 5e3]
    code, _, err = run(capsys, joints, "-o", tmp_path / "tau.csv", "--simulate", tmp_path / "r.json",
                       "--kp", *kp, "--kd", "150", "--step", "5e-4")
    assert code == 0, err
    report = json.loads((tmp_path / "r.json").read_text())
    assert report["computed_torque"]["kp_per_s2"] == kp
    assert report["computed_torque"]["kd_per_s"] == [150.0] * 7
    assert report["integrator"]["steps"] == 400
    # Gains of zero: computed torque is the open loop.
    run(capsys, joints, "-o", tmp_path / "tau.csv", "--simulate", tmp_path / "r0.json", "--kp", "0", "--kd", "0")
    zero = json.loads((tmp_path / "r0.json").read_text())
    assert zero["computed_torque"]["joint_error_max"] == zero["feedforward"]["joint_error_max"]


def test_plot_without_simulation(tmp_path, capsys):
    joints = write_joints(tmp_path / "j.csv", jaw=False)
    code, out, err = run(capsys, joints, "-o", tmp_path / "tau.csv", "--plot", tmp_path / "e.png")
    assert code == 0, err
    assert (tmp_path / "e.png").read_bytes()[:4] == b"\x89PNG"


BAD_INPUTS = {
    "short row": ("t,yaw,pitch,insertion,roll,wrist_pitch,wrist_yaw\n0,0,0,0.1,0,0,0\n0.1,0,0,0.1,0,0\n", ":3:"),
    "non-increasing time": ("t,yaw,pitch,insertion,roll,wrist_pitch,wrist_yaw\n0,0,0,0.1,0,0,0\n"
                            "0.1,0,0,0.1,0,0,0\n0.1,0,0,0.1,0,0,0\n", ":4:"),
    "NaN": ("t,yaw,pitch,insertion,roll,wrist_pitch,wrist_yaw\n0,0,0,0.1,0,0,0\n0.1,0,nan,0.1,0,0,0\n", ":3:"),
    "unknown column": ("t,yaw,pitch,insertion,roll,wrist_pitch,wrist_yaw,elbow\n0,0,0,0.1,0,0,0,0\n",
                       "elbow"),
    "missing column": ("t,yaw,pitch,insertion,roll,wrist_pitch\n0,0,0,0.1,0,0\n", "wrist_yaw"),
    "not a number": ("t,yaw,pitch,insertion,roll,wrist_pitch,wrist_yaw\n0,0,0,x,0,0,0\n", ":2:"),
    "partial rate columns": ("t,yaw,pitch,insertion,roll,wrist_pitch,wrist_yaw,yaw_vel\n0,0,0,0.1,0,0,0,0\n",
                             "_vel"),
}


@pytest.mark.parametrize("case", sorted(BAD_INPUTS))
def test_bad_input_refused(case, tmp_path, capsys):
    text, fragment = BAD_INPUTS[case]
    joints = tmp_path / "bad.csv"
    joints.write_text(text)
    code, out, err = run(capsys, joints, "-o", tmp_path / "tau.csv", "--simulate", tmp_path / "r.json",
                         "--plot", tmp_path / "t.png")
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("psm-id: error: ") and "Traceback" not in err, err
    assert str(joints) in err and fragment in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.csv"], "no output file, no temporary file"


def test_missing_file_and_unwritable_output(tmp_path, capsys):
    code, _, err = run(capsys, tmp_path / "absent.csv", "-o", tmp_path / "tau.csv")
    assert code == 2 and err.count("\n") == 1 and "absent.csv" in err and "no such file" in err
    joints = write_joints(tmp_path / "j.csv")
    code, _, err = run(capsys, joints, "-o", tmp_path / "tau.csv", "--simulate", tmp_path / "no" / "r.json")
    assert code == 2 and err.count("\n") == 1 and "no such folder" in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["j.csv"]


@pytest.mark.parametrize("argv, fragment", [
    (["--kp", "1", "2"], "--kp takes one value or 7"),
    (["--kd", "-3"], "must not be negative"),
    (["--step", "0"], "must be positive"),
    (["--gravity", "0", "nan", "1"], "not finite"),
    (["--backend", "matlab"], "invalid choice"),
    (["--gravity-only", "--simulate", "r.json"], "cannot be combined"),
])
def test_bad_options_refused(argv, fragment, tmp_path, capsys, monkeypatch):
    joints = write_joints(tmp_path / "j.csv")
    monkeypatch.chdir(tmp_path)  # relative outputs (r.json) would land here, and are checked for
    with pytest.raises(SystemExit) as exit_info:
        main([str(joints), "-o", str(tmp_path / "tau.csv"), *argv])
    err = capsys.readouterr().err
    assert exit_info.value.code == 2
    assert err.count("\n") == 1 and fragment in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["j.csv"]


def _script() -> Path:
    script = Path(sys.executable).parent / "psm-id"
    if not script.exists():
        pytest.skip(f"console script not installed beside {sys.executable}")
    return script


def test_console_script(tmp_path):
    joints = write_joints(tmp_path / "j.csv", duration=0.5)
    done = subprocess.run([str(_script()), str(joints), "--simulate", str(tmp_path / "r.json"), "--params", "rbe501"],
                          capture_output=True, text=True, timeout=300, check=False, env=dict(os.environ))
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("t,yaw,pitch,insertion,roll,wrist_pitch,wrist_yaw,jaw\n")
    assert len(done.stdout.splitlines()) == 52
    assert "computed_torque:" in done.stderr
    report = json.loads((tmp_path / "r.json").read_text())
    assert report["computed_torque"]["tip_position_error_max_m"] < TIP_BOUNDS[report["engine"]][0]


def test_console_script_bad_input(tmp_path):
    joints = tmp_path / "bad.csv"
    joints.write_text("t,yaw,pitch,insertion,roll,wrist_pitch,wrist_yaw\n0,0,0,0.1,0,0,0\n0.1,0,0,0.1\n")
    done = subprocess.run([str(_script()), str(joints), "-o", str(tmp_path / "tau.csv")],
                          capture_output=True, text=True, timeout=300, check=False)
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and f"{joints}:3:" in done.stderr and "Traceback" not in done.stderr
    assert done.stdout == "" and not (tmp_path / "tau.csv").exists()


@pytest.mark.parametrize("path_name", ["crown", "circle", "line"])
def test_tip_tracks_psm_ik_paths_under_computed_torque(path_name, full_psm, tmp_path, capsys):
    # The check: psm-ik NAME -o j.csv && psm-id j.csv --simulate r.json, on psm-ik's
    # defaults (both commands in-process).
    from psm_model.cli.ik import main as psm_ik

    joints = tmp_path / "j.csv"
    assert psm_ik([path_name, "-o", str(joints)]) == 0, capsys.readouterr().err
    capsys.readouterr()
    code, out, err = run(capsys, joints, "-o", tmp_path / "tau.csv", "--simulate", tmp_path / "r.json",
                         "--params", "rbe501")  # the reference tree's set
    assert code == 0, err
    report = json.loads((tmp_path / "r.json").read_text())
    ct = report["computed_torque"]
    assert report["samples"] >= 100 and ct["diverged_at_s"] is None
    assert ct["tip_position_error_max_m"] < TIP_BOUNDS[report["engine"]][0], ct
    assert ct["tip_orientation_error_max_rad"] < TIP_BOUNDS[report["engine"]][1], ct
    # Independent of psm-id: the efforts it wrote equal the reduced full tree's at the spline rates.
    t, q = read_efforts(joints)[1:]
    q = np.column_stack([q, np.zeros(len(t))]) if q.shape[1] == 6 else q
    v, a = spline_rates(t, q)
    tau = read_efforts(tmp_path / "tau.csv")[2]
    assert_close(tau, reference_efforts(full_psm, q, v, a)[:, :tau.shape[1]], atol=1e-10, rtol=1e-10,
                 what=f"{path_name} efforts")


def test_psm_ik_then_psm_id_console_scripts(tmp_path):
    # psm-ik crown -o j.csv && psm-id j.csv --simulate r.json --plot t.png, as installed.
    ik_script = Path(sys.executable).parent / "psm-ik"
    if not ik_script.exists():
        pytest.skip(f"psm-ik not installed beside {sys.executable}")
    done = subprocess.run([str(ik_script), "crown", "-o", str(tmp_path / "j.csv")], capture_output=True,
                          text=True, timeout=300, check=False)
    assert done.returncode == 0, done.stderr
    done = subprocess.run([str(_script()), str(tmp_path / "j.csv"), "--simulate", str(tmp_path / "r.json"),
                           "--plot", str(tmp_path / "t.png"), "--params", "rbe501"], capture_output=True, text=True, timeout=300,
                          check=False)
    assert done.returncode == 0, done.stderr
    report = json.loads((tmp_path / "r.json").read_text())
    assert report["computed_torque"]["tip_position_error_max_m"] < TIP_BOUNDS[report["engine"]][0]
    assert (tmp_path / "t.png").read_bytes()[:4] == b"\x89PNG"


def _only_line(err: str) -> str:
    assert err.count("\n") == 1 and err.startswith("psm-id: error: ") and "Traceback" not in err, err
    return err.strip()


@pytest.mark.filterwarnings("error::RuntimeWarning")  # numpy warnings would raise
def test_non_finite_efforts_are_refused_naming_the_line_and_joint(tmp_path, capsys):
    joints = tmp_path / "far.csv"
    joints.write_text("t,yaw,pitch,insertion,roll,wrist_pitch,wrist_yaw\n0,0,0,0.1,0,0,0\n"
                      "0.1,0,0,1e300,0,0,0\n0.2,0,0,0.1,0,0,0\n")
    code, out, err = run(capsys, joints, "-o", tmp_path / "tau.csv", "--plot", tmp_path / "t.png")
    assert code == 2 and out == ""
    line = _only_line(err)  # the bound of every joint log, at the sample's own line
    assert f"{joints}:3: the position of insertion is 1e+300, beyond 400 rad or m" in line, line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["far.csv"]
    # with the rates given, a velocity no PSM reaches is refused at its own line, before any effort
    joints.write_text("t,yaw,pitch,insertion,roll,wrist_pitch,wrist_yaw," + ",".join(
        f"{j}_{k}" for k in ("vel", "acc") for j in ARM_JOINTS) + "\n" + "\n".join(
        f"{t},0,0.3,0.1,0,0,0,0,{v},0,0,0,0," + ",".join(["0"] * 6) for t, v in ((0, 0), (0.1, 1e200), (0.2, 0)))
        + "\n")
    code, out, err = run(capsys, joints, "-o", tmp_path / "tau.csv")
    assert code == 2 and f"{joints}:3: the velocity of pitch is 1e+200, beyond 1000" in _only_line(err)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["far.csv"]


def test_joints_outside_the_limits_draw_one_warning(full_psm, tmp_path, capsys):
    t, q, v, a = sinusoid()
    q[7, 1] = 1.2  # pitch beyond its 0.925 rad limit
    header = ["t", *PSM_JOINTS, *(f"{j}_vel" for j in PSM_JOINTS), *(f"{j}_acc" for j in PSM_JOINTS)]
    joints = tmp_path / "wide.csv"
    write_csv(joints, header, np.column_stack([t, q, v, a]))
    code, out, err = run(capsys, joints, "-o", tmp_path / "tau.csv", "--params", "rbe501")
    assert code == 0, err
    assert err == (f"psm-id: warning: {joints}:9: 1 of 101 samples are outside the joint limits, the first at "
                   f"t = {t[7]:g} s (pitch = 1.2, limits -0.925025 .. 0.925025); efforts computed as given\n"
                   "psm-id: parameter set rbe501 (not identified from measurements, without actuation terms); "
                   "model full\n")
    tau = read_efforts(tmp_path / "tau.csv")[2]
    assert_close(tau, reference_efforts(full_psm, q, v, a), atol=1e-10, rtol=1e-10, what="efforts, as given")


@pytest.mark.parametrize("samples, step, count", [
    ("0,0,0,0.1,0,0,0\n1e6,0,0,0.1,0,0,0\n", "1e-3", "1e+09"),
    ("".join(f"{k},0,0,0.1,0,0,0\n" for k in range(11)), "1e-6", "1e+07"),
])
def test_runge_kutta_step_count_is_capped_before_any_work(samples, step, count, tmp_path, capsys):
    from psm_model.simulation import MAX_STEPS, step_count, step_grid

    joints = tmp_path / "long.csv"
    joints.write_text("t,yaw,pitch,insertion,roll,wrist_pitch,wrist_yaw\n" + samples)
    code, out, err = run(capsys, joints, "-o", tmp_path / "tau.csv", "--simulate", tmp_path / "r.json",
                         "--step", step)
    assert code == 2 and out == ""
    line = _only_line(err)
    assert f"--simulate would take {count} Runge-Kutta steps" in line and f"more than {MAX_STEPS}" in line, line
    assert "use a larger --step" in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["long.csv"]
    # step_count is the number of steps step_grid makes
    t = np.array([0.0, 0.3, 0.31, 1.0, 1.0004])
    for max_step in (1e-3, 0.01, 0.05, 1.0):
        assert step_count(t, max_step) == len(step_grid(t, max_step)[0]) - 1, max_step


@pytest.mark.parametrize("case", ["-o is the input", "-o is --simulate", "--plot is -o", "--simulate -",
                                  "-o -", "-o a folder", "-o under a file", "-o no folder"])
def test_bad_output_paths_are_refused_before_any_work(case, tmp_path, capsys):
    joints = write_joints(tmp_path / "j.csv", duration=0.2)
    s, j = tmp_path / "s", joints
    argv, named, fragment = {
        "-o is the input": (["-o", j], j, "-o names the same file as the joints file"),
        "-o is --simulate": (["-o", s, "--simulate", tmp_path / "." / "s"], tmp_path / "." / "s",
                             "--simulate names the same file as -o"),
        "--plot is -o": (["-o", s, "--plot", s], s, "--plot names the same file as -o"),
        "--simulate -": (["--simulate", "-"], "-", "--simulate needs a file name"),
        "-o -": (["-o", "-"], "-", "-o needs a file name; leave -o out to write to stdout"),
        "-o a folder": (["-o", tmp_path], tmp_path, "is a directory"),
        "-o under a file": (["-o", j / "x.csv"], j / "x.csv", "is not a folder"),
        "-o no folder": (["-o", tmp_path / "no" / "x.csv"], tmp_path / "no" / "x.csv", "no such folder"),
    }[case]
    before = joints.read_bytes()
    code, out, err = run(capsys, joints, *argv)
    assert code == 2 and out == ""
    line = _only_line(err)
    assert line.startswith(f"psm-id: error: {named}: ") and fragment in line, line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["j.csv"] and joints.read_bytes() == before


def test_every_message_line_names_the_program(tmp_path, capsys):
    joints = write_joints(tmp_path / "j.csv", duration=0.2)
    code, out, err = run(capsys, joints, "-o", tmp_path / "tau.csv", "--simulate", tmp_path / "r.json",
                         "--plot", tmp_path / "t.png", "--params", "rbe501")
    # stderr: progress (when slow) and, last, the one line naming the set
    assert code == 0 and err.splitlines()[-1].startswith("psm-id: parameter set rbe501 "), err
    assert all(line.startswith("psm-id: ") for line in err.splitlines()), err
    lines = out.splitlines()
    assert len(lines) == 5 and all(line.startswith("psm-id: ") for line in lines), out
    assert lines[-1] == f"psm-id: wrote {tmp_path / 'tau.csv'}, {tmp_path / 'r.json'}, {tmp_path / 't.png'}"


def test_console_script_absurd_input_is_one_line(tmp_path):
    joints = tmp_path / "far.csv"
    joints.write_text("t,yaw,pitch,insertion,roll,wrist_pitch,wrist_yaw\n0,0,0,0.1,0,0,0\n"
                      "0.1,0,0,1e300,0,0,0\n0.2,0,0,0.1,0,0,0\n")
    done = subprocess.run([str(_script()), str(joints), "-o", str(tmp_path / "tau.csv")], capture_output=True,
                          text=True, timeout=300, check=False)
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr == f"psm-id: error: {joints}:3: the position of insertion is 1e+300, beyond 400 rad or m: " \
                          "a corrupt sample or a unit mix-up\n", done.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["far.csv"]
