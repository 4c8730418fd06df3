"""Joint rates along Cartesian paths: J qd = twist through Pinocchio, and finite differences."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from helpers import assert_close
from psm_model import DimensionError, UnreachableError, trajectory
from psm_model.ik import joint_path


def _central(values, t):
    return (values[2:] - values[:-2]) / (t[2:] - t[:-2])[:, None]


def _geodesic_path(samples):
    r0 = trajectory.HOME_ORIENTATION
    r1 = Rotation.from_rotvec([0.2, -0.3, 0.25]).as_matrix() @ r0
    return trajectory.cartesian_quintic([-0.02, 0.01, -0.09], [0.02, -0.01, -0.11], samples=samples, duration=2.0,
                                        orientation=r0, end_orientation=r1)


@pytest.mark.parametrize("make", [trajectory.crown, trajectory.circle, trajectory.line, _geodesic_path],
                         ids=["crown", "circle", "line", "geodesic"])
def test_joint_rates_map_to_the_tip_twist_and_match_finite_differences(full_psm, make):
    path = make(samples=4001)
    joints = joint_path(full_psm, path, jaw=0.0)
    assert joints.q.shape == (4001, 7)
    for k in range(0, 4001, 400):
        jacobian = full_psm.frame_jacobian(joints.q[k])
        assert_close(jacobian @ joints.velocity[k], np.hstack([path.velocity[k], path.angular_velocity[k]]),
                     atol=1e-12, what=f"J qd = (v, w) at sample {k}")
    assert_close(joints.velocity[1:-1], _central(joints.q, joints.t), atol=2e-5, what="qd vs dq/dt")
    assert_close(joints.acceleration[1:-1], _central(joints.velocity, joints.t), atol=2e-4, what="qdd vs dqd/dt")
    assert_close(joints.velocity[[0, -1]], 0.0, atol=1e-12, what="rest to rest")
    tip = full_psm.forward_kinematics(joints.q)
    assert_close(tip[:, :3, 3], path.position, atol=1e-12, what="positions through FK")


def test_joint_path_refuses_position_paths_and_unreachable_ones(full_psm):
    crown = trajectory.crown(samples=5)
    crown.rotation = None
    with pytest.raises(DimensionError, match="pose path"):
        joint_path(full_psm, crown)
    with pytest.raises(UnreachableError, match="15 of 200"):
        joint_path(full_psm, trajectory.crown(preset="report"))
