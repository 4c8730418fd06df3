"""The iterative IK on any RobotModel and frame: both PSM backends, other frames, UR5, Panda.

Every answer is checked through the forward kinematics of the *other* backend: a solve on the
Pinocchio-backed PsmModel (its one-call ``computeFrameJacobian`` path) is checked with the
hand-written PoeModel's FK and vice versa (the PoeModel goes through the RobotModel protocol:
``forward_kinematics`` and ``frame_jacobian``). Targets are FK poses of seeded random
configurations, so each is reachable; the solver starts cold (no warm start).
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers import assert_close
from poe.support import ROBOTS, robots_directory

from psm_model import PsmModel
from psm_model.ik import IKStatus, IterativeOptions, solve_iterative, solve_path
from psm_model.ik.iterative import frame_kinematics, is_psm_arm, solved_joints
from psm_model.backends.poe import PoeModel
from psm_model.lie import pose_residuals
from psm_model.backends import load_model

#: FK(IK(x)) must equal x to this [m, rad] (the solver's tolerance is 1e-11).
RESIDUAL = 1e-9
COLD = IterativeOptions(warm_start=False)

_ROBOTS: dict[tuple[str, str], object] = {}


def robot(name: str, backend: str):
    """An example-robot-data robot as a PsmModel ("pinocchio") or a PoeModel ("poe"), cached."""
    key = (name, backend)
    if key not in _ROBOTS:
        path = robots_directory() / ROBOTS[name]
        _ROBOTS[key] = PsmModel.from_urdf(path) if backend == "pinocchio" else PoeModel.from_urdf(path)
    return _ROBOTS[key]


_PSMS: dict[tuple[str, str], object] = {}


def psm(model: str, backend: str):
    """A PSM variant (tool 400006) in one backend, cached."""
    key = (model, backend)
    if key not in _PSMS:
        _PSMS[key] = load_model(model, backend=backend, params="rbe501")
    return _PSMS[key]


def other(backend: str) -> str:
    return "poe" if backend == "pinocchio" else "pinocchio"


def reachable_targets(model, frame, rng, count, min_insertion=None):
    """FK poses (count, 4, 4) of ``frame`` at random configurations within the limits."""
    q = model.random_configuration(rng, count)
    if min_insertion is not None:
        q[:, 2] = rng.uniform(min_insertion, model.upper_limits[2], count)
    return model.forward_kinematics(q, frame)


def check_through(model, result, targets, frame, what):
    """Converged samples reach their targets through ``model``'s FK; the others are flagged."""
    achieved = model.forward_kinematics(result.configurations(), frame)
    position, orientation = pose_residuals(achieved, targets)
    ok = result.status == IKStatus.OK
    assert_close(position[ok], 0.0, atol=RESIDUAL, what=f"{what}: position residual [m]")
    assert_close(orientation[ok], 0.0, atol=RESIDUAL, what=f"{what}: orientation residual [rad]")
    lower, upper = model.lower_limits, model.upper_limits
    configurations = result.configurations()
    assert np.all((configurations >= lower) & (configurations <= upper)), f"{what}: outside the limits"
    for k in np.flatnonzero(~ok):
        assert result.status[k] == IKStatus.NOT_CONVERGED
        assert result.reasons[int(k)].startswith("not converged after")
    return ok


@pytest.mark.parametrize("variant", ["full", "simplified"])
@pytest.mark.parametrize("backend", ["pinocchio", "poe"])
def test_psm_pose_ik_on_either_backend_checked_through_the_other(variant, backend, rng):
    model = psm(variant, backend)
    count = 200 if backend == "pinocchio" else 40  # the numpy backend is ~5x slower per iteration
    targets = reachable_targets(model, "tool_tip_link", rng, count, min_insertion=0.02)
    result = solve_iterative(model, targets[:, :3, 3], targets[:, :3, :3], options=COLD)
    assert result.ok, list(result.reasons.items())[:3]
    assert result.q.shape == (count, 6) and result.joint_names == ("yaw", "pitch", "insertion", "roll",
                                                                    "wrist_pitch", "wrist_yaw")
    check_through(psm(variant, other(backend)), result, targets, "tool_tip_link", f"{variant}/{backend}")


