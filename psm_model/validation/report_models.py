"""Checks of the RBE501 report's own models (its simplified PoE model and the AMBF one) against ours.

Each of the report's misprints is checked as a difference as well as each agreement
(:mod:`psm_model.backends.poe.report_models`; docs/poe.md, "The report's models"). Poses 4 x 4 in
rcm_link [m]; efforts [N m, N]; inertias [kg, kg m^2].
"""

from __future__ import annotations

import numpy as np

from psm_model.validation.checks import Context, above, at_most, check, section, worst_difference

SECTION = section("The report's own models", "report")
WHERE = "poe/test_report_models.py::test_"


def _states(ctx: Context):
    ours = ctx.poe("simplified")
    rng = ctx.rng("report")
    q = ours.random_configuration(rng, max(2, ctx.samples // 10))
    return q, rng.normal(size=q.shape), rng.normal(size=q.shape)


def _shut(ctx: Context) -> np.ndarray:
    q = ctx.memo(_states)[0].copy()
    q[:, 6] = 0.0
    return q


@check(SECTION, "simplified model (3.1.2) S, S7 = S6 included", "space screws of both URDF variants at q = 0",
       at_most(1e-12), also=WHERE + "simplified_screws_equal_ours_including_s7_equal_to_s6")
def simplified_screws(ctx: Context) -> float:
    from psm_model.backends.poe import report_models

    screws = report_models.simplified_model().screws
    return max(worst_difference(ctx.poe(v).space_jacobian(np.zeros(7), "jaw_link").T, screws)
               for v in ("simplified", "full"))


@check(SECTION, "simplified model FK", "our jaw frame turned by pi about z", at_most(1e-12),
       also=WHERE + "simplified_home_is_the_jaw_frame_turned_by_pi_not_the_tip")
def simplified_fk(ctx: Context) -> float:
    from psm_model.backends.poe import report_models

    q = ctx.memo(_states)[0]
    rotate_pi = np.diag([-1.0, -1.0, 1.0, 1.0])
    return worst_difference(report_models.simplified_model().forward_kinematics(q),
                            ctx.poe("simplified").forward_kinematics(q, "jaw_link") @ rotate_pi)


@check(SECTION, "AMBF model FK, S6 corrected to 0.0065, jaw shut", "our tip FK", at_most(1e-12),
       also=WHERE + "ambf_printed_wrist_yaw_screw_misses_the_wrist_yaw_axis")
def ambf_fk(ctx: Context) -> float:
    from psm_model.backends.poe import report_models

    shut = _shut(ctx)
    return worst_difference(report_models.ambf_model().forward_kinematics(shut),
                            ctx.poe("simplified").forward_kinematics(shut))


@check(SECTION, "AMBF model FK with the printed S6 (0.065)", "our tip FK (must differ)", above(1e-3),
       also=WHERE + "ambf_printed_wrist_yaw_screw_misses_the_wrist_yaw_axis")
def ambf_fk_as_printed(ctx: Context) -> float:
    from psm_model.backends.poe import report_models

    shut = _shut(ctx)
    return worst_difference(report_models.ambf_model(wrist_yaw_typo=True).forward_kinematics(shut),
                            ctx.poe("simplified").forward_kinematics(shut))


@check(SECTION, "AMBF G1..G7 / 100, moved to our link frames", "URDF spatial inertias", at_most(1e-15),
       also=WHERE + "ambf_inertias_at_the_link_frames_equal_the_urdf_inertials")
def ambf_inertias(ctx: Context) -> float:
    from psm_model.backends.poe import report_models
    from psm_model.lie import inverse_transform, transform_inertia

    ours, ambf = ctx.poe("simplified"), report_models.ambf_model()
    inertias = np.asarray(ambf.inertias)  # the AMBF model has them (the simplified one has none)
    return max(worst_difference(transform_inertia(inverse_transform(ours.home_pose(link)) @ ambf.link_frames[i],
                                                  inertias[i]), ours.tree.inertias[i])
               for i, link in enumerate(ours.tree.names))


@check(SECTION, "AMBF RNE (corrected, jaw about the wrist-yaw axis)", "our simplified RNE",
       at_most(1e-12, "over max(1, max |tau|)"), also=WHERE + "ambf_dynamics_with_the_wrist_yaw_jaw_equal_ours")
def ambf_rne(ctx: Context) -> float:
    from psm_model.backends.poe import dynamics, report_models

    ours = ctx.poe("simplified")
    q, v, a = ctx.memo(_states)
    tau = dynamics.inverse_dynamics(report_models.ambf_model(jaw_axis="wrist_yaw").tree(), q, v, a, ours.gravity)
    return worst_difference(tau, ours.rnea(q, v, a)) / max(1.0, float(np.abs(tau).max()))


@check(SECTION, "AMBF mass matrix (same corrections)", "our simplified M", at_most(1e-13),
       also=WHERE + "ambf_dynamics_with_the_wrist_yaw_jaw_equal_ours")
def ambf_mass_matrix(ctx: Context) -> float:
    from psm_model.backends.poe import dynamics, report_models

    q = ctx.memo(_states)[0]
    return worst_difference(dynamics.mass_matrix(report_models.ambf_model(jaw_axis="wrist_yaw").tree(), q),
                            ctx.poe("simplified").mass_matrix(q))
