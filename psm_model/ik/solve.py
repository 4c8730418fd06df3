"""Solving a batch of tool-tip targets: reading the targets, choosing the method and mode.

:func:`solve_path` is the entry point of :mod:`psm_model.ik`: it takes targets in any of the
package's forms (:func:`targets_of`), picks the closed form (:mod:`psm_model.ik.closed_form`)
or the iterative method (:mod:`psm_model.ik.iterative`) and keeps the answer continuous
along the path. :func:`geometry_of` caches the closed form's :class:`PsmGeometry` per model.

Targets are poses or positions in ``rcm_link`` of the tool tip (``tool_tip_link``, default) or
of the controller's control point (``tool_cp_link``): positions [m], rotations 3 x 3.
"""

from __future__ import annotations

import logging
import weakref

import numpy as np

from psm_model.constants import TIP_FRAME
from psm_model.errors import DescriptionError, DimensionError, InvalidChoiceError, InvalidValueError
from psm_model.ik.closed_form import solve_pose, solve_position
from psm_model.ik.geometry import PsmGeometry
from psm_model.ik.iterative import IterativeOptions, solve_iterative
from psm_model.ik.result import IKResult
from psm_model.lie import make_transform

#: Method names.
METHODS = ("closed-form", "iterative")
#: Mode names.
MODES = ("pose", "position")

logger = logging.getLogger(__name__)

_GEOMETRIES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def geometry_of(psm_or_geometry, frame: str = TIP_FRAME) -> PsmGeometry:
    """The :class:`PsmGeometry` of a PsmModel for a target frame (``tool_tip_link`` or
    ``tool_cp_link``; measured once per model and frame, cached), or the geometry itself.

    Raises:
        DescriptionError: the model's chain is not the PSM's (see
            :meth:`PsmGeometry.from_model`; e.g. a snake-like wrist).
        InvalidChoiceError: a PsmGeometry measured for another frame.
    """
    if isinstance(psm_or_geometry, PsmGeometry):
        if psm_or_geometry.frame != frame:
            raise InvalidChoiceError(f"frame for a PsmGeometry measured for {psm_or_geometry.frame}", frame,
                                     [psm_or_geometry.frame])
        return psm_or_geometry
    cached = _GEOMETRIES.setdefault(psm_or_geometry, {})
    if frame not in cached:
        cached[frame] = PsmGeometry.from_model(psm_or_geometry, frame=frame)
    return cached[frame]


def _closed_form_fits(psm_or_geometry, frame: str) -> bool:
    """Whether the closed form applies (False for the snake-like wrists, which the default
    method then solves iteratively)."""
    try:
        geometry_of(psm_or_geometry, frame)
    except DescriptionError as exc:
        logger.info("closed form not applicable (%s); using the iterative method", exc)
        return False
    return True


def targets_of(targets) -> tuple[np.ndarray | None, np.ndarray, np.ndarray | None]:
    """Split targets into (t or None, positions (N, 3), rotations (N, 3, 3) or None).

    Accepted: a :class:`~psm_model.trajectory.CartesianPath`, a
    :class:`~psm_model.io.TargetPath` (quaternions, scalar last), an (N, 4, 4) / (4, 4) array
    of poses, or an (N, 3) / (3,) array of positions; in rcm_link [s, m].

    Raises:
        DimensionError: a shape that is none of these.
        InvalidValueError: a non-finite position or rotation entry (names the first sample).
    """
    from scipy.spatial.transform import Rotation

    t = getattr(targets, "t", None)
    if hasattr(targets, "position"):
        position = np.asarray(targets.position, dtype=float)
        rotation = getattr(targets, "rotation", None)
        if rotation is None:
            quaternion = getattr(targets, "quaternion", None)
            if quaternion is not None:
                rotation = Rotation.from_quat(np.asarray(quaternion, dtype=float)).as_matrix()
        if rotation is not None:
            rotation = np.asarray(rotation, dtype=float)
    else:
        array = np.asarray(targets, dtype=float)
        if array.shape[-2:] == (4, 4):
            array = array.reshape(-1, 4, 4)
            position, rotation = array[:, :3, 3], array[:, :3, :3]
        elif array.shape[-1:] == (3,) and array.ndim <= 2:
            position, rotation = array.reshape(-1, 3), None
        else:
            raise DimensionError(f"targets must be (N, 4, 4) poses or (N, 3) positions, got shape {array.shape}")
    if position.ndim != 2 or position.shape[1] != 3:
        raise DimensionError(f"target positions must have shape (N, 3), got {position.shape}")
    if rotation is not None and rotation.shape != (len(position), 3, 3):
        raise DimensionError(f"target rotations must have shape (N, 3, 3), got {rotation.shape}")
    finite = np.isfinite(position).all(axis=1)
    if rotation is not None:
        finite &= np.isfinite(rotation).all(axis=(1, 2))
    if not finite.all():
        raise InvalidValueError(f"targets: sample {int(np.flatnonzero(~finite)[0])} has a non-finite entry")
    return (None if t is None else np.asarray(t, dtype=float)), position, rotation


