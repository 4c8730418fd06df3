"""Closed-form IK: geometry measured from the model, FK(IK(x)) = x, branches, singularities, limits.

References: Pinocchio's forward kinematics (``PsmModel.forward_kinematics``) and the
independent modified-DH table in ``tests/dh_reference.py``.
"""

import numpy as np
import pytest

from dh_reference import TOOL_SHAFT, dh_tip
from helpers import assert_close
from psm_model import DescriptionError, DimensionError, PsmModel, UnreachableError
from psm_model.ik import IKStatus, PsmGeometry, geometry_of, pose_residuals, solve_pose, solve_position

VARIANTS = [(model, tool) for model in ("full", "simplified") for tool in ("400006", "420006")]
L_RCC = 0.4318


@pytest.mark.parametrize("model,tool", VARIANTS)
def test_geometry_measured_from_the_model_matches_the_dh_table(psm_loader, model, tool, rng):
    psm = psm_loader(model, tool)
    geometry = PsmGeometry.from_model(psm)
    assert_close(geometry.shaft_offset, TOOL_SHAFT[tool] - L_RCC, atol=1e-12, what="shaft offset")
    assert_close(geometry.pitch_to_yaw, 0.0091, atol=1e-12, what="L_pitch2yaw")
    assert_close(geometry.yaw_to_tip, 0.0102, atol=1e-12, what="L_yaw2CtrlPnt")
    assert_close(geometry.lower_limits, psm.lower_limits[:6], atol=0, what="lower limits")
    assert_close(geometry.upper_limits, psm.upper_limits[:6], atol=0, what="upper limits")
    q = psm.random_configuration(rng, 200)
    fk = geometry.forward_kinematics(q[:, :6])
    assert_close(fk, np.array([dh_tip(qk, tool) for qk in q]), atol=1e-12, what="numpy FK vs DH table")
    assert_close(fk, psm.forward_kinematics(q), atol=1e-12, what="numpy FK vs Pinocchio")


def test_geometry_refuses_a_model_whose_chain_differs(official_urdf):
    # The official URDF rounds its rpy values to 1.5708: its tip differs from the DH chain by ~1e-5.
    psm = PsmModel.from_urdf(official_urdf, prefix="PSM1_")
    with pytest.raises(DescriptionError, match="differ from the PSM chain"):
        PsmGeometry.from_model(psm)
    loose = PsmGeometry.from_model(psm, tolerance=1e-4)
    assert_close(loose.pitch_to_yaw, 0.0091, atol=1e-6, what="official L_pitch2yaw")


@pytest.mark.parametrize("model,tool", VARIANTS)
def test_fk_of_ik_is_the_target_over_random_reachable_poses(psm_loader, model, tool, rng):
    psm = psm_loader(model, tool)
    q = psm.random_configuration(rng, 2000)
    targets = psm.forward_kinematics(q)
    result = solve_pose(geometry_of(psm), targets, path=False)
    assert result.ok, list(result.reasons.items())[:3]
    achieved = psm.forward_kinematics(result.configurations())
    position, orientation = pose_residuals(achieved, targets)
    assert_close(position, 0.0, atol=1e-12, what="position residual [m] (Pinocchio FK)")
    assert_close(orientation, 0.0, atol=1e-10, what="orientation residual [rad]")
    assert_close(result.position_error, position, atol=1e-14, what="solver's own position residual")
    inside = (result.q >= psm.lower_limits[:6]) & (result.q <= psm.upper_limits[:6])
    assert inside.all(), result.q[~inside.all(axis=1)][:3]
    # Where the solution is unique (wrist-yaw point clear of the cannula), it is the sampled one,
    # up to a 2 pi turn of roll.
    unique = q[:, 2] > 0.03
    difference = result.q - q[:, :6]
    difference[:, 3] = np.mod(difference[:, 3] + np.pi, 2 * np.pi) - np.pi
    assert_close(difference[unique], 0.0, atol=1e-9, what="recovered joints")


def test_single_pose_fast_path_equals_the_batch(full_psm, rng):
    geometry = geometry_of(full_psm)
    q = full_psm.random_configuration(rng, 300)
    targets = full_psm.forward_kinematics(q)
    batch = solve_pose(geometry, targets, path=False)
    single = np.array([solve_pose(geometry, pose).q[0] for pose in targets])
    assert_close(single, batch.q, atol=1e-13, what="single-pose vs batch joints")
    one = solve_pose(geometry, targets[5])
    assert_close(one.position_error, batch.position_error[5], atol=1e-15, what="single-pose residual")
    assert_close(one.orientation_error, batch.orientation_error[5], atol=1e-13, what="single-pose residual")


