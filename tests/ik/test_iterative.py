"""The report's iterative IK: convergence through an independent FK, limits, history, agreement.

The iterative method uses Pinocchio; its answers are checked through the numpy FK of
``PsmGeometry`` (itself checked against the DH table in test_closed_form.py) and against the
closed form.
"""

import numpy as np
import pinocchio as pin
import pytest

from helpers import assert_close
from psm_model import DimensionError, InvalidChoiceError
from psm_model import trajectory
from psm_model.errors import InvalidValueError
from psm_model.ik import (IKStatus, IterativeOptions, geometry_of, pose_residuals, solve_iterative, solve_path,
                          solve_pose)


def _reachable_poses(psm, rng, count, min_insertion):
    q = psm.random_configuration(rng, count)
    q[:, 2] = rng.uniform(min_insertion, psm.upper_limits[2], count)
    return q, psm.forward_kinematics(q)


@pytest.mark.parametrize("model", ["full", "simplified"])
def test_cold_start_pose_ik_converges_over_random_reachable_poses(psm_loader, model, rng):
    psm = psm_loader(model, "400006")
    _, targets = _reachable_poses(psm, rng, 1000, min_insertion=0.02)
    result = solve_iterative(psm, targets[:, :3, 3], targets[:, :3, :3], options=IterativeOptions(warm_start=False))
    assert result.ok, list(result.reasons.items())[:3]
    position, orientation = pose_residuals(geometry_of(psm).forward_kinematics(result.q), targets)
    assert_close(position, 0.0, atol=1e-8, what="position residual [m]")
    assert_close(orientation, 0.0, atol=1e-8, what="orientation residual [rad]")
    assert ((result.q >= psm.lower_limits[:6]) & (result.q <= psm.upper_limits[:6])).all()
    # the same joints as the closed form (up to 2 pi of roll) where the solution is unique
    closed = solve_pose(geometry_of(psm), targets)
    unique = closed.q[:, 2] > 0.03
    difference = result.q - closed.q
    difference[:, 3] = np.mod(difference[:, 3] + np.pi, 2 * np.pi) - np.pi
    assert_close(difference[unique], 0.0, atol=1e-8, what="iterative vs closed-form joints")


def test_every_sample_is_either_exact_or_flagged_over_the_whole_joint_range(full_psm, rng):
    # Insertion below ~17 mm puts the wrist inside the cannula, where a cold start can fail;
    # such samples must be reported, never returned as successes.
    _, targets = _reachable_poses(full_psm, rng, 1000, min_insertion=0.0)
    result = solve_iterative(full_psm, targets[:, :3, 3], targets[:, :3, :3],
                             options=IterativeOptions(warm_start=False))
    assert np.count_nonzero(result.status) <= 10, np.count_nonzero(result.status)
    ok = result.status == IKStatus.OK
    position, orientation = pose_residuals(geometry_of(full_psm).forward_kinematics(result.q), targets)
    assert_close(position[ok], 0.0, atol=1e-8, what="position residual of successes")
    assert_close(orientation[ok], 0.0, atol=1e-8, what="orientation residual of successes")
    for k in np.flatnonzero(~ok):
        assert result.status[k] == IKStatus.NOT_CONVERGED
        assert result.reasons[int(k)].startswith("not converged after")
        assert position[k] > 1e-11 or orientation[k] > 1e-11


def test_position_only_ik_converges_within_the_limits(full_psm, rng):
    _, targets = _reachable_poses(full_psm, rng, 1000, min_insertion=0.0)
    points = targets[:, :3, 3]
    result = solve_iterative(full_psm, points, options=IterativeOptions(warm_start=False))
    assert result.ok, list(result.reasons.items())[:3]
    achieved = geometry_of(full_psm).forward_kinematics(result.q)[:, :3, 3]
    assert_close(achieved, points, atol=1e-8, what="position-only FK")
    assert ((result.q >= full_psm.lower_limits[:6]) & (result.q <= full_psm.upper_limits[:6])).all()
    assert result.mode == "position"
    assert_close(result.orientation_error, 0.0, atol=0, what="no orientation error in position mode")