def solve_path(psm_or_geometry, targets, method: str | None = None, mode: str | None = None,
               q_previous=None, options: IterativeOptions | None = None, frame: str = TIP_FRAME) -> IKResult:
    """Solve IK for every target, keeping the solution continuous along the path.

    Args:
        psm_or_geometry: a :class:`~psm_model.backends.pinocchio.PsmModel` (both methods), another
            RobotModel of the PSM such as :class:`~psm_model.backends.poe.PoeModel` (iterative
            method), or a :class:`PsmGeometry` (closed form only).
        targets: a ``CartesianPath`` (from :mod:`psm_model.trajectory`), a ``TargetPath`` (from
            :func:`psm_model.io.read_targets`), (N, 4, 4) poses or (N, 3) positions of
            ``frame``, in rcm_link [m].
        method: ``"closed-form"`` or ``"iterative"``; default closed form for poses
            (iterative for the snake-like wrists, which the closed form does not cover),
            iterative for positions.
        mode: ``"pose"`` or ``"position"``; default pose when the targets have orientations.
            Position mode on pose targets ignores the orientations.
        q_previous: the arm joints (6,) before the first sample (roll branch and warm start);
            default: roll principal for the closed form,
            :data:`~psm_model.ik.geometry.HOME_CONFIGURATION` as the iterative method's first
            seed.
        options: tolerances and caps of the iterative method.
        frame: the frame the targets are poses of: ``tool_tip_link`` (the report's and
            dvrk_model's tip) or ``tool_cp_link`` (the dVRK controller's ``measured_cp``),
            without the model's prefix.

    Returns:
        An :class:`IKResult` with ``t`` taken from the targets when they have times. Failed
        samples are flagged, not raised: call ``result.raise_for_status()``.

    Raises:
        InvalidChoiceError: unknown method or mode, or the iterative method without a model.
        DimensionError: malformed targets, or pose mode on targets without orientations.
        InvalidValueError: non-finite targets.
    """
    t, position, rotation = targets_of(targets)
    if mode is None:
        mode = "pose" if rotation is not None else "position"
    if mode not in MODES:
        raise InvalidChoiceError("mode", mode, MODES)
    if mode == "pose" and rotation is None:
        raise DimensionError("pose IK needs target orientations; these targets have positions only")
    if method is None:
        method = "closed-form" if mode == "pose" and _closed_form_fits(psm_or_geometry, frame) else "iterative"
    if method not in METHODS:
        raise InvalidChoiceError("method", method, METHODS)
    if method == "closed-form":
        geometry = geometry_of(psm_or_geometry, frame)
        if mode == "pose":
            result = solve_pose(geometry, make_transform(rotation, position), q_previous=q_previous, path=True)
        else:
            result = solve_position(geometry, position, q_previous=q_previous)
    else:
        if isinstance(psm_or_geometry, PsmGeometry):
            raise InvalidChoiceError("method with a PsmGeometry (the iterative method needs a PsmModel)",
                                     method, ["closed-form"])
        result = solve_iterative(psm_or_geometry, position, rotation if mode == "pose" else None,
                                 q_previous=q_previous, options=options, frame=frame)
    result.t = t
    return result
