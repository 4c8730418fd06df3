"""Checks of the inverse kinematics: FK(IK(x)) = x, the joints where they are unique, the paths.

The closed form is checked through Pinocchio's FK; the iterative method, which uses Pinocchio
itself, through the numpy FK of ``PsmGeometry`` (itself checked against the DH table). Joints
are compared only above 3 cm of insertion, where the solution is unique. Positions [m],
orientations [rad] (the angle of the relative rotation), joints [rad, m].
"""

from __future__ import annotations

import numpy as np

from psm_model.validation.checks import (
    VARIANTS,
    Check,
    Context,
    at_most,
    default_path,
    figure,
    register,
    section,
    worst_difference,
)
from psm_model.validation.dh_table import dh_tip

SECTION = section("Inverse kinematics", "ik")
#: Insertion above which the IK solution is unique [m].
UNIQUE_INSERTION = 0.03


def _wrapped_joint_difference(q: np.ndarray, expected: np.ndarray, unique: np.ndarray) -> float:
    difference = q - expected
    difference[:, 3] = np.mod(difference[:, 3] + np.pi, 2 * np.pi) - np.pi  # roll modulo a turn
    return float(np.abs(difference[unique]).max()) if unique.any() else 0.0


def _outside_limits(psm, q6: np.ndarray) -> int:
    inside = (q6 >= psm.lower_limits[:6]) & (q6 <= psm.upper_limits[:6])
    return int(np.count_nonzero(~inside.all(axis=1)))


