"""Closed-form inverse kinematics of the PSM (RCM + two wrist offsets), vectorised.

Given the pose ``(R, p)`` in rcm_link of the target frame (``tool_tip_link`` or the
controller's ``tool_cp_link``; geometry, offsets and the frame's constant rotation E measured
per instrument in :mod:`psm_model.ik.geometry`), first turned to the tip row's axes
(``R E^T``; E = I except for the stapler 410298):

1. the wrist-yaw axis is ``z6 = -x_tip`` and the wrist-yaw point ``P6 = p - yaw_to_tip z_tip``;
2. the wrist-pitch point ``P5 = P6 - pitch_to_yaw x5`` lies on the shaft line through the RCM,
   and ``x5`` is perpendicular to ``z6`` in the plane through the RCM that holds ``P6`` and
   ``z6``: ``x5 = +-u`` with ``u`` the unit component of ``P6`` perpendicular to ``z6``;
3. the shaft axis is ``z4 = sigma P5 / |P5|`` with ``sigma`` the sign that makes
   ``cos(wrist_pitch) = x5 . z4`` positive; insertion ``q3 = sigma |P5| - shaft_offset``;
4. yaw and pitch point ``z4``; roll turns ``y3`` onto ``y4 = z5 = x5 x z6``; wrist pitch and
   wrist yaw follow from ``x5`` in frame 4 and ``x6 = -y_tip`` in frame 5.

Branches: ``x5 = +u`` is the only solution unless the wrist-yaw point is within
``pitch_to_yaw - shaft_offset`` (24.7 mm, tool 400006 on the Classic arm; never when the shaft
offset is positive, as for an S/Si tool on the Classic arm) of the RCM; there ``x5 = -u`` is tried too, and the
one within the limits (nearest the previous sample) wins. Roll has a second solution 2 pi
away when ``|roll| > 2 pi - 4.538``; along a path roll stays on the branch nearest the
previous sample (unwrapped), jumping only when the limits force it.

Singular targets (measure zero, both need insertion below 16 mm) are solved with the free
parameter taken from the previous sample: ``P6`` on the wrist-yaw axis line through the RCM
(``u`` undefined; ``x5`` kept from the previous sample) and ``P5`` at the RCM (the shaft
direction is free; wrist pitch kept from the previous sample).

Nothing is clamped: a sample needing a joint outside its limits keeps its exact solution and
gets a status and a reason (see :class:`~psm_model.ik.result.IKResult`).
"""

from __future__ import annotations

import logging
import math

import numpy as np

from psm_model.errors import DimensionError
from psm_model.constants import ARM_JOINTS
from psm_model.ik.geometry import MathOps, PsmGeometry, chain
from psm_model.lie import pose_residuals
from psm_model.ik.result import IKResult, IKStatus

logger = logging.getLogger(__name__)

#: Below this length [m] a direction is undefined (the singular cases above).
SINGULAR_LENGTH = 1e-12
#: Joint limits are checked with this slack [rad, m] (round-off at a limit is not a failure).
LIMIT_SLACK = 1e-12
#: Largest accepted deviation of R^T R from the identity in a target.
ROTATION_TOLERANCE = 1e-6

_TWO_PI = 2.0 * math.pi


def as_poses(transform_tip_to_rcm, name: str = "transform_tip_to_rcm") -> tuple[np.ndarray, bool]:
    """Check and return targets as an (N, 4, 4) array and whether a single (4, 4) was given.

    Raises:
        DimensionError: wrong shape or a non-finite entry (names the first bad sample).
    """
    poses = np.asarray(transform_tip_to_rcm, dtype=float)
    single = poses.ndim == 2
    if single:
        poses = poses[None]
    if poses.ndim != 3 or poses.shape[1:] != (4, 4):
        raise DimensionError(f"{name} must have shape (4, 4) or (N, 4, 4), got {np.shape(transform_tip_to_rcm)}")
    if not np.isfinite(poses).all():
        bad = int(np.flatnonzero(~np.isfinite(poses).all(axis=(1, 2)))[0])
        raise DimensionError(f"{name} has non-finite entries (sample {bad})")
    return poses, single