def test_linear_rows_of_the_jacobian_are_the_reports_analytic_jacobian(full_psm, rng):
    # eq 9: J_a = J_v - [p] J_w from the space (WORLD) Jacobian; the iterative method uses the
    # LOCAL_WORLD_ALIGNED frame Jacobian, whose linear rows must equal it.
    model, data = full_psm.model, full_psm.data
    fid = full_psm.frame_id("tool_tip_link")
    for q in full_psm.random_configuration(rng, 20):
        world = pin.computeFrameJacobian(model, data, q, fid, pin.ReferenceFrame.WORLD)
        p = full_psm.forward_kinematics(q)[:3, 3]
        analytic = world[:3] - pin.skew(p) @ world[3:]
        aligned = pin.computeFrameJacobian(model, data, q, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        assert_close(aligned[:3], analytic, atol=1e-12, what="eq 9 analytic Jacobian")


@pytest.mark.parametrize("name", sorted(trajectory.PATHS))
def test_closed_form_and_iterative_agree_along_the_default_paths(full_psm, name):
    path = trajectory.PATHS[name]()
    closed = solve_path(full_psm, path, method="closed-form")
    iterative = solve_path(full_psm, path, method="iterative")
    assert closed.ok and iterative.ok
    assert_close(iterative.q, closed.q, atol=1e-8, what=f"{name}: iterative vs closed form")
    # warm-started along the path, a handful of iterations per sample
    assert iterative.iterations.mean() < 6
    assert_close(iterative.t, path.t, atol=0, what="times carried over")


def test_history_records_the_convergence(full_psm):
    path = trajectory.crown(samples=50)
    options = IterativeOptions(position_tolerance=1e-12, orientation_tolerance=1e-12)
    result = solve_path(full_psm, path, method="iterative", options=options)
    assert result.ok
    assert len(result.history) == len(path)
    for trace, count in zip(result.history, result.iterations):
        assert len(trace) == count + 1
        assert trace[-1] <= 2e-12
    first = result.history[0]  # cold start from HOME_CONFIGURATION
    assert first[0] > 1e-3 and np.all(np.diff(first) < 0), first


def test_tolerance_and_iteration_cap_are_honoured(full_psm):
    path = trajectory.crown(samples=20)
    loose = solve_path(full_psm, path, method="iterative", options=IterativeOptions(position_tolerance=1e-4,
                                                                                    orientation_tolerance=1e-4))
    assert loose.ok and np.all(loose.position_error <= 1e-4) and np.all(loose.orientation_error <= 1e-4)
    capped = solve_path(full_psm, path, method="iterative",
                        options=IterativeOptions(max_iterations=1, warm_start=False, restarts=0))
    assert not capped.ok
    assert np.all(capped.iterations <= 1)
    assert "not converged after 1 iterations" in capped.reasons[0]


def test_targets_outside_the_limits_are_reported_and_the_iterate_stays_inside(full_psm):
    geometry = geometry_of(full_psm)
    q = np.array([[0.1, 0.2, 0.10, 0.3, 0.2, 0.1], [0.1, 1.2, 0.10, 0.3, 0.2, 0.1]])
    targets = geometry.forward_kinematics(q)
    result = solve_iterative(full_psm, targets[:, :3, 3], targets[:, :3, :3])
    assert result.status.tolist() == [IKStatus.OK, IKStatus.NOT_CONVERGED]
    assert "pitch at its limit" in result.reasons[1]
    assert ((result.q >= full_psm.lower_limits[:6]) & (result.q <= full_psm.upper_limits[:6])).all()
    near = solve_iterative(full_psm, [[0.0, 0.0, -0.0005]])
    assert near.status.tolist() == [IKStatus.NEAR_RCM]
    assert near.reasons[0] == "target 0.5 mm from the RCM (minimum 1 mm)"


def test_the_reports_plain_gradient_far_phase_also_converges(full_psm, rng):
    geometry = geometry_of(full_psm)
    q = np.array([0.0, 0.0, 0.12, 0.0, 0.0, 0.0]) + rng.uniform(-0.3, 0.3, (10, 6)) * [1, 1, 0.1, 1, 1, 1]
    targets = geometry.forward_kinematics(q)
    options = IterativeOptions(far_step="gradient", warm_start=False, max_iterations=3000, restarts=0)
    result = solve_iterative(full_psm, targets[:, :3, 3], targets[:, :3, :3], options=options)
    assert result.ok
    position, orientation = pose_residuals(geometry.forward_kinematics(result.q), targets)
    assert_close(position, 0.0, atol=1e-8, what="gradient far phase: position")
    assert_close(orientation, 0.0, atol=1e-8, what="gradient far phase: orientation")


@pytest.mark.parametrize("options,error", [
    (IterativeOptions(far_step="newton"), InvalidChoiceError),
    (IterativeOptions(position_tolerance=0.0), InvalidValueError),
    (IterativeOptions(max_iterations=0), InvalidValueError),
    (IterativeOptions(damping=-1.0), InvalidValueError),
])
def test_bad_options_raise(full_psm, options, error):
    with pytest.raises(error):
        solve_iterative(full_psm, [[0.0, 0.0, -0.1]], options=options)


def test_bad_targets_raise(full_psm):
    with pytest.raises(InvalidValueError):
        solve_iterative(full_psm, [[0.0, np.nan, -0.1]])
    with pytest.raises(DimensionError):
        solve_iterative(full_psm, [[0.0, 0.0, -0.1]], np.eye(3)[None].repeat(2, axis=0))
    with pytest.raises(InvalidValueError, match="not a rotation"):
        solve_iterative(full_psm, [[0.0, 0.0, -0.1]], np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(InvalidChoiceError):
        solve_path(geometry_of(full_psm), trajectory.crown(samples=5), method="iterative")
    with pytest.raises(InvalidChoiceError):
        solve_path(full_psm, trajectory.crown(samples=5), method="newton")


def test_iterative_ik_works_on_the_official_dvrk_urdf(official_urdf, rng):
    # The closed form refuses this file (its rounded rpy values move the tip by ~1e-5 m);
    # the iterative method only needs Pinocchio's FK and Jacobian.
    from psm_model import PsmModel

    psm = PsmModel.from_urdf(official_urdf, prefix="PSM1_")
    q = psm.random_configuration(rng, 50)
    q[:, 2] = rng.uniform(0.05, 0.2, len(q))
    targets = psm.forward_kinematics(q)
    result = solve_iterative(psm, targets[:, :3, 3], targets[:, :3, :3], options=IterativeOptions(warm_start=False))
    assert result.ok
    position, orientation = pose_residuals(psm.forward_kinematics(result.configurations()), targets)
    assert_close(position, 0.0, atol=1e-8, what="official URDF: position residual")
    assert_close(orientation, 0.0, atol=1e-8, what="official URDF: orientation residual")
