"""psm_model.lie against Pinocchio's Lie-group functions and against its own identities.

Pinocchio's motions are linear first; ``swap_twist_halves`` converts. Tolerances: 1e-12 for
algebraic identities on unit-sized values; finite differences (central, step 1e-6) 1e-8.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from helpers import assert_close
from psm_model import lie


def random_rotation(rng) -> np.ndarray:
    return pin.exp3(rng.uniform(-np.pi, np.pi) * _unit(rng.normal(size=3)))


def _unit(x):
    return x / np.linalg.norm(x)


def random_pose(rng) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = random_rotation(rng)
    T[:3, 3] = rng.normal(size=3)
    return T


def test_skew_is_the_cross_product_and_unskew_inverts_it(rng):
    a, b = rng.normal(size=(2, 50, 3))
    assert_close(lie.skew(a) @ b[..., None], np.cross(a, b)[..., None], what="[a] b")
    assert_close(lie.cross(a, b), np.cross(a, b), what="cross")
    assert_close(lie.unskew(lie.skew(a)), a, what="unskew(skew(a))")
    assert_close(lie.skew(a) + np.swapaxes(lie.skew(a), -1, -2), 0.0, what="skew symmetry")


def test_twist_matrix_is_pinocchios_se3_hat_and_untwist_inverts_it(rng):
    twists = rng.normal(size=(20, 6))  # (omega, v), angular first
    for twist, matrix in zip(twists, lie.twist_matrix(twists)):
        hat = np.zeros((4, 4))
        hat[:3, :3] = pin.skew(twist[:3])
        hat[:3, 3] = twist[3:]
        assert_close(matrix, hat, atol=0.0, what="[V] as in Pinocchio's skew and the linear part")
    assert_close(lie.untwist_matrix(lie.twist_matrix(twists)), twists, atol=0.0, what="untwist([V])")


def test_exp_rotation_matches_pinocchio_exp3(rng):
    axis = _unit(rng.normal(size=3))
    angles = rng.uniform(-4, 4, size=20)
    expected = np.array([pin.exp3(axis * t) for t in angles])
    assert_close(lie.exp_rotation(axis, angles), expected, atol=1e-14, what="Rodrigues")


def test_exp_screw_revolute_and_prismatic_match_pinocchio_exp6(rng):
    angles = rng.uniform(-4, 4, size=20)
    revolute = np.concatenate([_unit(rng.normal(size=3)), rng.normal(size=3)])
    prismatic = np.concatenate([np.zeros(3), _unit(rng.normal(size=3))])
    for screw in (revolute, prismatic):
        expected = np.array([pin.exp6(pin.Motion(lie.swap_twist_halves(screw * t))).homogeneous for t in angles])
        assert_close(lie.exp_screw(screw, angles), expected, atol=1e-13, what=f"exp of screw {screw}")
        assert_close(lie.exp_twist(screw[None, :] * angles[:, None]), expected, atol=1e-13, what="exp_twist")
    assert_close(lie.exp_screw(prismatic, 0.3)[:3, 3], 0.3 * prismatic[3:], what="prismatic translation")


def test_log_inverts_exp_including_small_and_near_pi_angles(rng):
    axes = np.array([_unit(rng.normal(size=3)) for _ in range(6)])
    angles = np.array([1e-12, 1e-7, 0.3, 2.5, np.pi - 1e-9, np.pi])
    twists = np.concatenate([axes * angles[:, None], rng.normal(size=(6, 3))], axis=1)
    T = lie.exp_twist(twists)
    back = lie.exp_twist(lie.log_transform(T))
    assert_close(back, T, atol=1e-9, what="exp(log(T))")
    regular = angles < 3.0
    assert_close(lie.log_transform(T)[regular], twists[regular], atol=1e-9, what="log(exp(V))")
    R = lie.exp_rotation(axes[2], 0.3)
    assert_close(lie.log_rotation(R), pin.log3(R), atol=1e-14, what="log3")
    pose = random_pose(rng)
    assert_close(lie.log_transform(pose), lie.swap_twist_halves(pin.log6(pin.SE3(pose)).vector), atol=1e-12,
                 what="log6")


def test_adjoint_matches_pinocchio_and_is_a_homomorphism(rng):
    T1, T2 = random_pose(rng), random_pose(rng)
    twist = rng.normal(size=6)
    expected = lie.swap_twist_halves(pin.SE3(T1).act(pin.Motion(lie.swap_twist_halves(twist))).vector)
    assert_close(lie.adjoint(T1) @ twist, expected, atol=1e-12, what="Ad_T V")
    assert_close(lie.adjoint(T1 @ T2), lie.adjoint(T1) @ lie.adjoint(T2), atol=1e-12, what="Ad_{T1 T2}")
    assert_close(lie.adjoint(lie.inverse_transform(T1)), np.linalg.inv(lie.adjoint(T1)), atol=1e-12, what="Ad_{T^-1}")
    assert_close(lie.inverse_transform(T1) @ T1, np.eye(4), atol=1e-14, what="T^-1 T")
    # Ad_T [V] T^-1 = [Ad_T V]
    assert_close(T1 @ lie.twist_matrix(twist) @ lie.inverse_transform(T1), lie.twist_matrix(lie.adjoint(T1) @ twist),
                 atol=1e-12, what="T [V] T^-1")


def test_ad_is_the_lie_bracket_and_the_derivative_of_the_adjoint(rng):
    V1, V2 = rng.normal(size=(2, 6))
    bracket = lie.twist_matrix(V1) @ lie.twist_matrix(V2) - lie.twist_matrix(V2) @ lie.twist_matrix(V1)
    assert_close(lie.twist_matrix(lie.ad(V1) @ V2), bracket, atol=1e-12, what="[ad_V1] V2")
    expected = lie.swap_twist_halves(pin.Motion(lie.swap_twist_halves(V1)).cross(
        pin.Motion(lie.swap_twist_halves(V2))).vector)
    assert_close(lie.ad(V1) @ V2, expected, atol=1e-12, what="ad vs pin Motion.cross")
    h = 1e-6
    derivative = (lie.adjoint(lie.exp_twist(h * V1)) - lie.adjoint(lie.exp_twist(-h * V1))) / (2 * h)
    assert_close(derivative, lie.ad(V1), atol=1e-8, what="d/dt Ad_exp(tV) at 0")


def test_spatial_inertia_matches_pinocchio_and_moves_with_the_adjoint(rng):
    mass = 2.5
    com = rng.normal(size=3)
    A = rng.normal(size=(3, 3))
    rotational = A @ A.T + np.eye(3)
    G = lie.spatial_inertia(mass, com, rotational)
    pin_matrix = pin.Inertia(mass, com, rotational).matrix()  # linear first
    swap = np.r_[3:6, 0:3]
    assert_close(G, pin_matrix[np.ix_(swap, swap)], atol=1e-12, what="spatial inertia")
    T = random_pose(rng)
    moved = lie.transform_inertia(T, G)
    pin_moved = pin.SE3(T).act(pin.Inertia(mass, com, rotational)).matrix()
    assert_close(moved, pin_moved[np.ix_(swap, swap)], atol=1e-12, what="inertia in another frame")
    # kinetic energy is frame-independent: V_a = Ad_T V_b
    V_b = rng.normal(size=6)
    V_a = lie.adjoint(T) @ V_b
    assert V_a @ moved @ V_a == pytest.approx(V_b @ G @ V_b, rel=1e-12)


def test_batched_functions_equal_per_sample_calls(rng):
    poses = np.array([random_pose(rng) for _ in range(5)])
    twists = rng.normal(size=(5, 6))
    assert_close(lie.adjoint(poses), np.array([lie.adjoint(T) for T in poses]), what="batched adjoint")
    assert_close(lie.ad(twists), np.array([lie.ad(V) for V in twists]), what="batched ad")
    assert_close(lie.log_transform(poses), np.array([lie.log_transform(T) for T in poses]), what="batched log")
    assert_close(lie.exp_twist(twists), np.array([lie.exp_twist(V) for V in twists]), what="batched exp")
    J = rng.normal(size=(5, 6, 4))
    assert_close(lie.swap_jacobian_rows(lie.swap_jacobian_rows(J)), J, what="swap twice")
    assert_close(lie.swap_jacobian_rows(J)[:, :3], J[:, 3:], what="swap rows")
