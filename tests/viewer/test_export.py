"""The exported HTML: what meshcat receives (decoded back from the page), and that the page is
self-contained. The rendering itself is checked in a real browser in test_browser.py."""

from __future__ import annotations

import re

import numpy as np
import pytest
import umsgpack
import yourdfpy
from scipy.spatial.transform import Rotation
from helpers import assert_close

from psm_model.io import JointTrajectory, read_joint_trajectory
from psm_model.viewer import ArmGeometry, RecordingWindow, build_scene, html_document, prepare_replay, write_replay_html
from psm_model.viewer.geometry import CYLINDER_Y_TO_Z
from psm_model.viewer.scene import ARM_PATH, FRAMES_PATH, TARGET_PATH, TIP_PATH

from .support import decode_html_commands, sinusoidal_joints, write_joints


@pytest.fixture(scope="module")
def arm(full_psm):
    return ArmGeometry(full_psm)


@pytest.fixture(scope="module")
def exported(arm, tmp_path_factory):
    folder = tmp_path_factory.mktemp("export")
    t, q = sinusoidal_joints(duration=2.0, rate=40.0)
    trajectory = read_joint_trajectory(write_joints(folder / "joints.csv", t + 0.5, q))
    targets = arm.psm.forward_kinematics(q[::4])[:, :3, 3] + 0.001
    replay = prepare_replay(arm, trajectory, targets, fps=20.0, speed=0.8)
    page = write_replay_html(folder / "arm.html", replay, title="a <test> & page")
    text = page.read_text()
    return dict(trajectory=trajectory, targets=targets, replay=replay, text=text, commands=decode_html_commands(text))


def _by_type(commands, kind):
    return [c for c in commands if c["type"] == kind]


def test_scene_objects(exported, arm):
    commands, replay = exported["commands"], exported["replay"]
    objects = {c["path"]: c["object"] for c in _by_type(commands, "set_object")}
    for shape in arm.shapes:
        obj = objects[f"{ARM_PATH}/{shape.name}"]
        assert obj["materials"][0]["color"] == shape.colour
        assert obj["materials"][0]["transparent"] == (shape.rgba[3] < 1)
        assert obj["geometries"][0]["type"] == {"box": "BoxGeometry", "cylinder": "CylinderGeometry",
                                                "sphere": "SphereGeometry"}[shape.kind]
    # the tip path is the FK of the samples, the target path the targets (float32 in meshcat)
    for path, expected in [(TIP_PATH, arm.psm.forward_kinematics(exported["trajectory"].q)[:, :3, 3]),
                           (TARGET_PATH, exported["targets"])]:
        position = objects[path]["geometries"][0]["data"]["attributes"]["position"]
        points = np.frombuffer(position["array"].data, dtype=np.float32).reshape(-1, 3)
        assert_close(points, expected, 1e-7, what=f"points of {path}")
    # the camera: /meshcat shifted so that the target is the origin, the eye set relative to it
    transforms = {c["path"]: np.array(c["matrix"]).reshape(4, 4).T for c in _by_type(commands, "set_transform")}
    assert_close(transforms["/meshcat"][:3, 3], -replay.view.target, 1e-15, what="/meshcat translation")
    assert_close(transforms["/Cameras/default"], np.eye(4), 0.0, what="/Cameras/default")
    position = [c for c in _by_type(commands, "set_property")
                if c["path"] == "/Cameras/default/rotated/<object>" and c["property"] == "position"]
    assert len(position) == 1
    offset = replay.view.eye - replay.view.target
    assert_close(position[0]["value"], [offset[0], offset[2], -offset[1]], 1e-15, what="camera position")
    # the first pose of every shape is the first frame's
    first = arm.meshcat_transforms(replay.q[0])
    for shape, pose in zip(arm.shapes, first):
        assert_close(transforms[f"{ARM_PATH}/{shape.name}"], pose, 1e-15, what=f"initial pose of {shape.name}")


