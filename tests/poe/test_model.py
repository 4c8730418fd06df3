"""PoeModel's interface: shapes, single vs batch, names, prefixes, input errors."""

from __future__ import annotations

import numpy as np
import pytest

from helpers import assert_close
from poe.support import poe_psm
from psm_model import DimensionError, InvalidChoiceError, InvalidValueError, UnknownFrameError, UnknownJointError
from psm_model.backends.poe import PoeModel


def test_shapes_of_single_and_batched_calls(rng):
    poe = poe_psm("full", "400006")
    q = poe.random_configuration(rng, 4)
    v = rng.normal(size=q.shape)
    assert poe.forward_kinematics(q[0]).shape == (4, 4)
    assert poe.forward_kinematics(q).shape == (4, 4, 4)
    assert poe.space_jacobian(q).shape == (4, 6, 7)
    assert poe.body_jacobian(q[0], "jaw_link").shape == (6, 7)
    assert poe.position_jacobian(q).shape == (4, 3, 7)
    assert poe.mass_matrix(q).shape == (4, 7, 7)
    assert poe.kinetic_energy(q, v).shape == (4,)
    for k in range(len(q)):
        assert_close(poe.space_jacobian(q[k]), poe.space_jacobian(q)[k], atol=1e-15, what="J_s single vs batch")
        # M has a condition number near 1e6 here: single and batched solves may differ by ~cond * eps
        assert_close(poe.forward_dynamics(q[k], v[k], v[k]), poe.forward_dynamics(q, v, v)[k], atol=1e-12, rtol=1e-10,
                     what="forward dynamics single vs batch")


def test_names_limits_and_sizes():
    poe = poe_psm("full", "400006")
    assert poe.nq == poe.nv == 7
    assert poe.joint_index("insertion") == 2
    assert poe.upper_limits[2] == pytest.approx(0.24)
    assert "tool_tip_link" in poe.link_names
    with pytest.raises(UnknownJointError):
        poe.joint_index("elbow")


def test_prefixed_variant_accepts_names_with_and_without_prefix(rng):
    plain = poe_psm("simplified", "400006")
    prefixed = PoeModel.from_variant("simplified", prefix="PSM2_", params="rbe501")
    assert prefixed.joint_names == tuple("PSM2_" + n for n in plain.joint_names)
    q = plain.random_configuration(rng, 3)
    assert_close(prefixed.forward_kinematics(q, "tool_tip_link"), plain.forward_kinematics(q), what="no prefix")
    assert_close(prefixed.forward_kinematics(q, "PSM2_tool_tip_link"), plain.forward_kinematics(q), what="prefix")


def test_bad_inputs_give_one_line_errors():
    poe = poe_psm("full", "400006")
    with pytest.raises(DimensionError, match=r"q must have shape \(7,\)"):
        poe.forward_kinematics(np.zeros(6))
    with pytest.raises(InvalidValueError, match="non-finite"):
        poe.rnea(np.full(7, np.nan), np.zeros(7), np.zeros(7))
    with pytest.raises(DimensionError, match="batches of one size"):
        poe.rnea(np.zeros((3, 7)), np.zeros((2, 7)), np.zeros((3, 7)))
    with pytest.raises(UnknownFrameError, match="tool_tip_link"):
        poe.forward_kinematics(np.zeros(7), "no_such_link")
    with pytest.raises(InvalidChoiceError, match="LOCAL_WORLD_ALIGNED"):
        poe.frame_jacobian(np.zeros(7), reference="GLOBAL")
    with pytest.raises(DimensionError, match="gravity"):
        PoeModel.from_variant("simplified", gravity=(0.0, -9.81))


def test_gravity_is_settable_and_copied(rng):
    poe = PoeModel.from_variant("simplified", params="rbe501")
    q = poe.random_configuration(rng, 2)
    g_down = poe.gravity_torque(q)
    poe.gravity = (0.0, 0.0, 9.81)
    assert_close(poe.gravity_torque(q), -g_down, atol=1e-12, what="reversed gravity")
    vector = poe.gravity
    vector[2] = 0.0
    assert poe.gravity[2] == 9.81


def test_twist_adjoints_map_body_to_space_jacobians(rng):
    poe = poe_psm("full", "420006")
    q = poe.random_configuration(rng, 3)
    assert_close(poe.twist_to_world(q) @ poe.body_jacobian(q), poe.space_jacobian(q), atol=1e-12, what="Ad_T J_b")
    assert_close(poe.twist_to_link(q) @ poe.space_jacobian(q), poe.body_jacobian(q), atol=1e-12, what="Ad_T^-1 J_s")