def _rotation_defect(columns):
    """Largest deviation of the columns (x, y, z) from a right-handed orthonormal triple.

    ``columns`` is (3, 3, N) (column, row, sample). The Gram matrix must be the identity
    and ``(x X y) . z = 1`` (with orthonormal columns the determinant is +-1).
    """
    gram = np.einsum("cin,din->cdn", columns, columns)
    gram[0, 0] -= 1.0
    gram[1, 1] -= 1.0
    gram[2, 2] -= 1.0
    x, y, z = columns
    determinant = (z[0] * (x[1] * y[2] - x[2] * y[1]) + z[1] * (x[2] * y[0] - x[0] * y[2])
                   + z[2] * (x[0] * y[1] - x[1] * y[0]))
    return np.maximum(np.abs(gram).reshape(9, -1).max(axis=0), np.abs(determinant - 1.0))


def _previous_vector(q_previous):
    if q_previous is None:
        return None
    if type(q_previous) is np.ndarray and q_previous.shape == (6,) and math.isfinite(sum(q_previous.tolist())):
        return q_previous  # the common case along a path, checked cheaply
    q_previous = np.asarray(q_previous, dtype=float)
    if q_previous.ndim != 1 or q_previous.shape[0] not in (6, 7) or not np.all(np.isfinite(q_previous)):
        raise DimensionError(f"q_previous must be a finite (6,) or (7,) vector, got shape {q_previous.shape}")
    return q_previous[:6]


def _kernel(geometry: PsmGeometry, x_tip, y_tip, z_tip, p6, x5, z4=None):
    """Joints (6, N) for a chosen x5 (3, N), unit and perpendicular to z6 = -x_tip; also |P5|.

    Steps 3-4 of the module docstring on (3, N) blocks, with the identities (x5 unit, x5 _|_ z6)
    ``x5 . x4 = -z4 . z6`` and ``x6 . z5 = x5 . z_tip`` and the yaw/pitch frame written in
    terms of z4, so that only five inverse trigonometric calls remain. ``z4`` (3, N)
    overrides the shaft direction where P5 is at the RCM (sigma = +1, |P5| = 0).
    """
    a = geometry.pitch_to_yaw
    alpha = -(p6 * x_tip).sum(0)  # P6 . z6
    c = (x5 * p6).sum(0) - a  # x5 . P5
    if z4 is None:
        sigma = np.where(c >= 0.0, 1.0, -1.0)
        n5 = np.sqrt(alpha * alpha + c * c)
        z4 = (p6 - a * x5) * (sigma / n5)
        q5 = np.arctan2(-sigma * alpha, np.abs(c))
    else:
        sigma = np.ones(1)
        n5 = np.zeros(x5.shape[1])
        q5 = None
    q = np.empty((6, x5.shape[1]))
    q[0] = np.arctan2(z4[0], -z4[2])
    q[1] = np.arcsin(np.clip(-z4[1], -1.0, 1.0))
    q[2] = sigma * n5 - geometry.shaft_offset
    z5x = x_tip[1] * x5[2] - x_tip[2] * x5[1]  # z5 = x5 X z6 = x_tip X x5
    z5y = x_tip[2] * x5[0] - x_tip[0] * x5[2]
    z5z = x_tip[0] * x5[1] - x_tip[1] * x5[0]
    x4x = z5y * z4[2] - z5z * z4[1]  # x4 = z5 X z4
    x4z = z5x * z4[1] - z5y * z4[0]
    # roll: atan2(y3 . x4, y3 . z5) with y3 = (z4z, 0, -z4x) / cos(pitch)
    q[3] = np.arctan2(z4[2] * x4x - z4[0] * x4z, z4[2] * z5x - z4[0] * z5z)
    if q5 is None:
        x4y = z5z * z4[0] - z5x * z4[2]
        q5 = np.arctan2(x5[0] * x4x + x5[1] * x4y + x5[2] * x4z, (x5 * z4).sum(0))
    q[4] = q5
    q[5] = np.arctan2(-(y_tip * x5).sum(0), (x5 * z_tip).sum(0))
    return q, n5


