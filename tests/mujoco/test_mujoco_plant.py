"""MuJoCo as the simulation plant of ``psm-id --simulate``.

Checked: the README's crown on MuJoCo (computed-torque tip error < 2e-5 m, loop closure < 1e-6
rad at the default 1 ms step), the open-loop run stopped by the joint limits, the plant
integrating the same dynamics as the model (first-order convergence of the difference as the
step halves, which also shows the efforts are held over each step), and the engine choice.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from helpers import assert_close

from psm_model import load_model
from psm_model.derivatives import JointReference, spline_rates
from psm_model.errors import InvalidChoiceError
from psm_model.io import read_joint_trajectory
from psm_model.simulation import simulate_tracking


@pytest.fixture(scope="module")
def crown(tmp_path_factory):
    """The README's crown: ``psm-ik crown -o crown_joints.csv`` (in-process)."""
    from psm_model.cli.ik import main as psm_ik

    path = tmp_path_factory.mktemp("crown") / "crown_joints.csv"
    assert psm_ik(["crown", "-o", str(path)]) == 0
    return path


def _reference(psm, path, samples=None):
    trajectory = read_joint_trajectory(path)
    t, q = trajectory.t[:samples], trajectory.q[:samples]
    v, a = spline_rates(t, q)
    return JointReference(t, q, v, a)


def test_the_readme_crown_runs_on_mujoco(crown, tmp_path, capsys, mujoco):
    from psm_model.cli.id import main as psm_id

    report_path = tmp_path / "crown_report.json"
    code = psm_id([str(crown), "-o", str(tmp_path / "crown_efforts.csv"), "--simulate", str(report_path)])
    out, err = capsys.readouterr()
    assert code == 0, err
    report = json.loads(report_path.read_text())
    assert report["engine"] == "mujoco" and report["integrator"]["max_step_s"] == 1e-3
    assert "mujoco" in report["integrator"]["method"]
    ct, ff = report["computed_torque"], report["feedforward"]
    assert ct["engine"] == ff["engine"] == "mujoco"
    assert ct["diverged_at_s"] is None and ff["diverged_at_s"] is None
    # the README runs the default set, the identified arm: its hard friction (MuJoCo's
    # frictionloss) and light wrist hold computed torque to about 7e-5 m here (rbe501's
    # 2e-5 m bound is checked in tests/cli/test_psm_id.py)
    assert ct["tip_position_error_max_m"] < 1e-4, ct
    assert ct["closure_error_max_rad"] < 1e-6, ct
    assert ct["left_joint_limits_at_s"] is None
    # open loop the arm drifts, but the limits stop it: a bounded error, not hundreds of metres
    assert 1e-3 < ff["tip_position_error_max_m"] < 0.5, ff
    assert ff["closure_error_max_rad"] < 1e-5, ff
    assert "loop closure max" in out


def test_the_feedforward_run_stays_inside_the_joint_limits(crown, full_psm, mujoco):
    reference = _reference(full_psm, crown)
    mujoco_run = simulate_tracking(full_psm, reference, engine="mujoco",
                                   controllers=("feedforward",))["feedforward"]
    q, v = mujoco_run.q, mujoco_run.v
    lower, upper = full_psm.lower_limits, full_psm.upper_limits
    past = np.maximum(np.maximum(lower - q, q - upper).max(axis=0), 0.0)
    assert mujoco_run.limit_overshoot == dict(zip(full_psm.joint_names, past.tolist()))
    # The limits are stiff constraints that act from the step after a joint reaches them: a
    # joint goes past by at most one step of its travel.
    allowance = np.abs(v).max(axis=0) * mujoco_run.max_step
    for j, name in enumerate(full_psm.joint_names):
        assert past[j] <= allowance[j], f"{name}: {past[j]:.3g} past its limits, allowance {allowance[j]:.3g}"
    assert past.max() < 0.05
    # The model's own plant has no limits: the same open-loop run leaves them by far more.
    model_run = simulate_tracking(full_psm, reference, engine="model",
                                  controllers=("feedforward",))["feedforward"]
    model_past = np.maximum(lower - model_run.q, model_run.q - upper).max()
    assert model_past > 10 * past.max()