def test_animation_keyframes_are_the_forward_kinematics(exported, arm, full_psm):
    """Each keyframe's pose equals yourdfpy's FK at the joints interpolated at its time."""
    commands, trajectory = exported["commands"], exported["trajectory"]
    (animation,) = _by_type(commands, "set_animation")
    assert animation["options"] == {"play": True, "repetitions": 1}
    urdf = yourdfpy.URDF.load(str(full_psm.urdf_path), build_scene_graph=True, load_meshes=False)
    visuals = {f"{link.name}_{k}": (link.name, v) for link in urdf.robot.links for k, v in enumerate(link.visuals)}
    clips = {a["path"]: a["clip"] for a in animation["animations"]}
    assert sorted(clips) == sorted([f"{ARM_PATH}/{s.name}" for s in arm.shapes]
                                   + [f"{FRAMES_PATH}/{f}" for f in arm.frames])  # test_tip_frames.py
    duration = (trajectory.t[-1] - trajectory.t[0]) / 0.8
    checked = 0
    for shape in arm.shapes:
        clip = clips[f"{ARM_PATH}/{shape.name}"]
        assert clip["fps"] == 20.0
        tracks = {track["name"]: track for track in clip["tracks"]}
        positions, quaternions = tracks[".position"]["keys"], tracks[".quaternion"]["keys"]
        times = np.array([key["time"] for key in positions]) / clip["fps"]
        assert_close(times[-1], duration, 1e-12, what="clip duration")
        for k in (0, 7, len(times) // 2, len(times) - 1):
            shown = trajectory.t[0] + 0.8 * times[k]
            q = np.array([np.interp(shown, trajectory.t, trajectory.q[:, j]) for j in range(7)])
            urdf.update_cfg(q)
            link, visual = visuals[shape.name]
            expected = urdf.get_transform(link, urdf.base_link) @ (visual.origin if visual.origin is not None else np.eye(4))
            if shape.kind == "cylinder":
                expected = expected @ CYLINDER_Y_TO_Z
            pose = np.eye(4)
            pose[:3, :3] = Rotation.from_quat(quaternions[k]["value"]).as_matrix()  # (x, y, z, w)
            pose[:3, 3] = positions[k]["value"]
            assert_close(pose, expected, 1e-9, what=f"{shape.name} at frame {k} (t = {shown:.4f} s)")
            checked += 1
    assert checked == 4 * len(arm.shapes)


def test_page_is_self_contained(exported):
    text = exported["text"]
    assert "<title>a &lt;test&gt; &amp; page</title>" in text
    assert not re.search(r"<(script|img|link|iframe)[^>]*\b(src|href)\s*=", text, flags=re.I), "external resource"
    assert not re.search(r"""\burl\(\s*['"]?(https?:)?//""", text, flags=re.I), "CSS url() to the network"
    # the only absolute URL is an XML namespace name inside three.js, which is never fetched
    assert set(re.findall(r"https?://[^\s\"'<>)\\]+", text)) <= {"http://www.w3.org/1999/xhtml"}
    assert "fetch(" not in text.split("var viewer = new MeshCat.Viewer", 1)[1], "the page replays commands by fetch"
    assert text.count("</script>") == 2, "a script closes early"


def test_loop_and_single_frame(arm, tmp_path):
    t, q = sinusoidal_joints(duration=1.0, rate=20.0)
    trajectory = JointTrajectory(t=t, q=q, velocity=None, acceleration=None, has_jaw=True, path=tmp_path)
    window = RecordingWindow()
    build_scene(window.visualizer(), prepare_replay(arm, trajectory), animate=True, loop=True)
    (animation,) = [m for m in map(umsgpack.unpackb, window.messages) if m["type"] == "set_animation"]
    assert animation["options"]["repetitions"] == float("inf")
    # one sample: a still picture, no animation
    still = JointTrajectory(t=t[:1], q=q[:1], velocity=None, acceleration=None, has_jaw=True, path=tmp_path)
    replay = prepare_replay(arm, still)
    page = write_replay_html(tmp_path / "still.html", replay)
    commands = decode_html_commands(page.read_text())
    assert not _by_type(commands, "set_animation")
    # the shapes, the tip frames' triads and the tip path
    assert len(_by_type(commands, "set_object")) == len(arm.shapes) + len(arm.frames) + 1


def test_document_replays_messages_in_order():
    window = RecordingWindow()
    vis = window.visualizer()
    for k in range(3):
        vis[f"/meshcat/box{k}"].set_transform(np.diag([1.0, 1.0, 1.0, 1.0 + k]))
    commands = decode_html_commands(html_document(window.messages))
    assert [c["path"] for c in commands] == ["/meshcat/box0", "/meshcat/box1", "/meshcat/box2"]
    assert [c["matrix"][-1] for c in commands] == [1.0, 2.0, 3.0]


def test_control_panel_can_be_hidden():
    assert ".dg.main { display: none; }" in html_document([], controls=False)
    assert ".dg.main { display: none; }" not in html_document([])