def test_small_insertion_takes_the_wrist_branch_within_the_limits(full_psm, rng):
    # Below 15.6 mm insertion (tool 400006) a second wrist solution exists; whichever is
    # returned must be exact and within the limits.
    q = full_psm.random_configuration(rng, 2000)
    q[:, 2] = rng.uniform(0.0, 0.016, len(q))
    targets = full_psm.forward_kinematics(q)
    result = solve_pose(geometry_of(full_psm), targets, path=False)
    assert result.ok
    position, orientation = pose_residuals(full_psm.forward_kinematics(result.configurations()), targets)
    assert_close(position, 0.0, atol=1e-12, what="position residual")
    assert_close(orientation, 0.0, atol=1e-10, what="orientation residual")
    # with the sampled joints as the previous sample, the nearest branch is the sampled one
    for k in range(0, 2000, 97):
        again = solve_pose(geometry_of(full_psm), targets[k], q_previous=q[k])
        assert_close(again.q[0], q[k, :6], atol=1e-8, what=f"branch nearest the previous sample {k}")


@pytest.mark.parametrize("wrist_pitch", [0.3, -0.8])
def test_wrist_singularity_wrist_yaw_point_on_its_axis_through_the_rcm(full_psm, wrist_pitch):
    geometry = geometry_of(full_psm)
    # P6 on the wrist-yaw axis line through the RCM when (q3 + shaft_offset) cos(q5) = -pitch_to_yaw
    insertion = -geometry.pitch_to_yaw / np.cos(wrist_pitch) - geometry.shaft_offset
    q = np.array([0.2, -0.3, insertion, 0.4, wrist_pitch, 0.5])
    target = geometry.forward_kinematics(q)
    previous = q + 1e-3
    result = solve_pose(geometry, target[None], q_previous=previous)
    assert result.ok
    assert_close(geometry.forward_kinematics(result.q[0]), target, atol=1e-12, what="FK at the singularity")
    assert_close(result.q[0], q, atol=1e-2, what="free parameter kept from the previous sample")
    cold = solve_pose(geometry, target)
    assert_close(geometry.forward_kinematics(cold.q[0]), target, atol=1e-12, what="FK without a previous sample")


def test_wrist_pitch_point_at_the_rcm_keeps_the_previous_wrist_pitch(full_psm):
    geometry = geometry_of(full_psm)
    q = np.array([0.1, 0.2, -geometry.shaft_offset, -0.7, 0.6, -0.2])
    target = geometry.forward_kinematics(q)
    result = solve_pose(geometry, target[None], q_previous=q)
    assert result.ok
    assert_close(geometry.forward_kinematics(result.q[0]), target, atol=1e-12, what="FK with P5 at the RCM")
    assert_close(result.q[0], q, atol=1e-9, what="joints with P5 at the RCM")


def test_roll_stays_on_the_branch_nearest_the_previous_sample(full_psm):
    geometry = geometry_of(full_psm)
    q = np.tile([0.2, -0.1, 0.12, 0.0, 0.3, -0.2], (60, 1))
    q[:, 3] = np.linspace(2.0, 4.4, 60)  # passes pi: the principal value would jump by 2 pi
    result = solve_pose(geometry, geometry.forward_kinematics(q), path=True)
    assert_close(result.q, q, atol=1e-10, what="roll continuous through pi")
    independent = solve_pose(geometry, geometry.forward_kinematics(q))  # each roll principal
    assert_close(independent.q[:, 3], np.where(q[:, 3] > np.pi, q[:, 3] - 2 * np.pi, q[:, 3]), atol=1e-10,
                 what="independent poses: principal roll")
    backwards = solve_pose(geometry, geometry.forward_kinematics(q[::-1]), q_previous=q[-1], path=True)
    assert_close(backwards.q, q[::-1], atol=1e-10, what="roll from q_previous")
    # beyond the roll limit (4.538) the branch jumps by 2 pi, exactly and within the limits
    q[:, 3] = np.linspace(4.0, 5.0, 60)
    jumped = solve_pose(geometry, geometry.forward_kinematics(q), q_previous=q[0], path=True)
    assert jumped.ok
    expected = np.where(q[:, 3] > geometry.upper[3], q[:, 3] - 2 * np.pi, q[:, 3])
    assert_close(jumped.q[:, 3], expected, atol=1e-10, what="roll jumps only where the limit forces it")
    # without a previous sample the path starts on the principal value and stays continuous
    principal = solve_pose(geometry, geometry.forward_kinematics(q), path=True)
    assert_close(principal.q[:, 3], q[:, 3] - 2 * np.pi, atol=1e-10, what="principal start, continuous")


