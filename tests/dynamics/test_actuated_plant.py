"""The simulation plant with an actuation model: forward and inverse dynamics, the Dahl states,
the step limit, and rigid sets left exactly as they were.

Independent references: the actuation model's own regressor (ActuationModel.effort, column by
column) for the plant's channel form, finite differences for the friction's fastest rate, the
trajectory itself for forward(inverse(tau)), and a Runge-Kutta 4 loop written here for the rigid
plant (bit-identical).
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from helpers import assert_close

from psm_model import load_model
from psm_model.actuation import ActuationModel, channel_form, dahl_state
from psm_model.cli import id as id_cli
from psm_model.cli import ik as ik_cli
from psm_model.derivatives import JointReference
from psm_model.simulation import (STIFF_STEP_FACTOR, ActuatedPlant, model_actuation, simulate_tracking, stage_times,
                                step_grid)

AMPLITUDE = np.array([0.5, 0.4, 0.05, 1.0, 0.8, 0.8, 0.5])
OMEGA = np.array([1.3, 2.1, 0.7, 3.0, 2.5, 1.9, 1.1])
CENTRE = np.array([0.0, 0.0, 0.12, 0.0, 0.0, 0.0, 0.5])


def sinusoid_reference(duration, dt=0.01):
    t = np.arange(0.0, duration + dt / 2, dt)
    phase = OMEGA * t[:, None] + 0.3
    q = CENTRE + AMPLITUDE * np.sin(phase)
    return JointReference(t, q, AMPLITUDE * OMEGA * np.cos(phase), -AMPLITUDE * OMEGA ** 2 * np.sin(phase))


@pytest.fixture(scope="module")
def wpi_psm():
    return load_model("simplified", params="wpi2018")


def random_actuation(rng) -> ActuationModel:
    """Every term non-zero (motor-side ones too), signs as the set's validation allows."""
    base = ActuationModel.zero()
    values = rng.uniform(0.01, 0.2, len(base.labels))
    return base.with_vector(values)


def test_channel_form_is_the_actuation_model(rng):
    actuation = random_actuation(rng)
    form = channel_form(actuation)
    q, v, a = rng.normal(size=(3, 40, 7))
    along = rng.normal(size=40)
    expected = actuation.regressor(q, v, a, along) @ actuation.vector  # Dahl columns zero without t
    assert_close(form.effort(q, v, None, along) + a @ form.inertia, expected, atol=1e-13, what="batched efforts")
    for k in range(3):  # one sample at a time, as the plant evaluates it
        assert_close(form.effort(q[k], v[k], None, float(along[k])) + form.inertia @ a[k], expected[k], atol=1e-13,
                     what="one-sample efforts")
    # The Dahl terms: the states of the joints and the motors (motor rates A^-1 v_wrist).
    t = np.cumsum(rng.uniform(0.001, 0.01, 40))
    with_dahl = actuation.effort(q, v, a, along, t)
    z = np.hstack([dahl_state(t, v, form.dahl_shape[:7]), dahl_state(t, v @ form.selection[7:].T, form.dahl_shape[7:])])
    assert_close(form.effort(q, v, z, along) + a @ form.inertia, with_dahl, atol=1e-13, what="efforts with Dahl states")
    # The rotor inertia: joint armature on the diagonal, A^-T diag(J_m) A^-1 on the wrist block.
    inverse = np.linalg.inv(actuation.coupling)
    motor = np.array([actuation.coefficients[f"motor.{j}.armature"] for j in ("wrist_pitch", "wrist_yaw", "jaw")])
    expected_inertia = np.diag([actuation.coefficients[f"joint.{j}.armature"] for j in actuation.joint_names])
    expected_inertia[4:, 4:] += inverse.T @ np.diag(motor) @ inverse
    assert_close(form.inertia, expected_inertia, atol=1e-15, what="rotor inertia")
    assert np.abs(form.inertia[4:, 4:] - np.diag(np.diag(form.inertia[4:, 4:]))).max() > 1e-3, "not diagonal"


