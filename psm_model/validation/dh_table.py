"""An independent reference: the dVRK modified-DH table of the Classic PSM, typed in again.

Source of the figures: ``../shared/reference/dvrk_psm_facts.md`` (sawIntuitiveResearchKit
``share/kinematic/PSM.json`` and the Large Needle Driver tool files). Craig's modified DH: the
transform from frame i-1 to frame i is ``Rx(alpha) Tx(a) Rz(theta) Tz(d)``, with
``theta = q + offset`` for a revolute joint and ``d = q + d_offset`` for the prismatic one. The
last row is the fixed tool-tip frame. Frame 0 is rcm_link.

This module is an independent reference for the cross-checks of :mod:`psm_model.validation`
and the tests: it imports nothing from psm_model (numpy only), so a mistake in the URDF, the
xacro or a backend cannot reach it. Poses are 4 x 4 homogeneous matrices ``transform_frame_to_rcm``
in metres.
"""

from __future__ import annotations

import numpy as np


HALF_PI = np.pi / 2

#: Roll-to-wrist length d of the roll row, per instrument [m].
TOOL_SHAFT = {"400006": 0.4162, "420006": 0.4670}

#: (alpha [rad], a [m], d [m], theta offset [rad], type) per row; d of the roll row per tool.
DH_ROWS = (
    (+HALF_PI, 0.0, 0.0, +HALF_PI, "revolute"),    # yaw
    (-HALF_PI, 0.0, 0.0, -HALF_PI, "revolute"),    # pitch
    (+HALF_PI, 0.0, -0.4318, 0.0, "prismatic"),    # insertion
    (0.0, 0.0, None, 0.0, "revolute"),             # roll (d = tool shaft)
    (-HALF_PI, 0.0, 0.0, -HALF_PI, "revolute"),    # wrist_pitch
    (-HALF_PI, 0.0091, 0.0, -HALF_PI, "revolute"), # wrist_yaw
)
TIP_ROW = (-HALF_PI, 0.0, 0.0102, +HALF_PI)

#: The links whose frames are the DH frames 1..6 and the tip frame 7.
DH_LINKS = ("yaw_link", "pitch_link", "insertion_link", "roll_link", "wrist_pitch_link",
            "wrist_yaw_link", "tool_tip_link")

#: Home pose of the tip at zero joints (facts file), rotation and position in rcm_link.
TIP_HOME_ROTATION = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
TIP_HOME_POSITION = np.array([0.0, 0.0, -0.0037])


def _rot_x(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def _rot_z(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def _trans(x: float = 0.0, z: float = 0.0) -> np.ndarray:
    out = np.eye(4)
    out[0, 3] = x
    out[2, 3] = z
    return out


def modified_dh(alpha: float, a: float, theta: float, d: float) -> np.ndarray:
    """Craig's modified-DH link transform ``Rx(alpha) Tx(a) Rz(theta) Tz(d)`` (4 x 4)."""
    return _rot_x(alpha) @ _trans(x=a) @ _rot_z(theta) @ _trans(z=d)


def dh_frames(q, tool: str = "400006") -> list[np.ndarray]:
    """Poses in rcm_link of the DH frames 1..6 and the tip frame, for joints q (>= 6 entries).

    Args:
        q: yaw, pitch [rad], insertion [m], roll, wrist_pitch, wrist_yaw [rad] (jaw ignored).
        tool: "400006" or "420006".
    Returns:
        Seven 4 x 4 matrices (frames of DH_LINKS).
    """
    pose = np.eye(4)
    frames = []
    for (alpha, a, d, offset, kind), value in zip(DH_ROWS, q[:6]):
        if d is None:
            d = TOOL_SHAFT[str(tool)]
        if kind == "revolute":
            pose = pose @ modified_dh(alpha, a, value + offset, d)
        else:
            pose = pose @ modified_dh(alpha, a, offset, d + value)
        frames.append(pose)
    alpha, a, d, offset = TIP_ROW
    frames.append(pose @ modified_dh(alpha, a, offset, d))
    return frames


def dh_tip(q, tool: str = "400006") -> np.ndarray:
    """Pose of the tool tip in rcm_link (4 x 4, metres), for joints q as in :func:`dh_frames`."""
    return dh_frames(q, tool)[-1]
