"""Trajectories: eq 19 boundary conditions, path shapes, rates by finite differences, reachability."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from helpers import assert_close
from psm_model import DimensionError, InvalidChoiceError, InvalidValueError
from psm_model import trajectory
from psm_model.ik import IKStatus, solve_path


def _central_difference(values, t):
    return (values[2:] - values[:-2]) / (t[2:] - t[:-2])[:, None]


def test_quintic_meets_all_six_boundary_conditions(rng):
    start, end = rng.uniform(-1, 1, 4), rng.uniform(-1, 1, 4)
    v0, vf, a0, af = (rng.uniform(-2, 2, 4) for _ in range(4))
    t0, tf = 0.7, 2.9
    coefficients = trajectory.quintic_coefficients(t0, tf, start, end, v0, vf, a0, af)
    position, velocity, acceleration = trajectory.evaluate_quintic(coefficients, [t0, tf])
    assert_close(position, [start, end], atol=1e-12, what="boundary positions")
    assert_close(velocity, [v0, vf], atol=1e-11, what="boundary velocities")
    assert_close(acceleration, [a0, af], atol=1e-10, what="boundary accelerations")
    # the rates are the derivatives of the position
    t = np.linspace(t0, tf, 2001)
    p, v, a = trajectory.evaluate_quintic(coefficients, t)
    assert_close(v[1:-1], _central_difference(p, t), atol=1e-5, what="velocity vs d/dt position")
    assert_close(a[1:-1], _central_difference(v, t), atol=1e-4, what="acceleration vs d/dt velocity")


def test_joint_quintic_and_time_scaling(rng):
    q0, q1 = rng.uniform(-1, 1, 7), rng.uniform(-1, 1, 7)
    path = trajectory.joint_quintic(q0, q1, duration=3.0, samples=31, start_velocity=0.5, end_acceleration=-1.0)
    assert_close(path.t[[0, -1]], [0.0, 3.0], atol=0, what="times")
    assert_close(path.q[[0, -1]], [q0, q1], atol=1e-12, what="joint end points")
    assert_close(path.velocity[[0, -1]], [np.full(7, 0.5), np.zeros(7)], atol=1e-11, what="joint end velocities")
    assert_close(path.acceleration[[0, -1]], [np.zeros(7), np.full(7, -1.0)], atol=1e-10, what="end accelerations")
    t, s, s_dot, s_ddot = trajectory.time_scaling(101, 2.0)
    assert_close([s[0], s[-1], s_dot[0], s_dot[-1], s_ddot[0], s_ddot[-1]], [0, 1, 0, 0, 0, 0], atol=1e-12,
                 what="rest-to-rest scaling")
    assert np.all(np.diff(s) > 0)
    assert_close(s[50], 0.5, atol=1e-12, what="symmetric scaling")


def test_crown_shape_rates_and_presets():
    path = trajectory.crown(samples=20001, duration=8.0)
    x, y, z = path.position.T
    theta = np.arctan2(y, x)
    assert_close(np.hypot(x, y), 0.04, atol=1e-12, what="crown radius")
    assert_close(z, 0.02 * np.sin(3 * theta) - 0.10, atol=1e-12, what="crown height")
    assert_close(path.position[0], [-0.04, 0.0, -0.10], atol=1e-12, what="starts at theta = -pi")
    assert_close(path.velocity[[0, -1]], 0.0, atol=1e-12, what="rest to rest")
    assert_close(path.velocity[1:-1], _central_difference(path.position, path.t), atol=1e-6, what="velocity")
    assert_close(path.acceleration[1:-1], _central_difference(path.velocity, path.t), atol=1e-5, what="accel")
    assert_close(path.rotation, np.broadcast_to(trajectory.HOME_ORIENTATION, (20001, 3, 3)), atol=0,
                 what="fixed home orientation")
    report = trajectory.crown(preset="report", timing="uniform", samples=9)
    theta = np.linspace(-np.pi, np.pi, 9)
    assert_close(report.position, np.column_stack([0.1 * np.cos(theta), 0.1 * np.sin(theta),
                                                   0.05 * np.sin(3 * theta) - 0.1]), atol=1e-15,
                 what="report crown, uniform theta")
    assert_close(report.velocity[:, 2], 0.05 * 3 * np.cos(3 * theta) * 2 * np.pi / 10.0, atol=1e-12,
                 what="uniform-timing rate")
    custom = trajectory.crown(samples=3, radius=0.02, amplitude=0.0, depth=0.05, center=(0.01, -0.01))
    assert_close(custom.position[:, 2], -0.05, atol=1e-15, what="custom depth")
    assert_close(np.hypot(custom.position[:, 0] - 0.01, custom.position[:, 1] + 0.01), 0.02, atol=1e-15,
                 what="custom radius and centre")


def test_circle_and_line_shapes():
    circle = trajectory.circle(samples=20001, radius=0.02, center=(0.01, 0.0, -0.09), normal=(0, 1, 1))
    offset = circle.position - [0.01, 0.0, -0.09]
    assert_close(np.linalg.norm(offset, axis=1), 0.02, atol=1e-12, what="circle radius")
    assert_close(offset @ (np.array([0, 1, 1]) / np.sqrt(2)), 0.0, atol=1e-12, what="circle plane")
    assert_close(circle.position[0], circle.position[-1], atol=1e-12, what="closed circle")
    assert_close(circle.velocity[1:-1], _central_difference(circle.position, circle.t), atol=1e-6,
                 what="circle velocity")
    line = trajectory.line(samples=101)
    start, end = np.array([-0.03, -0.02, -0.08]), np.array([0.03, 0.02, -0.12])
    fraction = (line.position - start) @ (end - start) / np.dot(end - start, end - start)
    assert_close(line.position, start + fraction[:, None] * (end - start), atol=1e-15, what="straight line")
    assert_close(line.position[[0, -1]], [start, end], atol=1e-15, what="line end points")
    assert_close(line.velocity[[0, -1]], 0.0, atol=1e-12, what="line from rest to rest")


def test_cartesian_quintic_turns_on_the_geodesic():
    r0 = trajectory.HOME_ORIENTATION
    r1 = Rotation.from_rotvec([0.3, -0.2, 0.4]).as_matrix() @ r0
    path = trajectory.cartesian_quintic([0, 0, -0.1], [0.02, 0, -0.1], samples=2001, duration=2.0,
                                        orientation=r0, end_orientation=r1, start_velocity=(0.01, 0, 0))
    assert_close(path.rotation[[0, -1]], [r0, r1], atol=1e-12, what="end orientations")
    assert_close(path.velocity[0], [0.01, 0, 0], atol=1e-12, what="start velocity")
    # angular velocity in rcm_link from finite differences: [w] = dR/dt R^T
    dt = path.t[1] - path.t[0]
    d_rotation = (path.rotation[2:] - path.rotation[:-2]) / (2 * dt)
    skew = np.einsum("nij,nkj->nik", d_rotation, path.rotation[1:-1])
    omega = np.stack([skew[:, 2, 1], skew[:, 0, 2], skew[:, 1, 0]], axis=1)
    assert_close(omega, path.angular_velocity[1:-1], atol=1e-6, what="angular velocity")
    assert_close(path.angular_acceleration[1:-1], _central_difference(path.angular_velocity, path.t), atol=5e-6,
                 what="angular acceleration")
    assert_close(path.quaternion, Rotation.from_matrix(path.rotation).as_quat(), atol=0, what="quaternions")


@pytest.mark.parametrize("tool", ["400006", "420006"])
@pytest.mark.parametrize("name", sorted(trajectory.PATHS))
def test_default_paths_are_reachable(psm_loader, name, tool):
    psm = psm_loader("full", tool)
    path = trajectory.PATHS[name]()
    result = solve_path(psm, path)
    assert result.ok, list(result.reasons.values())[:3]
    assert ((result.q >= psm.lower_limits[:6]) & (result.q <= psm.upper_limits[:6])).all()
    # at least 45 mm from the RCM everywhere, like the dVRK's Cartesian control
    assert np.linalg.norm(path.position, axis=1).min() > 0.045


def test_report_crown_preset_is_partly_outside_the_pitch_limit(full_psm):
    # As docs/ik.md states: with 200 samples and quintic timing, samples 64..78 are unreachable
    # (theta about -111 to -71 degrees, where the crown rises to 5 cm below the RCM at 10 cm
    # radius on the -y side); with uniform timing samples 38..61. Every one fails on pitch only.
    for timing, rows in (("quintic", range(64, 79)), ("uniform", range(38, 62))):
        path = trajectory.crown(preset="report", timing=timing)
        for method in ("closed-form", "iterative"):
            result = solve_path(full_psm, path, method=method)
            assert result.failed_rows.tolist() == list(rows), (timing, method, result.failed_rows)
        closed = solve_path(full_psm, path)
        assert all(closed.status[r] == IKStatus.JOINT_LIMIT for r in rows)
        assert all(closed.reasons[r].startswith("needs pitch") and "," not in closed.reasons[r] for r in rows)
        theta = np.degrees(np.arctan2(path.position[rows, 1], path.position[rows, 0]))
        assert -112.0 < theta.min() and theta.max() < -68.0
        assert_close(closed.q[:, 1].max(), 1.2729, atol=1e-3 if timing == "uniform" else 0.2, what="largest pitch")


@pytest.mark.parametrize("call,error", [
    (lambda: trajectory.crown(samples=1), InvalidValueError),
    (lambda: trajectory.crown(duration=0.0), InvalidValueError),
    (lambda: trajectory.crown(preset="large"), InvalidChoiceError),
    (lambda: trajectory.crown(timing="cubic"), InvalidChoiceError),
    (lambda: trajectory.circle(radius=-0.01), InvalidValueError),
    (lambda: trajectory.circle(normal=(0, 0, 0)), InvalidValueError),
    (lambda: trajectory.line(start=(0, 0)), DimensionError),
    (lambda: trajectory.line(orientation=np.diag([1.0, 1.0, -1.0])), InvalidValueError),
    (lambda: trajectory.line(orientation=(0, 0, 0, 0)), InvalidValueError),
    (lambda: trajectory.quintic_coefficients(1.0, 1.0, 0.0, 1.0), InvalidValueError),
    (lambda: trajectory.quintic_coefficients(0.0, 1.0, [0.0, 1.0], [0.0, 1.0, 2.0]), DimensionError),
])
def test_bad_parameters_raise(call, error):
    with pytest.raises(error):
        call()


def test_quaternion_orientation_and_csv_columns():
    quaternion = Rotation.from_matrix(trajectory.HOME_ORIENTATION).as_quat()
    path = trajectory.line(samples=4, orientation=quaternion)
    assert_close(path.rotation[0], trajectory.HOME_ORIENTATION, atol=1e-15, what="quaternion orientation")
    header, data = path.csv_columns()
    assert header == ["t", "x", "y", "z", "qx", "qy", "qz", "qw"]
    assert_close(data[:, 1:4], path.position, atol=0, what="csv positions")