def test_plant_forward_dynamics_inverts_its_inverse_dynamics(rng):
    psm = load_model("full", params="rbe501")
    actuation = random_actuation(rng)
    plant = ActuatedPlant(psm, actuation)
    form = plant.form
    for _ in range(5):
        q = psm.random_configuration(rng)
        v, a = rng.normal(size=(2, 7))
        z = rng.uniform(-1.0, 1.0, len(form.selection))
        tau = plant.inverse_dynamics(q, v, a, z)
        # independent: rigid RNEA plus the actuation model's regressor with these Dahl states
        along = float(psm.forward_kinematics(q, frame="insertion_link")[:3, 2] @ psm.gravity)
        rest = actuation.regressor(q, v, a, along) @ actuation.vector + form.dahl * z @ form.selection
        assert_close(tau, psm.rnea(q, v, a) + rest, atol=1e-12, what="inverse dynamics with actuation")
        assert_close(plant.acceleration(q, v, tau, z), a, atol=1e-9, rtol=1e-9, what="forward of inverse")
    assert np.abs(tau - psm.rnea(q, v, a)).max() > 1e-2, "the actuation must change the efforts"


def test_fastest_rate_is_the_jacobians_spectral_radius(wpi_psm, rng):
    plant = ActuatedPlant(wpi_psm, model_actuation(wpi_psm))
    form = plant.form
    q = wpi_psm.random_configuration(rng)
    n, c = 7, len(form.selection)
    tau = plant.inverse_dynamics(q, np.zeros(n), np.zeros(n), np.zeros(c))

    def f(x):
        v, z = x[:n], x[n:]
        return np.concatenate([plant.acceleration(q, v, tau, z), form.dahl_rate(v, z)])

    step = 1e-7
    jacobian = np.empty((n + c, n + c))
    for k in range(n + c):
        dx = np.zeros(n + c)
        dx[k] = step
        jacobian[:, k] = (f(dx) - f(-dx)) / (2 * step)
    # Dahl states with a zero coefficient do not feed back: drop them from the reference too.
    keep = np.concatenate([np.arange(n), n + np.flatnonzero(form.dahl != 0.0)])
    radius = np.abs(np.linalg.eigvals(jacobian[np.ix_(keep, keep)])).max()
    assert_close(plant.fastest_rate(q), radius, rtol=1e-5, what="fastest friction rate [1/s]")
    assert radius > 500.0, "wpi2018's roll friction is fast (the reason for the step limit)"


def test_forward_of_inverse_with_the_wpi2018_actuation(wpi_psm):
    reference = sinusoid_reference(1.0)
    results = simulate_tracking(wpi_psm, reference)
    rate = max(ActuatedPlant(wpi_psm, model_actuation(wpi_psm)).fastest_rate(qk)
               for qk in reference.q[np.unique(np.linspace(0, len(reference.q) - 1, 11).astype(int))])
    for name, result in results.items():
        assert result.diverged_at is None, name
        assert_close(result.max_step, STIFF_STEP_FACTOR / rate, rtol=1e-12, what="the step limit")
        assert result.max_step < 1e-3
        # friction damps the open loop too: both runs stay on the trajectory
        assert result.tip_position_error.max() < 1e-9, result.summary()
        assert np.abs(result.joint_error).max() < 1e-7, result.summary()
    # The same feedforward on the rigid plant (or the rigid feedforward on the actuated one)
    # leaves the trajectory: the actuation is in both, and it matters.
    rigid_plant = simulate_tracking(wpi_psm, reference, actuation=None,
                                    controller_actuation=model_actuation(wpi_psm), controllers=("feedforward",))
    assert rigid_plant["feedforward"].tip_position_error.max() > 1e-3
    rigid_feedforward = simulate_tracking(wpi_psm, reference, controller_actuation=None, controllers=("feedforward",))
    assert rigid_feedforward["feedforward"].tip_position_error.max() > 1e-3


