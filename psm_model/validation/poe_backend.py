"""Checks of the hand-written PoE / RNE backend: against Pinocchio, and by identities without it.

Against Pinocchio the error is scaled per sample by ``max(1, max |ref|)`` (the poe tests'
``assert_scaled``); the identities state their scaling in their tolerance. Units SI.
"""

from __future__ import annotations

import numpy as np

from psm_model.backends import JACOBIAN_REFERENCES
from psm_model.validation.checks import (
    VARIANTS,
    Check,
    Context,
    above,
    at_most,
    figure,
    register,
    section,
    worst_difference,
    worst_scaled,
)

AGAINST_PINOCCHIO = section("Hand-written PoE / RNE against Pinocchio", "poe")
IDENTITIES = section("Hand-written PoE / RNE: identities without Pinocchio", "poe-identities")
SCALED = "over max(1, max |ref|) per sample"
FD_STEP = 1e-6
KINEMATICS = "poe/test_kinematics.py::test_"
DYNAMICS = "poe/test_dynamics.py::test_"


def _psm(ctx: Context) -> dict:
    """PoeModel against PsmModel on the four PSM variants, and the batched RNEA."""
    rng = ctx.rng("poe")
    n = max(2, ctx.samples // 4)
    err = dict.fromkeys(["fk", "J", "rnea", "M", "g", "h", "fd"], 0.0)
    for model, tool in VARIANTS:
        poe, psm = ctx.poe(model, tool), ctx.psm(model, tool)
        q = poe.random_configuration(rng, n)
        v, a = rng.normal(size=q.shape), rng.normal(size=q.shape)
        for link in poe.link_names:
            err["fk"] = max(err["fk"], worst_scaled(poe.forward_kinematics(q, link), psm.forward_kinematics(q, link)))
            for reference in JACOBIAN_REFERENCES:
                err["J"] = max(err["J"], worst_scaled(poe.frame_jacobian(q, link, reference),
                                                      [psm.frame_jacobian(qk, link, reference) for qk in q]))
        tau = poe.rnea(q, v, a)
        err["rnea"] = max(err["rnea"], worst_scaled(tau, [psm.rnea(*s) for s in zip(q, v, a)]))
        err["M"] = max(err["M"], worst_scaled(poe.mass_matrix(q), [psm.mass_matrix(qk) for qk in q]))
        err["g"] = max(err["g"], worst_scaled(poe.gravity_torque(q), [psm.gravity_torque(qk) for qk in q]))
        err["h"] = max(err["h"], worst_scaled(poe.nonlinear_effects(q, v),
                                              [psm.nonlinear_effects(*s) for s in zip(q, v)]))
        tau2 = tau + rng.normal(size=tau.shape)
        err["fd"] = max(err["fd"], worst_scaled(poe.forward_dynamics(q, v, tau2),
                                                [psm.forward_dynamics(*s) for s in zip(q, v, tau2)]))
    poe, psm = ctx.poe("full"), ctx.psm("full")
    q = poe.random_configuration(rng, 10 * ctx.samples)
    v, a = 2.0 * rng.normal(size=q.shape), 10.0 * rng.normal(size=q.shape)
    expected = psm.rnea(q, v, a)
    scale = np.maximum(np.abs(expected).max(axis=1, keepdims=True), 1e-3)
    err["batch"] = float(np.max(np.abs(poe.rnea(q, v, a) - expected) / scale))
    return err


def _robots(ctx: Context) -> dict:
    """PoeModel against Pinocchio on the example-robot-data robots."""
    import pinocchio as pin

    from psm_model import lie
    from psm_model.validation.example_robots import ROBOTS, robot_pair

    rng = ctx.rng("poe.robots")
    err = dict.fromkeys(["fk", "J", "rnea", "M", "gh", "fd"], 0.0)
    for robot in sorted(ROBOTS):
        poe, reference = robot_pair(robot)
        q = poe.random_configuration(rng, max(2, ctx.samples // 50))
        v, a = rng.normal(size=q.shape), rng.normal(size=q.shape)
        for link in reference.body_frames:
            err["fk"] = max(err["fk"], worst_scaled(poe.forward_kinematics(q, link),
                                                    [reference.frame_placement(qk, link) for qk in q]))
            err["J"] = max(
                err["J"],
                worst_scaled(lie.swap_jacobian_rows(poe.space_jacobian(q, link)),
                             [reference.frame_jacobian(qk, link, pin.ReferenceFrame.WORLD) for qk in q]),
                worst_scaled(lie.swap_jacobian_rows(poe.body_jacobian(q, link)),
                             [reference.frame_jacobian(qk, link, pin.ReferenceFrame.LOCAL) for qk in q]))
        tau = poe.rnea(q, v, a)
        err["rnea"] = max(err["rnea"], worst_scaled(tau, [reference.rnea(*s) for s in zip(q, v, a)]))
        err["M"] = max(err["M"], worst_scaled(poe.mass_matrix(q), [reference.mass_matrix(x) for x in q]))
        err["gh"] = max(err["gh"], worst_scaled(poe.gravity_torque(q), [reference.gravity_torque(x) for x in q]),
                        worst_scaled(poe.nonlinear_effects(q, v), [reference.nonlinear_effects(*s) for s in zip(q, v)]))
        err["fd"] = max(err["fd"], worst_scaled(poe.forward_dynamics(q, v, tau),
                                                [reference.forward_dynamics(*s) for s in zip(q, v, tau)]))
    return err


def _row(section_title, group, key, quantity, against, tolerance, also) -> Check:
    name = f"{'psm' if group is _psm else 'robots'}_{key}" if section_title == AGAINST_PINOCCHIO else key
    measure = figure(group, key)
    return register(Check(section_title, name, quantity, against, tolerance, measure, (also,)))


_row(AGAINST_PINOCCHIO, _psm, "fk", "FK of every link, 4 PSM variants", "Pinocchio (PsmModel)",
     at_most(1e-9, SCALED), KINEMATICS + "every_psm_link_pose_matches_pinocchio")
_row(AGAINST_PINOCCHIO, _psm, "J", "frame Jacobians of every link, 3 reference frames, 4 variants",
     "Pinocchio WORLD, LOCAL, LOCAL_WORLD_ALIGNED", at_most(1e-9, SCALED),
     KINEMATICS + "psm_jacobians_match_pinocchio_frame_jacobians")
_row(AGAINST_PINOCCHIO, _psm, "rnea", "RNEA, 4 variants", "Pinocchio rnea", at_most(1e-9, SCALED),
     DYNAMICS + "psm_dynamics_match_pinocchio")
_row(AGAINST_PINOCCHIO, _psm, "M", "mass matrix (sum J^T G J), 4 variants", "Pinocchio crba (WORLD)",
     at_most(1e-9, SCALED), DYNAMICS + "psm_dynamics_match_pinocchio")
_row(AGAINST_PINOCCHIO, _psm, "g", "g, 4 variants", "Pinocchio computeGeneralizedGravity", at_most(1e-9, SCALED),
     DYNAMICS + "psm_dynamics_match_pinocchio")
_row(AGAINST_PINOCCHIO, _psm, "h", "h, 4 variants", "Pinocchio nonLinearEffects", at_most(1e-9, SCALED),
     DYNAMICS + "psm_dynamics_match_pinocchio")
_row(AGAINST_PINOCCHIO, _psm, "fd", "forward dynamics, 4 variants", "PsmModel.forward_dynamics",
     at_most(1e-9, SCALED), DYNAMICS + "psm_dynamics_match_pinocchio")
_row(AGAINST_PINOCCHIO, _psm, "batch", "batched RNEA, 10 N states, v x 2, a x 10", "PsmModel.rnea on the batch",
     at_most(1e-10, "over each sample's max |tau|"),
     DYNAMICS + "batched_rnea_on_the_full_psm_matches_pinocchio_to_1e_10")
_row(AGAINST_PINOCCHIO, _robots, "fk", "FK of every body, ur5 / panda / allegro / baxter", "Pinocchio",
     at_most(1e-9, SCALED), KINEMATICS + "other_robots_kinematics_match_pinocchio")
_row(AGAINST_PINOCCHIO, _robots, "J", "J_s, J_b of every body, 4 robots", "Pinocchio WORLD, LOCAL",
     at_most(1e-9, SCALED), KINEMATICS + "other_robots_kinematics_match_pinocchio")
_row(AGAINST_PINOCCHIO, _robots, "rnea", "RNEA, 4 robots", "Pinocchio", at_most(1e-9, SCALED),
     DYNAMICS + "other_robots_dynamics_match_pinocchio")
_row(AGAINST_PINOCCHIO, _robots, "M", "mass matrix, 4 robots", "Pinocchio crba (WORLD)", at_most(1e-9, SCALED),
     DYNAMICS + "other_robots_dynamics_match_pinocchio")
_row(AGAINST_PINOCCHIO, _robots, "gh", "g, h, 4 robots", "Pinocchio", at_most(1e-9, SCALED),
     DYNAMICS + "other_robots_dynamics_match_pinocchio")
_row(AGAINST_PINOCCHIO, _robots, "fd", "forward dynamics, 4 robots", "solve with Pinocchio's M and h",
     at_most(1e-9, SCALED), DYNAMICS + "other_robots_dynamics_match_pinocchio")


def official_urdf_vs_pinocchio(ctx: Context) -> float:
    """PoeModel and PsmModel of the official dVRK URDF (continuous mimics): FK of every link, tip J."""
    from psm_model.backends.pinocchio import PsmModel
    from psm_model.backends.poe import PoeModel

    path = ctx.official_urdf
    poe, pin_model = PoeModel.from_urdf(path, prefix="PSM1_"), PsmModel.from_urdf(path, prefix="PSM1_")
    q = pin_model.random_configuration(ctx.rng("poe.official"), max(2, ctx.samples // 20))
    out = 0.0
    for link in pin_model.link_names:
        out = max(out, worst_scaled(poe.forward_kinematics(q, link), pin_model.forward_kinematics(q, link)))
    return max(out, worst_scaled(poe.frame_jacobian(q, "PSM1_tool_tip_link", "WORLD"),
                                 [pin_model.frame_jacobian(qk, "PSM1_tool_tip_link", "WORLD") for qk in q]))


register(Check(AGAINST_PINOCCHIO, "official_urdf", "official dVRK URDF: FK of every link, tip Jacobian", "Pinocchio",
               at_most(1e-9, SCALED), official_urdf_vs_pinocchio,
               ("poe/test_from_urdf.py::test_official_dvrk_urdf_with_continuous_mimics_matches_pinocchio",)))


# ---------------------------------------------------------------------------------- identities
def _rk4_power_balance(poe, rng, step=2e-4, steps=250) -> float:
    """Worst |dK/dt - v . (tau - g)| over max |power| along an RK4 run."""
    q = poe.random_configuration(rng, 3)
    q = 0.5 * (q + 0.5 * (poe.lower_limits + poe.upper_limits))
    v = 0.5 * rng.normal(size=q.shape)
    amplitude = np.einsum("nii->ni", poe.mass_matrix(q)) * rng.uniform(0.5, 2.0, size=q.shape)
    phase = rng.uniform(0, 2 * np.pi, size=q.shape)

    def torque(t, x):
        return 0.9 * poe.gravity_torque(x) + amplitude * np.sin(3.0 * t + phase)

    def derivative(t, x, xd):
        return xd, poe.forward_dynamics(x, xd, torque(t, x))

    t, energies, powers = 0.0, [], []
    for _ in range(steps + 1):
        energies.append(poe.kinetic_energy(q, v))
        powers.append(np.einsum("ni,ni->n", v, torque(t, q) - poe.gravity_torque(q)))
        k1 = derivative(t, q, v)
        k2 = derivative(t + step / 2, q + step / 2 * k1[0], v + step / 2 * k1[1])
        k3 = derivative(t + step / 2, q + step / 2 * k2[0], v + step / 2 * k2[1])
        k4 = derivative(t + step, q + step * k3[0], v + step * k3[1])
        q = q + step / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        v = v + step / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        t += step
    energy, power = np.array(energies), np.array(powers)
    dK = (energy[2:] - energy[:-2]) / (2 * step)
    return worst_difference(dK, power[1:-1]) / float(np.max(np.abs(power)))


def _identities(ctx: Context) -> dict:
    from psm_model import lie

    rng = ctx.rng("identities")
    n = max(2, ctx.samples // 10)
    err = dict.fromkeys(["sym", "cols", "Ma", "ke", "Cvg", "fd", "J_fd", "grad", "power"], 0.0)
    err["eig"] = np.inf
    for model, tool in (("full", "400006"), ("simplified", "420006")):
        poe = ctx.poe(model, tool)
        q = poe.random_configuration(rng, n)
        v, a = rng.normal(size=q.shape), rng.normal(size=q.shape)
        M = poe.mass_matrix(q)
        g = poe.gravity_torque(q)
        zeros = np.zeros_like(v)
        M_rne = np.stack([poe.rnea(q, zeros, np.broadcast_to(e, v.shape)) - g for e in np.eye(poe.nq)], axis=2)
        scale_M = max(1.0, float(np.abs(M).max()))
        err["eig"] = min(err["eig"], float(np.linalg.eigvalsh(M).min()))
        err["sym"] = max(err["sym"], worst_difference(M_rne, np.swapaxes(M_rne, 1, 2)) / scale_M)
        err["cols"] = max(err["cols"], worst_difference(M_rne, M) / scale_M)
        rne = poe.rnea(q, zeros, a) - g
        err["Ma"] = max(err["Ma"], worst_difference(np.einsum("nij,nj->ni", M, a), rne)
                        / max(1.0, float(np.abs(rne).max())))
        err["ke"] = max(err["ke"], worst_difference(poe.kinetic_energy(q, v),
                                                    0.5 * np.einsum("ni,nij,nj->n", v, M, v)) / scale_M)
        Cv = np.einsum("nij,nj->ni", poe.coriolis_matrix(q, v), v)
        err["Cvg"] = max(err["Cvg"], worst_difference(Cv + g, poe.nonlinear_effects(q, v)))
        err["fd"] = max(err["fd"], worst_difference(poe.forward_dynamics(q, v, poe.rnea(q, v, a)), a)
                        / max(1.0, float(np.abs(a).max())))
        grad = np.stack([(poe.potential_energy(q + FD_STEP * e) - poe.potential_energy(q - FD_STEP * e))
                         / (2 * FD_STEP) for e in np.eye(poe.nq)], axis=1)
        err["grad"] = max(err["grad"], worst_difference(g, grad) / max(1.0, float(np.abs(g).max())))
        for link in ("tool_tip_link", "jaw_link", "insertion_link"):
            T_inv = lie.inverse_transform(poe.forward_kinematics(q, link))
            space, body = [], []
            for e in np.eye(poe.nq):
                plus = poe.forward_kinematics(q + FD_STEP * e, link)
                minus = poe.forward_kinematics(q - FD_STEP * e, link)
                space.append((lie.log_transform(plus @ T_inv) - lie.log_transform(minus @ T_inv)) / (2 * FD_STEP))
                body.append((lie.log_transform(T_inv @ plus) - lie.log_transform(T_inv @ minus)) / (2 * FD_STEP))
            err["J_fd"] = max(err["J_fd"], worst_difference(poe.space_jacobian(q, link), np.stack(space, axis=-1)),
                              worst_difference(poe.body_jacobian(q, link), np.stack(body, axis=-1)))
    for model in ("full", "simplified"):
        err["power"] = max(err["power"], _rk4_power_balance(ctx.poe(model), rng))
    return err


SPD = DYNAMICS + "mass_matrix_is_symmetric_positive_definite_and_agrees_with_rne"
OVER_M = "over max(1, max |M|)"
_row(IDENTITIES, _identities, "eig", "smallest eigenvalue of M (positive definite)", "0", above(0.0, "kg m^2"), SPD)
_row(IDENTITIES, _identities, "sym", "M from RNE columns rnea(q, 0, e_j) - g: asymmetry", "its transpose",
     at_most(1e-12, OVER_M), SPD)
_row(IDENTITIES, _identities, "cols", "M from RNE columns", "composite-inertia M", at_most(1e-12, OVER_M), SPD)
_row(IDENTITIES, _identities, "Ma", "M a", "rnea(q, 0, a) - g", at_most(1e-12, "over max(1, max |ref|)"), SPD)
_row(IDENTITIES, _identities, "ke", "kinetic energy from body twists", "v^T M v / 2", at_most(1e-12, OVER_M), SPD)
_row(IDENTITIES, _identities, "Cvg", "C v + g", "h", at_most(1e-10), SPD)
_row(IDENTITIES, _identities, "fd", "forward_dynamics(rnea(a))", "a", at_most(1e-9, "over max(1, max |a|)"), SPD)
_row(IDENTITIES, _identities, "grad", "g", "central differences of the potential energy",
     at_most(1e-7, "over max(1, max |g|)"), DYNAMICS + "gravity_torque_is_the_gradient_of_potential_energy")
_row(IDENTITIES, _identities, "J_fd", "J_s, J_b of tip, jaw, insertion links",
     "central differences of FK through the SE(3) log", at_most(1e-8),
     KINEMATICS + "psm_tip_jacobians_match_finite_differences")
_row(IDENTITIES, _identities, "power", "power balance d/dt(v^T M v / 2) along RK4 (0.2 ms, 50 ms)", "v . (tau - g)",
     at_most(1e-6, "over max |power|"), DYNAMICS + "power_balance_along_a_forward_simulated_motion")
