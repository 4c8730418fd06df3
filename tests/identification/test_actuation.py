"""The actuation model: terms, motor-side coupling, the parameter-set section."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import assert_close

from psm_model.actuation import (
    WRIST_JOINTS,
    ActuationModel,
    dahl_state,
    instrument_coupling,
    wrist_coupling,
)
from psm_model.constants import PSM_JOINTS
from psm_model.errors import InvalidChoiceError, InvalidValueError


def test_coupling_figures_and_wrist_block():
    A = wrist_coupling("400006")
    assert A.shape == (3, 3)
    assert_close(A[1], [-0.8306, 0.6089, 0.6089], atol=0, what="wrist_yaw row")
    assert_close(instrument_coupling()[1:, 1:], A, atol=0, what="block")
    with pytest.raises(InvalidChoiceError):
        wrist_coupling("999999")


def test_joint_side_terms(rng):
    model = ActuationModel.zero().with_vector(np.zeros(len(ActuationModel.zero().labels)))
    coefficients = {"joint.yaw.coulomb": 0.3, "joint.yaw.viscous": 0.2, "joint.yaw.offset": -0.1,
                    "joint.yaw.armature": 0.05, "joint.roll.spring": 0.02}
    model = ActuationModel(coefficients=coefficients)
    q, v, a = rng.normal(size=(3, 10, 7))
    tau = model.effort(q, v, a)
    eps = model.smoothing["yaw"]
    assert_close(tau[:, 0], 0.3 * np.tanh(v[:, 0] / eps) + 0.2 * v[:, 0] - 0.1 + 0.05 * a[:, 0], atol=1e-15, what="yaw")
    assert_close(tau[:, 3], 0.02 * q[:, 3], atol=1e-15, what="roll spring")
    assert_close(tau[:, [1, 2, 4, 5, 6]], 0.0, atol=0, what="the other joints")


def test_motor_side_terms_balance_power(rng):
    base = ActuationModel.zero()
    motor = [i for i, t in enumerate(base.terms) if t.side == "motor"]
    values = np.zeros(len(base.labels))
    values[motor] = rng.uniform(0.1, 1.0, size=len(motor))
    model = base.with_vector(values)
    q, v, a = rng.normal(size=(3, 8, 7))
    t = 0.01 * np.arange(8)
    tau = model.effort(q, v, a, t=t)
    wrist = [PSM_JOINTS.index(j) for j in WRIST_JOINTS]
    A = model.coupling
    v_motor = v[:, wrist] @ np.linalg.inv(A).T
    a_motor = a[:, wrist] @ np.linalg.inv(A).T
    q_motor = q[:, wrist] @ np.linalg.inv(A).T
    c = {term.label: x for term, x in zip(model.terms, values)}
    z_motor = dahl_state(t, v_motor, [model.dahl_shape[m] for m in WRIST_JOINTS])
    tau_motor = np.column_stack([
        c[f"motor.{m}.coulomb"] * np.tanh(v_motor[:, k] / model.smoothing[m]) + c[f"motor.{m}.viscous"] * v_motor[:, k]
        + c[f"motor.{m}.offset"] + c[f"motor.{m}.armature"] * a_motor[:, k] + c[f"motor.{m}.spring"] * q_motor[:, k]
        + c[f"motor.{m}.dahl"] * z_motor[:, k] for k, m in enumerate(WRIST_JOINTS)])
    assert_close(tau[:, wrist] @ A, tau_motor, atol=1e-14, what="A^T tau_joint = tau_motor")
    assert_close(np.sum(tau[:, wrist] * v[:, wrist], axis=1), np.sum(tau_motor * v_motor, axis=1), atol=1e-12,
                 what="power")
    assert_close(tau[:, :4], 0.0, atol=0, what="arm joints untouched")


def test_section_round_trip_and_errors(rng):
    base = ActuationModel.zero()
    model = base.with_vector(rng.uniform(0, 1, size=len(base.labels)))
    again = ActuationModel.from_dict(model.to_dict())
    assert_close(again.vector, model.vector, atol=0, what="coefficients")
    assert again.smoothing == model.smoothing
    section = model.to_dict()
    section["joints"]["yaw"]["coulomb"] = -1.0
    with pytest.raises(InvalidValueError, match=r"actuation.joints.yaw.coulomb: must be non-negative"):
        ActuationModel.from_dict(section)
    with pytest.raises(InvalidValueError, match=r"unknown term"):
        ActuationModel.from_dict({"joints": {"yaw": {"spring": 1.0}}})
    with pytest.raises(InvalidValueError, match=r"unknown name 'elbow'"):
        ActuationModel.from_dict({"joints": {"elbow": {"coulomb": 1.0}}})
    with pytest.raises(InvalidValueError, match=r"smoothing: must be positive"):
        ActuationModel.from_dict({"motors": {"jaw": {"smoothing": 0.0}}})
    with pytest.raises(InvalidValueError, match=r"must be a finite number"):
        ActuationModel.from_dict({"joints": {"yaw": {"viscous": "1e-3"}}})


def test_dahl_state_against_a_fine_integration_and_its_hysteresis():
    t = np.linspace(0.0, 4.0, 401)
    v = np.column_stack([np.cos(np.pi * t), 0.3 * np.sin(2 * np.pi * t)])
    shape = np.array([8.0, 30.0])
    z = dahl_state(t, v, shape)
    # reference: explicit Euler on a 100x finer grid with the rate interpolated piecewise constant
    fine = np.linspace(0.0, 4.0, 40001)
    v_fine = v[np.minimum(np.searchsorted(t, fine, side="left"), len(t) - 1)]
    state = np.sign(v[0]).astype(float)
    reference = [state.copy()]
    for k in range(1, len(fine)):
        dt = fine[k] - fine[k - 1]
        state = state + dt * shape * (v_fine[k] - np.abs(v_fine[k]) * state)
        reference.append(state.copy())
    reference = np.array(reference)[::100]
    assert_close(z, reference, atol=2e-3, what="Dahl state vs a fine Euler integration")
    assert np.all(np.abs(z) <= 1.0)
    # hysteresis: after the reversal at t = 0.5 s the state turns over a travel of about 1/shape
    travel = np.cumsum(np.abs(v[:, 0]) * np.gradient(t))
    after = (t > 0.5) & (z[:, 0] < 0)
    first = np.flatnonzero(after)[0]
    reversal = np.flatnonzero(t > 0.5)[0]
    assert 0.3 / shape[0] < travel[first] - travel[reversal] < 3.0 / shape[0]


def test_dahl_terms_need_the_times():
    model = ActuationModel(coefficients={"joint.roll.dahl": 0.01})
    q = v = a = np.zeros((5, 7))
    with pytest.raises(InvalidValueError, match="need the trajectory's sample times"):
        model.effort(q, v, a)
    t = np.arange(5) * 0.01
    v = np.ones((5, 7))
    assert_close(model.effort(q, v, a, t=t)[:, 3], 0.01, atol=1e-15, what="steady sliding: dahl * 1")


def test_a_counterbalance_of_the_inserted_mass_cancels_the_insertion_gravity(rng):
    from psm_model import load_model
    from psm_model.description.parameter_files import load_parameter_set

    psm = load_model("full", params="rbe501")
    links = load_parameter_set("rbe501").links
    carried = sum(links[name].mass for name in ("insertion_link", "roll_link", "wrist_pitch_link",
                                                "wrist_yaw_link", "jaw_link"))
    model = ActuationModel(coefficients={"joint.insertion.counterbalance": carried})
    q = psm.random_configuration(rng, 20)
    rest = np.zeros_like(q)
    gravity = np.asarray(psm.gravity_torque(q))
    total = gravity + model.model_effort(psm, q, rest, rest)
    assert np.max(np.abs(gravity[:, 2])) > 1.0, "the test needs configurations where insertion carries weight"
    assert_close(total[:, 2], 0.0, atol=1e-12, what="insertion gravity + counterbalance")
