"""Both variants and both tools against the dVRK modified-DH table (tests/dh_reference.py).

Tolerances: 1e-9 for poses (they agree to ~1e-15 today: the URDF writes pi/2 exactly and the
parallelogram closes exactly).
"""

import numpy as np
import pytest

from dh_reference import DH_LINKS, TIP_HOME_POSITION, TIP_HOME_ROTATION, TOOL_SHAFT, dh_frames
from helpers import assert_close
from psm_model import PSM_JOINTS

VARIANTS = [(model, tool) for model in ("full", "simplified") for tool in ("400006", "420006")]
SAMPLES = 500
POSE_TOL = 1e-9

#: dVRK controller limits, rad / m: the Classic arm (facts file) and the tool file of 400006
#: (sawIntuitiveResearchKit share/tool/LARGE_NEEDLE_DRIVER_400006.json: roll +-4.5379, wrist
#: +-1.3963, jaw -0.698132 .. 1.39626). The jaw of 420006 opens from -0.349066.
DVRK_LOWER = [-1.588, -0.925025, 0.0, -4.5379, -1.3963, -1.3963, -0.698132]
DVRK_UPPER = [1.588, 0.925025, 0.240, 4.5379, 1.3963, 1.3963, 1.39626]
JAW_LOWER = {"400006": -0.698132, "420006": -0.349066}


@pytest.mark.parametrize("model, tool", VARIANTS)
def test_tip_equals_dh_table_at_random_joints(psm_loader, model, tool, rng):
    psm = psm_loader(model, tool)
    q = rng.uniform(DVRK_LOWER, DVRK_UPPER, size=(SAMPLES, 7))
    tips = psm.forward_kinematics(q, "tool_tip_link")
    expected = np.array([dh_frames(qk, tool)[-1] for qk in q])
    assert_close(tips, expected, atol=POSE_TOL, what=f"{model}/{tool} rcm_link -> tool_tip_link vs DH")


@pytest.mark.parametrize("model, tool", VARIANTS)
def test_every_dh_link_frame_equals_the_table(psm_loader, model, tool, rng):
    psm = psm_loader(model, tool)
    links = [name for name in DH_LINKS if name in psm.link_names]
    if model == "full":
        assert "pitch_link" not in links  # the full model's pitch body is the parallelogram
    for qk in rng.uniform(DVRK_LOWER, DVRK_UPPER, size=(50, 7)):
        placements = psm.link_poses(qk)
        expected = dict(zip(DH_LINKS, dh_frames(qk, tool)))
        for name in links:
            assert_close(placements[name], expected[name], atol=POSE_TOL, what=f"{model}/{tool} {name}")


@pytest.mark.parametrize("model, tool", VARIANTS)
def test_zero_pose(psm_loader, model, tool):
    tip = psm_loader(model, tool).forward_kinematics(np.zeros(7))
    assert_close(tip[:3, :3], TIP_HOME_ROTATION, atol=1e-12, what="tip rotation at q = 0")
    # 400006: (0, 0, -0.0037); the S/Si tool's longer shaft moves the tip down by 0.0508 m
    expected = TIP_HOME_POSITION - [0.0, 0.0, TOOL_SHAFT[tool] - TOOL_SHAFT["400006"]]
    assert_close(tip[:3, 3], expected, atol=1e-12, what="tip position at q = 0")
    assert_close(tip[3], [0, 0, 0, 1], atol=0, what="homogeneous row")


def test_the_si_tool_only_lengthens_the_shaft(psm_loader, rng):
    """420006 differs from 400006 by 0.4670 - 0.4162 along the insertion axis (roll_link z)
    (the S/Si tool files' roll d; 0.4826 is the Si arm's insertion offset, not a tool length)."""
    for model in ("full", "simplified"):
        short, long_ = psm_loader(model, "400006"), psm_loader(model, "420006")
        for qk in rng.uniform(DVRK_LOWER, DVRK_UPPER, size=(20, 7)):
            roll_short = short.forward_kinematics(qk, "roll_link")
            roll_long = long_.forward_kinematics(qk, "roll_link")
            assert_close(roll_long[:3, 3] - roll_short[:3, 3], roll_short[:3, 2] * (0.4670 - 0.4162),
                         atol=1e-12, what=f"{model}: roll_link shift between tools")


@pytest.mark.parametrize("tool", ["400006", "420006"])
def test_full_and_simplified_agree_on_every_shared_link(psm_loader, tool, rng):
    full, simple = psm_loader("full", tool), psm_loader("simplified", tool)
    shared = sorted(set(full.link_names) & set(simple.link_names))
    assert {"rcm_link", "yaw_link", "insertion_link", "roll_link", "wrist_pitch_link", "wrist_yaw_link",
            "jaw_link", "tool_tip_link"} <= set(shared)
    for qk in rng.uniform(DVRK_LOWER, DVRK_UPPER, size=(100, 7)):
        a, b = full.link_poses(qk), simple.link_poses(qk)
        for name in shared:
            assert_close(a[name], b[name], atol=POSE_TOL, what=f"{tool}: {name} full vs simplified")


def test_parallelogram_bars_move_as_a_parallelogram(full_psm, rng):
    """Back and front bars turn with pitch; bottom and top bars translate only (their -1
    multiplier cancels the back bar's turn); the carrier turns with pitch like link 2."""
    zero = full_psm.link_poses(np.zeros(7))
    for qk in rng.uniform(DVRK_LOWER, DVRK_UPPER, size=(20, 7)):
        now = full_psm.link_poses(qk)
        pitch_frame = dh_frames(qk)[1]
        for bar in ("back_bar_link", "front_bar_link", "carrier_link"):
            assert_close(now[bar][:3, :3], pitch_frame[:3, :3], atol=1e-12, what=f"{bar} turns with pitch")
        yaw_frame = now["yaw_link"]
        for bar in ("bottom_bar_link", "top_bar_link"):
            in_yaw_now = np.linalg.inv(yaw_frame) @ now[bar]
            in_yaw_zero = np.linalg.inv(zero["yaw_link"]) @ zero[bar]
            assert_close(in_yaw_now[:3, :3], in_yaw_zero[:3, :3], atol=1e-12, what=f"{bar} does not turn")


@pytest.mark.parametrize("model, tool", VARIANTS)
def test_joint_names_order_and_limits(psm_loader, model, tool):
    psm = psm_loader(model, tool)
    assert psm.joint_names == PSM_JOINTS
    assert psm.nq == psm.nv == 7
    assert_close(psm.lower_limits, DVRK_LOWER[:6] + [JAW_LOWER[tool]], atol=0, what="lower limits")
    assert_close(psm.upper_limits, DVRK_UPPER, atol=0, what="upper limits")


def test_full_tree_counts(full_psm, simplified_psm):
    assert full_psm.model.nvExtended == 11  # 7 actuated + 4 mimic joints
    assert simplified_psm.model.nvExtended == 7
    assert len(full_psm.mimic_map.full_joint_names) == 11
