"""Checks of inverse dynamics along trajectories, the spline rates and the forward simulation.

References: the mimic-free tree reduced by G, the hand-written backend, sinusoids with known
derivatives, energy conservation with zero effort, and tracking under computed torque.
Efforts [N m, N], joints [rad, m], tip positions [m], orientations [rad], energies [J].
"""

from __future__ import annotations

import numpy as np

from psm_model.validation.checks import (
    Check,
    Context,
    at_most,
    default_path,
    figure,
    register,
    section,
    worst_difference,
    worst_relative_one,
)
from psm_model.validation.reduced_tree import ReducedReference

SECTION = section("Inverse dynamics and simulation", "dynamics")
#: The test sinusoid: q = centre + amplitude sin(omega t + phase), per joint.
AMPLITUDE = np.array([0.5, 0.4, 0.05, 1.0, 0.8, 0.8, 0.5])
OMEGA = np.array([1.3, 2.1, 0.7, 3.0, 2.5, 1.9, 1.1])
PHASE = np.array([0.3, -0.2, 1.0, 0.0, 0.7, -1.1, 0.4])
CENTRE = np.array([0.0, 0.0, 0.12, 0.0, 0.0, 0.0, 0.5])


def sinusoid(t, phase=PHASE):
    """q, v, a of the test sinusoid at times t [s], each (N, 7)."""
    angle = OMEGA * np.asarray(t)[:, None] + phase
    return (CENTRE + AMPLITUDE * np.sin(angle), AMPLITUDE * OMEGA * np.cos(angle),
            -AMPLITUDE * OMEGA ** 2 * np.sin(angle))


def _efforts(ctx: Context) -> dict:
    """Batched inverse dynamics of both backends against the reduced tree, full and simplified."""
    from psm_model.inverse_dynamics import gravity_efforts, inverse_dynamics

    rng = ctx.rng("id")
    n = ctx.samples
    err = dict.fromkeys(["pin", "gravity", "poe", "poe_g"], 0.0)
    for model in ("full", "simplified"):
        psm, poe = ctx.psm(model), ctx.poe(model)
        nq = psm.nq
        zero = np.zeros(nq)
        ref = ReducedReference(psm.urdf_path, psm.joint_names, psm.gravity)
        q = psm.random_configuration(rng, n)
        v, a = rng.uniform(-1.0, 1.0, (n, nq)), rng.uniform(-5.0, 5.0, (n, nq))
        tau = inverse_dynamics(psm, q, v, a)
        err["pin"] = max(err["pin"], worst_relative_one(tau, [ref.rnea(*s) for s in zip(q, v, a)]))
        gravity = gravity_efforts(psm, q)
        err["gravity"] = max(err["gravity"], worst_relative_one(gravity, [ref.rnea(x, zero, zero) for x in q]),
                             worst_relative_one(gravity, psm.rnea(q, np.zeros_like(q), np.zeros_like(q))))
        scale = float(np.abs(tau).max())
        err["poe"] = max(err["poe"], worst_difference(inverse_dynamics(poe, q, v, a), tau) / scale)
        err["poe_g"] = max(err["poe_g"], worst_difference(gravity_efforts(poe, q), gravity) / scale)
    return err


def _spline(ctx: Context) -> dict:
    """Spline rates of the sampled sinusoid against its analytic derivatives, 10 ms and 5 ms."""
    from psm_model.derivatives import spline_rates

    out = {}
    for dt, label in ((0.01, "10ms"), (0.005, "5ms")):
        t = np.arange(0.0, 2.0 + dt / 2, dt)
        q, v, a = sinusoid(t)
        v_s, a_s = spline_rates(t, q)
        out[f"v_{label}"] = worst_difference(v_s, v)
        out[f"a_{label}"] = worst_difference(a_s, a)
        out[f"a_{label}_interior"] = worst_difference(a_s[5:-5], a[5:-5])
    return out