def test_dahl_states_converge_with_the_step(rng):
    # A Dahl-only model (no stiff friction, so the step is the one asked for), no gravity: the
    # open-loop error shrinks faster than h^2 as the step halves (about 8x: the |w| kink of the
    # Dahl rate at each reversal costs Runge-Kutta 4 its fourth order there).
    psm = load_model("full", params="rbe501", gravity=(0.0, 0.0, 0.0))
    actuation = ActuationModel.zero()
    coefficients = {f"joint.{j}.dahl": 0.05 for j in ("yaw", "pitch", "insertion")}
    coefficients.update({f"motor.{j}.dahl": 0.001 for j in ("wrist_pitch", "wrist_yaw", "jaw")})
    actuation = actuation.with_vector([coefficients.get(label, 0.0) for label in actuation.labels])
    reference = sinusoid_reference(1.0)
    errors = []
    for step in (1e-3, 5e-4):
        run = simulate_tracking(psm, reference, max_step=step, actuation=actuation,
                                controllers=("feedforward",))["feedforward"]
        assert run.max_step == step
        errors.append(np.abs(run.joint_error).max())
    assert errors[0] < 1e-5, errors
    assert errors[0] / errors[1] > 3.5, f"errors {errors}: the Dahl feedforward must converge with the step"


def test_rigid_set_runs_the_rigid_plant_bit_for_bit(full_psm):
    # rbe501 has no actuation section: the result is today's RK4 of model.forward_dynamics,
    # re-written here in the same arithmetic order.
    assert model_actuation(full_psm) is None
    reference = sinusoid_reference(0.3)
    run = simulate_tracking(full_psm, reference, controllers=("feedforward",))["feedforward"]
    times, _ = step_grid(reference.t, 1e-3)
    q_s, v_s, a_s = reference(stage_times(times))
    effort = full_psm.rnea(q_s, v_s, a_s)
    q, v = q_s[0].copy(), v_s[0].copy()
    states = [q]
    for i in range(len(times) - 1):
        h = times[i + 1] - times[i]
        half = 0.5 * h
        k1 = full_psm.forward_dynamics(q, v, effort[2 * i])
        q2, v2 = q + half * v, v + half * k1
        k2 = full_psm.forward_dynamics(q2, v2, effort[2 * i + 1])
        q3, v3 = q + half * v2, v + half * k2
        k3 = full_psm.forward_dynamics(q3, v3, effort[2 * i + 1])
        q4, v4 = q + h * v3, v + h * k3
        k4 = full_psm.forward_dynamics(q4, v4, effort[2 * i + 2])
        sixth = h / 6.0
        q = q + sixth * (v + 2.0 * (v2 + v3) + v4)
        v = v + sixth * (k1 + 2.0 * (k2 + k3) + k4)
        states.append(q)
    assert np.array_equal(run.q, np.array(states)), "the rigid plant must be bit-identical"
    assert run.max_step == 1e-3
    explicit = simulate_tracking(full_psm, reference, controllers=("feedforward",), actuation=None,
                                 controller_actuation=None)["feedforward"]
    assert np.array_equal(explicit.q, run.q)


def test_psm_id_crown_with_wpi2018_tracks(tmp_path, capsys):
    joints, report = tmp_path / "crown.csv", tmp_path / "report.json"
    assert ik_cli.main(["crown", "--samples", "40", "--duration", "2", "-o", str(joints)]) == 0
    assert id_cli.main([str(joints), "--params", "wpi2018", "--engine", "model", "-o", str(tmp_path / "e.csv"),
                        "--simulate", str(report)]) == 0
    capsys.readouterr()
    data = json.loads(report.read_text())
    assert data["actuation_efforts"] is True
    assert data["integrator"]["max_step_s"] < 1e-3
    assert data["computed_torque"]["tip_position_error_max_m"] < 1e-6
    assert data["feedforward"]["tip_position_error_max_m"] < 1e-6
    # --rigid-only: neither the plant nor the feedforward has the actuation, so the step is the default
    assert id_cli.main([str(joints), "--params", "wpi2018", "--engine", "model", "--rigid-only", "-o",
                        str(tmp_path / "r.csv"), "--simulate", str(report)]) == 0
    capsys.readouterr()
    data = json.loads(report.read_text())
    assert data["actuation_efforts"] is False and data["integrator"]["max_step_s"] == 1e-3
    assert data["computed_torque"]["tip_position_error_max_m"] < 1e-6
