"""The iterative IK's named steps: eq 10, the gradient step, limits, stagnation, seeds, checks.

Each step is checked against an independent formula (the push-through form of eq 10, the
pseudo-inverse, the line minimum of the linearised error) or through the model's FK.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers import assert_close

from psm_model.errors import (
    DimensionError,
    InvalidValueError,
    UnknownFrameError,
    UnknownJointError,
)
from psm_model.ik import (
    HOME_CONFIGURATION,
    IKStatus,
    IterativeOptions,
    iterative,
    solve_iterative,
)
from psm_model.ik.iterative import (
    MAX_ITERATIONS,
    MAX_ITERATIONS_LIMIT,
    STALL_DECREASE,
    Attempt,
    build_problem,
    default_configuration,
    dls_step,
    failure_reason,
    gradient_step,
    projected_dls_step,
    restart_seeds,
    solved_joints,
    start_configuration,
)


@pytest.mark.parametrize("rows,columns", [(6, 6), (3, 6), (6, 7)])
def test_dls_step_is_the_damped_least_squares_minimiser(rows, columns, rng):
    for _ in range(20):
        jacobian = rng.normal(size=(rows, columns))
        error = rng.normal(size=rows)
        damping = 10.0 ** rng.uniform(-3, 0)
        step = dls_step(jacobian, error, damping ** 2 * np.eye(rows))
        # eq 10 is the minimiser of |J dq - e|^2 + l^2 |dq|^2: the least-squares solution of the
        # stacked system [J; l I] dq = [e; 0] (solved here by SVD, not by normal equations)
        stacked = np.vstack([jacobian, damping * np.eye(columns)])
        expected = np.linalg.lstsq(stacked, np.concatenate([error, np.zeros(columns)]), rcond=None)[0]
        assert_close(step, expected, atol=1e-9, rtol=1e-9, what="eq 10 step vs the damped least squares")


def test_dls_step_without_damping_on_a_singular_jacobian_is_the_pseudo_inverse(rng):
    jacobian = rng.normal(size=(6, 6))
    jacobian[:, 5] = jacobian[:, 4]          # rank 5: J J^T is singular, Cholesky fails
    error = rng.normal(size=6)
    step = dls_step(jacobian, error, np.zeros((6, 6)))
    assert_close(step, np.linalg.pinv(jacobian) @ error, atol=1e-8, what="lambda = 0 on a rank-5 Jacobian")
    square = rng.normal(size=(6, 6))
    assert_close(square @ dls_step(square, error, np.zeros((6, 6))), error, atol=1e-10, what="Newton step solves J dq = e")


def test_gradient_step_has_the_cauchy_length(rng):
    for _ in range(20):
        jacobian = rng.normal(size=(6, 6))
        error = rng.normal(size=6)
        free = np.full(6, -np.inf), np.full(6, np.inf)
        step = gradient_step(jacobian, error, np.zeros(6), *free)
        assert_close(step / np.linalg.norm(step), jacobian.T @ error / np.linalg.norm(jacobian.T @ error),
                     atol=1e-12, what="direction J^T e")
        residual = error - jacobian @ step  # at the line minimum the residual is orthogonal to J step
        assert_close(residual @ (jacobian @ step), 0.0, atol=1e-10, what="line-minimum condition")
        for scale in (0.9, 1.1):
            assert np.linalg.norm(error - scale * jacobian @ step) > np.linalg.norm(residual)


def test_joints_on_a_limit_pushed_outwards_do_not_move(rng):
    jacobian = rng.normal(size=(6, 6))
    error = rng.normal(size=6)
    shift = 1e-4 * np.eye(6)
    free_step = dls_step(jacobian, error, shift)
    j = int(np.argmax(np.abs(free_step)))
    lower, upper = np.full(6, -1.0), np.full(6, 1.0)
    q = np.zeros(6)
    q[j] = -1.0 if free_step[j] < 0 else 1.0      # on the limit the free step pushes through
    step = projected_dls_step(jacobian, error, shift, q, lower, upper)
    assert step[j] == 0.0
    reduced = np.delete(jacobian, j, axis=1)
    assert_close(np.delete(step, j), dls_step(reduced, error, shift), atol=1e-12, what="the other joints' step")
    # inside the limits nothing is removed
    assert_close(projected_dls_step(jacobian, error, shift, np.zeros(6), lower, upper), free_step, atol=0,
                 what="no blocked joint")
    direction = jacobian.T @ error
    q = np.where(direction < 0, -1.0, 1.0) * (np.arange(6) == j)   # joint j on the limit g pushes through
    gradient = gradient_step(jacobian, error, q, lower, upper)
    assert gradient[j] == 0.0 and np.all(gradient[np.arange(6) != j] != 0.0)


def test_an_unreachable_target_stops_on_stagnation_with_its_reason(full_psm):
    target = [[0.0, 0.0, -0.5]]     # 0.5 m below the RCM: insertion (<= 0.24 m) cannot reach it
    result = solve_iterative(full_psm, target)
    assert result.status.tolist() == [IKStatus.NOT_CONVERGED]
    reason = result.reasons[0]
    assert "insertion at its limit" in reason
    assert f"best attempt stalled (|e| fell less than 0.1% in {iterative.STALL_ITERATIONS} iterations)" in reason
    attempts = 1 + IterativeOptions().restarts
    assert result.iterations[0] < attempts * MAX_ITERATIONS / 2
    assert len(result.history[0]) == result.iterations[0] + attempts  # each attempt's trace starts at its seed
    # without the stagnation stop every attempt runs to the cap
    capped = solve_iterative(full_psm, target, options=IterativeOptions(stall_iterations=0))
    assert capped.iterations.tolist() == [attempts * MAX_ITERATIONS]
    assert capped.reasons[0].endswith(f"best attempt reached the iteration cap ({MAX_ITERATIONS})")
    assert_close(capped.position_error, result.position_error, atol=1e-9, what="same error either way [m]")


def test_stagnation_is_measured_over_the_window(full_psm, rng):
    # a tolerance below round-off: the error stops falling at ~1e-16 and the attempt stalls
    q = np.array([0.2, -0.3, 0.15, 0.4, 0.3, -0.2, 0.0])
    target = full_psm.forward_kinematics(q)
    window = 12
    options = IterativeOptions(position_tolerance=1e-30, orientation_tolerance=1e-30, restarts=0,
                               stall_iterations=window)
    result = solve_iterative(full_psm, target[:3, 3], target[:3, :3], options=options)
    assert result.status.tolist() == [IKStatus.NOT_CONVERGED] and "stalled" in result.reasons[0]
    trace = result.history[0]
    assert len(trace) == result.iterations[0] + 1 < MAX_ITERATIONS
    # the last `window` iterations did not improve on the best before them by STALL_DECREASE ...
    before = trace[:-window].min()
    assert trace[-window:].min() >= before * (1 - STALL_DECREASE)
    assert trace[-1] < 1e-13                # ... at round-off, the answer is exact
    assert_close(result.position_error, 0.0, atol=1e-14, what="stalled at round-off [m]")


def test_iteration_cap_constants_and_option_domains(full_psm):
    assert IterativeOptions().max_iterations == MAX_ITERATIONS
    assert IterativeOptions(max_iterations=MAX_ITERATIONS_LIMIT).check().max_iterations == MAX_ITERATIONS_LIMIT
    for bad in ({"max_iterations": MAX_ITERATIONS_LIMIT + 1}, {"max_iterations": 2.5}, {"max_iterations": True},
                {"stall_iterations": -1}, {"restarts": 1.5}, {"orientation_tolerance": np.inf},
                {"gradient_threshold": -0.1}, {"damping": np.nan}, {"restart_seed": 0.5}):
        with pytest.raises(InvalidValueError):
            IterativeOptions(**bad).check()


def test_explicit_joints_hold_the_others_at_the_seed(full_psm, rng):
    seed = np.array([0.0, 0.0, 0.12, 0.5, 0.6, -0.4])      # the wrist bent and held there
    q = np.column_stack([rng.uniform(-0.5, 0.5, (20, 2)), rng.uniform(0.05, 0.2, 20), np.tile(seed[3:], (20, 1)),
                         np.zeros(20)])
    points = full_psm.forward_kinematics(q)[:, :3, 3]
    result = solve_iterative(full_psm, points, q_previous=seed, joints=["yaw", "pitch", "insertion"],
                             options=IterativeOptions(warm_start=False))
    assert result.ok and result.q.shape == (20, 3) and result.joint_names == ("yaw", "pitch", "insertion")
    configurations = result.configurations(jaw=0.3)
    assert_close(configurations[:, 3:6], seed[3:], atol=0, what="held wrist joints")
    assert_close(configurations[:, 6], 0.3, atol=0, what="the jaw argument")
    assert_close(configurations[:, :3], q[:, :3], atol=1e-8, what="unique yaw, pitch, insertion")
    assert_close(full_psm.forward_kinematics(configurations)[:, :3, 3], points, atol=1e-9, what="FK of the answer")


def test_joint_and_frame_names_are_checked(full_psm):
    with pytest.raises(UnknownJointError):
        solved_joints(full_psm, joints=["yaw", "elbow"])
    with pytest.raises(InvalidValueError, match="twice"):
        solved_joints(full_psm, joints=["yaw", "yaw"])
    with pytest.raises(InvalidValueError):
        solved_joints(full_psm, joints=[])
    with pytest.raises(UnknownFrameError):
        solve_iterative(full_psm, [[0.0, 0.0, -0.1]], frame="no_such_link")
    with pytest.raises(InvalidValueError, match="no joint of the model moves"):
        solve_iterative(full_psm, [[0.0, 0.0, -0.1]], frame="rcm_link")


def test_seeds_and_their_checks(full_psm):
    solved = solved_joints(full_psm)
    home = default_configuration(full_psm)
    assert_close(home, [*HOME_CONFIGURATION, 0.0], atol=0, what="PSM default seed")
    arm = np.array([0.1, 0.2, 0.1, 0.3, 0.2, 0.1])
    assert_close(start_configuration(full_psm, solved, arm), [*arm, 0.0], atol=0, what="(6,) seed")
    assert_close(start_configuration(full_psm, solved, [*arm, 0.5]), [*arm, 0.5], atol=0, what="(7,) seed")
    assert_close(start_configuration(full_psm, solved, [0, 5.0, 0.1, 0, 0, 0])[1], full_psm.upper_limits[1],
                 atol=0, what="seed clipped into the limits")
    with pytest.raises(DimensionError):
        start_configuration(full_psm, solved, np.zeros(5))
    with pytest.raises(InvalidValueError):
        start_configuration(full_psm, solved, [0, np.nan, 0.1, 0, 0, 0])


def test_psm_restart_seeds_aim_the_shaft_at_the_target(full_psm, rng):
    problem = build_problem(full_psm, solved_joints(full_psm), IterativeOptions().check(), pose_mode=True)
    start = default_configuration(full_psm)
    for target in rng.uniform([-0.05, -0.05, -0.2], [0.05, 0.05, -0.05], (10, 3)):
        seeds = restart_seeds(problem, full_psm, start, target, 4)
        assert_close([seed[3] for seed in seeds], [0.0, np.pi / 2, -np.pi / 2, np.pi], atol=0, what="rolls")
        for seed in seeds:
            assert_close(seed[4:6], 0.0, atol=0, what="wrist straight")
            tip = full_psm.forward_kinematics(seed)[:3, 3]   # on the shaft axis, through the RCM
            assert_close(tip / np.linalg.norm(tip), target / np.linalg.norm(target), atol=1e-12,
                         what="shaft pointed at the target")


def test_failure_reason_names_the_errors_limits_and_stop(full_psm):
    problem = build_problem(full_psm, solved_joints(full_psm), IterativeOptions().check(), pose_mode=True)
    q = default_configuration(full_psm)
    q[1] = full_psm.upper_limits[1]
    q[2] = full_psm.upper_limits[2]
    attempt = Attempt(q=q, converged=False, iterations=40, position_error2=0.01 ** 2, orientation_error2=0.2 ** 2,
                      stop="stalled")
    assert failure_reason(problem, attempt, 120, pose_mode=True) == (
        "not converged after 120 iterations (position error 0.01 m, orientation error 0.2 rad); pitch, insertion "
        f"at their limits; best attempt stalled (|e| fell less than 0.1% in {iterative.STALL_ITERATIONS} iterations)")
