"""RNE dynamics against Pinocchio (PSM variants and example-robot-data robots) and identities.

Pinocchio comparisons: 1e-9 x max(1, |reference|) per quantity (mass matrix: Pinocchio's crba
with pin.Convention.WORLD; forward dynamics: solving with it). Identities between the
hand-written algorithms (mass matrix from body Jacobians vs RNE; kinetic energy from body
twists vs 1/2 v^T M v): 1e-12 relative. Finite differences (step 1e-6): 1e-7 relative. The
power balance along an RK4 simulation: see its test.
"""

from __future__ import annotations

import numpy as np
import pytest

from helpers import assert_close
from poe.support import PSM_VARIANTS, ROBOTS, assert_scaled, poe_psm, random_state, robot_pair
from psm_model import PsmModel
from psm_model.backends.poe import PoeModel

SAMPLES = 6


def _scale(x) -> float:
    return max(1.0, float(np.max(np.abs(x))))


# ---------------------------------------------------------------------------- Pinocchio, PSM
@pytest.mark.parametrize("model,tool", PSM_VARIANTS)
def test_psm_dynamics_match_pinocchio(model, tool, psm_loader, rng):
    poe = poe_psm(model, tool)
    reference = psm_loader(model, tool)
    assert poe.joint_names == reference.joint_names
    q, v, a = random_state(poe, rng, SAMPLES)
    tau = poe.rnea(q, v, a)
    M = poe.mass_matrix(q)
    g = poe.gravity_torque(q)
    h = poe.nonlinear_effects(q, v)
    for k in range(SAMPLES):
        assert_scaled(tau[k], reference.rnea(q[k], v[k], a[k]), what=f"{model}/{tool} rnea, sample {k}")
        assert_scaled(M[k], reference.mass_matrix(q[k]), what=f"{model}/{tool} mass matrix, sample {k}")
        assert_scaled(g[k], reference.gravity_torque(q[k]), what=f"{model}/{tool} gravity, sample {k}")
        assert_scaled(h[k], reference.nonlinear_effects(q[k], v[k]), what=f"{model}/{tool} nle, sample {k}")
    tau2 = tau + rng.normal(size=tau.shape)
    accel = poe.forward_dynamics(q, v, tau2)
    for k in range(SAMPLES):
        assert_scaled(accel[k], reference.forward_dynamics(q[k], v[k], tau2[k]), what=f"{model}/{tool} fd, sample {k}")


def test_batched_rnea_on_the_full_psm_matches_pinocchio_to_1e_10(full_psm, rng):
    poe = poe_psm("full", "400006")
    q, v, a = random_state(poe, rng, 2000)
    v *= 2.0
    a *= 10.0
    expected = full_psm.rnea(q, v, a)
    tau = poe.rnea(q, v, a)
    # relative to each sample's largest effort
    scale = np.maximum(np.abs(expected).max(axis=1, keepdims=True), 1e-3)
    worst = float(np.max(np.abs(tau - expected) / scale))
    assert worst <= 1e-10, f"worst relative difference {worst:.3e}"


def test_gravity_direction_is_followed(rng):
    direction = rng.normal(size=3)
    gravity = 9.81 * direction / np.linalg.norm(direction)
    poe = PoeModel.from_variant("full", gravity=gravity, params="rbe501")
    reference = PsmModel.from_variant("full", gravity=gravity, params="rbe501")
    q, v, a = random_state(poe, rng, 3)
    for k in range(3):
        assert_scaled(poe.rnea(q[k], v[k], a[k]), reference.rnea(q[k], v[k], a[k]), what="rnea, tilted gravity")
    poe.gravity = (0.0, 0.0, 0.0)
    assert_close(poe.gravity_torque(q), 0.0, atol=1e-15, what="no gravity, no gravity torque")
    assert_close(poe.gravity, 0.0, what="gravity setter")


# ---------------------------------------------------------------------------- Pinocchio, others
@pytest.mark.parametrize("robot", sorted(ROBOTS))
def test_other_robots_dynamics_match_pinocchio(robot, rng):
    poe, reference = robot_pair(robot)
    q, v, a = random_state(poe, rng, 4)
    tau = poe.rnea(q, v, a)
    M = poe.mass_matrix(q)
    g = poe.gravity_torque(q)
    h = poe.nonlinear_effects(q, v)
    accel = poe.forward_dynamics(q, v, tau)
    for k in range(len(q)):
        assert_scaled(tau[k], reference.rnea(q[k], v[k], a[k]), what=f"{robot} rnea")
        assert_scaled(M[k], reference.mass_matrix(q[k]), what=f"{robot} mass matrix")
        assert_scaled(g[k], reference.gravity_torque(q[k]), what=f"{robot} gravity")
        assert_scaled(h[k], reference.nonlinear_effects(q[k], v[k]), what=f"{robot} nle")
        assert_scaled(accel[k], reference.forward_dynamics(q[k], v[k], tau[k]), what=f"{robot} forward dynamics")


# ---------------------------------------------------------------------------- identities
MODELS_FOR_IDENTITIES = [("full", "400006"), ("simplified", "420006")]