def _forward_of_inverse(ctx: Context) -> dict:
    """forward(inverse(tau)) without gravity, analytic rates: open loop and computed torque."""
    from psm_model.backends import load_model
    from psm_model.derivatives import JointReference
    from psm_model.simulation import simulate_tracking

    t = np.arange(0.0, 2.0 + 0.005, 0.01)
    reference = JointReference(t, *sinusoid(t, np.full(7, 0.3)))
    runs = simulate_tracking(load_model("full", params="rbe501", gravity=(0.0, 0.0, 0.0)), reference)
    ff, ct = runs["feedforward"], runs["computed_torque"]
    return {"ff_q": worst_difference(ff.q, ff.q_reference), "ff_tip": float(ff.tip_position_error.max()),
            "ct_q": worst_difference(ct.q, ct.q_reference)}


def _under_gravity(ctx: Context) -> dict:
    """Computed torque under gravity along the sinusoid, rates from the spline."""
    from psm_model.derivatives import JointReference, spline_rates
    from psm_model.simulation import simulate_tracking

    t = np.arange(0.0, 2.0 + 0.005, 0.01)
    q = sinusoid(t, np.full(7, 0.3))[0]
    reference = JointReference(t, q, *spline_rates(t, q))
    ct = simulate_tracking(ctx.psm("full"), reference, controllers=("computed_torque",))["computed_torque"]
    return {"tip": float(ct.tip_position_error.max()), "joints": float(np.abs(ct.joint_error).max())}


def _psm_ik_paths(ctx: Context) -> dict:
    """psm-ik's default paths through psm-id's code path, then computed torque (RK4, 1 ms)."""
    from psm_model import ik, trajectory
    from psm_model.derivatives import JointReference
    from psm_model.inverse_dynamics import effort_profile
    from psm_model.simulation import simulate_tracking

    full = ctx.psm("full")
    tip = orientation = 0.0
    for name in sorted(trajectory.PATHS):
        path = default_path(name)
        solution = ik.solve_path(full, path)
        solution.raise_for_status()
        profile = effort_profile(full, path.t, solution.configurations())
        reference = JointReference(path.t, solution.configurations(), profile.velocity, profile.acceleration)
        ct = simulate_tracking(full, reference, controllers=("computed_torque",))["computed_torque"]
        tip = max(tip, float(ct.tip_position_error.max()) if ct.diverged_at is None else np.inf)
        orientation = max(orientation, float(ct.tip_orientation_error.max()))
    return {"tip": tip, "orientation": orientation}


def energy_drift_without_effort(ctx: Context) -> float:
    """Total energy (on the mimic-free tree) along an RK4 run with zero effort, from its start."""
    import pinocchio as pin

    from psm_model.simulation import integrate

    full = ctx.psm("full")
    rng = ctx.rng("dynamics.energy")
    ref = ReducedReference(full.urdf_path, full.joint_names, full.gravity)
    times = np.linspace(0.0, 0.3, 601)
    q0 = full.random_configuration(rng)
    q0[2] = 0.12
    q_sim, v_sim, diverged = integrate(full, times, np.zeros((2 * len(times) - 1, full.nq)), q0,
                                       rng.uniform(-0.5, 0.5, full.nq))
    if diverged is not None:
        return np.inf
    mass = sum(inertia.mass for inertia in ref.model.inertias)

    def energy(qk, vk):
        com = pin.centerOfMass(ref.model, ref.data, ref.q_full(qk))
        return ref.kinetic_energy(qk, vk) - mass * full.gravity @ com

    energies = np.array([energy(qk, vk) for qk, vk in zip(q_sim, v_sim)])
    return worst_difference(energies, energies[0])


def _row(group, key, quantity, against, tolerance, *also, name=None) -> Check:
    return register(Check(SECTION, name or key, quantity, against, tolerance, figure(group, key), also))


ID = "dynamics/test_inverse_dynamics.py::test_"
SIM = "dynamics/test_simulate.py::test_"
CLI = "cli/test_psm_id.py::test_"
DERIVATIVES = "dynamics/test_derivatives.py::test_sinusoid_rates_within_stated_error"
RELATIVE = "over 1 + |ref|"
_row(_efforts, "pin", "efforts, PsmModel (Pinocchio), full and simplified", "G^T rnea_full(G q + b, G v, G a)",
     at_most(1e-10, RELATIVE), ID + "pinocchio_backend_equals_reduced_full_tree",
     CLI + "efforts_equal_reduced_full_tree_with_rate_columns", name="efforts_pinocchio")
