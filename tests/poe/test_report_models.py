"""The report's own models (RBE501, sections 3.1.2, 3.1.3, 3.2) against the URDF-built ones.

Each test states exactly what holds, including where the report's print differs. The
URDF-built reference is the simplified PSM with tool 400006 (the report's L_tool = 0.4162 m);
the full model has the same kinematics (tests/poe/test_kinematics.py) but splits link 2's mass
over the parallelogram, so the report's dynamics are compared with the simplified one.
Tolerance: 1e-12 (all quantities are O(1)); differences are asserted to exceed 1e-3.
"""

from __future__ import annotations

import numpy as np
import pytest

from helpers import assert_close
from poe.support import poe_psm, random_state
from psm_model.backends.poe import dynamics, report_models
from psm_model.lie import exp_screw, inverse_transform, transform_inertia

LINKS = ("yaw_link", "pitch_link", "insertion_link", "roll_link", "wrist_pitch_link", "wrist_yaw_link", "jaw_link")
ROTATE_PI_ABOUT_Z = np.diag([-1.0, -1.0, 1.0, 1.0])


@pytest.fixture(scope="module")
def ours():
    return poe_psm("simplified", "400006")


def our_screws(model) -> np.ndarray:
    """Space screws of the actuated joints at zero (columns of J_s(0) of the jaw link), rows."""
    return model.space_jacobian(np.zeros(model.nq), "jaw_link").T


# ---------------------------------------------------------------------------- simplified (3.1.2)
@pytest.mark.parametrize("variant", ["simplified", "full"])
def test_simplified_screws_equal_ours_including_s7_equal_to_s6(variant):
    report = report_models.simplified_model()
    assert_close(our_screws(poe_psm(variant, "400006")), report.screws, atol=1e-12, what=f"S vs {variant} URDF")
    assert_close(report.screws[6], report.screws[5], what="report S7 = S6")


def test_simplified_home_is_the_jaw_frame_turned_by_pi_not_the_tip(ours, rng):
    report = report_models.simplified_model()
    assert_close(report.home, ours.home_pose("jaw_link") @ ROTATE_PI_ABOUT_Z, atol=1e-12, what="M = M_jaw Rz(pi)")
    q = ours.random_configuration(rng, 20)
    assert_close(report.forward_kinematics(q), ours.forward_kinematics(q, "jaw_link") @ ROTATE_PI_ABOUT_Z,
                 atol=1e-12, what="report FK = our jaw frame Rz(pi)")
    tip = ours.home_pose("tool_tip_link")
    offset = report.home[:3, 3] - tip[:3, 3]
    assert_close(offset, [0.0, 0.0, report_models.L_YAW2CTRLPNT], atol=1e-12, what="M is L_yaw2CtrlPnt above the tip")
    assert np.max(np.abs(report.home[:3, :3] - tip[:3, :3])) > 0.5, "M has the tip's rotation"


# ---------------------------------------------------------------------------- AMBF kinematics
def test_ambf_home_is_our_tool_tip_and_the_corrected_screws_are_ours(ours):
    report = report_models.ambf_model()
    assert_close(report.home, ours.home_pose("tool_tip_link"), atol=1e-15, what="M = tip home")
    assert_close(report.screws[:6], our_screws(ours)[:6], atol=1e-12, what="S1..S6 (wrist yaw 0.0065)")


def test_ambf_printed_wrist_yaw_screw_misses_the_wrist_yaw_axis(ours, rng):
    printed = report_models.ambf_model(wrist_yaw_typo=True)
    corrected = report_models.ambf_model()
    wrist_yaw_point = np.array([0.0, 0.0, report_models.L_RCC - report_models.L_TOOL - report_models.L_PITCH2YAW, 1.0])
    assert_close(ours.home_pose("wrist_yaw_link")[:, 3], wrist_yaw_point, atol=1e-12, what="wrist-yaw point")
    assert_close(exp_screw(corrected.screws[5], 0.7) @ wrist_yaw_point, wrist_yaw_point, atol=1e-15,
                 what="corrected S6 fixes the wrist-yaw point")
    moved = exp_screw(printed.screws[5], 0.7) @ wrist_yaw_point - wrist_yaw_point
    assert np.linalg.norm(moved) > 1e-2, "the printed S6 would be a correct axis"
    q = ours.random_configuration(rng, 10)
    q[:, 6] = 0.0
    assert_close(corrected.forward_kinematics(q), ours.forward_kinematics(q), atol=1e-12, what="corrected FK = ours")
    assert np.max(np.abs(printed.forward_kinematics(q) - ours.forward_kinematics(q))) > 1e-3
    q[:, 5] = 0.0
    assert_close(printed.forward_kinematics(q), ours.forward_kinematics(q), atol=1e-12, what="printed FK at q6 = 0")


