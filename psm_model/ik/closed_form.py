"""Closed-form inverse kinematics of the PSM (RCM + two wrist offsets), vectorised.

Given the tip pose ``(R, p)`` in rcm_link (geometry in :mod:`psm_model.ik.geometry`):

1. the wrist-yaw axis is ``z6 = -x_tip`` and the wrist-yaw point ``P6 = p - yaw_to_tip z_tip``;
2. the wrist-pitch point ``P5 = P6 - pitch_to_yaw x5`` lies on the shaft line through the RCM,
   and ``x5`` is perpendicular to ``z6`` in the plane through the RCM that holds ``P6`` and
   ``z6``: ``x5 = +-u`` with ``u`` the unit component of ``P6`` perpendicular to ``z6``;
3. the shaft axis is ``z4 = sigma P5 / |P5|`` with ``sigma`` the sign that makes
   ``cos(wrist_pitch) = x5 . z4`` positive; insertion ``q3 = sigma |P5| - shaft_offset``;
4. yaw and pitch point ``z4``; roll turns ``y3`` onto ``y4 = z5 = x5 x z6``; wrist pitch and
   wrist yaw follow from ``x5`` in frame 4 and ``x6 = -y_tip`` in frame 5.

Branches: ``x5 = +u`` is the only solution unless the wrist-yaw point is within
``-shaft_offset`` (15.6 mm, tool 400006) of the RCM; there ``x5 = -u`` is tried too, and the
one within the limits (nearest the previous sample) wins. Roll has a second solution 2 pi
away when ``|roll| > 2 pi - 4.538``; along a path roll stays on the branch nearest the
previous sample (``numpy.unwrap``), jumping only when the limits force it.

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
from psm_model.ik.geometry import ARM_JOINTS, MathOps, NumpyOps, PsmGeometry, chain, cross3, dot3, shaft_axes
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
        DimensionError: wrong shape, a non-finite entry, or a rotation block that is not a
            rotation (names the first bad sample).
    """
    poses = np.asarray(transform_tip_to_rcm, dtype=float)
    single = poses.ndim == 2
    if single:
        poses = poses[None]
    if poses.ndim != 3 or poses.shape[1:] != (4, 4):
        raise DimensionError(f"{name} must have shape (4, 4) or (N, 4, 4), got {np.shape(transform_tip_to_rcm)}")
    finite = np.isfinite(poses).all(axis=(1, 2))
    if not finite.all():
        raise DimensionError(f"{name} has non-finite entries (sample {int(np.flatnonzero(~finite)[0])})")
    return poses, single


def _columns(poses: np.ndarray):
    """x_tip, y_tip, z_tip, p as component tuples of (N,) arrays."""
    block = np.ascontiguousarray(poses[:, :3, :].transpose(2, 1, 0))  # (column, row, N)
    return tuple(tuple(block[c, r] for r in range(3)) for c in range(4))


def _rotation_defect(x, y, z):
    """Largest deviation of (x, y, z) from a right-handed orthonormal triple (floats or arrays)."""
    terms = (dot3(x, x) - 1.0, dot3(y, y) - 1.0, dot3(z, z) - 1.0, dot3(x, y), dot3(x, z), dot3(y, z),
             dot3(cross3(x, y), z) - 1.0)
    if isinstance(x[0], float):
        return max(abs(t) for t in terms)
    return np.max(np.abs(np.stack(terms)), axis=0)


def _previous_vector(q_previous):
    if q_previous is None:
        return None
    q_previous = np.asarray(q_previous, dtype=float)
    if q_previous.ndim != 1 or q_previous.shape[0] not in (6, 7) or not np.all(np.isfinite(q_previous)):
        raise DimensionError(f"q_previous must be a finite (6,) or (7,) vector, got shape {q_previous.shape}")
    return q_previous[:6]


def _wrist_yaw_point(geometry: PsmGeometry, x_tip, z_tip, p):
    """P6, the wrist-yaw axis z6 and the component w of P6 perpendicular to z6."""
    t = geometry.yaw_to_tip
    p6 = (p[0] - t * z_tip[0], p[1] - t * z_tip[1], p[2] - t * z_tip[2])
    z6 = (-x_tip[0], -x_tip[1], -x_tip[2])
    along = dot3(p6, z6)
    w = (p6[0] - along * z6[0], p6[1] - along * z6[1], p6[2] - along * z6[2])
    return p6, z6, w


