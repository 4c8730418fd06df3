"""Checks of the Pinocchio backend with mimic joints, and of Pinocchio's mimic gaps.

The reference is the mimic-free tree reduced by a G read from the URDF's XML
(:class:`psm_model.validation.reduced_tree.ReducedReference`), plus identities (finite
differences, ``M e_i = rnea(q, 0, e_i) - g``, the skew symmetry of ``dM/dt - 2 C``). A "gap"
check measures a raw Pinocchio call on the mimic model: it must still be wrong (``> bound``)
for its workaround in ``PsmModel`` to be needed. Units SI (N m, N, kg m^2, J).
"""

from __future__ import annotations

import numpy as np

from psm_model.lie import log_rotation
from psm_model.backends import JACOBIAN_REFERENCES
from psm_model.validation.checks import (
    Check,
    Context,
    above,
    at_most,
    figure,
    register,
    section,
    worst_difference,
    worst_relative_one,
)
from psm_model.validation.reduced_tree import ReducedReference

SECTION = section("Pinocchio with mimic joints", "mimic")
#: Frames whose Jacobians are compared.
FRAMES = ("tool_tip_link", "wrist_yaw_link", "insertion_link", "yaw_link")
#: Central-difference step [rad, m].
FD_STEP = 1e-6


def _sample_dynamics(psm, ref: ReducedReference, q, v, a, err: dict) -> None:
    """Fold one state's dynamics differences into ``err``: rnea, M, C and kinetic energy against
    the reduced reference; ``g = rnea(q, 0, 0)``, ``h = rnea(q, v, 0)``; forward dynamics
    against rnea both ways (and against the reference's rnea). Units SI (N m, N, kg m^2, J)."""
    zero = np.zeros(psm.nq)
    err["rnea"] = max(err["rnea"], worst_difference(psm.rnea(q, v, a), ref.rnea(q, v, a)))
    err["M"] = max(err["M"], worst_difference(psm.mass_matrix(q), ref.mass_matrix(q)))
    err["C"] = max(err["C"], worst_difference(psm.coriolis_matrix(q, v), ref.coriolis_matrix(q, v)))
    err["ke"] = max(err["ke"], worst_relative_one(psm.kinetic_energy(q, v), ref.kinetic_energy(q, v)))
    err["g_h"] = max(err["g_h"], worst_difference(psm.gravity_torque(q), psm.rnea(q, zero, zero)),
                     worst_difference(psm.nonlinear_effects(q, v), psm.rnea(q, v, zero)))
    tau = psm.rnea(q, v, a)
    err["fd"] = max(err["fd"], worst_relative_one(psm.forward_dynamics(q, v, tau), a))
    a_fd = psm.forward_dynamics(q, v, tau + 1.0)
    err["fd_tau"] = max(err["fd_tau"], worst_difference(psm.rnea(q, v, a_fd), tau + 1.0))
    err["fd_ref"] = max(err["fd_ref"], worst_difference(ref.rnea(q, v, a_fd), tau + 1.0))


def _sample_identities(psm, ref: ReducedReference, q, v, err: dict) -> None:
    """Fold one state's Jacobians (against the reference, every frame and reference) and the
    identities ``dM/dt - 2 C`` skew and ``M e_i = rnea(q, 0, e_i) - g`` into ``err``."""
    import pinocchio as pin

    nq = psm.nq
    zero = np.zeros(nq)
    for frame in FRAMES:
        for reference in JACOBIAN_REFERENCES:
            err["J"] = max(err["J"], worst_difference(
                psm.frame_jacobian(q, frame, reference),
                ref.frame_jacobian(q, frame, getattr(pin.ReferenceFrame, reference))))
    M_dot = (psm.mass_matrix(q + FD_STEP * v) - psm.mass_matrix(q - FD_STEP * v)) / (2 * FD_STEP)
    N = M_dot - 2 * psm.coriolis_matrix(q, v)
    err["skew"] = max(err["skew"], worst_difference(N, -N.T))
    g = psm.gravity_torque(q)
    columns = np.array([psm.rnea(q, zero, e) - g for e in np.eye(nq)]).T
    err["columns"] = max(err["columns"], worst_difference(psm.mass_matrix(q), columns))


def _sample_differences(psm, q, v, err: dict) -> None:
    """Fold one state's finite-difference checks into ``err``: the ``LOCAL_WORLD_ALIGNED``
    Jacobian against central differences of FK (step :data:`FD_STEP`), and ``dJ/dt`` against
    central differences of J along v, for every frame of :data:`FRAMES`."""
    nq = psm.nq
    for frame in FRAMES:  # J from central differences of FK, dJ/dt from those of J
        numeric = np.zeros((6, nq))
        for i, e in enumerate(np.eye(nq)):
            plus = psm.forward_kinematics(q + FD_STEP * e, frame)
            minus = psm.forward_kinematics(q - FD_STEP * e, frame)
            numeric[:3, i] = (plus[:3, 3] - minus[:3, 3]) / (2 * FD_STEP)
            numeric[3:, i] = log_rotation(plus[:3, :3] @ minus[:3, :3].T) / (2 * FD_STEP)
        err["J_fd"] = max(err["J_fd"], worst_difference(
            psm.frame_jacobian(q, frame, "LOCAL_WORLD_ALIGNED"), numeric))
        for reference in JACOBIAN_REFERENCES:
            dJ = (psm.frame_jacobian(q + FD_STEP * v, frame, reference)
                  - psm.frame_jacobian(q - FD_STEP * v, frame, reference)) / (2 * FD_STEP)
            err["dJ_fd"] = max(err["dJ_fd"], worst_difference(
                psm.frame_jacobian_time_variation(q, v, frame, reference), dJ))