def test_the_two_backends_find_the_same_joints(rng):
    targets = reachable_targets(psm("full", "pinocchio"), "tool_tip_link", rng, 30, min_insertion=0.03)
    answers = [solve_iterative(psm("full", backend), targets[:, :3, 3], targets[:, :3, :3], options=COLD)
               for backend in ("pinocchio", "poe")]
    assert answers[0].ok and answers[1].ok
    difference = answers[0].q - answers[1].q
    difference[:, 3] = np.mod(difference[:, 3] + np.pi, 2 * np.pi) - np.pi
    assert_close(difference, 0.0, atol=1e-8, what="pinocchio vs poe iterative joints")


@pytest.mark.parametrize("backend", ["pinocchio", "poe"])
def test_frame_kinematics_is_the_models_pose_and_jacobian(backend, rng):
    model = psm("full", backend)
    for frame in ("tool_tip_link", "wrist_pitch_link", "insertion_link"):
        evaluate = frame_kinematics(model, frame)
        for q in model.random_configuration(rng, 5):
            rotation, position, jacobian = evaluate(q)
            pose = psm("full", other(backend)).forward_kinematics(q, frame)
            assert_close(rotation, pose[:3, :3], atol=1e-12, what=f"{frame}: rotation")
            assert_close(position, pose[:3, 3], atol=1e-12, what=f"{frame}: position")
            expected = psm("full", other(backend)).frame_jacobian(q, frame, "LOCAL_WORLD_ALIGNED")
            assert_close(jacobian, expected, atol=1e-12, what=f"{frame}: LOCAL_WORLD_ALIGNED Jacobian")


@pytest.mark.parametrize("frame,solved", [
    ("wrist_yaw_link", ("yaw", "pitch", "insertion", "roll", "wrist_pitch", "wrist_yaw")),
    ("wrist_pitch_link", ("yaw", "pitch", "insertion", "roll", "wrist_pitch")),
    ("jaw_link", ("yaw", "pitch", "insertion", "roll", "wrist_pitch", "wrist_yaw", "jaw")),
])
def test_psm_pose_ik_of_another_frame(frame, solved, rng):
    model = psm("full", "pinocchio")
    assert tuple(model.joint_names[j] for j in solved_joints(model, frame)) == solved
    targets = reachable_targets(model, frame, rng, 100, min_insertion=0.03)
    if frame == "wrist_pitch_link":  # five joints cannot place a 6-DoF pose: solve its position
        result = solve_iterative(model, targets[:, :3, 3], options=COLD, frame=frame)
        achieved = psm("full", "poe").forward_kinematics(result.configurations(), frame)[:, :3, 3]
        assert result.ok, list(result.reasons.items())[:3]
        assert_close(achieved, targets[:, :3, 3], atol=RESIDUAL, what=f"{frame}: position residual [m]")
    else:
        result = solve_iterative(model, targets[:, :3, 3], targets[:, :3, :3], options=COLD, frame=frame)
        assert np.count_nonzero(result.status) <= 1, list(result.reasons.items())[:3]
        check_through(psm("full", "poe"), result, targets, frame, frame)
    assert result.joint_names == solved and result.q.shape == (100, len(solved))
    assert result.configurations().shape == (100, model.nq)


