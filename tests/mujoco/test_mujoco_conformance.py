"""MujocoModel against the RobotModel conformance suite (tests/test_robot_model.py).

The suite's backend-independent checks (the one batching rule, results that do not alias
buffers, the dynamics identities, settable gravity, Jacobian against finite differences of FK,
errors keeping their meaning, non-finite and overflowing inputs) run here on the MuJoCo model of
both variants; its comparison with Pinocchio is tests/mujoco/test_mujoco_model.py.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers import assert_close
from test_robot_model import (  # the suite's checks, collected here with this module's `model`
    test_dynamics_identities,
    test_errors_keep_their_meaning,
    test_gravity_is_settable,
    test_jacobian_matches_finite_differences_of_fk,
    test_non_finite_inputs_are_refused,
    test_one_batching_rule,
    test_overflowing_efforts_are_refused_not_returned,
    test_results_do_not_alias_internal_buffers,
)

from psm_model.constants import PSM_JOINTS, ROOT_FRAME, TIP_FRAME
from psm_model.robot_model import RobotModel

__all__ = [
    "test_dynamics_identities", "test_errors_keep_their_meaning", "test_gravity_is_settable",
    "test_jacobian_matches_finite_differences_of_fk", "test_non_finite_inputs_are_refused",
    "test_one_batching_rule", "test_overflowing_efforts_are_refused_not_returned",
    "test_results_do_not_alias_internal_buffers",
]


@pytest.fixture(scope="module", params=["full", "simplified"])
def model(request, mujoco):
    """A MujocoModel of each variant (its own instance: the gravity test changes it)."""
    from psm_model.mujoco.model import MujocoModel

    return MujocoModel.from_variant(request.param, params="rbe501")


def test_names_sizes_and_limits(model):
    assert isinstance(model, RobotModel)
    assert model.backend == "mujoco"
    assert model.nq == model.nv == len(PSM_JOINTS)
    assert tuple(model.joint_names) == PSM_JOINTS
    assert tuple(model.joint_units) == ("rad", "rad", "m", "rad", "rad", "rad", "rad")
    assert {ROOT_FRAME, TIP_FRAME} <= set(model.link_names)
    assert model.mimic_map.matrix.shape[1] == model.nq
    assert np.all(model.lower_limits < model.upper_limits)
    assert model.joint_index("insertion") == 2
    assert_close(model.gravity, [0.0, 0.0, -9.81], atol=0, what="default gravity")