def test_ambf_jaw_turns_about_the_tool_axis_ours_about_the_wrist_yaw_axis(ours, rng):
    report = report_models.ambf_model()
    assert_close(report.screws[6], [0.0, 0.0, -1.0, 0.0, 0.0, 0.0], what="report S7")
    assert_close(our_screws(ours)[6], our_screws(ours)[5], atol=1e-12, what="our jaw screw = wrist-yaw screw")
    # our tip does not move with the jaw; the report's turns about the tool axis
    q = ours.random_configuration(rng, 10)
    q[:, 6] = rng.uniform(0.2, 1.0, size=10)
    shut = q.copy()
    shut[:, 6] = 0.0
    assert_close(ours.forward_kinematics(q), ours.forward_kinematics(shut), atol=1e-15, what="our tip vs jaw")
    assert_close(report.forward_kinematics(shut), ours.forward_kinematics(shut), atol=1e-12, what="tip, jaw shut")
    assert np.max(np.abs(report.forward_kinematics(q) - ours.forward_kinematics(q))) > 1e-2


def test_ambf_link_frames_close_on_m_only_with_the_corrected_m67():
    corrected = report_models.ambf_model().link_frames
    printed = report_models.ambf_model(m67_typo=True).link_frames
    home = report_models.ambf_model().home
    assert_close(corrected[6], home, atol=1e-15, what="M7 = M01 ... M67 = M")
    miss = np.linalg.norm(printed[6][:3, 3] - home[:3, 3])
    assert miss == pytest.approx(2 * report_models.L_YAW2CTRLPNT, abs=1e-12)
    assert_close(printed[6][:3, :3], home[:3, :3], what="printed M67 rotation is right")


# ---------------------------------------------------------------------------- AMBF dynamics
def test_ambf_inertias_at_the_link_frames_equal_the_urdf_inertials(ours):
    """Each G_i (real scale) at M_i, moved to our link frame, is our body's spatial inertia."""
    report = report_models.ambf_model()
    tree = ours.tree
    assert tree.names == LINKS
    for i, link in enumerate(LINKS):
        frame_in_link = inverse_transform(ours.home_pose(link)) @ report.link_frames[i]
        assert_close(transform_inertia(frame_in_link, report.inertias[i]), tree.inertias[i], atol=1e-15,
                     what=f"G{i + 1} in {link}")


def test_ambf_inertias_are_printed_values_over_100():
    real = report_models.ambf_model()
    printed = report_models.ambf_model(inertia_scale=1.0)
    assert_close(real.inertias[:, :3, :3], printed.inertias[:, :3, :3] / 100.0, atol=1e-15, what="I / 100")
    assert_close(real.inertias[:, 3:, 3:], printed.inertias[:, 3:, 3:], what="masses unscaled")
    assert_close(printed.inertias[3, :3, :3].diagonal(), [1.192, 1.192, 0.0009], what="G4 as printed")


def test_ambf_dynamics_with_the_wrist_yaw_jaw_equal_ours(ours, rng):
    tree = report_models.ambf_model(jaw_axis="wrist_yaw").tree()
    q, v, a = random_state(ours, rng, 10)
    tau = dynamics.inverse_dynamics(tree, q, v, a, ours.gravity)
    assert_close(tau, ours.rnea(q, v, a), atol=1e-12 * max(1.0, np.abs(tau).max()), what="report RNE = ours")
    assert_close(dynamics.mass_matrix(tree, q), ours.mass_matrix(q), atol=1e-13, what="report M = ours")


def test_ambf_dynamics_with_the_printed_jaw_differ_only_in_the_jaw_effort(ours, rng):
    tree = report_models.ambf_model().tree()
    q, v, a = random_state(ours, rng, 10)
    for x in (q, v, a):
        x[:, 6] = 0.0
    tau = dynamics.inverse_dynamics(tree, q, v, a, ours.gravity)
    expected = ours.rnea(q, v, a)
    assert_close(tau[:, :6], expected[:, :6], atol=1e-12 * max(1.0, np.abs(tau).max()), what="joints 1-6")
    assert np.min(np.abs(tau[:, 6] - expected[:, 6])) > 1e-4, "the jaw axis makes no difference"