def _kernel_repaired(geometry: PsmGeometry, x_tip, y_tip, z_tip, p6, x5, wrist_pitch_free):
    """_kernel, then the rows whose P5 is at the RCM again with a kept wrist pitch."""
    with np.errstate(invalid="ignore", divide="ignore"):
        q, n5 = _kernel(geometry, x_tip, y_tip, z_tip, p6, x5)
    at_rcm = np.flatnonzero(n5 < SINGULAR_LENGTH)
    if at_rcm.size:
        # P5 at the RCM: the shaft may swing about the wrist-pitch axis; keep wrist pitch.
        q5 = 0.0 if wrist_pitch_free is None else float(wrist_pitch_free)
        rows = (slice(None), at_rcm)
        z4 = math.cos(q5) * x5[rows] + math.sin(q5) * x_tip[rows]  # cos q5 x5 - sin q5 z6
        fixed, _ = _kernel(geometry, x_tip[rows], y_tip[rows], z_tip[rows], p6[rows], x5[rows], z4=z4)
        q[rows] = fixed
        logger.info("%d targets with the wrist-pitch point at the RCM (shaft direction free)", at_rcm.size)
    return q


def _within(q, lower, upper):
    return np.all((q >= lower - LIMIT_SLACK) & (q <= upper + LIMIT_SLACK), axis=1)


def _roll_branches(q4, lower, upper, reference, path: bool):
    """Move roll by 2 pi turns: continuous along a path, nearest ``reference`` at its start."""
    if path and len(q4) > 1:
        # unwrap: each sample on the 2 pi turn nearest the previous one
        q4 = q4.copy()
        q4[1:] -= _TWO_PI * np.cumsum(np.round(np.diff(q4) / _TWO_PI))
    start = 0.0 if reference is None else reference
    if path:
        q4 = q4 + _TWO_PI * np.round((start - q4[0]) / _TWO_PI)
    elif reference is not None:
        q4 = q4 + _TWO_PI * np.round((start - q4) / _TWO_PI)
    high = q4 > upper + LIMIT_SLACK
    low = q4 < lower - LIMIT_SLACK
    if high.any() or low.any():
        # Limits force a jump: take the turn nearest the continuous value that fits.
        q4 = q4 - _TWO_PI * np.where(high, np.ceil((q4 - upper - LIMIT_SLACK) / _TWO_PI), 0.0) \
            + _TWO_PI * np.where(low, np.ceil((lower - LIMIT_SLACK - q4) / _TWO_PI), 0.0)
        logger.info("roll jumps by 2 pi at %d samples to stay within its limits", int(high.sum() + low.sum()))
    return q4


def solve_pose(geometry: PsmGeometry, transform_tip_to_rcm, q_previous=None, path: bool = False,
               residuals: bool = True) -> IKResult:
    """Closed-form pose IK for a batch of tool-tip poses.

    Args:
        geometry: the PSM geometry (:meth:`PsmGeometry.from_model`).
        transform_tip_to_rcm: tip poses in rcm_link, (4, 4) or (N, 4, 4) [m].
        q_previous: the arm joints (6,) before the first sample (roll branch, the wrist
            branch and the singular cases follow it); None starts roll on its principal
            value (-pi, pi].
        path: whether the samples form a path (roll continuous from sample to sample, as
            :func:`psm_model.ik.solve_path` asks); with False (independent poses) each
            sample's roll is the turn nearest ``q_previous``'s roll, or principal.
        residuals: make ``position_error`` and ``orientation_error`` available (computed on
            first access through the numpy FK of ``geometry``); False leaves them None.

    Returns:
        An :class:`IKResult` (method ``"closed-form"``, mode ``"pose"``); every row holds the
        exact solution, with a status and reason for rows outside the limits.

    Raises:
        DimensionError: malformed targets (shape, non-finite, not a rotation) or
            ``q_previous``.
    """
    previous = _previous_vector(q_previous)
    if (type(transform_tip_to_rcm) is np.ndarray and transform_tip_to_rcm.shape == (4, 4)
            and geometry.tip_rotation_matrix is None):
        result = _solve_single(geometry, transform_tip_to_rcm, previous)
        if result is not None:
            if residuals:  # computed on first access (no reference cycle through result)
                q_single, target = result.q, transform_tip_to_rcm[None].copy()
                result._residuals = lambda: pose_residuals(geometry.forward_kinematics(q_single), target)
            return result
    poses, _ = as_poses(transform_tip_to_rcm)
    block = np.ascontiguousarray(poses[:, :3, :].transpose(2, 1, 0))  # (column, row, N)
    return solve_block(geometry, block, previous, path, residuals)


