"""The one home of psm-model's named constants (joint names, frames, gravity).

Generic layers (inverse dynamics, simulation, IK over any model) use ``model.joint_names`` and
``model.nq``; these constants name the packaged PSM's joints and frames and the defaults.
"""

from __future__ import annotations

#: The PSM's actuated joints in configuration order: yaw, pitch [rad], insertion [m], then the
#: instrument's roll, wrist pitch, wrist yaw and jaw [rad] (the dVRK's order).
PSM_JOINTS: tuple[str, ...] = ("yaw", "pitch", "insertion", "roll", "wrist_pitch", "wrist_yaw", "jaw")

#: The arm and wrist joints that place the tool tip (every joint but the jaw).
ARM_JOINTS: tuple[str, ...] = PSM_JOINTS[:6]

#: The root frame: the dVRK base frame at the remote centre of motion.
ROOT_FRAME = "rcm_link"

#: The tool-tip frame of the report and of dvrk_model (0.0102 m beyond the wrist-yaw axis).
TIP_FRAME = "tool_tip_link"

#: The dVRK controller's control point (``measured_cp``): the instrument's DH rows followed by
#: its tool file's ``tooltip_offset`` (no 0.0102 m translation); TIP_FRAME is this frame moved
#: 0.0102 m along its z.
CP_FRAME = "tool_cp_link"

#: Default gravity in the root (rcm_link) frame, [m/s^2].
DEFAULT_GRAVITY: tuple[float, float, float] = (0.0, 0.0, -9.81)

#: The default model variant: the parallelogram as mimic joints (``"simplified"``: a serial chain).
DEFAULT_MODEL = "full"

#: The default instrument: the Large Needle Driver (part 400006).
DEFAULT_TOOL = "400006"

#: The default arm: the Classic PSM (``"si"``: the PSM Si).
DEFAULT_ARM = "classic"

#: The largest gravity magnitude a model accepts, [m/s^2] (100 g: anything larger is a typo).
MAX_GRAVITY = 981.0

#: The heaviest link (or controller row) a parameter file may give [kg]: the whole arm is ~15 kg.
MAX_LINK_MASS = 100.0
#: The largest centre-of-mass coordinate (or DH length) a parameter file may give [m]: the arm is
#: under 1 m, so more is a file in millimetres.
MAX_LINK_LENGTH = 2.0

#: The parameter set every command and :func:`psm_model.load_model` use when none is named:
#: the identified real arm (``urdf/params/wpi2018.yaml``, docs/identification.md). The
#: report's guesses stay available by name, ``"rbe501"``.
DEFAULT_PARAMETER_SET = "wpi2018"
