"""Forward simulation: the integrator, forward(inverse(tau)), and computed-torque tracking.

Independent references: energy conservation on the mimic-free tree (tests/reduced_reference.py),
the fourth-order convergence of Runge-Kutta 4, the equilibrium of the control law solved
directly, and the trajectory itself (the efforts from inverse dynamics must reproduce it).
"""

from __future__ import annotations

import json

import numpy as np
import pinocchio as pin
import pytest
from helpers import assert_close
from reduced_reference import ReducedReference

from psm_model import load_model
from psm_model.derivatives import JointReference, spline_rates
from psm_model.errors import InvalidChoiceError
from psm_model.simulation import integrate, simulate_tracking, stage_times, step_grid

AMPLITUDE = np.array([0.5, 0.4, 0.05, 1.0, 0.8, 0.8, 0.5])
OMEGA = np.array([1.3, 2.1, 0.7, 3.0, 2.5, 1.9, 1.1])
CENTRE = np.array([0.0, 0.0, 0.12, 0.0, 0.0, 0.0, 0.5])


def sinusoid_reference(duration, dt=0.01, analytic_rates=True):
    t = np.arange(0.0, duration + dt / 2, dt)
    phase = OMEGA * t[:, None] + 0.3
    q = CENTRE + AMPLITUDE * np.sin(phase)
    if analytic_rates:
        v, a = AMPLITUDE * OMEGA * np.cos(phase), -AMPLITUDE * OMEGA ** 2 * np.sin(phase)
    else:
        v, a = spline_rates(t, q)
    return JointReference(t, q, v, a)


def test_step_grid_contains_every_sample(rng):
    t = np.concatenate([[0.0], np.cumsum(rng.uniform(0.0003, 0.0047, 50))])
    times, index = step_grid(t, 1e-3)
    assert np.array_equal(times[index], t), "every sample must be a step point, exactly"
    steps = np.diff(times)
    assert steps.min() > 0 and steps.max() <= 1e-3 * (1 + 1e-12)
    for k in range(len(t) - 1):  # equal steps within each interval, as few as possible
        within = steps[index[k]:index[k + 1]]
        assert_close(within, (t[k + 1] - t[k]) / len(within), atol=1e-15, what=f"steps of interval {k}")
        assert len(within) == int(np.ceil((t[k + 1] - t[k]) / 1e-3 - 1e-9))
    stages = stage_times(times)
    assert_close(stages[0::2], times, atol=0, what="stage step points")
    assert_close(stages[1::2], 0.5 * (times[1:] + times[:-1]), atol=0, what="stage midpoints")
    with pytest.raises(InvalidChoiceError, match="integration step"):
        step_grid(t, 0.0)


def test_energy_is_conserved_without_effort(full_psm, rng):
    # tau = 0: kinetic + potential energy is constant. Evaluated on the mimic-free tree.
    reference = ReducedReference(full_psm.urdf_path, full_psm.joint_names)
    times = np.linspace(0.0, 0.3, 601)
    q0 = full_psm.random_configuration(rng)
    q0[2] = 0.12
    v0 = rng.uniform(-0.5, 0.5, 7)
    q, v, diverged = integrate(full_psm, times, np.zeros((2 * len(times) - 1, 7)), q0, v0)
    assert diverged is None
    mass = sum(inertia.mass for inertia in reference.model.inertias)
    g = np.array([0.0, 0.0, -9.81])

    def energy(qk, vk):
        com = pin.centerOfMass(reference.model, reference.data, reference.q_full(qk))
        return reference.kinetic_energy(qk, vk) - mass * g @ com

    energies = np.array([energy(qk, vk) for qk, vk in zip(q, v)])
    moved = np.abs(q[-1] - q0).max()
    assert moved > 0.05, f"the arm should fall under gravity (moved {moved})"
    assert_close(energies, energies[0], atol=1e-7, what="total energy [J]")


def test_runge_kutta_converges_at_fourth_order(full_psm):
    # Successive halvings of the step: the differences of the final states shrink by 2^4.
    q0 = np.array([0.2, -0.3, 0.1, 0.5, 0.3, -0.2, 0.4])
    v0 = np.array([0.2, -0.2, 0.02, 0.3, 0.2, -0.3, 0.1])
    effort = np.array([0.05, -0.05, 0.5, 0.01, 0.02, 0.01, 0.005])

    def final_state(steps):
        times = np.linspace(0.0, 0.1, steps + 1)
        return integrate(full_psm, times, np.tile(effort, (2 * steps + 1, 1)), q0, v0)[0][-1]

    states = [final_state(n) for n in (100, 200, 400, 800)]
    differences = np.array([np.abs(states[i] - states[i + 1]).max() for i in range(3)])
    ratios = differences[:-1] / differences[1:]
    assert np.all((ratios > 14) & (ratios < 18)), f"differences {differences}, ratios {ratios} (expected 16)"


