"""MuJoCo as the third reference: the MJCF's kinematics and dynamics against Pinocchio's mimic model.

Every variant (full, simplified), both tools and a prefix. Tolerances: tip pose 1e-12 (m and
rotation entries), efforts ``G^T mj_inverse`` 1e-10 N m, mass matrix and Jacobians 1e-12.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers import assert_close

from psm_model import load_model
from psm_model.errors import DimensionError, UnknownFrameError, UnknownJointError
from psm_model.backends import RobotModel

VARIANTS = [("full", "400006", ""), ("full", "420006", ""), ("simplified", "400006", ""),
            ("simplified", "420006", ""), ("full", "400006", "PSM2_"), ("simplified", "420006", "PSM3_")]
SAMPLES = 40

_PIN = {}


def _pinocchio(model, tool, prefix):
    key = (model, tool, prefix)
    if key not in _PIN:
        _PIN[key] = load_model(model, tool=tool, prefix=prefix, params="rbe501")  # as mujoco_models
    return _PIN[key]


def _states(psm, rng, count=SAMPLES):
    q = psm.random_configuration(rng, count)
    return q, rng.uniform(-2.0, 2.0, (count, psm.nv)), rng.uniform(-5.0, 5.0, (count, psm.nv))


@pytest.mark.parametrize("model, tool, prefix", VARIANTS)
def test_tip_pose_and_every_link_pose_equal_pinocchio(model, tool, prefix, mujoco_models, rng):
    mj, psm = mujoco_models(model, tool, prefix), _pinocchio(model, tool, prefix)
    assert isinstance(mj, RobotModel)
    assert mj.joint_names == psm.joint_names
    q, _, _ = _states(psm, rng)
    expected = psm.forward_kinematics(q)
    assert_close(mj.forward_kinematics(q), expected, atol=1e-12, what=f"{model} {tool} tip pose (body)")
    assert_close(mj.forward_kinematics(q, "tool_tip"), expected, atol=1e-12, what="tip pose (site)")
    poses = mj.link_poses(q[0])
    reference = psm.link_poses(q[0])
    assert set(poses) == set(reference)
    for link, pose in poses.items():
        assert_close(pose, reference[link], atol=1e-12, what=f"pose of {link}")


@pytest.mark.parametrize("model, tool, prefix", VARIANTS)
def test_inverse_dynamics_equal_pinocchio_mimic_rnea(model, tool, prefix, mujoco_models, rng):
    mj, psm = mujoco_models(model, tool, prefix), _pinocchio(model, tool, prefix)
    q, v, a = _states(psm, rng)
    assert_close(mj.rnea(q, v, a), psm.rnea(q, v, a), atol=1e-10, what=f"{model} {tool} G^T mj_inverse")
    assert_close(mj.gravity_torque(q[0]), psm.gravity_torque(q[0]), atol=1e-10, what="gravity torque")
    assert_close(mj.nonlinear_effects(q[1], v[1]), psm.nonlinear_effects(q[1], v[1]), atol=1e-10,
                 what="nonlinear effects")


@pytest.mark.parametrize("model, tool, prefix", VARIANTS)
def test_reduced_mass_matrix_equals_pinocchio(model, tool, prefix, mujoco_models, rng):
    mj, psm = mujoco_models(model, tool, prefix), _pinocchio(model, tool, prefix)
    q, v, a = _states(psm, rng, 10)
    M = mj.mass_matrix(q)
    assert M.shape == (10, 7, 7)
    for k in range(len(q)):
        assert_close(M[k], psm.mass_matrix(q[k]), atol=1e-12, what=f"{model} {tool} G^T M G")
    assert_close(M, np.swapaxes(M, 1, 2), atol=0.0, what="symmetry")
    # M a + h is the inverse dynamics (MuJoCo against itself: mj_crb vs mj_inverse)
    h = mj.nonlinear_effects(q, v)
    assert_close(np.einsum("nij,nj->ni", M, a) + h, mj.rnea(q, v, a), atol=1e-10, what="M a + h = rnea")


@pytest.mark.parametrize("model, tool, prefix", VARIANTS[:3])
def test_jacobians_equal_pinocchio_in_every_reference(model, tool, prefix, mujoco_models, rng):
    mj, psm = mujoco_models(model, tool, prefix), _pinocchio(model, tool, prefix)
    q, _, _ = _states(psm, rng, 5)
    for reference in ("LOCAL", "WORLD", "LOCAL_WORLD_ALIGNED"):
        for frame in ("tool_tip_link", "wrist_pitch_link", "carrier_link" if model == "full" else "insertion_link"):
            for qk in q:
                assert_close(mj.frame_jacobian(qk, frame, reference), psm.frame_jacobian(qk, frame, reference),
                             atol=1e-12, what=f"{frame} Jacobian, {reference}")


@pytest.mark.parametrize("model", ["full", "simplified"])
def test_coriolis_forward_dynamics_and_energy(model, mujoco_models, rng):
    mj, psm = mujoco_models(model), _pinocchio(model, "400006", "")
    q, v, a = _states(psm, rng, 5)
    for qk, vk, ak in zip(q, v, a):
        C = mj.coriolis_matrix(qk, vk)
        assert_close(C @ vk, psm.nonlinear_effects(qk, vk) - psm.gravity_torque(qk), atol=1e-10, what="C v = h - g")
        # dM/dt - 2 C is skew: dM/dt by a central difference along v (error ~ eps^2)
        eps = 1e-5
        Mdot = (mj.mass_matrix(qk + eps * vk) - mj.mass_matrix(qk - eps * vk)) / (2 * eps)
        N = Mdot - 2 * C
        assert_close(N + N.T, np.zeros_like(N), atol=1e-8, what="dM/dt - 2C skew")
        tau = psm.rnea(qk, vk, ak)
        assert_close(mj.forward_dynamics(qk, vk, tau), ak, atol=1e-8, rtol=1e-8, what="forward dynamics")
        assert_close(mj.kinetic_energy(qk, vk), psm.kinetic_energy(qk, vk), atol=1e-12, what="kinetic energy")
    batched = mj.forward_dynamics(q, v, psm.rnea(q, v, a))
    assert batched.shape == (5, 7)
    assert_close(batched, a, atol=1e-8, rtol=1e-8, what="batched forward dynamics")
    assert mj.kinetic_energy(q, v).shape == (5,)


@pytest.mark.parametrize("model, prefix", [("full", ""), ("full", "PSM2_"), ("simplified", "")])
def test_the_name_based_joint_map_equals_pinocchios(model, prefix, mujoco_models):
    mj, psm = mujoco_models(model, "400006", prefix), _pinocchio(model, "400006", prefix)
    ours, theirs = mj.mimic_map, psm.mimic_map
    assert set(ours.full_joint_names) == set(theirs.full_joint_names)
    assert ours.joint_names == theirs.joint_names
    for row, name in enumerate(ours.full_joint_names):
        other = theirs.full_joint_names.index(name)
        assert ours.matrix[row].tolist() == theirs.matrix[other].tolist(), name
        assert ours.offset[row] == theirs.offset[other], name
    assert_close(mj.lower_limits, psm.lower_limits, atol=0.0, what="lower limits")
    assert_close(mj.upper_limits, psm.upper_limits, atol=0.0, what="upper limits")


def test_joint_order_is_by_name_not_by_index(mujoco_models, rng):
    from psm_model.backends.mujoco import MujocoModel

    base = mujoco_models("full")
    order = ("jaw", "yaw", "roll", "insertion", "pitch", "wrist_yaw", "wrist_pitch")
    shuffled = MujocoModel(base.xml, joint_names=order)
    assert shuffled.joint_names == order
    q = base.random_configuration(rng)
    index = [base.joint_index(name) for name in order]
    assert_close(shuffled.forward_kinematics(q[index]), base.forward_kinematics(q), atol=0.0, what="FK, reordered")
    v, a = rng.normal(size=7), rng.normal(size=7)
    assert_close(shuffled.rnea(q[index], v[index], a[index]), base.rnea(q, v, a)[index], atol=1e-12,
                 what="rnea, reordered")


def test_gravity_is_settable_and_reaches_the_plant_model(mujoco, rng):
    from psm_model.backends.mujoco import MujocoModel

    mj = MujocoModel.from_variant("simplified", params="rbe501", gravity=(0.0, 0.0, -9.81))
    psm = load_model("simplified", params="rbe501", gravity=(1.0, 2.0, 3.0))
    mj.gravity = (1.0, 2.0, 3.0)
    assert mj.gravity.tolist() == [1.0, 2.0, 3.0] and mj.mj_model.opt.gravity.tolist() == [1.0, 2.0, 3.0]
    q = psm.random_configuration(rng)
    assert_close(mj.gravity_torque(q), psm.gravity_torque(q), atol=1e-10, what="gravity torque, other gravity")


def test_bad_arguments(mujoco_models):
    mj = mujoco_models("full")
    with pytest.raises(UnknownFrameError, match="no_such_link"):
        mj.forward_kinematics(np.zeros(7), "no_such_link")
    with pytest.raises(UnknownJointError):
        mj.joint_index("pitch_top_bar")  # a mimic joint is not a configuration entry
    with pytest.raises(DimensionError):
        mj.rnea(np.zeros((3, 7)), np.zeros((2, 7)), np.zeros((3, 7)))
    with pytest.raises(DimensionError):
        mj.forward_kinematics(np.zeros(11))


def test_mujoco_warnings_go_to_logging_not_to_a_file_in_the_working_folder(mujoco, tmp_path, monkeypatch, caplog):
    import psm_model.backends.mujoco  # noqa: F401 (installs the warning hook)

    monkeypatch.chdir(tmp_path)
    model = mujoco.MjModel.from_xml_string(
        '<mujoco><worldbody><body><freejoint/><geom size="0.1"/></body></worldbody></mujoco>')
    data = mujoco.MjData(model)
    data.qvel[:] = 1e300  # MuJoCo warns "Nan, Inf or huge value in QVEL" and resets
    with caplog.at_level("WARNING", logger="psm_model.backends.mujoco"):
        mujoco.mj_step(model, data)
    assert any("QVEL" in record.getMessage() for record in caplog.records), caplog.text
    assert list(tmp_path.iterdir()) == [], "MuJoCo wrote a log file into the working folder"
