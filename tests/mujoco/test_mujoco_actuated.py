"""The MuJoCo plant with the whole actuation model (psm_model.simulation.mujoco_actuated) against the
model's own RK4 plant with it (psm_model.simulation.ActuatedPlant): the same arm, two engines."""

from __future__ import annotations

import numpy as np

import psm_model
from helpers import assert_close
from psm_model.simulation import actuation_feedforward, integrate, stage_times

MID = np.array([0.15, 0.1, 0.13, 0.2, 0.1, -0.1, 0.4])
AMPLITUDE = np.array([0.25, 0.2, 0.03, 0.4, 0.3, 0.3, 0.2])
OMEGA = 2 * np.pi * np.array([0.31, 0.43, 0.37, 0.53, 0.47, 0.59, 0.41])


def _reference(t):
    phase = OMEGA * t[:, None]
    return MID + AMPLITUDE * np.sin(phase), AMPLITUDE * OMEGA * np.cos(phase), -AMPLITUDE * OMEGA ** 2 * np.sin(phase)


def test_the_whole_actuation_on_mujoco_matches_the_rk4_plant_open_loop(mujoco):
    """0.3 s open loop under the whole inverse dynamics (Dahl, offsets, counterbalance, motor terms)."""
    from psm_model.simulation.mujoco_actuated import ActuationForce, actuated_plant
    from psm_model.simulation.mujoco_plant import run

    arm = psm_model.load_model("simplified", params="wpi2018")
    actuation = arm.variant.parameter_set.actuation
    times = np.arange(301) * 1e-3
    stage_q, stage_v, stage_a = _reference(stage_times(times))
    stage_effort = np.asarray(arm.rnea(stage_q, stage_v, stage_a)) + actuation_feedforward(
        arm, actuation, times, stage_q, stage_v, stage_a)
    q_rk4, _, diverged = integrate(arm, times, stage_effort, stage_q[0], stage_v[0], actuation=actuation)
    assert diverged is None
    q_ref, v_ref, _ = _reference(times)
    plant = actuated_plant(arm, actuation)
    whole = run(plant, arm, times, q_ref, v_ref, stage_effort[0::2], applied=ActuationForce(arm, actuation))
    bare = run(plant, arm, times, q_ref, v_ref, stage_effort[0::2])
    assert whole["diverged_at"] is None
    # efforts held over 1 ms steps and the wrist's off-diagonal rotor inertia explicit: 1e-3 rad
    assert_close(whole["q"], q_rk4, atol=1e-3, what="MuJoCo (whole actuation) vs RK4 joints [rad; m]")
    assert np.abs(bare["q"] - q_rk4).max() > 0.1, "without the applied terms the arm must drift away"
