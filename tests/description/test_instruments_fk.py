"""Every catalogued instrument on both arms: the URDF's frames against the modified-DH rows of
its tool file, built by tests/instrument_reference.py from ``../shared/reference/
dvrk_instruments.json`` (not from the URDF or the catalogue), and the joint limits against the
files. Tolerance: 1e-12 (m and rotation-matrix entries).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pytest

from helpers import assert_close
from psm_model.description.instruments import available_instruments
from instrument_reference import file_limits, reference_frames, tool_file

TOL = 1e-12
SAMPLES = 12


@lru_cache(maxsize=None)
def _model(model: str, part: str, arm: str):
    from psm_model import load_model

    return load_model(model, tool=part, arm=arm, params="rbe501")


@pytest.mark.parametrize("part", available_instruments())
def test_every_instrument_matches_its_tool_file(part, rng):
    """Full model, Classic arm: every DH link frame, the jaw, tool_cp_link and tool_tip_link to
    1e-12 over seeded random joints within the limits; the limits equal the files'."""
    entry = tool_file(part)
    psm = _model("full", part, "classic")
    lower, upper = file_limits(entry, "classic")
    assert psm.joint_names == ("yaw", "pitch", "insertion", "roll", "wrist_pitch", "wrist_yaw", "jaw")
    assert_close(psm.lower_limits, lower, atol=0, what=f"{part} lower limits")
    assert_close(psm.upper_limits, upper, atol=0, what=f"{part} upper limits")
    for q in rng.uniform(lower, upper, size=(SAMPLES, 7)):
        placements = psm.link_poses(q)
        for link, expected in reference_frames(entry, "classic", q).items():
            assert_close(placements[link], expected, atol=TOL, what=f"{part} {link}")


@pytest.mark.parametrize("part", ["400006", "420006", "410298", "400117", "420093-geared"])
@pytest.mark.parametrize("model", ["full", "simplified"])
def test_si_arm_and_both_models(part, model, rng):
    """The Si arm (its insertion offset and limits) with both models."""
    entry = tool_file(part)
    psm = _model(model, part, "si")
    lower, upper = file_limits(entry, "si")
    assert_close(psm.lower_limits, lower, atol=0, what=f"si {part} lower limits")
    assert_close(psm.upper_limits, upper, atol=0, what=f"si {part} upper limits")
    for q in rng.uniform(lower, upper, size=(SAMPLES, 7)):
        placements = psm.link_poses(q)
        for link, expected in reference_frames(entry, "si", q).items():
            assert_close(placements[link], expected, atol=TOL, what=f"si/{model} {part} {link}")


@pytest.mark.parametrize("si_tool, classic_tool", [("420006", "400006"), ("420093", "400093"), ("420036", "400036")])
def test_si_arm_with_an_si_tool_is_the_classic_with_400006(si_tool, classic_tool, rng):
    """Si arm + S/Si tool (roll d 0.4670, insertion offset -0.4826) and Classic + the Classic
    tool (0.4162, -0.4318; 400006 for the Large Needle Driver 420006) have the same RCM-to-tip
    kinematics: the wrist-pitch point 0.0156 m short of the RCM at zero insertion. Joints drawn
    within both sets of limits."""
    si, classic = _model("full", si_tool, "si"), _model("full", classic_tool, "classic")
    lower = np.maximum(si.lower_limits, classic.lower_limits)
    upper = np.minimum(si.upper_limits, classic.upper_limits)
    q = rng.uniform(lower, upper, size=(50, 7))
    for frame in ("tool_cp_link", "tool_tip_link", "wrist_yaw_link", "wrist_pitch_link"):
        assert_close(si.forward_kinematics(q, frame), classic.forward_kinematics(q, frame), atol=TOL,
                     what=f"si + {si_tool} vs classic + {classic_tool}, {frame}")


def test_420006_is_the_s_tool_not_the_si_arm_offset(rng):
    """The fix: 420006's roll d is 0.4670 (every S/Si tool file), not 0.4826. On the Classic arm
    its tip is 0.4670 - 0.4162 = 0.0508 m further along the shaft than 400006's, at every
    configuration; at q = 0 the tip is at z = -0.0037 - 0.0508 = -0.0545 m (cp: -0.0443 m)."""
    lnd, lnd_s = _model("full", "400006", "classic"), _model("full", "420006", "classic")
    assert_close(lnd_s.forward_kinematics(np.zeros(7))[:3, 3], [0.0, 0.0, -0.0545], atol=TOL, what="tip at q = 0")
    assert_close(lnd_s.forward_kinematics(np.zeros(7), "tool_cp_link")[:3, 3], [0.0, 0.0, -0.0443], atol=TOL,
                 what="cp at q = 0")
    q = rng.uniform(lnd_s.lower_limits, lnd_s.upper_limits, size=(20, 7))
    shaft = lnd.forward_kinematics(q, "roll_link")[:, :3, 2]
    assert_close(lnd_s.forward_kinematics(q)[:, :3, 3] - lnd.forward_kinematics(q)[:, :3, 3], 0.0508 * shaft,
                 atol=TOL, what="420006 tip - 400006 tip")