def _random_poses(ctx: Context) -> dict:
    """Closed form over 10 N random reachable poses per variant, iterative (cold) on tool 400006."""
    from psm_model import ik

    rng = ctx.rng("ik")
    n = 10 * ctx.samples
    err = dict.fromkeys(["numpy_fk", "cf_p", "cf_r", "cf_q", "cf_bad", "it_p", "it_r", "it_q", "it_bad"], 0.0)
    for model, tool in VARIANTS:
        psm = ctx.psm(model, tool)
        geometry = ik.geometry_of(psm)
        q = psm.random_configuration(rng, n)
        fk = geometry.forward_kinematics(q[:, :6])
        few = max(10, n // 10)
        err["numpy_fk"] = max(err["numpy_fk"], worst_difference(fk, psm.forward_kinematics(q)),
                              worst_difference(fk[:few], [dh_tip(qk, tool) for qk in q[:few]]))
        targets = psm.forward_kinematics(q)
        result = ik.solve_path(psm, targets, method="closed-form")
        position, orientation = ik.pose_residuals(psm.forward_kinematics(result.configurations()), targets)
        err["cf_p"], err["cf_r"] = max(err["cf_p"], float(position.max())), max(err["cf_r"], float(orientation.max()))
        err["cf_bad"] += np.count_nonzero(result.status != ik.IKStatus.OK) + _outside_limits(psm, result.q)
        err["cf_q"] = max(err["cf_q"], _wrapped_joint_difference(result.q, q[:, :6], q[:, 2] > UNIQUE_INSERTION))
        if tool != "400006":
            continue
        q_it = psm.random_configuration(rng, n)
        q_it[:, 2] = rng.uniform(0.02, psm.upper_limits[2], n)
        targets = psm.forward_kinematics(q_it)
        result = ik.solve_path(psm, targets, method="iterative", options=ik.IterativeOptions(warm_start=False))
        position, orientation = ik.pose_residuals(geometry.forward_kinematics(result.q), targets)
        err["it_p"], err["it_r"] = max(err["it_p"], float(position.max())), max(err["it_r"], float(orientation.max()))
        err["it_bad"] += np.count_nonzero(result.status != ik.IKStatus.OK) + _outside_limits(psm, result.q)
        closed = ik.solve_path(psm, targets, method="closed-form")
        err["it_q"] = max(err["it_q"], _wrapped_joint_difference(result.q, closed.q,
                                                                 closed.q[:, 2] > UNIQUE_INSERTION))
    return {key: float(value) for key, value in err.items()}


CF = "ik/test_closed_form.py::test_"
IT = "ik/test_iterative.py::test_"
PINOCCHIO_FK = "Pinocchio FK"
NUMPY_FK = "numpy FK of PsmGeometry (no Pinocchio)"


def _row(key, quantity, against, tolerance, also) -> Check:
    return register(Check(SECTION, key, quantity, against, tolerance, figure(_random_poses, key), (also,)))


_row("numpy_fk", "numpy FK used by the IK (PsmGeometry), 4 variants", "Pinocchio FK and the DH table",
     at_most(1e-12), CF + "geometry_measured_from_the_model_matches_the_dh_table")
_row("cf_p", "closed form: tip position of FK(IK(x)), 10 N random poses x 4 variants", PINOCCHIO_FK,
     at_most(1e-12, "m"), CF + "fk_of_ik_is_the_target_over_random_reachable_poses")
_row("cf_r", "closed form: tip orientation of FK(IK(x))", PINOCCHIO_FK, at_most(1e-10, "rad"),
     CF + "fk_of_ik_is_the_target_over_random_reachable_poses")
_row("cf_q", "closed form: joints where the solution is unique (insertion > 3 cm)", "the sampled joints",
     at_most(1e-9), CF + "fk_of_ik_is_the_target_over_random_reachable_poses")
_row("cf_bad", "closed form: samples failed or outside the limits", "0", at_most(0, "count"),
     CF + "fk_of_ik_is_the_target_over_random_reachable_poses")
_row("it_p", "iterative (cold start): tip position, 10 N random poses x full, simplified", NUMPY_FK,
     at_most(1e-8, "m"), IT + "cold_start_pose_ik_converges_over_random_reachable_poses")
_row("it_r", "iterative (cold start): tip orientation", NUMPY_FK, at_most(1e-8, "rad"),
     IT + "cold_start_pose_ik_converges_over_random_reachable_poses")
_row("it_q", "iterative: joints where unique", "closed form", at_most(1e-8),
     IT + "cold_start_pose_ik_converges_over_random_reachable_poses")
_row("it_bad", "iterative: samples failed or outside the limits", "0", at_most(0, "count"),
     IT + "cold_start_pose_ik_converges_over_random_reachable_poses")


def iterative_vs_closed_form_paths(ctx: Context) -> float:
    """Iterative joints (warm started) against the closed form along crown, circle and line."""
    from psm_model import ik, trajectory

    full = ctx.psm("full")
    out = 0.0
    for name in sorted(trajectory.PATHS):
        path = default_path(name)
        closed = ik.solve_path(full, path, method="closed-form")
        iterative = ik.solve_path(full, path, method="iterative")
        out = max(out, worst_difference(iterative.q, closed.q) if closed.ok and iterative.ok else np.inf)
    return out


def joint_rates_vs_tip_twist(ctx: Context) -> float:
    """``J qd`` of ``ik.joint_path`` against each default path's tip twist (v, w), every 50th sample."""
    from psm_model import ik, trajectory

    full = ctx.psm("full")
    out = 0.0
    for name in sorted(trajectory.PATHS):
        path = default_path(name, samples=1001)
        joints = ik.joint_path(full, path, jaw=0.0)
        for k in range(0, 1001, 50):
            twist = np.hstack([path.velocity[k], path.angular_velocity[k]])
            out = max(out, worst_difference(full.frame_jacobian(joints.q[k]) @ joints.velocity[k], twist))
    return out


def report_crown_reachability(ctx: Context) -> float:
    """Rows of the report's crown preset reported unreachable other than 64-78, or returned clamped."""
    from psm_model import ik, trajectory

    full = ctx.psm("full")
    unreachable = ik.solve_path(full, trajectory.crown(preset="report"))
    failed = set(np.flatnonzero(unreachable.status != ik.IKStatus.OK).tolist())
    pitch = unreachable.q[sorted(failed), 1]
    clamped = int(np.count_nonzero(np.abs(pitch) <= full.upper_limits[1]))
    return float(len(failed ^ set(range(64, 79))) + clamped)


register(Check(SECTION, "paths", "iterative joints along crown, circle, line (warm started)", "closed form",
               at_most(1e-8), iterative_vs_closed_form_paths,
               (IT + "closed_form_and_iterative_agree_along_the_default_paths",)))
register(Check(SECTION, "rates", "joint rates of joint_path: J qd", "the path's tip twist (v, w)", at_most(1e-12),
               joint_rates_vs_tip_twist,
               ("ik/test_rates.py::test_joint_rates_map_to_the_tip_twist_and_match_finite_differences",)))
register(Check(SECTION, "report_crown",
               "report crown preset: rows reported unreachable other than 64-78, or returned with pitch clamped",
               "samples 64-78 (15 of 200) need pitch beyond 0.925", at_most(0, "count"), report_crown_reachability,
               ("test_trajectory.py::test_report_crown_preset_is_partly_outside_the_pitch_limit",)))
