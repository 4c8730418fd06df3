"""The meshcat scene of a PSM replay: stage, arm, paths and the animation.

Everything here talks to a ``meshcat.Visualizer``; whether its commands go to a live server
(:mod:`psm_model.viewer.server`) or into a self-contained HTML file
(:mod:`psm_model.viewer.export`) is the visualizer's window's business. The meshcat world frame
is the model's world frame, rcm_link for the PSM (z along the instrument shaft at zero joints,
pointing away from the patient), shifted so that the camera's target is the origin: the
``/meshcat`` node is translated by ``-target`` (see :mod:`psm_model.viewer.camera`), and every
pose below is relative to that node, i.e. in rcm_link.

Scene paths:

- ``/meshcat/psm/<shape>``: the arm's visual primitives (names ``<link>_<k>``);
- ``/meshcat/frames/<frame>``: the tip frames ``tool_tip_link`` and ``tool_cp_link`` as RGB
  triads (x red, y green, z blue), moving with the arm;
- ``/meshcat/paths/tool_tip``: the line the tool tip traces over the trajectory;
- ``/meshcat/paths/targets``: the target path of a ``psm-ik`` input, if given.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import meshcat
import meshcat.animation
import meshcat.geometry as mg
import meshcat.path
import numpy as np

from psm_model.io import JointTrajectory
from psm_model.viewer.camera import CameraView, frame_points
from psm_model.viewer.geometry import MARKED_FRAMES, ArmGeometry
from psm_model.viewer.timeline import animation_times, interpolate_joints

logger = logging.getLogger(__name__)

ARM_PATH = "/meshcat/psm"
FRAMES_PATH = "/meshcat/frames"
TIP_PATH = "/meshcat/paths/tool_tip"
TARGET_PATH = "/meshcat/paths/targets"

#: Background gradient, top and bottom, RGB in [0, 1].
BACKGROUND_TOP = (0.97, 0.97, 0.98)
BACKGROUND_BOTTOM = (0.72, 0.76, 0.82)
TIP_PATH_COLOUR = 0xD62728
TARGET_PATH_COLOUR = 0x1F77B4

#: At most this many configurations are used to size the camera's bounding box.
_BOX_SAMPLES = 200
#: More animation frames than this draw a warning about the HTML's size.
_MANY_FRAMES = 20000


@dataclass
class Replay:
    """A joint trajectory prepared for showing: frames, poses and paths.

    Attributes:
        geometry: the arm's shapes.
        trajectory_times: trajectory time of each animation frame [s], (F,).
        playback_times: playback time of each frame [s], (F,), ``k / fps`` (the last may be
            shorter after the one before).
        q: joint positions at each frame, (F, nq).
        fps: frames per second of playback.
        speed: playback speed relative to real time.
        tip_path: tool-tip positions at every trajectory sample, in rcm_link [m], (N, 3).
        target_path: target positions in rcm_link [m], (M, 3), or None.
        view: the camera framing the arm over the whole trajectory (its shapes' corners at up
            to 200 frames, and the targets).
        box: ``(lower, upper)`` corners [m] of the world box holding the arm over the
            trajectory (and the targets).
    """

    geometry: ArmGeometry
    trajectory_times: np.ndarray
    playback_times: np.ndarray
    q: np.ndarray
    fps: float
    speed: float
    tip_path: np.ndarray
    target_path: np.ndarray | None
    view: CameraView
    box: tuple[np.ndarray, np.ndarray]

    @property
    def duration(self) -> float:
        """Playback duration [s]."""
        return float(self.playback_times[-1])


def prepare_replay(geometry: ArmGeometry, trajectory: JointTrajectory, target_positions=None, *,
                   fps: float = 30.0, speed: float = 1.0, aspect: float = 4.0 / 3.0) -> Replay:
    """Sample a joint trajectory on a uniform frame grid and frame the camera on it.

    Args:
        geometry: the arm's shapes (its model gives the FK).
        trajectory: the joints, in :data:`psm_model.constants.PSM_JOINTS` order.
        target_positions: optional target path, (M, 3) in rcm_link [m].
        fps: animation frames per second of playback [1/s].
        speed: playback speed (2 plays twice as fast as real time).
        aspect: expected width / height of the view, for the camera framing.

    Returns:
        The replay.
    """
    psm = geometry.psm
    playback, times = animation_times(trajectory.t, fps, speed)
    q = interpolate_joints(trajectory.t, trajectory.q, times)
    if len(q) > _MANY_FRAMES:
        logger.warning("%d animation frames (%.0f s at %g fps): an HTML export will be large (about %.0f MB); "
                       "a lower fps makes it smaller", len(q), playback[-1], fps, len(q) * 5e-3)
    tip_path = psm.forward_kinematics(trajectory.q, "tool_tip_link")[:, :3, 3]
    step = max(1, int(np.ceil(len(q) / _BOX_SAMPLES)))
    box_q = np.vstack([q[::step], q[-1:]])
    points = geometry.corner_points(box_q)
    targets = None
    if target_positions is not None:
        targets = np.asarray(target_positions, dtype=float).reshape(-1, 3)
        points = np.vstack([points, targets])
    lower, upper = points.min(axis=0), points.max(axis=0)
    view = frame_points(points, aspect=aspect)
    logger.info("replay: %d samples over %.3f s shown as %d frames at %g fps, speed %g; arm box %s .. %s m",
                len(trajectory.t), trajectory.t[-1] - trajectory.t[0], len(q), fps, speed,
                np.round(lower, 3).tolist(), np.round(upper, 3).tolist())
    return Replay(geometry=geometry, trajectory_times=times, playback_times=playback, q=q, fps=fps,
                  speed=speed, tip_path=tip_path, target_path=targets, view=view,
                  box=(lower, upper))


def set_stage(vis: meshcat.Visualizer, view: CameraView, floor=None) -> None:
    """Background, floor grid, no world axes, and the camera.

    Args:
        vis: the visualizer.
        view: where the camera looks from.
        floor: ``(lower, upper)`` corners of a box [m] to put a floor grid under (40 x 40 cells
            covering the box's footprint with a 10 % margin, just below it), or None to hide the
            grid.
    """
    vis["/Background"].set_property("top_color", list(BACKGROUND_TOP))
    vis["/Background"].set_property("bottom_color", list(BACKGROUND_BOTTOM))
    vis["/Axes"].set_property("visible", False)
    if floor is None:
        vis["/Grid"].set_property("visible", False)
    else:
        lower, upper = (np.asarray(c, dtype=float) for c in floor)
        margin = 0.1 * max(upper[0] - lower[0], upper[1] - lower[1], 0.1)
        grid = np.diag([(upper[0] - lower[0] + 2 * margin) / 20.0,  # meshcat's grid: 20 m, 40 cells
                        (upper[1] - lower[1] + 2 * margin) / 20.0, 1.0, 1.0])
        grid[:3, 3] = np.array([(lower[0] + upper[0]) / 2, (lower[1] + upper[1]) / 2, lower[2] - 0.005]) - view.target
        vis["/Grid"].set_transform(grid)
    vis["/meshcat"].set_transform(view.scene_transform)
    vis["/Cameras/default"].set_transform(np.eye(4))
    vis["/Cameras/default/rotated/<object>"].set_property("position", view.position_in_rotated_frame)


def add_arm(vis: meshcat.Visualizer, geometry: ArmGeometry, q) -> None:
    """Create the arm's shapes and its marked frames' triads and place them at configuration
    ``q`` (nq,)."""
    poses = geometry.meshcat_transforms(q)
    for shape, pose in zip(geometry.shapes, poses):
        node = vis[f"{ARM_PATH}/{shape.name}"]
        node.set_object(shape.meshcat_object())
        node.set_transform(pose)
    for frame, pose in zip(geometry.frames, geometry.frame_poses(q)):
        node = vis[f"{FRAMES_PATH}/{frame}"]
        node.set_object(mg.triad(MARKED_FRAMES[frame]))
        node.set_transform(pose)


def set_arm_pose(vis: meshcat.Visualizer, geometry: ArmGeometry, q) -> None:
    """Move the arm's shapes and marked frames to configuration ``q`` (nq,)."""
    for shape, pose in zip(geometry.shapes, geometry.meshcat_transforms(q)):
        vis[f"{ARM_PATH}/{shape.name}"].set_transform(pose)
    for frame, pose in zip(geometry.frames, geometry.frame_poses(q)):
        vis[f"{FRAMES_PATH}/{frame}"].set_transform(pose)


def add_path(vis: meshcat.Visualizer, path: str, points, colour: int) -> None:
    """A polyline through ``points`` (N, 3) [m] in the world frame."""
    points = np.asarray(points, dtype=np.float32).reshape(-1, 3)
    if len(points) == 1:
        points = np.vstack([points, points])
    vis[path].set_object(mg.Line(mg.PointsGeometry(np.ascontiguousarray(points.T)),
                                 mg.LineBasicMaterial(color=colour, linewidth=2)))


def arm_animation(replay: Replay) -> meshcat.animation.Animation:
    """The meshcat animation of the arm's shapes and marked frames over the replay's frames.

    Keyframe k sits at frame k of a clip at ``replay.fps`` (playback time ``k / fps``); the last
    keyframe sits at the replay's duration times fps (it may be fractional).
    """
    animation = meshcat.animation.Animation(default_framerate=replay.fps)
    geometry = replay.geometry
    poses = geometry.meshcat_transforms(replay.q)
    marked = geometry.frame_poses(replay.q)
    for playback_time, frame_poses, marked_poses in zip(replay.playback_times, poses, marked):
        frame = float(playback_time * replay.fps)
        frame = round(frame) if abs(frame - round(frame)) < 1e-9 else frame
        at = meshcat.animation.AnimationFrameVisualizer(animation, meshcat.path.Path(), frame)
        for shape, pose in zip(geometry.shapes, frame_poses):
            at[f"{ARM_PATH}/{shape.name}"].set_transform(pose)
        for name, pose in zip(geometry.frames, marked_poses):
            at[f"{FRAMES_PATH}/{name}"].set_transform(pose)
    return animation


def build_scene(vis: meshcat.Visualizer, replay: Replay, *, animate: bool, loop: bool = False,
                floor: bool = True) -> None:
    """Put a replay on a visualizer: stage, arm at the first frame, paths, and (optionally)
    the arm's animation.

    Args:
        vis: the visualizer.
        replay: the prepared replay.
        animate: send the meshcat animation (for an HTML export); a live player moves the arm
            itself instead.
        loop: repeat the animation forever (else play it once).
        floor: show a floor grid just under the arm.
    """
    set_stage(vis, replay.view, replay.box if floor else None)
    add_arm(vis, replay.geometry, replay.q[0])
    add_path(vis, TIP_PATH, replay.tip_path, TIP_PATH_COLOUR)
    if replay.target_path is not None:
        add_path(vis, TARGET_PATH, replay.target_path, TARGET_PATH_COLOUR)
    if animate and len(replay.q) > 1:
        vis.set_animation(arm_animation(replay), play=True, repetitions=float("inf") if loop else 1)

