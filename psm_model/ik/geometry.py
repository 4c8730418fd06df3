"""The PSM geometry the inverse kinematics works with, measured from a loaded model.

The closed form and the fast numpy forward kinematics need three lengths and the joint
limits. They are not typed in here: :meth:`PsmGeometry.from_model` measures them from the
model's own forward kinematics at the zero configuration (so the URDF's single source of
dimensions, ``urdf/psm_dimensions.xacro``, stays the only one), then checks that the chain
built from them reproduces the model's tool-tip pose at a set of fixed configurations.

The chain (frames as in the dVRK modified-DH table, all in ``rcm_link``; axes written
``x3`` for the x axis of DH frame 3 = ``insertion_link``, and so on):

- the shaft axis ``z3 = z4 = (sin q1 cos q2, -sin q2, -cos q1 cos q2)`` passes through the
  RCM (the origin); yaw ``q1`` and pitch ``q2`` point it;
- the wrist-pitch point is ``P5 = (q3 + shaft_offset) z4``, where
  ``shaft_offset = L_tool - L_rcc`` (-0.0156 m for the 400006 tool, +0.0508 m for 420006);
- the wrist-yaw point is ``P6 = P5 + pitch_to_yaw x5`` (``L_pitch2yaw`` = 0.0091 m for the
  400006 tool; 0.0091 .. 0.0112 m over the catalogue, 0 for the stapler 410298);
- the target frame's axes are those of the dVRK tip row, ``(x, y, z)_std = (-z6, -x6, y6)``,
  turned by the instrument's constant ``tip_rotation`` E (``R_target = R_std E``; E = I for
  every instrument but the stapler, whose tooltip_offset differs), and its origin is
  ``p = P6 + yaw_to_tip y6``: 0.0102 m (``L_yaw2CtrlPnt``) for ``tool_tip_link``, 0 for the
  controller's ``tool_cp_link``.

The lengths, E and the limits are measured from the model for the chosen target frame, so the
closed form follows each instrument's DH rows and tooltip offset. The snake-like 5 mm wrists
(two extra mimic rows) are not this chain: :meth:`PsmGeometry.from_model` refuses them and
the iterative method solves them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from psm_model.errors import DescriptionError


#: Fixed configurations (yaw, pitch, insertion, roll, wrist_pitch, wrist_yaw, jaw) at which
#: :meth:`PsmGeometry.from_model` checks the measured chain against the model.
_CHECK_CONFIGURATIONS = np.array([
    [0.3, -0.2, 0.10, 0.7, 0.4, -0.5, 0.0],
    [-1.1, 0.6, 0.21, -2.9, -1.2, 1.0, 0.3],
    [0.05, 0.9, 0.004, 4.0, 0.9, 1.3, 0.0],
    [1.5, -0.8, 0.17, -4.4, -0.2, -1.35, 1.0],
])


@dataclass(frozen=True)
class PsmGeometry:
    """Lengths and limits of the PSM's arm chain (yaw .. wrist_yaw).

    Attributes:
        shaft_offset: ``L_tool - L_rcc``, the wrist-pitch point's position along the shaft
            axis at zero insertion, measured from the RCM [m].
        pitch_to_yaw: wrist-pitch axis to wrist-yaw axis, ``L_pitch2yaw`` [m].
        yaw_to_tip: wrist-yaw axis to the target frame's origin along the wrist-yaw frame's y
            (``L_yaw2CtrlPnt`` = 0.0102 m for tool_tip_link, 0 for tool_cp_link) [m].
        lower: lower limits of the six arm joints [rad, m for insertion], shape (6,).
        upper: upper limits, shape (6,).
        rcm_distance_min: targets closer than this to the RCM are refused [m] (the dVRK
            controller's 1 mm).
        source: where the numbers came from (the URDF path), for messages.
        tip_rotation: E, the target frame's rotation relative to the dVRK tip row's
            orientation (3 x 3, nested tuples; None = identity): ``R_target = R_std E``.
        frame: the target frame's name (for messages).
    """

    shaft_offset: float
    pitch_to_yaw: float
    yaw_to_tip: float
    lower: tuple
    upper: tuple
    rcm_distance_min: float = 1e-3
    source: str = ""
    tip_rotation: tuple | None = None
    frame: str = "tool_tip_link"

    @cached_property
    def tip_rotation_matrix(self) -> np.ndarray | None:
        """E as a read-only (3, 3) array, or None when it is the identity."""
        if self.tip_rotation is None:
            return None
        matrix = _read_only(self.tip_rotation)
        return None if np.array_equal(matrix, np.eye(3)) else matrix

    @cached_property
    def lower_limits(self) -> np.ndarray:
        """Lower limits of the six arm joints, shape (6,) (read-only)."""
        return _read_only(self.lower)

    @cached_property
    def upper_limits(self) -> np.ndarray:
        """Upper limits of the six arm joints, shape (6,) (read-only)."""
        return _read_only(self.upper)

    @classmethod
    def from_model(cls, psm, tolerance: float = 1e-9, frame: str = "tool_tip_link") -> "PsmGeometry":
        """Measure the geometry from a :class:`~psm_model.backends.pinocchio.PsmModel` (or any RobotModel).

        Args:
            psm: the loaded model (``full`` or ``simplified``, any standard-wrist tool, either
                arm, any prefix).
            tolerance: largest accepted difference between the measured chain and the
                model's pose of ``frame`` at the check configurations [m, and rotation-matrix
                entries].
            frame: the target frame, ``tool_tip_link`` or ``tool_cp_link`` (without prefix;
                any link fixed to the wrist-yaw link works).

        Raises:
            DescriptionError: the model is not a PSM of the expected structure (its pose of
                ``frame`` differs from the measured chain by more than ``tolerance``, e.g. a
                snake-like wrist: use the iterative method).
        """
        prefix = getattr(psm, "prefix", "") or ""
        q0 = np.zeros(psm.nq)
        wrist_pitch = psm.forward_kinematics(q0, prefix + "wrist_pitch_link")
        wrist_yaw = psm.forward_kinematics(q0, prefix + "wrist_yaw_link")
        roll = psm.forward_kinematics(q0, prefix + "roll_link")
        target = psm.forward_kinematics(q0, prefix + frame)
        shaft_offset = float(wrist_pitch[:3, 3] @ roll[:3, 2])
        pitch_to_yaw = float((wrist_yaw[:3, 3] - wrist_pitch[:3, 3]) @ wrist_pitch[:3, 0])
        offset = np.linalg.solve(wrist_yaw, target)  # the target frame in the wrist-yaw frame
        yaw_to_tip = float(offset[1, 3])
        # E = S^T R_offset, S the tip row's rotation (x, y, z)_std = (-z6, -x6, y6) in frame 6
        standard = np.array([[0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [-1.0, 0.0, 0.0]])
        rotation = standard.T @ offset[:3, :3]
        # entries within round-off of 0 or +-1 made exact (E = I is then recognised exactly)
        rotation = np.where(np.abs(rotation) < 1e-14, 0.0, rotation)
        rotation = np.where(np.abs(np.abs(rotation) - 1.0) < 1e-14, np.sign(rotation), rotation)
        lower = psm.lower_limits[:6]
        upper = psm.upper_limits[:6]
        geometry = cls(shaft_offset, pitch_to_yaw, yaw_to_tip, tuple(float(v) for v in lower),
                       tuple(float(v) for v in upper), source=str(psm.source),
                       tip_rotation=tuple(tuple(float(v) for v in row) for row in rotation), frame=frame)
        checks = _CHECK_CONFIGURATIONS[:, : psm.nq]
        expected = psm.forward_kinematics(checks, prefix + frame)
        measured = geometry.forward_kinematics(checks[:, :6])
        worst = float(np.max(np.abs(expected - measured)))
        if not worst <= tolerance:
            raise DescriptionError(
                f"{psm.source}: the {frame} kinematics differ from the PSM chain the closed-form IK assumes "
                f"by {worst:.3g} (tolerance {tolerance:g}); use the iterative method (e.g. for a snake-like wrist)")
        return geometry

    def forward_kinematics(self, q) -> np.ndarray:
        """Pose of the target frame (:attr:`frame`) in rcm_link, vectorised over a batch.

        Args:
            q: arm joints (6,) or (N, 6) [rad, m]; a 7th (jaw) column is ignored.
        Returns:
            ``transform_tip_to_rcm``, (4, 4) or (N, 4, 4).
        """
        q = np.asarray(q, dtype=float)
        single = q.ndim == 1
        q = np.atleast_2d(q)
        frames = chain(NumpyOps, self, *(q[:, j] for j in range(6)))
        out = np.zeros((len(q), 4, 4))
        for column, name in enumerate(("x_tip", "y_tip", "z_tip", "p_tip")):
            for row in range(3):
                out[:, row, column] = frames[name][row]
        out[:, 3, 3] = 1.0
        if self.tip_rotation_matrix is not None:
            out[:, :3, :3] = out[:, :3, :3] @ self.tip_rotation_matrix
        return out[0] if single else out


class NumpyOps:
    """The functions :func:`chain` needs, on arrays (the batch path)."""

    sin = staticmethod(np.sin)
    cos = staticmethod(np.cos)

    @staticmethod
    def zeros_like(value):
        return np.zeros_like(value)


class MathOps:
    """The same functions on Python floats (one configuration, no numpy overhead)."""

    sin = staticmethod(math.sin)
    cos = staticmethod(math.cos)

    @staticmethod
    def zeros_like(value):
        return 0.0


# 3-vectors below are tuples of three components (floats or equal-length arrays).
def cross3(a, b):
    """a x b"""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _read_only(values) -> np.ndarray:
    array = np.array(values, dtype=float)
    array.setflags(write=False)
    return array


def shaft_axes(ops, yaw, pitch):
    """Axes x3, y3, z3 of DH frame 3 (``insertion_link``) in rcm_link, as component tuples.

    ``R3 = Ry(-yaw) Rx(-pitch) R3(0)`` with ``R3(0)`` having columns (0,-1,0), (-1,0,0),
    (0,0,-1): yaw turns about -y and pitch about -x of rcm_link (the space screw axes).
    """
    c1, s1 = ops.cos(yaw), ops.sin(yaw)
    c2, s2 = ops.cos(pitch), ops.sin(pitch)
    x3 = (-s1 * s2, -c2, c1 * s2)
    y3 = (-c1, ops.zeros_like(c1), -s1)
    z3 = (s1 * c2, -s2, -c1 * c2)
    return x3, y3, z3


def chain(ops, geometry: PsmGeometry, q1, q2, q3, q4, q5, q6) -> dict:
    """Frame axes and points of the arm chain (component tuples; floats or arrays)."""
    x3, y3, z3 = shaft_axes(ops, q1, q2)
    c4, s4 = ops.cos(q4), ops.sin(q4)
    c5, s5 = ops.cos(q5), ops.sin(q5)
    c6, s6 = ops.cos(q6), ops.sin(q6)
    x4 = tuple(c4 * a + s4 * b for a, b in zip(x3, y3))
    y4 = tuple(c4 * b - s4 * a for a, b in zip(x3, y3))
    z4 = z3
    x5 = tuple(s5 * a + c5 * b for a, b in zip(x4, z4))
    y5 = tuple(c5 * a - s5 * b for a, b in zip(x4, z4))
    z5 = y4
    z6 = y5
    x6 = tuple(s6 * a + c6 * b for a, b in zip(x5, z5))
    y6 = cross3(z6, x6)
    d = q3 + geometry.shaft_offset
    p5 = tuple(d * a for a in z4)
    p6 = tuple(a + geometry.pitch_to_yaw * b for a, b in zip(p5, x5))
    p_tip = tuple(a + geometry.yaw_to_tip * b for a, b in zip(p6, y6))
    return {"x3": x3, "y3": y3, "z4": z4, "x4": x4, "x5": x5, "z5": z5, "x6": x6, "z6": z6,
            "p5": p5, "p6": p6, "x_tip": tuple(-a for a in z6), "y_tip": tuple(-a for a in x6),
            "z_tip": y6, "p_tip": p_tip}


#: A configuration in the middle of the workspace (shaft along -z, 12 cm inserted): the
#: iterative method's default first seed [rad, m].
HOME_CONFIGURATION = (0.0, 0.0, 0.12, 0.0, 0.0, 0.0)
