"""The dVRK tool files as a test reference, independent of psm_model (like dh_reference.py).

``../shared/reference/dvrk_instruments.json`` holds sawIntuitiveResearchKit's
``share/tool/*.json`` as numbers; :func:`tool_files` skips the calling test with the reason when
it is absent. :func:`reference_frames` builds the modified-DH chain of an instrument on an arm
from those numbers:

- Craig's modified DH, ``Rx(alpha) Tx(a) Rz(theta) Tz(d)``;
- the arm's rows (yaw, pitch, insertion with d offset -0.4318 m for the Classic, -0.4826 m
  for the Si; facts file: PSM.json, PSM_Si.json);
- the tool file's rows, its 1.5708 / 0.7071 read as pi/2 / sqrt(1/2) (snake wrists:
  wrist_yaw2 = wrist_yaw, wrist_pitch2 = wrist_pitch, saw's q5 = q6 and q4 = q7);
- then ``tooltip_offset`` for ``tool_cp_link`` and 0.0102 m further along its z for
  ``tool_tip_link``.

This module uses nothing from psm_model.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

TOOL_FILES = Path(__file__).resolve().parents[1].parent / "shared" / "reference" / "dvrk_instruments.json"
SNAKE_PARTS = {"400117", "420117", "400143"}
#: The arms' rows before the instrument and their limits (facts file: PSM.json, PSM_Si.json).
ARMS = {
    "classic": {"insertion_offset": -0.4318, "lower": [-1.588, -0.925025, 0.0], "upper": [1.588, 0.925025, 0.240]},
    "si": {"insertion_offset": -0.4826, "lower": [-2.964, -1.265, 0.0], "upper": [2.964, 1.301, 0.29]},
}
#: File joint name -> the actuated joint whose value it takes (the snake wrists' constraints).
FOLLOWS = {"roll": "roll", "wrist_pitch": "wrist_pitch", "wrist_yaw": "wrist_yaw", "wrist_pitch1": "wrist_pitch",
           "wrist_yaw1": "wrist_yaw", "wrist_yaw2": "wrist_yaw", "wrist_pitch2": "wrist_pitch"}
#: URDF link of each file joint's frame.
LINK_OF = {"roll": "roll_link", "wrist_pitch": "wrist_pitch_link", "wrist_yaw": "wrist_yaw_link",
           "wrist_pitch1": "wrist_pitch_link", "wrist_yaw1": "wrist_yaw_link", "wrist_yaw2": "wrist_yaw2_link",
           "wrist_pitch2": "wrist_pitch2_link"}


def tool_files() -> list[dict]:
    """The tool files as numbers (skips the test without the reference folder)."""
    if not TOOL_FILES.is_file():
        pytest.skip(f"reference not available: {TOOL_FILES} (needs ../shared/reference beside the repo)")
    return json.loads(TOOL_FILES.read_text())["instruments"]


def catalogue_key(entry: dict) -> str:
    """The catalogue's key of a tool file: its part, with "-geared" for a (Geared) file."""
    return entry["part"] + ("-geared" if entry["file"].endswith("_GEARED.json") else "")


def tool_file(part: str) -> dict:
    """The tool file of catalogue key ``part``."""
    for entry in tool_files():
        if catalogue_key(entry) == part:
            return entry
    raise AssertionError(f"{part} is not a tool file")


def exact(value: float) -> float:
    """The tool files' 1.5708 and 0.7071 as pi/2 and sqrt(1/2); other numbers unchanged."""
    if abs(abs(value) - 1.5708) < 1e-12:
        return math.copysign(math.pi / 2, value)
    if abs(abs(value) - 0.7071) < 1e-12:
        return math.copysign(math.sqrt(0.5), value)
    return value


def modified_dh(alpha, a, theta, d):
    """``Rx(alpha) Tx(a) Rz(theta) Tz(d)`` (4 x 4)."""
    ca, sa, ct, st = math.cos(alpha), math.sin(alpha), math.cos(theta), math.sin(theta)
    return np.array([[ct, -st, 0.0, a], [st * ca, ct * ca, -sa, -sa * d], [st * sa, ct * sa, ca, ca * d],
                     [0.0, 0.0, 0.0, 1.0]])


def reference_frames(entry: dict, arm: str, q) -> dict[str, np.ndarray]:
    """Poses in rcm_link of the DH frames, the jaw, tool_cp_link and tool_tip_link for q (>= 6,)
    (yaw, pitch, insertion, roll, wrist_pitch, wrist_yaw[, jaw]) [rad, m]."""
    half = math.pi / 2
    arm_rows = ((half, 0.0, 0.0, half, "yaw_link"), (-half, 0.0, 0.0, -half, None),
                (half, 0.0, ARMS[arm]["insertion_offset"], 0.0, "insertion_link"))
    values = dict(zip(("yaw", "pitch", "insertion", "roll", "wrist_pitch", "wrist_yaw"), q[:6]))
    pose = np.eye(4)
    frames = {}
    for (alpha, a, d, offset, link), joint in zip(arm_rows, ("yaw", "pitch", "insertion")):
        if joint == "insertion":
            pose = pose @ modified_dh(alpha, a, offset, d + values[joint])
        else:
            pose = pose @ modified_dh(alpha, a, values[joint] + offset, d)
        if link:
            frames[link] = pose
    for row in entry["dh_rows_after_insertion"]:
        pose = pose @ modified_dh(exact(row["alpha"]), row["a"], values[FOLLOWS[row["joint"]]]
                                  + exact(row["theta_offset"]), row["d"])
        frames[LINK_OF[row["joint"]]] = pose
    if len(q) > 6:
        frames["jaw_link"] = pose @ modified_dh(0.0, 0.0, q[6], 0.0)
    cp = pose @ np.array([[exact(v) for v in r] for r in entry["tooltip_offset"]])
    frames["tool_cp_link"] = cp
    frames["tool_tip_link"] = cp @ modified_dh(0.0, 0.0, 0.0, 0.0102)
    return frames


def file_limits(entry: dict, arm: str):
    """(lower, upper) of the seven actuated joints: the arm's, the tool file's, its jaw's."""
    rows = [r for r in entry["dh_rows_after_insertion"] if r["joint"] in ("roll", "wrist_pitch", "wrist_yaw",
                                                                              "wrist_pitch1", "wrist_yaw1")]
    lower = ARMS[arm]["lower"] + [r["limits"][0] for r in rows] + [entry["jaw_limits"][0]]
    upper = ARMS[arm]["upper"] + [r["limits"][1] for r in rows] + [entry["jaw_limits"][1]]
    return np.array(lower), np.array(upper)