def _numeric_jacobian(entry, arm, q, frame, step=1e-6):
    """Central differences of the reference chain: (6, 7), linear rows first, in rcm_link."""
    columns = []
    for j in range(7):
        dq = np.zeros(7)
        dq[j] = step
        plus, minus = reference_frames(entry, arm, q + dq)[frame], reference_frames(entry, arm, q - dq)[frame]
        linear = (plus[:3, 3] - minus[:3, 3]) / (2 * step)
        skew = (plus[:3, :3] - minus[:3, :3]) / (2 * step) @ reference_frames(entry, arm, q)[frame][:3, :3].T
        columns.append(np.concatenate([linear, [skew[2, 1], skew[0, 2], skew[1, 0]]]))
    return np.array(columns).T


@pytest.mark.parametrize("part", ["400006", "410298", "400143"])
def test_jacobians_of_both_tip_frames(part, rng):
    """frame_jacobian of tool_cp_link and tool_tip_link (Pinocchio and the PoE backend, which
    reads the snake wrist's mimic joints from the URDF) against central differences of the
    reference chain (step 1e-6: tolerance 1e-8)."""
    from psm_model.backends.poe import PoeModel

    entry = tool_file(part)
    psm = _model("full", part, "classic")
    poe = PoeModel.from_variant("full", tool=part, params="rbe501")
    for q in rng.uniform(psm.lower_limits, psm.upper_limits, size=(4, 7)):
        for frame in ("tool_cp_link", "tool_tip_link"):
            expected = _numeric_jacobian(entry, "classic", q, frame)
            assert_close(psm.frame_jacobian(q, frame), expected, atol=1e-8, what=f"{part} {frame} Pinocchio J")
            assert_close(poe.frame_jacobian(q, frame), expected, atol=1e-8, what=f"{part} {frame} PoE J")
            assert_close(poe.forward_kinematics(q, frame), reference_frames(entry, "classic", q)[frame], atol=TOL,
                         what=f"{part} {frame} PoE FK")


@pytest.mark.parametrize("part", ["400117", "420117", "400143"])
def test_snake_wrists_are_mimic_joints(part):
    """Pinocchio with mimic=True keeps the seven actuated joints; the full tree has the two
    wrist mimics (plus the parallelogram's four) and G maps wrist_yaw2 = wrist_yaw,
    wrist_pitch2 = wrist_pitch with multiplier 1."""
    psm = _model("full", part, "classic")
    assert psm.nq == 7
    coupling = psm.mimic_map
    names = coupling.full_joint_names
    assert len(names) == 13 and {"wrist_yaw2", "wrist_pitch2"} <= set(names)
    for mimic, primary in (("wrist_yaw2", "wrist_yaw"), ("wrist_pitch2", "wrist_pitch")):
        row = coupling.matrix[names.index(mimic)]
        expected = np.zeros(7)
        expected[psm.joint_names.index(primary)] = 1.0
        assert_close(row, expected, atol=0, what=f"{mimic} row of G")
        assert coupling.offset[names.index(mimic)] == 0.0


def test_si_physical_parameter_set():
    """si-physical: the Si arm's masses of PSM_Si_physical.json (facts file: yaw 0.994 kg, the
    pitch bars 1.005 + 2.060 + 2.041 kg, insertion 0.637 kg), the instrument's links as rbe501;
    loaded on the Si arm, the full model's three bars carry the bars' 5.106 kg."""
    from psm_model import load_parameter_set

    si, rbe501 = load_parameter_set("si-physical"), load_parameter_set("rbe501")
    masses = {name: link.mass for name, link in si.links.items()}
    assert_close([masses["yaw_link"], masses["pitch_link"], masses["insertion_link"]],
                 [0.994, 1.005 + 2.060 + 2.041, 0.637], atol=1e-12, what="Si arm masses")
    for name in ("roll_link", "wrist_pitch_link", "wrist_yaw_link", "jaw_link"):
        assert masses[name] == rbe501.links[name].mass
    heavy = _model_with_params("full", "420006", "si", "si-physical")
    bodies = ("pitch1_bar_link", "pitch2_bar_link", "pitch3_bar_link")  # the Si's bars
    joints = [heavy.model.frames[heavy.frame_id(body)].parentJoint for body in bodies]
    assert_close(sum(heavy.model.inertias[j].mass for j in joints), 5.106, atol=1e-12,
                 what="parallelogram bodies' mass")
    assert_close(heavy.forward_kinematics(np.zeros(7)), _model("full", "420006", "si").forward_kinematics(np.zeros(7)),
                 atol=0, what="parameters do not move frames")


def _model_with_params(model, part, arm, params):
    from psm_model import load_model

    return load_model(model, tool=part, arm=arm, params=params)