def _joints(ops, geometry: PsmGeometry, x5, p6, z6, x6, z4=None):
    """The six joints for a chosen x5 (steps 2-4 of the module docstring); also |P5|.

    ``z4`` overrides the shaft direction (when P5 is at the RCM), with sigma = +1.
    """
    a = geometry.pitch_to_yaw
    p5 = (p6[0] - a * x5[0], p6[1] - a * x5[1], p6[2] - a * x5[2])
    n5 = ops.sqrt(dot3(p5, p5))
    if z4 is None:
        sigma = ops.sign(dot3(x5, p5))
        k = sigma / n5
        z4 = (k * p5[0], k * p5[1], k * p5[2])
    else:
        sigma = 1.0
    q3 = sigma * n5 - geometry.shaft_offset
    q2 = ops.asin(-z4[1])
    q1 = ops.atan2(z4[0], -z4[2])
    x3, y3, _ = shaft_axes(ops, q1, q2)
    z5 = cross3(x5, z6)
    q4 = ops.atan2(-dot3(z5, x3), dot3(z5, y3))
    x4 = cross3(z5, z4)
    q5 = ops.atan2(dot3(x5, x4), dot3(x5, z4))
    q6 = ops.atan2(dot3(x6, x5), dot3(x6, z5))
    return [q1, q2, q3, q4, q5, q6], n5


def _take(vector, rows):
    return tuple(c[rows] for c in vector)


