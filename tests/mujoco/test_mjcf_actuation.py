"""The MJCF of a set with an actuation model: what goes on the joints, checked in MuJoCo itself.

Independent references: MuJoCo's compiled model and its own dynamics (the joint-space inertia
``G^T M G`` against the same URDF written without actuation, ``qfrc_passive`` against the set's
viscous and spring coefficients), and the parameter set's ActuationModel.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers import assert_close

from psm_model import render_urdf
from psm_model.description import load_parameter_set
from psm_model.mjcf import expressed_actuation, joint_actuation, mjcf_text, urdf_to_mjcf

JOINTS = ("yaw", "pitch", "insertion", "roll", "wrist_pitch", "wrist_yaw", "jaw")


@pytest.fixture(scope="module")
def wpi():
    return load_parameter_set("wpi2018").actuation


def _dofs(mujoco, m):
    return np.array([m.jnt_dofadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, j)] for j in JOINTS])


def _joint_side(actuation, term):
    return np.array([actuation.coefficients.get(f"joint.{j}.{term}", 0.0) for j in JOINTS])


@pytest.mark.parametrize("variant", ["simplified", "full"])
def test_joint_attributes_are_the_joint_side_terms(mujoco, wpi, variant):
    m = mujoco.MjModel.from_xml_string(mjcf_text(variant, params="wpi2018"))
    dofs = _dofs(mujoco, m)
    joints = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in JOINTS]
    # exact: the numbers are printed round-trip
    assert np.array_equal(m.dof_armature[dofs], _joint_side(wpi, "armature"))
    assert np.array_equal(m.dof_damping[dofs], _joint_side(wpi, "viscous"))
    assert np.array_equal(m.dof_frictionloss[dofs], _joint_side(wpi, "coulomb"))
    assert np.array_equal(m.jnt_stiffness[joints], _joint_side(wpi, "spring"))
    assert not np.any(m.qpos_spring), "springs about 0"
    others = np.setdiff1d(np.arange(m.nv), dofs)  # the parallelogram's mimic joints have none
    assert not np.any(m.dof_armature[others]) and not np.any(m.dof_damping[others])


def test_armature_shows_in_the_joint_space_inertia(mujoco, wpi, rng):
    from psm_model.backends.mujoco import MujocoModel

    urdf = render_urdf("full", params="wpi2018")
    actuated = MujocoModel(mjcf_text("full", params="wpi2018"), source="wpi2018")
    rigid = MujocoModel(urdf_to_mjcf(urdf), source="wpi2018 rigid")
    for q in actuated.random_configuration(rng, 4):
        assert_close(actuated.mass_matrix(q) - rigid.mass_matrix(q), np.diag(_joint_side(wpi, "armature")),
                     atol=1e-12, what="G^T M G difference [kg m^2; kg]")


def test_damping_and_springs_show_in_the_passive_forces(mujoco, wpi, rng):
    m = mujoco.MjModel.from_xml_string(mjcf_text("simplified", params="wpi2018"))
    d = mujoco.MjData(m)
    dofs = _dofs(mujoco, m)
    qpos = np.array([m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, j)] for j in JOINTS])
    q = np.array([0.2, -0.3, 0.1, 0.4, 0.2, -0.1, 0.3])
    v = rng.normal(size=7)
    d.qpos[qpos], d.qvel[dofs] = q, v
    mujoco.mj_forward(m, d)
    expected = -(_joint_side(wpi, "viscous") * v + _joint_side(wpi, "spring") * q)
    assert_close(d.qfrc_passive[dofs], expected, atol=1e-15, what="qfrc_passive [N m; N]")
    assert np.abs(expected).max() > 1e-3


def test_what_mjcf_cannot_say_is_listed(wpi):
    text = mjcf_text("simplified", params="wpi2018")
    start = text.index("<!-- Actuation")
    comment = text[start:text.index("-->", start)]
    for needle in ("motor-side armature", "motor-side viscous", "motor-side spring", "joint-side offset",
                   "joint-side dahl", "motor-side coulomb", "insertion counterbalance", "tanh"):
        assert needle in comment, needle
    assert start < text.index("<actuator>"), "the comment goes before the actuators"
    fields, notes = joint_actuation(wpi)
    assert set(fields) == set(JOINTS) and notes[0] in comment
    # the expressed part: joint-side armature, viscous, Coulomb and spring only
    expressed = expressed_actuation(wpi)
    kept = {label.split(".")[2] for label, value in expressed.coefficients.items() if value}
    assert kept == {"armature", "viscous", "coulomb", "spring"}
    assert all(label.startswith("joint.") for label in expressed.coefficients)


def test_a_set_without_actuation_exports_zeros(mujoco):
    text = mjcf_text("full", params="rbe501")
    assert "Actuation" not in text
    for attribute in ("armature=", "damping=", "frictionloss=", "stiffness="):
        assert attribute not in text
    m = mujoco.MjModel.from_xml_string(text)
    assert not (np.any(m.dof_armature) or np.any(m.dof_damping) or np.any(m.dof_frictionloss)
                or np.any(m.jnt_stiffness))
    assert text == urdf_to_mjcf(render_urdf("full", params="rbe501"), source="psm full 400006")


def test_mujoco_plant_with_the_set_tracks_under_computed_torque(mujoco):
    # The feedforward adds what the MJCF expresses (psm_model.simulation.mujoco_plant): the controller
    # believes the arm MuJoCo simulates, so computed torque holds it within the friction
    # constraint's play (hard friction loss against the model's tanh).
    from psm_model import load_model
    from psm_model.derivatives import JointReference
    from psm_model.simulation import simulate_tracking

    psm = load_model("simplified", params="wpi2018")
    t = np.linspace(0.0, 1.0, 101)
    phase = 2.0 * t[:, None] + 0.3
    amplitude = np.array([0.3, 0.2, 0.03, 0.5, 0.4, 0.4, 0.3])
    q = np.array([0.0, 0.0, 0.12, 0.0, 0.0, 0.0, 0.5]) + amplitude * np.sin(phase)
    reference = JointReference(t, q, 2.0 * amplitude * np.cos(phase), -4.0 * amplitude * np.sin(phase))
    with_set = simulate_tracking(psm, reference, engine="mujoco", controllers=("computed_torque",))
    rigid = simulate_tracking(psm, reference, engine="mujoco", controllers=("computed_torque",),
                              actuation=None, controller_actuation=None)
    error, rigid_error = (r["computed_torque"].tip_position_error.max() for r in (with_set, rigid))
    assert error < 1e-3, with_set["computed_torque"].summary()
    assert error < rigid_error, (error, rigid_error)