@pytest.mark.parametrize("model", ["full", "simplified"])
def test_forward_of_inverse_returns_the_trajectory(model):
    # Without gravity the PSM has no unstable equilibrium, so the open-loop run stays on the
    # trajectory over its whole length; what remains is the Runge-Kutta error, largest on the
    # light wrist, and it shrinks like h^4.
    psm = load_model(model, params="rbe501", gravity=(0.0, 0.0, 0.0))
    reference = sinusoid_reference(2.0)
    results = simulate_tracking(psm, reference)
    for name, result in results.items():
        assert result.diverged_at is None
        assert_close(result.q, result.q_reference, atol=5e-7, what=f"{model} {name} joints, no gravity")
        assert result.tip_position_error.max() < 5e-9, name
    coarse = np.abs(results["feedforward"].joint_error).max()
    fine = simulate_tracking(psm, reference, max_step=5e-4, controllers=("feedforward",))["feedforward"]
    assert 8 < coarse / np.abs(fine.joint_error).max() < 20, "open-loop error should scale like h^4"
    assert_close(results["computed_torque"].q, results["computed_torque"].q_reference, atol=3e-9,
                 what=f"{model} computed torque, no gravity")


@pytest.mark.parametrize("model", ["full", "simplified"])
def test_computed_torque_tracks_under_gravity(model, psm_loader):
    psm = psm_loader(model, "400006")
    reference = sinusoid_reference(2.0, analytic_rates=False)
    results = simulate_tracking(psm, reference)
    ct, ff = results["computed_torque"], results["feedforward"]
    assert ct.tip_position_error.max() < 1e-9, ct.summary()
    assert np.abs(ct.joint_error).max() < 1e-8, ct.summary()
    # Open loop under gravity, the light wrist is unstable: the drift grows from rounding.
    early = ff.t <= 0.05
    assert ff.tip_position_error[early].max() < 1e-9, "open loop must start on the trajectory"
    metrics = ct.metrics()
    assert metrics["tip_position_error_max_m"] == pytest.approx(ct.tip_position_error.max(), rel=0, abs=0)
    json.dumps({"ct": metrics, "ff": ff.metrics()}, allow_nan=False)


def test_computed_torque_corrects_wrong_feedforward(full_psm):
    # Feedforward from a model whose gravity is 10 % weak: closed loop stays close.
    weak = load_model("full", params="rbe501", gravity=(0.0, 0.0, -0.9 * 9.81))
    reference = sinusoid_reference(1.0)
    results = simulate_tracking(full_psm, reference, controller_model=weak)
    ct, ff = results["computed_torque"], results["feedforward"]
    assert ct.tip_position_error.max() < 5e-4, ct.summary()
    assert ff.tip_position_error.max() > 100 * ct.tip_position_error.max(), (ff.summary(), ct.summary())


def test_computed_torque_equilibrium_with_per_joint_gains(full_psm, rng):
    # Holding q_r with a weak-gravity feedforward, the arm settles where
    # g(q) = tau_ff + M(q) Kp (q_r - q): solve that directly and compare.
    q_r = full_psm.random_configuration(rng)
    q_r[2] = 0.1
    t = np.array([0.0, 0.6])
    hold = np.tile(q_r, (2, 1))
    reference = JointReference(t, hold, np.zeros((2, 7)), np.zeros((2, 7)))
    weak_model = load_model("full", params="rbe501", gravity=(0.0, 0.0, -0.9 * 9.81))
    kp = np.array([1e4, 2e4, 1e4, 3e4, 1e4, 2e4, 1e4])
    kd = 2.0 * np.sqrt(kp)
    result = simulate_tracking(full_psm, reference, controller_model=weak_model, kp=kp, kd=kd,
                               controllers=("computed_torque",))["computed_torque"]
    tau_ff = weak_model.gravity_torque(q_r)
    q = q_r.copy()
    for _ in range(20):  # Newton on r(q) = g(q) - tau_ff - M(q) Kp (q_r - q), Jacobian by differences
        residual = full_psm.gravity_torque(q) - tau_ff - full_psm.mass_matrix(q) @ (kp * (q_r - q))
        jac = np.empty((7, 7))
        for i in range(7):
            dq = np.zeros(7)
            dq[i] = 1e-7
            plus = full_psm.gravity_torque(q + dq) - tau_ff - full_psm.mass_matrix(q + dq) @ (kp * (q_r - q - dq))
            jac[:, i] = (plus - residual) / 1e-7
        q = q - np.linalg.solve(jac, residual)
    assert np.abs(q - q_r).max() > 1e-5, "the weak feedforward must leave a visible offset"
    assert_close(result.q[-1], q, atol=1e-10, what="settled configuration vs the law's equilibrium")
    assert_close(result.v[-1], 0.0, atol=1e-8, what="settled velocity")