def _mimic(ctx: Context) -> dict:
    """Every figure of this section from one pass over seeded random states."""
    rng = ctx.rng("mimic")
    n = ctx.samples
    few = max(3, n // 20)
    err = dict.fromkeys(["rnea", "M", "C", "J", "fk", "ke", "columns", "g_h", "fd", "fd_tau", "J_fd", "dJ_fd",
                         "grad", "skew", "crba_raw", "crba_fix", "cor_raw", "cor_fix", "dJ_raw", "dJ_fix",
                         "fd_ref"], 0.0)
    for model in ("full", "simplified"):
        psm = ctx.psm(model)
        nq = psm.nq
        ref = ReducedReference(psm.urdf_path, psm.joint_names, psm.gravity)
        q = psm.random_configuration(rng, n)
        v = rng.normal(scale=1.0, size=(n, nq))
        a = rng.normal(scale=2.0, size=(n, nq))
        for k in range(n):
            _sample_dynamics(psm, ref, q[k], v[k], a[k], err)
        for k in range(few):
            _sample_identities(psm, ref, q[k], v[k], err)
            _sample_differences(psm, q[k], v[k], err)
        if model == "full":
            _full_only(psm, ref, q[:few], v[:few], a[:few], err)
    return err


def _full_only(psm, ref: ReducedReference, q, v, a, err: dict) -> None:
    """FK of every link, the gravity gradient and the gaps, on the full model."""
    import pinocchio as pin

    nq = psm.nq
    for link in psm.link_names:
        for qk in q:
            err["fk"] = max(err["fk"], worst_difference(psm.forward_kinematics(qk, link), ref.frame_pose(qk, link)))
    mass, gravity = psm.total_mass(), psm.gravity
    data = psm.model.createData()

    def potential(x):
        return -mass * float(gravity @ pin.centerOfMass(psm.model, data, x))

    for qk in q:
        numeric = np.array([(potential(qk + FD_STEP * e) - potential(qk - FD_STEP * e)) / (2 * FD_STEP)
                            for e in np.eye(nq)])
        err["grad"] = max(err["grad"], worst_difference(psm.gravity_torque(qk), numeric))
    # the gaps: raw Pinocchio calls on the mimic model against the references
    raw, crba_data = psm.model.createData(), psm.model.createData()
    fid = psm.frame_id("tool_tip_link")
    for qk, vk in zip(q, v):
        expected = ref.mass_matrix(qk)
        pin.crba(psm.model, crba_data, qk)
        default = pin.crba(psm.model, crba_data, qk)  # a second call on the same Data, as in a loop
        default = np.triu(default) + np.triu(default, 1).T
        err["crba_raw"] = max(err["crba_raw"], worst_difference(default, expected))
        err["crba_fix"] = max(err["crba_fix"], worst_difference(psm.mass_matrix(qk), expected))
        h, g = psm.nonlinear_effects(qk, vk), psm.gravity_torque(qk)
        C_raw = pin.computeCoriolisMatrix(psm.model, raw, qk, vk)
        err["cor_raw"] = max(err["cor_raw"], worst_difference(C_raw @ vk + g, h))
        err["cor_fix"] = max(err["cor_fix"], worst_difference(psm.coriolis_matrix(qk, vk) @ vk + g, h))
        for reference in ("LOCAL", "LOCAL_WORLD_ALIGNED"):
            dJ = (psm.frame_jacobian(qk + FD_STEP * vk, "tool_tip_link", reference)
                  - psm.frame_jacobian(qk - FD_STEP * vk, "tool_tip_link", reference)) / (2 * FD_STEP)
            pin.computeJointJacobiansTimeVariation(psm.model, raw, qk, vk)
            pin.updateFramePlacements(psm.model, raw)
            dJ_raw = pin.getFrameJacobianTimeVariation(psm.model, raw, fid, getattr(pin.ReferenceFrame, reference))
            err["dJ_raw"] = max(err["dJ_raw"], worst_difference(dJ_raw, dJ))
            err["dJ_fix"] = max(err["dJ_fix"], worst_difference(
                psm.frame_jacobian_time_variation(qk, vk, "tool_tip_link", reference), dJ))
    # gap 4: aba and computeKineticEnergy refuse mimic models (count of calls accepted)
    accepted = {"aba": 0, "kinetic_energy": 0}
    for name, call in (("aba", lambda: pin.aba(psm.model, raw, q[0], v[0], a[0])),
                       ("kinetic_energy", lambda: pin.computeKineticEnergy(psm.model, raw, q[0], v[0]))):
        try:
            call()
            accepted[name] = 1
        except RuntimeError:
            pass
    err["aba_accepted"] = float(accepted["aba"])
    err["kinetic_energy_accepted"] = float(accepted["kinetic_energy"])


def _row(key: str, quantity: str, against: str, tolerance, also: str) -> Check:
    return register(Check(SECTION, key, quantity, against, tolerance, figure(_mimic, key), (also,)))


REDUCED = "G^T (mimic-free tree) G"
MODEL = "test_model.py::test_"
MIMIC = "test_mimic.py::test_"
_row("rnea", "rnea, full and simplified", "G^T rnea_full(G q + b, G v, G a)", at_most(1e-10),
     MODEL + "rnea_equals_the_reduced_full_tree")
_row("M", "mass matrix (crba, WORLD convention)", REDUCED, at_most(1e-10),
     MODEL + "mass_matrix_positive_definite_and_reduced")
_row("C", "Coriolis matrix", REDUCED, at_most(1e-10), MODEL + "coriolis_matrix")
_row("skew", "dM/dt - 2 C: skew-symmetric (dM/dt by central differences)", "its negated transpose",
     at_most(1e-6), MODEL + "coriolis_matrix")
_row("J", "frame Jacobians, 4 frames x LOCAL / WORLD / LOCAL_WORLD_ALIGNED", "J_full G", at_most(1e-12),
     MODEL + "frame_jacobian_equals_the_reduced_full_tree")
_row("fk", "FK of every link (full)", "mimic-free tree at G q + b", at_most(1e-12),
     MODEL + "forward_kinematics_batch_and_every_frame")
_row("ke", "kinetic energy", "computeKineticEnergy on the mimic-free tree", at_most(1e-12, "over 1 + |ref|"),
     MODEL + "kinetic_energy_equals_the_full_tree")
_row("columns", "M e_i", "rnea(q, 0, e_i) - g", at_most(1e-12), MODEL + "mass_matrix_columns_are_rnea_accelerations")
_row("g_h", "g, h", "rnea(q, 0, 0), rnea(q, v, 0)", at_most(1e-12),
     MODEL + "gravity_and_nonlinear_effects_are_rnea")
_row("grad", "g", "central differences of the potential energy (pin.centerOfMass)", at_most(1e-7),
     MODEL + "gravity_torque_is_the_gradient_of_potential_energy")
_row("fd", "forward_dynamics(q, v, rnea(q, v, a))", "a", at_most(1e-8, "over 1 + |a|"),
     MODEL + "forward_dynamics_inverts_rnea")
_row("fd_tau", "rnea(q, v, forward_dynamics(q, v, tau))", "tau", at_most(1e-9), MODEL + "forward_dynamics_inverts_rnea")
_row("J_fd", "frame Jacobian, LOCAL_WORLD_ALIGNED, 4 frames", "central differences of FK (step 1e-6)",
     at_most(1e-8), MODEL + "frame_jacobian_equals_finite_differences_of_fk")
_row("dJ_fd", "dJ/dt, 3 reference frames, 4 frames", "central differences of J along v", at_most(1e-8),
     MODEL + "jacobian_time_variation_equals_finite_differences")
_row("crba_raw", "gap 1: default-convention crba, repeated calls on one Data", REDUCED, above(1e-3),
     MIMIC + "gap_crba_default_convention")
_row("crba_fix", "gap 1 workaround: PsmModel.mass_matrix", REDUCED, at_most(1e-10),
     MIMIC + "gap_crba_default_convention")
_row("cor_raw", "gap 2: computeCoriolisMatrix, C v + g", "h", above(1e-3), MIMIC + "gap_coriolis_matrix")
_row("cor_fix", "gap 2 workaround: PsmModel.coriolis_matrix, C v + g", "h", at_most(1e-10),
     MIMIC + "gap_coriolis_matrix")
_row("dJ_raw", "gap 3: getFrameJacobianTimeVariation, LOCAL and LOCAL_WORLD_ALIGNED, tip",
     "central differences of J", above(1e-3), MIMIC + "gap_frame_jacobian_time_variation")
_row("dJ_fix", "gap 3 workaround: PsmModel.frame_jacobian_time_variation", "central differences of J",
     at_most(1e-8), MIMIC + "gap_frame_jacobian_time_variation")
_row("aba_accepted", "gap 4: pin.aba on the mimic model, calls accepted", "0 (it must still refuse)",
     at_most(0, "count"), MIMIC + "gap_aba_refuses_mimic_models_forward_dynamics_works")
_row("fd_ref", "gap 4 workaround: PsmModel.forward_dynamics, rnea at its answer", "tau, on the mimic-free tree",
     at_most(1e-9), MIMIC + "gap_aba_refuses_mimic_models_forward_dynamics_works")
_row("kinetic_energy_accepted", "gap 4: pin.computeKineticEnergy on the mimic model, calls accepted",
     "0 (it must still refuse)", at_most(0, "count"), MIMIC + "gap_kinetic_energy_refused_but_provided")