def solve_block(geometry: PsmGeometry, block: np.ndarray, previous=None, path: bool = False,
                residuals: bool = True) -> IKResult:
    """:func:`solve_pose` on targets given as a (4, 3, N) block: the tip's x, y, z axes and
    position in rcm_link, each (3, N) (column, row, sample). ``previous``: checked (6,) or None.

    Raises:
        DimensionError: a rotation block that is not a rotation.
    """
    lower, upper = geometry.lower_limits, geometry.upper_limits
    defect = _rotation_defect(block[:3])
    if not np.all(defect <= ROTATION_TOLERANCE):
        bad = int(np.flatnonzero(~(defect <= ROTATION_TOLERANCE))[0])
        raise DimensionError(f"transform_tip_to_rcm: sample {bad} is not a rotation (R^T R != I or det < 0)")
    targets = block
    if geometry.tip_rotation_matrix is not None:
        # the target frame's axes -> the tip row's: R_std = R_target E^T (columns mixed by E)
        block = np.concatenate([np.einsum("jk,krn->jrn", geometry.tip_rotation_matrix, block[:3]), block[3:]])
    x_tip, y_tip, z_tip, p = block
    p6 = p - geometry.yaw_to_tip * z_tip
    w = p6 - (p6 * x_tip).sum(0) * x_tip  # the part of P6 perpendicular to z6 = -x_tip
    beta = np.sqrt((w * w).sum(0))
    with np.errstate(invalid="ignore", divide="ignore"):
        u = w / beta
    on_axis = beta < SINGULAR_LENGTH
    if on_axis.any():
        _fill_free_x5(u, x_tip, on_axis, previous, geometry)
    wrist_pitch_free = None if previous is None else previous[4]
    q = _kernel_repaired(geometry, x_tip, y_tip, z_tip, p6, u, wrist_pitch_free).T

    # The second wrist branch exists only when P6 is near the RCM (see the module docstring).
    near = np.flatnonzero((p6 * p6).sum(0) < _second_branch_radius(geometry) ** 2)
    if near.size:
        rows = (slice(None), near)
        alt = _kernel_repaired(geometry, x_tip[rows], y_tip[rows], z_tip[rows], p6[rows], -u[rows],
                               wrist_pitch_free).T
        primary_ok = _within(_principal_roll(q[near]), lower, upper)
        alt_ok = _within(_principal_roll(alt), lower, upper)
        if previous is not None:
            closer = np.linalg.norm(alt - previous, axis=1) < np.linalg.norm(q[near] - previous, axis=1)
        else:
            closer = np.zeros(near.size, dtype=bool)
        take = alt_ok & (~primary_ok | closer)
        q[near[take]] = alt[take]

    q[:, 3] = _roll_branches(q[:, 3], lower[3], upper[3], None if previous is None else previous[3], path)
    status, reasons = _check(q, np.sqrt((p * p).sum(0)), geometry)
    result = IKResult(q=q, status=status, reasons=reasons, method="closed-form", mode="pose")
    if residuals:
        result._residuals = lambda: pose_residuals(geometry.forward_kinematics(q), _poses_of(targets))
    return result


def _poses_of(block: np.ndarray) -> np.ndarray:
    """(N, 4, 4) poses from a (4, 3, N) block."""
    poses = np.zeros((block.shape[2], 4, 4))
    poses[:, :3, :] = block.transpose(2, 1, 0)
    poses[:, 3, 3] = 1.0
    return poses