def test_unstable_integration_is_reported_not_raised(full_psm):
    # A 50 ms step with Kp = 1e4 is outside the stability region of Runge-Kutta 4.
    t = np.array([0.0, 40.0])
    q_r = np.array([0.1, 0.1, 0.1, 0.0, 0.1, 0.1, 0.2])
    reference = JointReference(t, np.tile(q_r, (2, 1)), np.zeros((2, 7)), np.zeros((2, 7)))
    result = simulate_tracking(full_psm, reference, max_step=0.05,
                               controllers=("computed_torque",))["computed_torque"]
    assert result.diverged_at is not None and 0.0 < result.diverged_at <= 40.0
    assert len(result.t) == len(result.q) < 801
    assert np.all(np.isfinite(result.q))
    metrics = result.metrics()
    json.dumps(metrics, allow_nan=False)
    assert metrics["diverged_at_s"] == result.diverged_at
    assert "diverged" in result.summary()


def test_bad_gains_refused(full_psm):
    reference = sinusoid_reference(0.05)
    with pytest.raises(InvalidChoiceError, match="kp"):
        simulate_tracking(full_psm, reference, kp=[1.0, 2.0])
    with pytest.raises(InvalidChoiceError, match="kd"):
        simulate_tracking(full_psm, reference, kd=-1.0)
    with pytest.raises(InvalidChoiceError, match="controller"):
        simulate_tracking(full_psm, reference, controllers=("pid",))


def test_progress_is_reported_per_controller(full_psm):
    calls = []
    reference = sinusoid_reference(0.5)
    simulate_tracking(full_psm, reference,
                      progress=lambda controller, fraction: calls.append((controller, fraction)))
    for controller in ("feedforward", "computed_torque"):
        fractions = [f for c, f in calls if c == controller]
        assert fractions[0] == 0.0 and fractions[-1] == 1.0 and np.all(np.diff(fractions) > 0), fractions
        assert 50 <= len(fractions) <= 102


def test_open_loop_run_reports_when_it_leaves_the_joint_limits(full_psm):
    """Feedforward alone drifts (the hanging arm is unstable); the report says when a joint
    first leaves its limits, checked here against the simulated states themselves."""
    from psm_model.derivatives import JointReference
    from psm_model.simulation import simulate_tracking

    t = np.linspace(0.0, 3.0, 61)
    q = np.tile([0.1, 0.2, 0.12, 0.0, 0.0, 0.0, 0.0], (len(t), 1))  # hold still
    reference = JointReference(t, q, np.zeros_like(q), np.zeros_like(q))
    runs = simulate_tracking(full_psm, reference)
    arm = full_psm.joint_names[:6]
    for run in runs.values():
        for joints in (full_psm.joint_names, arm):
            index = [full_psm.joint_names.index(j) for j in joints]
            outside = ((run.q < full_psm.lower_limits) | (run.q > full_psm.upper_limits))[:, index]
            metrics = run.metrics(joints)
            if outside.any():
                first = int(np.flatnonzero(outside.any(axis=1))[0])
                assert metrics["left_joint_limits_at_s"] == run.t[first]
                assert metrics["left_joint_limits_joint"] in [j for j, o in zip(joints, outside[first]) if o]
            else:
                assert metrics["left_joint_limits_at_s"] is None and metrics["left_joint_limits_joint"] is None
    assert runs["computed_torque"].metrics()["left_joint_limits_at_s"] is None
    assert runs["feedforward"].metrics()["left_joint_limits_at_s"] is not None
