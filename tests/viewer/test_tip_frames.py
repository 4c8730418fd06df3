"""The viewer draws both tip frames: tool_tip_link (the report's and dvrk_model's) and
tool_cp_link (the dVRK controller's measured_cp), as triads that move with the joints, in the
exported page (initial pose and animation) and live (set_arm_pose), checked against the
model's forward kinematics."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest
from helpers import assert_close
from scipy.spatial.transform import Rotation

from psm_model.constants import CP_FRAME, TIP_FRAME
from psm_model.io import read_joint_trajectory
from psm_model.backends.pinocchio import PsmModel
from psm_model.viewer import (ArmGeometry, RecordingWindow, html_document, prepare_replay, set_arm_pose,
                              write_replay_html)
from psm_model.viewer.geometry import MARKED_FRAMES
from psm_model.viewer.scene import FRAMES_PATH

from .support import decode_html_commands, sinusoidal_joints, write_joints

FRAMES = (TIP_FRAME, CP_FRAME)
#: Poses travel as float64 matrices; the animation as float64 positions and quaternions.
POSE_TOLERANCE = 1e-12
KEYFRAME_TOLERANCE = 1e-9


@pytest.fixture(scope="module")
def arm(full_psm):
    return ArmGeometry(full_psm)


@pytest.fixture(scope="module")
def exported(arm, tmp_path_factory):
    folder = tmp_path_factory.mktemp("frames")
    t, q = sinusoidal_joints(duration=2.0, rate=40.0)
    trajectory = read_joint_trajectory(write_joints(folder / "joints.csv", t, q))
    replay = prepare_replay(arm, trajectory, fps=20.0)
    page = write_replay_html(folder / "arm.html", replay)
    return dict(trajectory=trajectory, replay=replay, commands=decode_html_commands(page.read_text()))


def _by_type(commands, kind):
    return [c for c in commands if c["type"] == kind]


def test_both_frames_are_triads_in_the_exported_scene(exported, arm):
    assert arm.frames == FRAMES
    objects = {c["path"]: c["object"] for c in _by_type(exported["commands"], "set_object")}
    for frame in FRAMES:
        obj = objects[f"{FRAMES_PATH}/{frame}"]
        assert obj["object"]["type"] == "LineSegments"
        position = obj["geometries"][0]["data"]["attributes"]["position"]
        points = np.frombuffer(position["array"].data, dtype=np.float32).reshape(-1, 3)
        assert_close(points[1::2], MARKED_FRAMES[frame] * np.eye(3), 1e-9, what=f"axes of {frame}")


def test_initial_poses_are_the_forward_kinematics(exported, full_psm):
    transforms = {c["path"]: np.array(c["matrix"]).reshape(4, 4).T
                  for c in _by_type(exported["commands"], "set_transform")}
    q0 = exported["replay"].q[0]
    for frame in FRAMES:
        assert_close(transforms[f"{FRAMES_PATH}/{frame}"], full_psm.forward_kinematics(q0, frame), POSE_TOLERANCE,
                     what=f"initial pose of {frame}")
    # the two frames are distinct: the tip is 0.0102 m along the control point's z
    offset = np.eye(4)
    offset[2, 3] = 0.0102
    assert_close(transforms[f"{FRAMES_PATH}/{TIP_FRAME}"], transforms[f"{FRAMES_PATH}/{CP_FRAME}"] @ offset, 1e-12)


def test_the_frames_move_with_the_joints_in_the_animation(exported, full_psm):
    trajectory = exported["trajectory"]
    (animation,) = _by_type(exported["commands"], "set_animation")
    clips = {a["path"]: a["clip"] for a in animation["animations"]}
    for frame in FRAMES:
        clip = clips[f"{FRAMES_PATH}/{frame}"]
        tracks = {track["name"]: track for track in clip["tracks"]}
        positions, quaternions = tracks[".position"]["keys"], tracks[".quaternion"]["keys"]
        times = np.array([key["time"] for key in positions]) / clip["fps"]
        assert len(times) == len(exported["replay"].q)
        for k in (0, 5, len(times) // 2, len(times) - 1):
            shown = trajectory.t[0] + times[k]
            q = np.array([np.interp(shown, trajectory.t, trajectory.q[:, j]) for j in range(trajectory.q.shape[1])])
            pose = np.eye(4)
            pose[:3, :3] = Rotation.from_quat(quaternions[k]["value"]).as_matrix()  # (x, y, z, w)
            pose[:3, 3] = positions[k]["value"]
            assert_close(pose, full_psm.forward_kinematics(q, frame), KEYFRAME_TOLERANCE,
                         what=f"{frame} at frame {k} (t = {shown:.4f} s)")
        travel = np.ptp(np.array([key["value"] for key in positions]), axis=0)
        assert travel.max() > 0.05, f"{frame} does not move: {travel}"


def test_live_pose_updates_move_both_frames(arm, full_psm, rng):
    window = RecordingWindow()
    vis = window.visualizer()
    q = full_psm.random_configuration(rng)
    set_arm_pose(vis, arm, q)
    commands = decode_html_commands(html_document(window.messages))
    transforms = {c["path"]: np.array(c["matrix"]).reshape(4, 4).T for c in _by_type(commands, "set_transform")}
    for frame in FRAMES:
        assert_close(transforms[f"{FRAMES_PATH}/{frame}"], full_psm.forward_kinematics(q, frame), POSE_TOLERANCE,
                     what=f"live pose of {frame}")


def test_a_model_without_the_control_point_marks_the_tip_only(full_psm, rng):
    """A URDF with tool_tip_link but no tool_cp_link (as dvrk_model's): only the tip is drawn."""
    root = ET.fromstring(full_psm.urdf_text)
    joints = {j.get("name"): j for j in root.findall("joint")}
    cp_joint, tip_joint = joints["tool_cp"], joints["tool_tip"]
    tip_joint.find("parent").set("link", cp_joint.find("parent").get("link"))
    root.remove(cp_joint)
    root.remove(next(link for link in root.findall("link") if link.get("name") == CP_FRAME))
    other = PsmModel(ET.tostring(root, encoding="unicode"), source="no control point")
    geometry = ArmGeometry(other)
    assert geometry.frames == (TIP_FRAME,)
    q = other.random_configuration(rng, 3)
    poses = geometry.frame_poses(q)
    assert poses.shape == (3, 1, 4, 4)
    assert_close(poses[:, 0], other.forward_kinematics(q, TIP_FRAME), POSE_TOLERANCE)