def _solve_single(geometry: PsmGeometry, pose: np.ndarray, previous):
    """The regular single-pose case on Python floats (the kernel's formulas, written flat);
    None when the batch path must decide (singular, near the RCM, second wrist branch
    possible, outside the limits, malformed)."""
    (x0, y0, z0, p0), (x1, y1, z1, p1), (x2, y2, z2, p2) = pose.tolist()[:3]
    if not math.isfinite(x0 + x1 + x2 + y0 + y1 + y2 + z0 + z1 + z2 + p0 + p1 + p2):
        return None
    cx, cy, cz = x1 * y2 - x2 * y1, x2 * y0 - x0 * y2, x0 * y1 - x1 * y0
    if max(abs(x0 * x0 + x1 * x1 + x2 * x2 - 1.0), abs(y0 * y0 + y1 * y1 + y2 * y2 - 1.0),
           abs(z0 * z0 + z1 * z1 + z2 * z2 - 1.0), abs(x0 * y0 + x1 * y1 + x2 * y2),
           abs(cx * z0 + cy * z1 + cz * z2 - 1.0)) > ROTATION_TOLERANCE:
        return None
    t, a = geometry.yaw_to_tip, geometry.pitch_to_yaw
    e0, e1, e2 = p0 - t * z0, p1 - t * z1, p2 - t * z2  # P6
    if (p0 * p0 + p1 * p1 + p2 * p2 < geometry.rcm_distance_min ** 2
            or e0 * e0 + e1 * e1 + e2 * e2 < _second_branch_radius(geometry) ** 2):
        return None
    alpha = -(e0 * x0 + e1 * x1 + e2 * x2)
    w0, w1, w2 = e0 + alpha * x0, e1 + alpha * x1, e2 + alpha * x2
    beta = math.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
    if beta < SINGULAR_LENGTH:
        return None
    u0, u1, u2 = w0 / beta, w1 / beta, w2 / beta
    c = beta - a
    sigma = 1.0 if c >= 0.0 else -1.0
    n5 = math.sqrt(alpha * alpha + c * c)
    if n5 < SINGULAR_LENGTH:
        return None
    k = sigma / n5
    a0, a1, a2 = (e0 - a * u0) * k, (e1 - a * u1) * k, (e2 - a * u2) * k  # z4
    s0, s1, s2 = x1 * u2 - x2 * u1, x2 * u0 - x0 * u2, x0 * u1 - x1 * u0  # z5
    x4x, x4z = s1 * a2 - s2 * a1, s0 * a1 - s1 * a0
    roll = math.atan2(a2 * x4x - a0 * x4z, a2 * s0 - a0 * s2)
    reference = 0.0 if previous is None else float(previous[3])
    roll += _TWO_PI * round((reference - roll) / _TWO_PI)
    q = (math.atan2(a0, -a2), math.asin(max(-1.0, min(1.0, -a1))), sigma * n5 - geometry.shaft_offset, roll,
         math.atan2(-sigma * alpha, abs(c)), math.atan2(-(y0 * u0 + y1 * u1 + y2 * u2), u0 * z0 + u1 * z1 + u2 * z2))
    lower, upper = geometry.lower, geometry.upper
    for j in range(6):
        if not lower[j] - LIMIT_SLACK <= q[j] <= upper[j] + LIMIT_SLACK:
            return None
    return IKResult(q=np.array([q]), status=np.zeros(1, dtype=np.int8), reasons={}, method="closed-form",
                    mode="pose")


def _second_branch_radius(geometry: PsmGeometry) -> float:
    """The second wrist branch needs |P6| below this [m] (0 when the shaft offset is positive)."""
    return max(0.0, geometry.pitch_to_yaw - geometry.shaft_offset) if geometry.shaft_offset < 0 else 0.0


def _principal_roll(q):
    q = q.copy()
    q[:, 3] = np.mod(q[:, 3] + math.pi, _TWO_PI) - math.pi
    return q