@pytest.mark.parametrize("model", ["simplified", "full"])
def test_the_plant_integrates_the_models_dynamics_with_held_efforts(model, crown, mujoco):
    """MuJoCo (efforts held over each step, implicit-fast Euler) against RK4 of the model's forward
    dynamics (efforts at every stage), open loop over 0.2 s without gravity: the difference halves
    with the step (first order)."""
    psm = load_model(model, params="rbe501", gravity=(0.0, 0.0, 0.0))
    reference = _reference(psm, crown, samples=5)
    differences = []
    for step in (1e-3, 5e-4):
        a = simulate_tracking(psm, reference, max_step=step, engine="model", controllers=("feedforward",))
        b = simulate_tracking(psm, reference, max_step=step, engine="mujoco", controllers=("feedforward",))
        a, b = a["feedforward"], b["feedforward"]
        assert np.array_equal(a.t, b.t)
        assert_close(b.q[0], reference.q[0], atol=0.0, what="the first recorded state is the initial one")
        differences.append(np.abs(a.q - b.q).max())
    assert differences[0] < 1e-7, differences
    assert 1.8 < differences[0] / differences[1] < 2.2, differences


def test_under_gravity_the_plants_differ_by_the_soft_loops_sag(crown, mujoco):
    """The full model under gravity: the loop sags under the bars' weight by a closure error that
    falls 4x when the constraint's time constant (2 steps) halves, and the open-loop difference
    from the RK4 plant (the unstable arm magnifies the sag) falls with it, not with the step."""
    from psm_model.backends.mujoco import MujocoModel
    from psm_model.simulation.mujoco_plant import simulate_tracking as simulate_on_mujoco

    psm = load_model("full", params="rbe501")
    reference = _reference(psm, crown, samples=5)
    sag, difference = [], []
    for step in (1e-3, 5e-4):
        plant = MujocoModel.from_variant("full", timestep=step, params="rbe501")
        a = simulate_tracking(psm, reference, max_step=step, engine="model", controllers=("feedforward",))
        b = simulate_on_mujoco(psm, reference, max_step=step, controllers=("feedforward",), plant=plant)
        sag.append(b["feedforward"].closure_error.max())
        difference.append(np.abs(a["feedforward"].q - b["feedforward"].q).max())
    assert 1e-8 < sag[0] < 1e-6, sag
    assert 3.5 < sag[0] / sag[1] < 4.5, sag
    assert 3.0 < difference[0] / difference[1] < 4.5, difference


def test_a_mujoco_model_controls_its_own_plant(crown, mujoco_models, mujoco):
    from psm_model.simulation.mujoco_plant import plant_for

    mj = mujoco_models("full")
    assert plant_for(mj) is mj
    reference = _reference(mj, crown, samples=20)
    result = simulate_tracking(mj, reference, engine="mujoco", controllers=("computed_torque",))
    ct = result["computed_torque"]
    assert ct.engine == "mujoco" and ct.tip_position_error.max() < 2e-5 and ct.closure_error.max() < 1e-6


def test_the_plant_of_the_hand_written_model_maps_joints_by_name(full_psm, mujoco):
    from psm_model.simulation.mujoco_plant import plant_for
    from psm_model.backends.poe import PoeModel

    poe = PoeModel.from_variant("full", params="rbe501")
    plant = plant_for(poe)
    assert plant.joint_names == poe.joint_names
    q = full_psm.random_configuration(np.random.default_rng(7))
    assert np.abs(plant.forward_kinematics(q) - poe.forward_kinematics(q)).max() < 1e-12


def test_engine_choice(crown, full_psm, mujoco):
    reference = _reference(full_psm, crown, samples=3)
    with pytest.raises(InvalidChoiceError, match="simulation engine 'bullet'"):
        simulate_tracking(full_psm, reference, engine="bullet")
    model_run = simulate_tracking(full_psm, reference, engine="model")
    assert model_run["feedforward"].engine == "model" and model_run["feedforward"].closure_error is None
    assert "closure_error_max_rad" not in model_run["computed_torque"].metrics(full_psm.joint_names)


def test_psm_id_engine_options(crown, tmp_path, capsys, mujoco):
    from psm_model.cli.id import get_argument_parser
    from psm_model.cli.id import main as psm_id

    assert get_argument_parser().get_default("engine") == "mujoco"
    short = tmp_path / "short.csv"
    short.write_text("".join(crown.read_text().splitlines(keepends=True)[:11]))
    report = tmp_path / "r.json"
    assert psm_id([str(short), "-o", str(tmp_path / "e.csv"), "--simulate", str(report), "--engine", "model"]) == 0
    assert json.loads(report.read_text())["engine"] == "model"
    capsys.readouterr()
    with pytest.raises(SystemExit) as exit_info:
        psm_id([str(short), "--simulate", str(tmp_path / "x.json"), "--engine", "bullet"])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "invalid choice: 'bullet'" in err and not (tmp_path / "x.json").exists()


