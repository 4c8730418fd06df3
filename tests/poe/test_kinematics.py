"""PoE kinematics: chain identities, finite differences, and Pinocchio on the PSM and other robots.

Jacobian mapping checked here (rows: Pinocchio linear first, this package angular first):
Pinocchio WORLD = swap_jacobian_rows(J_space), LOCAL = swap_jacobian_rows(J_body),
LOCAL_WORLD_ALIGNED = [J_a; J_w]. Tolerances: Pinocchio comparisons 1e-9 x max(1, |reference|);
chain identities 1e-12; central finite differences (step 1e-6) 1e-8.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from helpers import assert_close
from poe.support import PSM_VARIANTS, ROBOTS, assert_scaled, poe_psm, robot_pair
from psm_model import lie
from psm_model.backends.poe import kinematics

FD_STEP = 1e-6
FD_TOLERANCE = 1e-8
REFERENCES = {"WORLD": pin.ReferenceFrame.WORLD, "LOCAL": pin.ReferenceFrame.LOCAL,
              "LOCAL_WORLD_ALIGNED": pin.ReferenceFrame.LOCAL_WORLD_ALIGNED}


def random_chain(rng, n=6):
    """Random space screws (revolute with offset axes, and prismatic ones) and a home pose."""
    screws = []
    for i in range(n):
        if i % 3 == 2:
            screws.append(np.concatenate([np.zeros(3), _unit(rng.normal(size=3))]))
        else:
            w = _unit(rng.normal(size=3))
            point = rng.normal(size=3)
            screws.append(np.concatenate([w, -np.cross(w, point)]))
    home = lie.exp_twist(rng.normal(size=6))
    return np.array(screws), home


def _unit(x):
    return x / np.linalg.norm(x)


def fd_space_jacobian(fk, q):
    """Columns log(T(q + h e_j) T(q)^-1) by central differences, angular first."""
    T_inv = lie.inverse_transform(fk(q))
    columns = []
    for j in range(q.shape[-1]):
        step = np.zeros_like(q)
        step[..., j] = FD_STEP
        plus = lie.log_transform(fk(q + step) @ T_inv)
        minus = lie.log_transform(fk(q - step) @ T_inv)
        columns.append((plus - minus) / (2 * FD_STEP))
    return np.stack(columns, axis=-1)


def fd_body_jacobian(fk, q):
    T_inv = lie.inverse_transform(fk(q))
    columns = []
    for j in range(q.shape[-1]):
        step = np.zeros_like(q)
        step[..., j] = FD_STEP
        plus = lie.log_transform(T_inv @ fk(q + step))
        minus = lie.log_transform(T_inv @ fk(q - step))
        columns.append((plus - minus) / (2 * FD_STEP))
    return np.stack(columns, axis=-1)


# ---------------------------------------------------------------------------- chain functions
def test_space_and_body_product_of_exponentials_agree(rng):
    screws, home = random_chain(rng)
    q = rng.uniform(-2, 2, size=(20, len(screws)))
    T_space = kinematics.forward_kinematics_space(screws, home, q)
    T_body = kinematics.forward_kinematics_body(kinematics.body_screws(screws, home), home, q)
    assert_close(T_body, T_space, atol=1e-12, what="M prod exp(B q) vs prod exp(S q) M")
    assert_close(kinematics.forward_kinematics_space(screws, home, np.zeros(len(screws))), home, atol=1e-15,
                 what="T(0) = M")
    assert_close(kinematics.forward_kinematics_space(screws, home, q[3]), T_space[3], atol=1e-15,
                 what="single sample = batch row")


def test_chain_jacobians_match_finite_differences_and_each_other(rng):
    screws, home = random_chain(rng)
    bodies = kinematics.body_screws(screws, home)
    q = rng.uniform(-2, 2, size=(4, len(screws)))

    def fk(x):
        return kinematics.forward_kinematics_space(screws, home, x)

    J_s = kinematics.space_jacobian(screws, q)
    J_b = kinematics.body_jacobian(bodies, q)
    assert_close(J_s, fd_space_jacobian(fk, q), atol=FD_TOLERANCE, what="space Jacobian vs FD")
    assert_close(J_b, fd_body_jacobian(fk, q), atol=FD_TOLERANCE, what="body Jacobian vs FD")
    assert_close(J_b, lie.adjoint(lie.inverse_transform(fk(q))) @ J_s, atol=1e-12, what="J_b = Ad_{T^-1} J_s")
    p = fk(q)[:, :3, 3]
    J_a = kinematics.position_jacobian(J_s, p)
    fd = np.stack([(fk(q + FD_STEP * e)[:, :3, 3] - fk(q - FD_STEP * e)[:, :3, 3]) / (2 * FD_STEP)
                   for e in np.eye(len(screws))], axis=-1)
    assert_close(J_a, fd, atol=FD_TOLERANCE, what="J_a = J_v - [p] J_w vs FD of p")


# ---------------------------------------------------------------------------- the PSM
@pytest.mark.parametrize("model,tool", PSM_VARIANTS)
def test_every_psm_link_pose_matches_pinocchio(model, tool, psm_loader, rng):
    poe = poe_psm(model, tool)
    reference = psm_loader(model, tool)
    q = poe.random_configuration(rng, 6)
    assert set(reference.link_names) == set(poe.link_names)
    recursion = poe.link_poses(q)
    for k in range(len(q)):
        expected = reference.link_poses(q[k])
        for link, pose in expected.items():
            assert_scaled(poe.forward_kinematics(q[k], link), pose, what=f"{model}/{tool} {link} pose, sample {k}")
            assert_close(recursion[link][k], pose, atol=1e-12, what=f"{link} tree recursion, sample {k}")
    assert_close(poe.forward_kinematics(q, "jaw_link"), recursion["jaw_link"], atol=1e-12, what="batched PoE")


@pytest.mark.parametrize("model,tool", PSM_VARIANTS)
def test_psm_jacobians_match_pinocchio_frame_jacobians(model, tool, psm_loader, rng):
    poe = poe_psm(model, tool)
    reference = psm_loader(model, tool)
    q = poe.random_configuration(rng, 4)
    for link in poe.link_names:
        J_s = poe.space_jacobian(q, link)
        J_b = poe.body_jacobian(q, link)
        J_a = poe.position_jacobian(q, link)
        for k in range(len(q)):
            world = reference.frame_jacobian(q[k], link, "WORLD")
            local = reference.frame_jacobian(q[k], link, "LOCAL")
            aligned = reference.frame_jacobian(q[k], link, "LOCAL_WORLD_ALIGNED")
            assert_scaled(lie.swap_jacobian_rows(J_s[k]), world, what=f"{link} space Jacobian vs WORLD")
            assert_scaled(lie.swap_jacobian_rows(J_b[k]), local, what=f"{link} body Jacobian vs LOCAL")
            assert_scaled(np.vstack([J_a[k], J_s[k, :3]]), aligned, what=f"{link} [J_a; J_w] vs LOCAL_WORLD_ALIGNED")
            for name, expected in (("WORLD", world), ("LOCAL", local), ("LOCAL_WORLD_ALIGNED", aligned)):
                assert_scaled(poe.frame_jacobian(q[k], link, name), expected, what=f"{link} frame_jacobian {name}")


@pytest.mark.parametrize("model", ["full", "simplified"])
def test_psm_tip_jacobians_match_finite_differences(model, rng):
    poe = poe_psm(model, "400006")
    q = poe.random_configuration(rng, 3)
    for link in ("tool_tip_link", "jaw_link", "insertion_link"):
        def fk(x, link=link):
            return poe.forward_kinematics(x, link)

        assert_close(poe.space_jacobian(q, link), fd_space_jacobian(fk, q), atol=FD_TOLERANCE,
                     what=f"{model} {link} space Jacobian vs FD")
        assert_close(poe.body_jacobian(q, link), fd_body_jacobian(fk, q), atol=FD_TOLERANCE,
                     what=f"{model} {link} body Jacobian vs FD")


def test_full_and_simplified_psm_have_the_same_serial_kinematics(rng):
    full, simplified = poe_psm("full", "400006"), poe_psm("simplified", "400006")
    q = full.random_configuration(rng, 10)
    for link in ("tool_tip_link", "insertion_link", "jaw_link"):
        assert_close(full.forward_kinematics(q, link), simplified.forward_kinematics(q, link), atol=1e-12,
                     what=f"{link}: full vs simplified")
        assert_close(full.space_jacobian(q, link), simplified.space_jacobian(q, link), atol=1e-12,
                     what=f"{link} Jacobian: full vs simplified")


# ---------------------------------------------------------------------------- other robots
@pytest.mark.parametrize("robot", sorted(ROBOTS))
def test_other_robots_kinematics_match_pinocchio(robot, rng):
    poe, reference = robot_pair(robot)
    q = poe.random_configuration(rng, 3)
    frames = reference.body_frames
    assert set(frames) == set(poe.link_names)
    for link in frames:
        T = poe.forward_kinematics(q, link)
        J_s = poe.space_jacobian(q, link)
        J_b = poe.body_jacobian(q, link)
        for k in range(len(q)):
            assert_scaled(T[k], reference.frame_placement(q[k], link), what=f"{robot} {link} pose")
            assert_scaled(lie.swap_jacobian_rows(J_s[k]), reference.frame_jacobian(q[k], link, REFERENCES["WORLD"]),
                          what=f"{robot} {link} space Jacobian vs WORLD")
            assert_scaled(lie.swap_jacobian_rows(J_b[k]), reference.frame_jacobian(q[k], link, REFERENCES["LOCAL"]),
                          what=f"{robot} {link} body Jacobian vs LOCAL")
