"""Other PSM URDFs: the official dVRK PSM1 file (../shared/reference, beside the repository).

The official file declares its parallelogram joints ``continuous`` mimics, which Pinocchio 4.1
refuses; PsmModel.from_urdf declares them revolute first. Its joint names are unprefixed, its
links prefixed ``PSM1_``; its rpy values round pi/2 to 1.5708, so its tip agrees with ours to
about 1e-5 (tolerance 1e-5). Its yaw and pitch limits are tighter than the dVRK controller's
(+-1.5707, +-0.7854) and its jaw lower limit is -0.349066.
"""

import logging
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest

from dh_reference import dh_tip
from helpers import assert_close
from psm_model import DescriptionError, PsmModel
from psm_model.description import load_urdf_text_for_pinocchio, rewrite_continuous_mimics

PARALLELOGRAM = {"pitch_2", "pitch_3", "pitch_4", "pitch_5", "pitch_6"}


@pytest.fixture(scope="module")
def official(official_urdf):
    return PsmModel.from_urdf(official_urdf, prefix="PSM1_")


def _rcm_to_tip(psm, q, rcm="RCM_link"):
    return np.linalg.inv(psm.forward_kinematics(q, rcm)) @ psm.forward_kinematics(q, "tool_tip_link")


def test_official_file_is_refused_as_is(official_urdf):
    with pytest.raises(Exception, match="different sizes"):
        pin.buildModelFromXML(official_urdf.read_text(), mimic=True)
    with pytest.raises(DescriptionError, match="Pinocchio refused"):
        PsmModel(official_urdf.read_text(), source=str(official_urdf))


def test_rewrite_declares_only_the_continuous_mimics_revolute(official_urdf):
    text, changed = rewrite_continuous_mimics(official_urdf.read_text(), str(official_urdf))
    assert set(changed) == PARALLELOGRAM
    before = {j.get("name"): j.get("type") for j in ET.parse(official_urdf).getroot().iter("joint")}
    after = {j.get("name"): j.get("type") for j in ET.fromstring(text).iter("joint")}
    assert set(before) == set(after)
    for name in before:
        assert after[name] == ("revolute" if name in PARALLELOGRAM else before[name]), name
    assert load_urdf_text_for_pinocchio(official_urdf) == text


def test_official_loads_and_logs_the_rewrite(official_urdf, caplog):
    with caplog.at_level(logging.INFO, logger="psm_model"):
        psm = PsmModel.from_urdf(official_urdf, prefix="PSM1_")
    for name in PARALLELOGRAM:
        assert f"'{name}'" in caplog.text
    assert psm.joint_names == ("yaw", "pitch", "insertion", "roll", "wrist_pitch", "wrist_yaw", "jaw")
    assert psm.nq == psm.nv == 7
    assert psm.model.nvExtended == 14  # five parallelogram and two jaw-finger mimics
    G = psm.mimic_map.matrix
    names = psm.mimic_map.full_joint_names
    assert_close(G[names.index("jaw_1"), 6], 0.5, atol=0, what="jaw_1 multiplier")
    assert_close(G[names.index("pitch_4"), 1], -1.0, atol=0, what="pitch_4 multiplier")


def test_official_limits(official):
    assert_close(official.lower_limits, [-1.5707, -0.7854, 0, -4.53786, -1.39626, -1.39626, -0.349066], atol=0,
                 what="official lower limits")
    assert_close(official.upper_limits, [1.5707, 0.7854, 0.24, 4.53786, 1.39626, 1.39626, 1.39626], atol=0,
                 what="official upper limits")


def test_official_tip_equals_ours(official, full_psm, rng):
    q = official.random_configuration(rng, 300)  # within the official (tighter) limits
    for qk in q:
        theirs = _rcm_to_tip(official, qk)
        assert_close(theirs, full_psm.forward_kinematics(qk), atol=1e-5, what="official tip vs ours")
        assert_close(theirs, dh_tip(qk), atol=1e-5, what="official tip vs DH")
    zero = _rcm_to_tip(official, np.zeros(7))
    assert_close(zero[:3, 3], [0, 0, -0.0037], atol=1e-6, what="official tip at q = 0")


def test_official_frames_resolve_with_and_without_prefix(official):
    assert official.frame_id("tool_tip_link") == official.frame_id("PSM1_tool_tip_link")
    assert official.joint_index("jaw") == 6


def test_bad_files_are_description_errors(tmp_path):
    missing = tmp_path / "absent.urdf"
    with pytest.raises(DescriptionError, match="cannot read") as error:
        PsmModel.from_urdf(missing)
    assert str(missing) in str(error.value)
    broken = tmp_path / "broken.urdf"
    broken.write_text("<robot name='x'>\n  <link name='a'>\n</robot>\n")
    with pytest.raises(DescriptionError, match=r"broken\.urdf:3:\d+: not valid XML"):
        PsmModel.from_urdf(broken)
    other = tmp_path / "other.xml"
    other.write_text("<sdf version='1.6'/>")
    with pytest.raises(DescriptionError, match="not <robot>"):
        PsmModel.from_urdf(other)