def _fill_free_x5(u, x_tip, rows, previous, geometry):
    """x5 (into u, (3, N)) for targets whose wrist-yaw point is on the wrist-yaw axis line
    through the RCM: the previous sample's x5 made perpendicular to z6, else the one
    pointing the shaft down."""
    for k in np.flatnonzero(rows):
        axis = -x_tip[:, k]
        if previous is not None:
            guess = np.array(chain(MathOps, geometry, *map(float, previous))["x5"])
        else:
            guess = np.array([0.0, 0.0, -1.0])  # x5 at zero joints: along the shaft
        guess = guess - (guess @ axis) * axis
        for fallback in ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]):
            if np.linalg.norm(guess) >= 1e-6:
                break
            guess = np.cross(axis, fallback)
        u[:, k] = guess / np.linalg.norm(guess)
    logger.info("%d targets at the wrist singularity (wrist-yaw point on its axis line through the RCM)",
                int(rows.sum()))


def solve_position(geometry: PsmGeometry, position, q_previous=None) -> IKResult:
    """Closed-form position-only IK with the wrist straight (wrist pitch = wrist yaw = 0).

    With the wrist straight the tip is on the shaft axis, ``p = (q3 + shaft_offset +
    pitch_to_yaw + yaw_to_tip) z4``: yaw and pitch point the shaft at the target and insertion
    sets the distance. Roll does not move the tip; it is kept at ``q_previous``'s roll (0).

    Args:
        geometry: the PSM geometry.
        position: tip positions in rcm_link, (3,) or (N, 3) [m].
        q_previous: the arm joints before the first sample (only its roll is used).
    """
    points = np.atleast_2d(np.asarray(position, dtype=float))
    if points.ndim != 2 or points.shape[1] != 3 or not np.all(np.isfinite(points)):
        raise DimensionError(f"position must be a finite (3,) or (N, 3) array, got shape {np.shape(position)}")
    previous = _previous_vector(q_previous)
    distance = np.linalg.norm(points, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        z4 = points / distance[:, None]
    z4[distance < SINGULAR_LENGTH] = (0.0, 0.0, -1.0)
    q = np.zeros((len(points), 6))
    q[:, 0] = np.arctan2(z4[:, 0], -z4[:, 2])
    q[:, 1] = np.arcsin(np.clip(-z4[:, 1], -1.0, 1.0))
    q[:, 2] = distance - geometry.shaft_offset - geometry.pitch_to_yaw - geometry.yaw_to_tip
    q[:, 3] = 0.0 if previous is None else previous[3]
    status, reasons = _check(q, distance, geometry)
    for k in reasons:
        if status[k] != IKStatus.NEAR_RCM:
            reasons[k] += " with the wrist straight (the iterative method may reach it with the wrist bent)"
    achieved = geometry.forward_kinematics(q)[:, :3, 3]
    return IKResult(q=q, status=status, reasons=reasons, method="closed-form", mode="position",
                    position_error=np.linalg.norm(achieved - points, axis=1),
                    orientation_error=np.zeros(len(points)))


def _check(q, distance, geometry: PsmGeometry):
    """Status codes and reasons: near the RCM, insertion range, other joint limits."""
    lower, upper = geometry.lower_limits, geometry.upper_limits
    low = q < lower - LIMIT_SLACK
    high = q > upper + LIMIT_SLACK
    outside = low | high
    near = distance < geometry.rcm_distance_min
    status = np.zeros(len(q), dtype=np.int8)
    status[outside.any(axis=1)] = IKStatus.JOINT_LIMIT
    status[outside[:, 2]] = IKStatus.INSERTION_LIMIT
    status[near] = IKStatus.NEAR_RCM
    reasons = {}
    for k in np.flatnonzero(status):
        reasons[int(k)] = describe_failure(q[k], distance[k], outside[k], geometry)
    return status, reasons


def describe_failure(q, distance, outside, geometry: PsmGeometry) -> str:
    """One-line reason for a failed sample (joints ``q`` (6,), tip distance from the RCM [m])."""
    if distance < geometry.rcm_distance_min:
        return f"target {distance * 1000:.3g} mm from the RCM (minimum {geometry.rcm_distance_min * 1000:g} mm)"
    parts = []
    for j in np.flatnonzero(outside):
        unit = "m" if j == 2 else "rad"
        parts.append(f"needs {ARM_JOINTS[j]} {q[j]:.6g} {unit} outside "
                     f"{geometry.lower[j]:g}..{geometry.upper[j]:g}")
    return ", ".join(parts) if parts else "failed"