def test_targets_needing_joints_outside_the_limits_are_reported_not_clamped(full_psm):
    geometry = geometry_of(full_psm)
    q = np.array([
        [0.1, 0.2, 0.10, 0.3, 0.2, 0.1],    # fine
        [0.1, 1.10, 0.10, 0.3, 0.2, 0.1],   # pitch beyond 0.925
        [0.1, 0.2, 0.26, 0.3, 0.2, 0.1],    # insertion beyond 0.24
        [0.1, 0.2, 0.10, 0.3, 1.45, 0.1],   # wrist pitch beyond 1.396
        [-1.7, 0.2, 0.10, 0.3, 0.2, -1.5],  # yaw and wrist yaw beyond their limits
    ])
    targets = geometry.forward_kinematics(q)
    result = solve_pose(geometry, targets)
    assert result.status.tolist() == [IKStatus.OK, IKStatus.JOINT_LIMIT, IKStatus.INSERTION_LIMIT,
                                      IKStatus.JOINT_LIMIT, IKStatus.JOINT_LIMIT]
    assert_close(result.q, q, atol=1e-10, what="exact, unclamped solutions")
    assert "pitch 1.1 rad outside" in result.reasons[1]
    assert "insertion 0.26 m outside 0..0.24" in result.reasons[2]
    assert "wrist_pitch 1.45" in result.reasons[3]
    assert "yaw -1.7" in result.reasons[4] and "wrist_yaw -1.5" in result.reasons[4]
    with pytest.raises(UnreachableError) as caught:
        result.raise_for_status()
    assert caught.value.rows == [1, 2, 3, 4]
    assert "4 of 5 targets unreachable" in str(caught.value)


def test_targets_within_a_millimetre_of_the_rcm_are_refused(full_psm):
    geometry = geometry_of(full_psm)
    target = np.eye(4)
    target[:3, :3] = [[0, 1, 0], [1, 0, 0], [0, 0, -1]]
    target[:3, 3] = [0.0, 0.0004, -0.0005]
    result = solve_pose(geometry, target)
    assert result.status.tolist() == [IKStatus.NEAR_RCM]
    assert result.reasons[0] == "target 0.64 mm from the RCM (minimum 1 mm)"
    far = solve_pose(geometry, geometry.forward_kinematics([0, 0, 0.0047, 0, 0, 0]))  # 1.0 mm
    assert far.ok


@pytest.mark.parametrize("bad,match", [
    (np.zeros((3, 4)), "shape"),
    (np.full((4, 4), np.nan), "non-finite"),
    (np.diag([2.0, 1.0, 1.0, 1.0]), "not a rotation"),
    (np.diag([1.0, 1.0, -1.0, 1.0]), "not a rotation"),
])
def test_malformed_targets_raise(full_psm, bad, match):
    with pytest.raises(DimensionError, match=match):
        solve_pose(geometry_of(full_psm), bad)
    with pytest.raises(DimensionError, match=match):
        solve_pose(geometry_of(full_psm), np.stack([np.eye(4), bad]) if bad.shape == (4, 4) else bad[None])


def test_position_only_closed_form_points_the_straight_tool(full_psm, rng):
    geometry = geometry_of(full_psm)
    q = full_psm.random_configuration(rng, 500)
    q[:, 2] = rng.uniform(0.01, 0.24, len(q))
    points = full_psm.forward_kinematics(q)[:, :3, 3]
    result = solve_position(geometry, points)
    reachable = result.status == IKStatus.OK
    assert reachable.mean() > 0.5
    achieved = full_psm.forward_kinematics(result.configurations())[:, :3, 3]
    assert_close(achieved[reachable], points[reachable], atol=1e-12, what="position-only FK")
    assert_close(result.q[:, 4:], 0.0, atol=0, what="straight wrist")
    # the others need a joint outside its limits with the wrist straight, and say which
    assert all("outside" in result.reasons[int(k)] for k in np.flatnonzero(~reachable))