def _solve_arrays(geometry: PsmGeometry, x5, p6, z6, x6, wrist_pitch_free):
    """_joints over arrays, repairing rows whose P5 is at the RCM; returns (N, 6)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        columns, n5 = _joints(NumpyOps, geometry, x5, p6, z6, x6)
    q = np.column_stack(columns)
    at_rcm = np.flatnonzero(n5 < SINGULAR_LENGTH)
    if at_rcm.size:
        # P5 at the RCM: the shaft may swing about the wrist-pitch axis; keep wrist pitch.
        q5 = np.full(at_rcm.size, 0.0 if wrist_pitch_free is None else float(wrist_pitch_free))
        c5, s5 = np.cos(q5), np.sin(q5)
        x5r, z6r = _take(x5, at_rcm), _take(z6, at_rcm)
        z4 = tuple(c5 * a - s5 * b for a, b in zip(x5r, z6r))
        fixed, _ = _joints(NumpyOps, geometry, x5r, _take(p6, at_rcm), z6r, _take(x6, at_rcm), z4=z4)
        q[at_rcm] = np.column_stack(fixed)
        logger.info("%d targets with the wrist-pitch point at the RCM (shaft direction free)", at_rcm.size)
    return q


def _within(q, lower, upper):
    return np.all((q >= lower - LIMIT_SLACK) & (q <= upper + LIMIT_SLACK), axis=1)


def _roll_branches(q4, lower, upper, reference, path: bool):
    """Move roll by 2 pi turns: continuous along a path, nearest ``reference`` at its start."""
    if path and len(q4) > 1:
        q4 = np.unwrap(q4)
    start = 0.0 if reference is None else reference
    if path:
        q4 = q4 + _TWO_PI * np.round((start - q4[0]) / _TWO_PI)
    else:
        q4 = q4 + _TWO_PI * np.round((start - q4) / _TWO_PI)
    outside = (q4 < lower - LIMIT_SLACK) | (q4 > upper + LIMIT_SLACK)
    if outside.any():
        # Limits force a jump: take the turn nearest the continuous value that fits.
        turns = np.array([-2.0, -1.0, 1.0, 2.0]) * _TWO_PI
        for k in np.flatnonzero(outside):
            options = q4[k] + turns
            fits = options[(options >= lower - LIMIT_SLACK) & (options <= upper + LIMIT_SLACK)]
            if fits.size:
                q4[k] = fits[np.argmin(np.abs(fits - q4[k]))]
        logger.info("roll jumps by 2 pi at %d samples to stay within its limits", int(outside.sum()))
    return q4


def solve_pose(geometry: PsmGeometry, transform_tip_to_rcm, q_previous=None, path: bool = True,
               residuals: bool = True) -> IKResult:
    """Closed-form pose IK for a batch of tool-tip poses.

    Args:
        geometry: the PSM geometry (:meth:`PsmGeometry.from_model`).
        transform_tip_to_rcm: tip poses in rcm_link, (4, 4) or (N, 4, 4) [m].
        q_previous: the arm joints (6,) before the first sample (roll branch, the wrist
            branch and the singular cases follow it); None starts roll on its principal
            value (-pi, pi].
        path: whether the samples form a path (roll continuous from sample to sample); with
            False each sample's roll is the turn nearest ``q_previous``'s roll (or principal).
        residuals: compute position and orientation residuals through the forward
            kinematics of ``geometry`` (cheap; skip for speed).

    Returns:
        An :class:`IKResult` (method ``"closed-form"``, mode ``"pose"``); every row holds the
        exact solution, with a status and reason for rows outside the limits.

    Raises:
        DimensionError: malformed targets (shape, non-finite, not a rotation) or
            ``q_previous``.
    """
    previous = _previous_vector(q_previous)
    if isinstance(transform_tip_to_rcm, np.ndarray) and transform_tip_to_rcm.shape == (4, 4):
        result = _solve_single(geometry, transform_tip_to_rcm, previous, residuals)
        if result is not None:
            return result
    poses, _ = as_poses(transform_tip_to_rcm)
    lower, upper = geometry.lower_limits, geometry.upper_limits
    x_tip, y_tip, z_tip, p = _columns(poses)
    defect = _rotation_defect(x_tip, y_tip, z_tip)
    if not np.all(defect <= ROTATION_TOLERANCE):
        bad = int(np.flatnonzero(~(defect <= ROTATION_TOLERANCE))[0])
        raise DimensionError(f"transform_tip_to_rcm: sample {bad} is not a rotation (R^T R != I or det < 0)")
    p6, z6, w = _wrist_yaw_point(geometry, x_tip, z_tip, p)
    x6 = (-y_tip[0], -y_tip[1], -y_tip[2])
    beta = np.sqrt(dot3(w, w))
    with np.errstate(invalid="ignore", divide="ignore"):
        u = (w[0] / beta, w[1] / beta, w[2] / beta)
    on_axis = beta < SINGULAR_LENGTH
    if on_axis.any():
        _fill_free_x5(u, z6, on_axis, previous, geometry)
    wrist_pitch_free = None if previous is None else previous[4]
    q = _solve_arrays(geometry, u, p6, z6, x6, wrist_pitch_free)

    # The second wrist branch exists only when P6 is within -shaft_offset of the RCM.
    near = np.flatnonzero(np.sqrt(dot3(p6, p6)) < -geometry.shaft_offset + geometry.pitch_to_yaw)
    if near.size:
        minus_u = tuple(-c[near] for c in u)
        alt = _solve_arrays(geometry, minus_u, _take(p6, near), _take(z6, near), _take(x6, near),
                            wrist_pitch_free)
        primary_ok = _within(_principal_roll(q[near]), lower, upper)
        alt_ok = _within(_principal_roll(alt), lower, upper)
        if previous is not None:
            closer = np.linalg.norm(alt - previous, axis=1) < np.linalg.norm(q[near] - previous, axis=1)
        else:
            closer = np.zeros(near.size, dtype=bool)
        take = alt_ok & (~primary_ok | closer)
        q[near[take]] = alt[take]

    q[:, 3] = _roll_branches(q[:, 3], lower[3], upper[3], None if previous is None else previous[3], path)
    distance = np.sqrt(dot3(p, p))
    status, reasons = _check(q, distance, geometry)
    result = IKResult(q=q, status=status, reasons=reasons, method="closed-form", mode="pose")
    if residuals:
        result.position_error, result.orientation_error = pose_residuals(geometry.forward_kinematics(q), poses)
    return result


def _solve_single(geometry: PsmGeometry, pose: np.ndarray, previous, residuals: bool):
    """The regular single-pose case on Python floats; None when the batch path must decide."""
    rows = pose.tolist()
    x_tip = (rows[0][0], rows[1][0], rows[2][0])
    y_tip = (rows[0][1], rows[1][1], rows[2][1])
    z_tip = (rows[0][2], rows[1][2], rows[2][2])
    p = (rows[0][3], rows[1][3], rows[2][3])
    if not all(map(math.isfinite, x_tip + y_tip + z_tip + p)):
        return None
    if not _rotation_defect(x_tip, y_tip, z_tip) <= ROTATION_TOLERANCE:
        return None
    distance = math.sqrt(dot3(p, p))
    p6, z6, w = _wrist_yaw_point(geometry, x_tip, z_tip, p)
    beta = math.sqrt(dot3(w, w))
    if (distance < geometry.rcm_distance_min or beta < SINGULAR_LENGTH
            or math.sqrt(dot3(p6, p6)) < -geometry.shaft_offset + geometry.pitch_to_yaw):
        return None
    u = (w[0] / beta, w[1] / beta, w[2] / beta)
    x6 = (-y_tip[0], -y_tip[1], -y_tip[2])
    q, n5 = _joints(MathOps, geometry, u, p6, z6, x6)
    if n5 < SINGULAR_LENGTH:
        return None
    reference = 0.0 if previous is None else float(previous[3])
    q[3] += _TWO_PI * round((reference - q[3]) / _TWO_PI)
    lower, upper = geometry.lower, geometry.upper
    for j in range(6):
        if not lower[j] - LIMIT_SLACK <= q[j] <= upper[j] + LIMIT_SLACK:
            return None
    result = IKResult(q=np.array([q]), status=np.zeros(1, dtype=np.int8), reasons={},
                      method="closed-form", mode="pose")
    if residuals:
        frames = chain(MathOps, geometry, *q)
        dp = [a - b for a, b in zip(frames["p_tip"], p)]
        # rotation angle of R_target^T R_achieved from its trace and skew part
        axes = (frames["x_tip"], frames["y_tip"], frames["z_tip"])
        targets = (x_tip, y_tip, z_tip)
        trace = sum(dot3(a, b) for a, b in zip(targets, axes))
        skew = [dot3(targets[2], axes[1]) - dot3(targets[1], axes[2]),
                dot3(targets[0], axes[2]) - dot3(targets[2], axes[0]),
                dot3(targets[1], axes[0]) - dot3(targets[0], axes[1])]
        result.position_error = np.array([math.sqrt(sum(v * v for v in dp))])
        result.orientation_error = np.array([math.atan2(math.sqrt(sum(v * v for v in skew)) / 2.0,
                                                        (trace - 1.0) / 2.0)])
    return result


def _principal_roll(q):
    q = q.copy()
    q[:, 3] = np.mod(q[:, 3] + math.pi, _TWO_PI) - math.pi
    return q


def _fill_free_x5(u, z6, rows, previous, geometry):
    """x5 for targets whose wrist-yaw point is on the wrist-yaw axis line through the RCM."""
    for k in np.flatnonzero(rows):
        axis = np.array([z6[0][k], z6[1][k], z6[2][k]])
        if previous is not None:
            guess = np.array(chain(MathOps, geometry, *map(float, previous))["x5"])
        else:
            guess = np.array([0.0, 0.0, -1.0])  # x5 at zero joints: along the shaft
        guess = guess - (guess @ axis) * axis
        for fallback in ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]):
            if np.linalg.norm(guess) >= 1e-6:
                break
            guess = np.cross(axis, fallback)
        guess = guess / np.linalg.norm(guess)
        for c in range(3):
            u[c][k] = guess[c]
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


def pose_residuals(achieved, target) -> tuple[np.ndarray, np.ndarray]:
    """Position [m] and orientation [rad] differences between two batches of 4 x 4 poses."""
    achieved = np.asarray(achieved, dtype=float).reshape(-1, 4, 4)
    target = np.asarray(target, dtype=float).reshape(-1, 4, 4)
    position = np.linalg.norm(achieved[:, :3, 3] - target[:, :3, 3], axis=1)
    relative = np.einsum("nki,nkj->nij", target[:, :3, :3], achieved[:, :3, :3])
    # angle from both the trace (large angles) and the skew part (small angles, accurate)
    cosine = (np.trace(relative, axis1=1, axis2=2) - 1.0) / 2.0
    skew = np.stack([relative[:, 2, 1] - relative[:, 1, 2], relative[:, 0, 2] - relative[:, 2, 0],
                     relative[:, 1, 0] - relative[:, 0, 1]], axis=1)
    sine = np.linalg.norm(skew, axis=1) / 2.0
    return position, np.arctan2(sine, cosine)