_row(_efforts, "gravity", "gravity-only efforts", "reduced rnea(q, 0, 0) and PsmModel.rnea(q, 0, 0)",
     at_most(1e-10, RELATIVE), ID + "gravity_efforts_are_rnea_at_rest", CLI + "gravity_only_and_gravity_vector",
     name="efforts_gravity")
_row(_efforts, "poe", "efforts, PoeModel (hand-written RNE)", "PsmModel", at_most(1e-8, "over max |tau|"),
     ID + "poe_backend_agrees_with_pinocchio", CLI + "poe_backend_agrees", name="efforts_poe")
_row(_efforts, "poe_g", "gravity efforts, PoeModel", "PsmModel", at_most(1e-8, "over max |tau|"),
     ID + "poe_backend_agrees_with_pinocchio", name="efforts_poe_gravity")
_row(_spline, "v_10ms", "spline velocity, 10 ms samples", "analytic sinusoid (up to 3 rad/s)",
     at_most(1e-8, "rad/s"), DERIVATIVES, name="spline_v_10ms")
_row(_spline, "a_10ms", "spline acceleration, 10 ms samples", "analytic sinusoid", at_most(5e-6, "rad/s^2"),
     DERIVATIVES, name="spline_a_10ms")
_row(_spline, "a_10ms_interior", "spline acceleration, 10 ms, interior", "analytic sinusoid",
     at_most(1e-7, "rad/s^2"), DERIVATIVES, name="spline_a_10ms_interior")
_row(_spline, "v_5ms", "spline velocity, 5 ms samples", "analytic sinusoid", at_most(3e-10, "rad/s"),
     DERIVATIVES, name="spline_v_5ms")
_row(_spline, "a_5ms", "spline acceleration, 5 ms samples", "analytic sinusoid", at_most(3e-7, "rad/s^2"),
     DERIVATIVES, name="spline_a_5ms")
register(Check(SECTION, "energy", "total energy with zero effort, RK4 0.5 ms steps over 0.3 s (arm falling)",
               "its initial value (mimic-free tree)", at_most(1e-7, "J"), energy_drift_without_effort,
               (SIM + "energy_is_conserved_without_effort",)))
_row(_forward_of_inverse, "ff_q", "forward(inverse(tau)), open loop, no gravity, 2 s: joints", "the trajectory",
     at_most(5e-7, "rad, m"), SIM + "forward_of_inverse_returns_the_trajectory", name="open_loop_joints")
_row(_forward_of_inverse, "ff_tip", "forward(inverse(tau)), open loop, no gravity: tip", "the trajectory through FK",
     at_most(5e-9, "m"), SIM + "forward_of_inverse_returns_the_trajectory", name="open_loop_tip")
_row(_forward_of_inverse, "ct_q", "computed torque, no gravity: joints", "the trajectory", at_most(3e-9, "rad, m"),
     SIM + "forward_of_inverse_returns_the_trajectory", name="computed_torque_joints")
_row(_under_gravity, "tip", "computed torque under gravity, 2 s sinusoid, spline rates: tip",
     "the trajectory through FK", at_most(1e-9, "m"), SIM + "computed_torque_tracks_under_gravity",
     name="gravity_tip")
_row(_under_gravity, "joints", "computed torque under gravity: joints", "the trajectory", at_most(1e-8, "rad, m"),
     SIM + "computed_torque_tracks_under_gravity", name="gravity_joints")
_row(_psm_ik_paths, "tip", "computed torque along psm-ik crown, circle, line: tip position",
     "the IK targets' joints through FK", at_most(1e-6, "m"), CLI + "tip_tracks_psm_ik_paths_under_computed_torque",
     name="paths_tip")
_row(_psm_ik_paths, "orientation", "computed torque along crown, circle, line: tip orientation", "the same",
     at_most(1e-6, "rad"), CLI + "tip_tracks_psm_ik_paths_under_computed_torque", name="paths_orientation")
