"""The meshcat viewer: the PSM replaying a joint trajectory, live or as one HTML file.

Quick use::

    import psm_model
    from psm_model.io import read_joint_trajectory
    from psm_model import viewer

    trajectory = read_joint_trajectory("joints.csv")
    replay = viewer.prepare_replay(viewer.ArmGeometry(psm_model.load_model()), trajectory)
    viewer.write_replay_html("arm.html", replay)          # open arm.html, or arm.html#t=2.5

    with viewer.MeshcatServer() as server:                 # live, on 127.0.0.1
        url = server.web_url                               # open it in a browser
        viewer.build_scene(server.visualizer, replay, animate=False)
        server.window.wait_for_browser()
        viewer.play(server.visualizer, replay, trajectory.t, trajectory.q)

See docs/viewer.md.
"""

import warnings

with warnings.catch_warnings():
    # meshcat 0.3.2 imports pyzmq's deprecated zmq.eventloop.ioloop; nothing here uses it
    warnings.filterwarnings("ignore", message="zmq.eventloop.ioloop is deprecated", category=DeprecationWarning)
    import meshcat  # noqa: F401

from psm_model.viewer.camera import CameraView, frame_box, frame_points
from psm_model.viewer.export import RecordingWindow, html_document, write_html, write_replay_html
from psm_model.viewer.geometry import ArmGeometry, Shape
from psm_model.viewer.live import play
from psm_model.viewer.scene import (
    ARM_PATH,
    FRAMES_PATH,
    TARGET_PATH,
    TIP_PATH,
    Replay,
    add_arm,
    add_path,
    arm_animation,
    build_scene,
    prepare_replay,
    set_arm_pose,
    set_stage,
)
from psm_model.viewer.server import MeshcatServer, ServerWindow, ViewerServerError
from psm_model.viewer.timeline import animation_times, interpolate_joints, trajectory_time_at

__all__ = [
    "ARM_PATH",
    "FRAMES_PATH",
    "TARGET_PATH",
    "TIP_PATH",
    "ArmGeometry",
    "CameraView",
    "MeshcatServer",
    "RecordingWindow",
    "Replay",
    "ServerWindow",
    "Shape",
    "ViewerServerError",
    "add_arm",
    "add_path",
    "animation_times",
    "arm_animation",
    "build_scene",
    "frame_box",
    "frame_points",
    "html_document",
    "interpolate_joints",
    "play",
    "prepare_replay",
    "set_arm_pose",
    "set_stage",
    "trajectory_time_at",
    "write_html",
    "write_replay_html",
]