@pytest.mark.parametrize("model,tool", MODELS_FOR_IDENTITIES)
def test_mass_matrix_is_symmetric_positive_definite_and_agrees_with_rne(model, tool, rng):
    poe = poe_psm(model, tool)
    q, v, a = random_state(poe, rng, 20)
    M = poe.mass_matrix(q)  # composite inertias: symmetric by construction
    # the columns M e_j = rnea(q, 0, e_j) - g(q) from RNE are not: their symmetry is a check
    g = poe.gravity_torque(q)
    zeros = np.zeros_like(v)
    M_rne = np.stack([poe.rnea(q, zeros, np.broadcast_to(e, v.shape)) - g for e in np.eye(poe.nq)], axis=2)
    assert_close(M_rne, np.swapaxes(M_rne, 1, 2), atol=1e-12 * _scale(M_rne), what="RNE M - M^T")
    assert_close(M_rne, M, atol=1e-12 * _scale(M), what="RNE columns vs composite-inertia M")
    assert np.all(np.linalg.eigvalsh(M) > 0.0), "M not positive definite"
    assert np.all(np.linalg.eigvalsh(0.5 * (M_rne + np.swapaxes(M_rne, 1, 2))) > 0.0), "RNE M not positive definite"
    # M from body Jacobians (sum J^T G J) against M a = rnea(q, 0, a) - g(q)
    Ma = np.einsum("nij,nj->ni", M, a)
    rne = poe.rnea(q, np.zeros_like(v), a) - poe.gravity_torque(q)
    assert_close(Ma, rne, atol=1e-12 * _scale(rne), what="M a vs RNE")
    # kinetic energy from body twists against 1/2 v^T M v
    assert_close(poe.kinetic_energy(q, v), 0.5 * np.einsum("ni,nij,nj->n", v, M, v), atol=1e-12 * _scale(M),
                 what="kinetic energy")
    # h = C v + g, and RNE inverts forward dynamics
    assert_close(np.einsum("nij,nj->ni", poe.coriolis_matrix(q, v), v) + poe.gravity_torque(q), poe.nonlinear_effects(q, v),
                 atol=1e-12 * _scale(poe.nonlinear_effects(q, v)),
                 what="C v + g = h")
    tau = poe.rnea(q, v, a)
    assert_close(poe.forward_dynamics(q, v, tau), a, atol=1e-9 * _scale(a), what="fd(rnea(a)) = a")


@pytest.mark.parametrize("model,tool", MODELS_FOR_IDENTITIES)
def test_gravity_torque_is_the_gradient_of_potential_energy(model, tool, rng):
    poe = poe_psm(model, tool)
    q = poe.random_configuration(rng, 5)
    step = 1e-6
    gradient = np.stack([(poe.potential_energy(q + step * e) - poe.potential_energy(q - step * e)) / (2 * step)
                         for e in np.eye(poe.nq)], axis=1)
    g = poe.gravity_torque(q)
    assert_close(g, gradient, atol=1e-7 * _scale(g), what="g(q) vs dU/dq")


def test_single_sample_calls_equal_batch_rows(rng):
    poe = poe_psm("full", "400006")
    q, v, a = random_state(poe, rng, 3)
    batch = poe.rnea(q, v, a)
    assert_close(poe.rnea(q[1], v[1], a[1]), batch[1], atol=1e-14 * _scale(batch), what="rnea single vs batch")
    assert_close(poe.mass_matrix(q[2]), poe.mass_matrix(q)[2], atol=1e-15, what="M single vs batch")
    assert poe.rnea(q[0], v[0], a[0]).shape == (7,)
    assert isinstance(poe.kinetic_energy(q[0], v[0]), float)


def _rk4_step(poe, t, q, v, dt, torque):
    def derivative(time, x_q, x_v):
        return x_v, poe.forward_dynamics(x_q, x_v, torque(time, x_q))

    k1 = derivative(t, q, v)
    k2 = derivative(t + dt / 2, q + dt / 2 * k1[0], v + dt / 2 * k1[1])
    k3 = derivative(t + dt / 2, q + dt / 2 * k2[0], v + dt / 2 * k2[1])
    k4 = derivative(t + dt, q + dt * k3[0], v + dt * k3[1])
    return (q + dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]),
            v + dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]))


POWER_STEP = 2e-4
POWER_STEPS = 250
#: Central differences of the kinetic energy have an O(dt^2) error: bound relative to max |power|.
POWER_TOLERANCE = 1e-6


@pytest.mark.parametrize("model", ["full", "simplified"])
def test_power_balance_along_a_forward_simulated_motion(model, rng):
    """d/dt (1/2 v^T M v) = v . (tau - g(q)) along motion integrated with RK4 (step 0.2 ms)."""
    poe = poe_psm(model, "400006")
    q0 = poe.random_configuration(rng, 3)
    q0 = 0.5 * (q0 + 0.5 * (poe.lower_limits + poe.upper_limits))  # away from the limits
    v0 = 0.5 * rng.normal(size=q0.shape)
    inertia_scale = np.einsum("nii->ni", poe.mass_matrix(q0))  # joint-space inertia per joint
    amplitude = inertia_scale * rng.uniform(0.5, 2.0, size=q0.shape)
    phase = rng.uniform(0, 2 * np.pi, size=q0.shape)

    def torque(t, q):
        return poe.gravity_torque(q) * 0.9 + amplitude * np.sin(3.0 * t + phase)

    q, v, t = q0, v0, 0.0
    energies, powers = [], []
    for _ in range(POWER_STEPS + 1):
        energies.append(poe.kinetic_energy(q, v))
        powers.append(np.einsum("ni,ni->n", v, torque(t, q) - poe.gravity_torque(q)))
        q, v = _rk4_step(poe, t, q, v, POWER_STEP, torque)
        t += POWER_STEP
    energies, powers = np.array(energies), np.array(powers)
    dK = (energies[2:] - energies[:-2]) / (2 * POWER_STEP)
    assert np.max(np.abs(powers)) > 1e-3, "the motion does no work; the test would be empty"
    assert_close(dK, powers[1:-1], atol=POWER_TOLERANCE * np.max(np.abs(powers)), what="dK/dt vs v . (tau - g)")
