"""Checks of the rendered URDF's kinematics: the DH table, the home pose, yourdfpy, the official file.

Poses are 4 x 4 in rcm_link; errors are the largest element of the difference (metres for the
translation part, dimensionless for the rotation part).
"""

from __future__ import annotations

import numpy as np

from psm_model.validation.checks import VARIANTS, Context, at_most, check, section, worst_difference
from psm_model.validation.dh_table import DH_LINKS, TIP_HOME_POSITION, TIP_HOME_ROTATION, TOOL_SHAFT, dh_frames

SECTION = section("URDF kinematics", "urdf")
DH = "description/test_variants_dh.py::"


@check(SECTION, "tip pose, 4 variants", "modified-DH table", at_most(1e-9),
       also=DH + "test_tip_equals_dh_table_at_random_joints")
def tip_vs_dh_table(ctx: Context) -> float:
    rng = ctx.rng("urdf.tip")
    out = 0.0
    for model, tool in VARIANTS:
        psm = ctx.psm(model, tool)
        q = psm.random_configuration(rng, ctx.samples)
        expected = np.array([dh_frames(qk, tool)[-1] for qk in q])
        out = max(out, worst_difference(psm.forward_kinematics(q), expected))
    return out


@check(SECTION, "DH link frames 1-6 and tip, 4 variants", "modified-DH table", at_most(1e-9),
       also=DH + "test_every_dh_link_frame_equals_the_table")
def dh_frames_vs_dh_table(ctx: Context) -> float:
    rng = ctx.rng("urdf.frames")
    out = 0.0
    for model, tool in VARIANTS:
        psm = ctx.psm(model, tool)
        q = psm.random_configuration(rng, ctx.samples)
        expected = np.array([dh_frames(qk, tool) for qk in q])
        for i, link in enumerate(DH_LINKS):
            if link in psm.link_names:
                out = max(out, worst_difference(psm.forward_kinematics(q, link), expected[:, i]))
    return out


@check(SECTION, "tip pose at q = 0", "dVRK home pose (facts file)", at_most(1e-12), also=DH + "test_zero_pose")
def home_pose(ctx: Context) -> float:
    out = 0.0
    for model, tool in VARIANTS:
        psm = ctx.psm(model, tool)
        home = psm.forward_kinematics(np.zeros(psm.nq))
        position = TIP_HOME_POSITION - [0.0, 0.0, TOOL_SHAFT[tool] - TOOL_SHAFT["400006"]]
        out = max(out, worst_difference(home[:3, :3], TIP_HOME_ROTATION), worst_difference(home[:3, 3], position))
    return out


@check(SECTION, "every shared link, full vs simplified", "each other (both tools)", at_most(1e-9),
       also=DH + "test_full_and_simplified_agree_on_every_shared_link")
def full_vs_simplified(ctx: Context) -> float:
    rng = ctx.rng("urdf.shared")
    out = 0.0
    for tool in ("400006", "420006"):
        full, simple = ctx.psm("full", tool), ctx.psm("simplified", tool)
        q = full.random_configuration(rng, ctx.samples)
        for link in sorted(set(full.link_names) & set(simple.link_names)):
            out = max(out, worst_difference(full.forward_kinematics(q, link), simple.forward_kinematics(q, link)))
    return out


def _yourdfpy(ctx: Context) -> dict:
    """yourdfpy's FK of every variant against the DH table and against Pinocchio."""
    import yourdfpy

    rng = ctx.rng("urdf.yourdfpy")
    dh = pin = 0.0
    for model, tool in VARIANTS:
        psm = ctx.psm(model, tool)
        robot = yourdfpy.URDF.load(str(psm.urdf_path), load_meshes=False, build_collision_scene_graph=False)
        for qk in psm.random_configuration(rng, max(5, ctx.samples // 4)):
            robot.update_cfg(qk)
            dh = max(dh, worst_difference(robot.get_transform("tool_tip_link", "rcm_link"), dh_frames(qk, tool)[-1]))
            for link, pose in psm.link_poses(qk).items():
                pin = max(pin, worst_difference(robot.get_transform(link, "rcm_link"), pose))
    return {"dh": dh, "pinocchio": pin}


@check(SECTION, "tip pose by yourdfpy, 4 variants", "modified-DH table", at_most(1e-9),
       also="description/test_render.py::test_yourdfpy_loads_every_variant_and_agrees_with_dh")
def yourdfpy_vs_dh_table(ctx: Context) -> float:
    return ctx.memo(_yourdfpy)["dh"]


@check(SECTION, "every link pose, yourdfpy vs Pinocchio, 4 variants", "each other", at_most(1e-12),
       also="viewer/test_geometry.py::test_placements_equal_yourdfpy_forward_kinematics")
def yourdfpy_vs_pinocchio(ctx: Context) -> float:
    return ctx.memo(_yourdfpy)["pinocchio"]


def _official(ctx: Context) -> dict:
    """The official dVRK URDF's rcm -> tip poses and the joints they were computed at."""
    from psm_model.backends.pinocchio import PsmModel

    official = PsmModel.from_urdf(ctx.official_urdf, prefix="PSM1_")
    q = official.random_configuration(ctx.rng("urdf.official"), ctx.samples)
    theirs = np.linalg.inv(official.forward_kinematics(q, "RCM_link")) @ official.forward_kinematics(q)
    return {"q": q, "rcm_to_tip": theirs}


OFFICIAL = "description/test_official.py::test_official_tip_equals_ours"


@check(SECTION, "official dVRK URDF: rcm -> tip", "our full model", at_most(1e-5), also=OFFICIAL)
def official_vs_ours(ctx: Context) -> float:
    official = ctx.memo(_official)
    return worst_difference(official["rcm_to_tip"], ctx.psm("full").forward_kinematics(official["q"]))


@check(SECTION, "official dVRK URDF: rcm -> tip", "modified-DH table", at_most(1e-5), also=OFFICIAL)
def official_vs_dh_table(ctx: Context) -> float:
    official = ctx.memo(_official)
    return worst_difference(official["rcm_to_tip"], np.array([dh_frames(qk)[-1] for qk in official["q"]]))