@pytest.mark.parametrize("name,frame,columns", [
    ("ur5", "tool0", 6),
    ("panda", "panda_hand_tcp", 7),     # the finger does not move the hand
    ("panda", "panda_leftfinger", 8),   # ... but moves the finger (a prismatic mimic pair)
])
@pytest.mark.parametrize("backend", ["pinocchio", "poe"])
def test_pose_ik_on_other_robots_checked_through_the_other_backend(name, frame, columns, backend, rng):
    model = robot(name, backend)
    assert not is_psm_arm(model)
    count = 100 if backend == "pinocchio" else 25
    targets = reachable_targets(model, frame, rng, count)
    result = solve_iterative(model, targets[:, :3, 3], targets[:, :3, :3], options=COLD, frame=frame)
    assert result.q.shape == (count, columns)
    assert result.configurations().shape == (count, model.nq)
    ok = check_through(robot(name, other(backend)), result, targets, frame, f"{name}/{frame}/{backend}")
    # from a cold start with four random restarts ~98 % converge (measured on 200 poses);
    # the rest are flagged with their reason, never returned as successes
    assert ok.mean() >= 0.9, list(result.reasons.items())[:3]


def test_unsolved_joints_keep_the_seed(rng):
    model = robot("panda", "pinocchio")
    seed = model.random_configuration(rng)
    targets = reachable_targets(model, "panda_hand_tcp", rng, 10)
    result = solve_iterative(model, targets[:, :3, 3], targets[:, :3, :3], q_previous=seed, frame="panda_hand_tcp")
    finger = model.joint_index("panda_finger_joint1")
    assert result.columns.tolist() == list(range(7))
    assert_close(result.configurations()[:, finger], seed[finger], atol=0, what="finger held at the seed")


def test_random_restarts_are_reproducible(rng):
    model = robot("ur5", "pinocchio")
    targets = reachable_targets(model, "tool0", rng, 40)
    options = IterativeOptions(warm_start=False, max_iterations=15)  # force restarts
    first = solve_iterative(model, targets[:, :3, 3], targets[:, :3, :3], options=options, frame="tool0")
    again = solve_iterative(model, targets[:, :3, 3], targets[:, :3, :3], options=options, frame="tool0")
    assert (first.iterations > options.max_iterations).any()  # some samples were restarted
    assert_close(again.q, first.q, atol=0, what="same restart_seed, same answers")
    assert again.status.tolist() == first.status.tolist()


def test_a_target_at_a_robots_base_origin_is_not_refused_as_near_the_rcm():
    # the RCM refusal is the PSM's (its world origin is the RCM); a UR5 target there is
    # merely iterated (and, being inside the base, not reached)
    model = robot("ur5", "pinocchio")
    result = solve_iterative(model, [[0.0, 0.0, 0.0005]], frame="tool0")
    assert result.status.tolist() == [IKStatus.NOT_CONVERGED]
    assert "RCM" not in result.reasons[0]


def test_solve_path_runs_the_iterative_method_on_the_numpy_backend(rng):
    from psm_model import trajectory

    path = trajectory.crown(samples=40)
    closed = solve_path(psm("full", "pinocchio"), path)
    iterative = solve_path(psm("full", "poe"), path, method="iterative")
    assert closed.ok and iterative.ok
    assert_close(iterative.q, closed.q, atol=1e-8, what="poe iterative vs closed form along the crown")


def test_a_prefixed_psm_urdf_is_still_a_psm(official_urdf, rng):
    # the official dVRK file names its joints PSM1_yaw ...: the RCM refusal and the aimed
    # restart seeds still apply, and the tip frame is found without its prefix
    model = PsmModel.from_urdf(official_urdf, prefix="PSM1_")
    assert is_psm_arm(model)
    near = solve_iterative(model, [[0.0, 0.0, -0.0005]])
    assert near.status.tolist() == [IKStatus.NEAR_RCM]
    targets = reachable_targets(model, "tool_tip_link", rng, 20, min_insertion=0.05)
    result = solve_iterative(model, targets[:, :3, 3], targets[:, :3, :3], options=COLD)
    assert result.ok and result.joint_names[:3] == ("yaw", "pitch", "insertion")
    achieved = model.forward_kinematics(result.configurations(), "PSM1_tool_tip_link")
    position, orientation = pose_residuals(achieved, targets)
    assert_close(position, 0.0, atol=RESIDUAL, what="official URDF: position [m]")
    assert_close(orientation, 0.0, atol=RESIDUAL, what="official URDF: orientation [rad]")