def test_without_mujoco_the_default_engine_is_the_model(crown, tmp_path):
    short = tmp_path / "short.csv"
    short.write_text("".join(crown.read_text().splitlines(keepends=True)[:11]))
    code = ("import sys; sys.modules['mujoco'] = None\n"
            "from psm_model.cli.id import get_argument_parser, main\n"
            "assert get_argument_parser().get_default('engine') == 'model'\n"
            f"sys.exit(main([{str(short)!r}, '-o', {str(tmp_path / 'e.csv')!r}, '--simulate', "
            f"{str(tmp_path / 'r.json')!r}]))\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, check=False)
    assert done.returncode == 0, done.stderr
    assert json.loads((tmp_path / "r.json").read_text())["engine"] == "model"


def test_psm_view_replays_the_simulated_joints(crown, tmp_path, capsys, mujoco):
    from psm_model.cli.id import main as psm_id
    from psm_model.cli.view import main as psm_view

    short = tmp_path / "short.csv"
    short.write_text("".join(crown.read_text().splitlines(keepends=True)[:21]))
    simulated = tmp_path / "sim.csv"
    argv = [str(short), "-o", str(tmp_path / "e.csv"), "--simulate", str(tmp_path / "r.json"),
            "--simulated-joints", str(simulated)]
    assert psm_id(argv) == 0, capsys.readouterr().err
    report = json.loads((tmp_path / "r.json").read_text())
    replay = read_joint_trajectory(simulated)
    source = read_joint_trajectory(short)
    assert len(replay.t) == report["feedforward"]["steps"] + 1 and replay.t[-1] == source.t[-1]
    assert_close(replay.q[0], source.q[0], atol=0.0, what="the replay starts at the input's first sample")
    assert np.abs(replay.q - source.q[0]).max() > 0.0  # it moved
    capsys.readouterr()
    assert psm_view([str(simulated), "--html", str(tmp_path / "fall.html")]) == 0, capsys.readouterr().err
    assert (tmp_path / "fall.html").stat().st_size > 10_000
    with pytest.raises(SystemExit) as exit_info:
        psm_id([str(short), "--simulated-joints", str(tmp_path / "x.csv")])
    assert exit_info.value.code == 2 and "--simulated-joints needs --simulate" in capsys.readouterr().err


def test_asking_for_mujoco_without_it_is_one_line(crown, tmp_path):
    short = tmp_path / "short.csv"
    short.write_text("".join(crown.read_text().splitlines(keepends=True)[:11]))
    out = tmp_path / "e.csv"
    code = ("import sys; sys.modules['mujoco'] = None\n"
            "from psm_model.cli.id import main\n"
            f"sys.exit(main([{str(short)!r}, '-o', {str(out)!r}, '--simulate', {str(tmp_path / 'r.json')!r}, "
            "'--engine', 'mujoco']))\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, check=False)
    assert done.returncode == 2, done.stderr
    assert done.stderr.count("\n") == 1 and "needs the mujoco package" in done.stderr and "Traceback" not in done.stderr
    assert not out.exists() and not (tmp_path / "r.json").exists()
    library = ("import sys; sys.modules['mujoco'] = None\n"
               "import numpy as np\n"
               "from psm_model import load_model\n"
               "from psm_model.derivatives import JointReference\n"
               "from psm_model.errors import InvalidValueError\n"
               "from psm_model.simulation import simulate_tracking\n"
               "psm = load_model('simplified')\n"
               "reference = JointReference([0.0, 0.1], np.zeros((2, 7)), np.zeros((2, 7)), np.zeros((2, 7)))\n"
               "try:\n"
               "    simulate_tracking(psm, reference, engine='mujoco')\n"
               "except InvalidValueError as error:\n"
               "    print(error)\n")
    done = subprocess.run([sys.executable, "-c", library], capture_output=True, text=True, timeout=300, check=False)
    assert done.returncode == 0 and "needs the mujoco package" in done.stdout, done.stderr
