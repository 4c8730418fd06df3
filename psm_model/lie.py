"""Rigid-body motion algebra in Lynch & Park's form (Modern Robotics, ch. 3 and 8), numpy only.

Conventions used throughout :mod:`psm_model.backends.poe`:

- A **twist** or **screw axis** is a 6-vector ``(omega, v)``, **angular part first**: ``omega``
  in [rad/s] (or [rad] per unit of joint motion for a screw axis), ``v`` in [m/s]. A space twist
  ``V_s`` is expressed in the world frame with ``v`` the velocity of the (possibly imaginary)
  body point at the world origin; a body twist ``V_b`` is the same motion in the body frame.
- A **wrench** is ``(m, f)``, moment [N m] first, force [N] second, paired with twists so that
  power = ``F . V``.
- Pinocchio's ``pin.Motion`` / ``pin.Force`` vectors put the **linear part first**; convert
  with :func:`swap_halves` where the two meet.
- Poses are 4 x 4 homogeneous matrices ``T = [[R, p], [0, 1]]``; ``transform_b_to_a`` (or
  ``aTb``) maps coordinates in frame b to coordinates in frame a.

Every function accepts a single item or a batch with the sample index first: a (3,) vector or
an (N, 3) array, a (4, 4) pose or an (N, 4, 4) array, and so on; results keep the batch shape.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from psm_model.errors import DimensionError

#: Below this rotation angle [rad] the logarithms use their series expansions.
SMALL_ANGLE = 1e-9

_EYE3 = np.eye(3)
_EYE3.flags.writeable = False


def skew(omega: np.ndarray) -> np.ndarray:
    """The 3 x 3 skew-symmetric matrix ``[omega]`` with ``[omega] x = omega x x`` (eq 1).

    Args:
        omega: a 3-vector, shape (..., 3).

    Returns:
        Shape (..., 3, 3).
    """
    omega = np.asarray(omega, dtype=float)
    out = np.zeros(omega.shape[:-1] + (3, 3))
    out[..., 0, 1] = -omega[..., 2]
    out[..., 0, 2] = omega[..., 1]
    out[..., 1, 0] = omega[..., 2]
    out[..., 1, 2] = -omega[..., 0]
    out[..., 2, 0] = -omega[..., 1]
    out[..., 2, 1] = omega[..., 0]
    return out


def unskew(matrix: np.ndarray) -> np.ndarray:
    """The inverse of :func:`skew`: the vector of the skew-symmetric part of ``matrix``.

    Args:
        matrix: shape (..., 3, 3).

    Returns:
        Shape (..., 3).
    """
    matrix = np.asarray(matrix, dtype=float)
    return 0.5 * np.stack(
        [
            matrix[..., 2, 1] - matrix[..., 1, 2],
            matrix[..., 0, 2] - matrix[..., 2, 0],
            matrix[..., 1, 0] - matrix[..., 0, 1],
        ],
        axis=-1,
    )


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product over the last axis of two (..., 3) arrays (broadcasting); faster than np.cross."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def twist_matrix(twist: np.ndarray) -> np.ndarray:
    """The 4 x 4 se(3) matrix ``[V] = [[[omega], v], [0, 0]]`` of a twist ``(omega, v)``.

    Args:
        twist: shape (..., 6), angular part first.

    Returns:
        Shape (..., 4, 4).
    """
    twist = np.asarray(twist, dtype=float)
    out = np.zeros(twist.shape[:-1] + (4, 4))
    out[..., :3, :3] = skew(twist[..., :3])
    out[..., :3, 3] = twist[..., 3:]
    return out


def untwist_matrix(matrix: np.ndarray) -> np.ndarray:
    """The inverse of :func:`twist_matrix`: (..., 4, 4) -> (..., 6), angular part first."""
    matrix = np.asarray(matrix, dtype=float)
    return np.concatenate([unskew(matrix[..., :3, :3]), matrix[..., :3, 3]], axis=-1)


def exp_rotation(omega: np.ndarray, angle) -> np.ndarray:
    """Rodrigues' formula ``exp([omega] angle) = I + sin [omega] + (1 - cos) [omega]^2`` (eq 2).

    Args:
        omega: a unit rotation axis, shape (3,).
        angle: rotation angle(s) [rad], a scalar or shape (N,).

    Returns:
        (3, 3) or (N, 3, 3).
    """
    W = skew(omega)
    angle = np.asarray(angle, dtype=float)
    s = np.sin(angle)[..., None, None]
    c = np.cos(angle)[..., None, None]
    return np.eye(3) + s * W + (1.0 - c) * (W @ W)


@lru_cache(maxsize=256)
def _screw_terms(screw_bytes: bytes) -> tuple[np.ndarray, ...]:
    """Per-screw constants of the exponential, for n screws given as the bytes of an (n, 6) array.

    Returns ``[omega]`` and ``[omega]^2`` (n, 3, 3) and ``v``, ``[omega] v``, ``[omega]^2 v``
    (n, 3), read-only; ``[omega]`` is zero for a prismatic screw (``|omega| < SMALL_ANGLE``).
    """
    screws = np.frombuffer(screw_bytes, dtype=float).reshape(-1, 6)
    omega = screws[:, :3].copy()
    omega[np.linalg.norm(omega, axis=1) < SMALL_ANGLE] = 0.0
    v = screws[:, 3:].copy()
    W = skew(omega)
    W2 = W @ W
    terms = (W, W2, v, np.einsum("nij,nj->ni", W, v), np.einsum("nij,nj->ni", W2, v))
    for term in terms:
        term.flags.writeable = False
    return terms


def exp_screws(screws: np.ndarray, q) -> np.ndarray:
    """The poses ``exp([S_i] q_i)`` of n screw axes at once (eq 4, 5; see :func:`exp_screw`).

    The per-screw constants (``[omega]``, its square and their products with ``v``) are
    computed once per set of screws and cached.

    Args:
        screws: (n, 6) screw axes, angular part first.
        q: joint values, [rad] / [m], shape (..., n).

    Returns:
        (..., n, 4, 4): entry i is ``exp([S_i] q[..., i])``.
    """
    screws = np.ascontiguousarray(screws, dtype=float)
    if screws.ndim != 2 or screws.shape[1] != 6:
        raise DimensionError(f"screws must have shape (n, 6), got {screws.shape}")
    W, W2, v, Wv, W2v = _screw_terms(screws.tobytes())
    q = np.asarray(q, dtype=float)
    s = np.sin(q)
    c1 = 1.0 - np.cos(q)
    out = np.empty(q.shape + (4, 4))
    # R = I + sin [w] + (1 - cos) [w]^2;  p = theta v + (1 - cos) [w] v + (theta - sin) [w]^2 v
    # (a prismatic screw has [w] = 0: R = I, p = theta v)
    np.add(_EYE3 + s[..., None, None] * W, c1[..., None, None] * W2, out=out[..., :3, :3])
    np.add(q[..., None] * v + c1[..., None] * Wv, (q - s)[..., None] * W2v, out=out[..., :3, 3])
    out[..., 3, :3] = 0.0
    out[..., 3, 3] = 1.0
    return out


def exp_screw(screw: np.ndarray, theta) -> np.ndarray:
    """The pose ``exp([S] theta)`` of a screw axis moved by joint value(s) ``theta`` (eq 4, 5).

    A revolute screw has ``|omega| = 1``; a prismatic screw has ``omega = 0`` and ``|v| = 1``
    (then ``exp = [[I, v theta], [0, 1]]``). Screws with a pitch (``omega . v != 0``) are also
    exact.

    Args:
        screw: the screw axis ``(omega, v)``, shape (6,), angular part first.
        theta: joint value(s), [rad] or [m], a scalar or shape (N,).

    Returns:
        (4, 4) or (N, 4, 4).
    """
    screw = np.asarray(screw, dtype=float).reshape(1, 6)
    return exp_screws(screw, np.asarray(theta, dtype=float)[..., None])[..., 0, :, :]


def exp_twist(twist: np.ndarray) -> np.ndarray:
    """The SE(3) exponential of a general twist (exponential coordinates), (..., 6) -> (..., 4, 4)."""
    twist = np.asarray(twist, dtype=float)
    single = twist.ndim == 1
    twists = twist.reshape(-1, 6)
    angle = np.linalg.norm(twists[:, :3], axis=1)
    out = np.zeros((len(twists), 4, 4))
    out[:, 3, 3] = 1.0
    small = angle < SMALL_ANGLE
    # pure translations (and rotations too small to resolve): first-order exact for omega = 0
    out[small, :3, :3] = np.eye(3) + skew(twists[small, :3])
    out[small, :3, 3] = twists[small, 3:]
    big = ~small
    if np.any(big):
        theta = angle[big]
        W = skew(twists[big, :3] / theta[:, None])
        W2 = W @ W
        v = twists[big, 3:] / theta[:, None]
        s, c = np.sin(theta), np.cos(theta)
        out[big, :3, :3] = np.eye(3) + s[:, None, None] * W + (1.0 - c)[:, None, None] * W2
        out[big, :3, 3] = (theta[:, None] * v + (1.0 - c)[:, None] * np.einsum("nij,nj->ni", W, v)
                           + (theta - s)[:, None] * np.einsum("nij,nj->ni", W2, v))
    return out[0] if single else out.reshape(twist.shape[:-1] + (4, 4))


def log_rotation(rotation: np.ndarray) -> np.ndarray:
    """The SO(3) logarithm: the rotation vector ``omega theta`` with ``theta`` in [0, pi].

    Args:
        rotation: (..., 3, 3) rotation matrices.

    Returns:
        (..., 3) rotation vectors [rad].
    """
    rotation = np.asarray(rotation, dtype=float)
    single = rotation.ndim == 2
    R = rotation.reshape(-1, 3, 3)
    cos_angle = np.clip((np.trace(R, axis1=1, axis2=2) - 1.0) / 2.0, -1.0, 1.0)
    axis_sin = unskew(R)  # = omega sin(theta)
    angle = rotation_angle(R)
    out = np.zeros((len(R), 3))
    small = angle < SMALL_ANGLE
    out[small] = axis_sin[small]
    regular = (~small) & (angle < np.pi - 1e-6)
    out[regular] = axis_sin[regular] * (angle[regular] / np.sin(angle[regular]))[:, None]
    near_pi = (~small) & ~regular
    for k in np.flatnonzero(near_pi):  # rare: R = I + 2 [omega]^2 near theta = pi
        B = (R[k] + R[k].T) / 2.0 - cos_angle[k] * np.eye(3)
        column = int(np.argmax(np.diag(B)))
        axis = B[:, column] / np.sqrt(B[column, column])
        if np.dot(axis, axis_sin[k]) < 0:
            axis = -axis
        out[k] = axis / np.linalg.norm(axis) * angle[k]
    return out[0] if single else out.reshape(rotation.shape[:-2] + (3,))


def rotation_angle(rotation: np.ndarray) -> np.ndarray:
    """The angle [rad] in [0, pi] of rotation matrices, accurate near 0 and pi.

    ``atan2(|axis sin|, cos)`` from the skew part and the trace: ``arccos`` of the trace alone
    loses half the digits near 0, and the chord formula loses them near pi.

    Args:
        rotation: (..., 3, 3).

    Returns:
        (...) angles [rad].
    """
    R = np.asarray(rotation, dtype=float)
    cosine = (np.trace(R, axis1=-2, axis2=-1) - 1.0) / 2.0
    sine = np.linalg.norm(unskew(R), axis=-1)
    return np.arctan2(sine, cosine)


def rotation_distance(rotation_a: np.ndarray, rotation_b: np.ndarray) -> np.ndarray:
    """The angle [rad] of ``R_a^T R_b`` (the geodesic distance on SO(3)), broadcast over (..., 3, 3)."""
    relative = np.swapaxes(np.asarray(rotation_a, dtype=float), -1, -2) @ np.asarray(rotation_b, dtype=float)
    return rotation_angle(relative)


def pose_residuals(achieved: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Position [m] and orientation [rad] differences between poses, (..., 4, 4) each.

    Returns:
        ``|p_achieved - p_target|`` and the angle of ``R_target^T R_achieved``, each (...).
    """
    achieved = np.asarray(achieved, dtype=float)
    target = np.asarray(target, dtype=float)
    position = np.linalg.norm(achieved[..., :3, 3] - target[..., :3, 3], axis=-1)
    return position, rotation_distance(target[..., :3, :3], achieved[..., :3, :3])


def make_transform(rotation, position) -> np.ndarray:
    """The 4 x 4 pose ``[[R, p], [0, 1]]`` (batched: (..., 3, 3) and (..., 3) give (..., 4, 4))."""
    rotation = np.asarray(rotation, dtype=float)
    position = np.asarray(position, dtype=float)
    shape = np.broadcast_shapes(rotation.shape[:-2], position.shape[:-1])
    out = np.zeros(shape + (4, 4))
    out[..., :3, :3] = rotation
    out[..., :3, 3] = position
    out[..., 3, 3] = 1.0
    return out


def log_transform(transform: np.ndarray) -> np.ndarray:
    """The SE(3) logarithm: exponential coordinates ``S theta`` (angular first) of a pose.

    Args:
        transform: (..., 4, 4) poses.

    Returns:
        (..., 6) twists with ``exp_twist(log_transform(T)) == T``.
    """
    transform = np.asarray(transform, dtype=float)
    single = transform.ndim == 2
    T = transform.reshape(-1, 4, 4)
    phi = log_rotation(T[:, :3, :3])
    angle = np.linalg.norm(phi, axis=1)
    p = T[:, :3, 3]
    out = np.zeros((len(T), 6))
    out[:, :3] = phi
    small = angle < SMALL_ANGLE
    out[small, 3:] = p[small] - 0.5 * cross(phi[small], p[small])
    big = ~small
    if np.any(big):
        theta = angle[big]
        W = skew(phi[big] / theta[:, None])
        half = theta / 2.0
        factor = 1.0 / theta - 0.5 / np.tan(half)
        G_inv = (np.eye(3) / theta[:, None, None] - 0.5 * W + factor[:, None, None] * (W @ W))
        out[big, 3:] = theta[:, None] * np.einsum("nij,nj->ni", G_inv, p[big])
    return out[0] if single else out.reshape(transform.shape[:-2] + (6,))


def inverse_transform(transform: np.ndarray) -> np.ndarray:
    """``T^-1 = [[R^T, -R^T p], [0, 1]]`` for (..., 4, 4) poses."""
    transform = np.asarray(transform, dtype=float)
    out = np.zeros_like(transform)
    Rt = np.swapaxes(transform[..., :3, :3], -1, -2)
    out[..., :3, :3] = Rt
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", Rt, transform[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out


def adjoint(transform: np.ndarray) -> np.ndarray:
    """The 6 x 6 adjoint ``Ad_T = [[R, 0], [[p] R, R]]`` of a pose (eq 7), twists angular first.

    ``Ad_T V_b`` is the twist ``V_b`` of frame b re-expressed in frame a for ``T = aTb``, and
    ``Ad_T^T`` maps wrenches the other way (a wrench in a to b).

    Args:
        transform: (..., 4, 4).

    Returns:
        (..., 6, 6).
    """
    transform = np.asarray(transform, dtype=float)
    R = transform[..., :3, :3]
    out = np.zeros(transform.shape[:-2] + (6, 6))
    out[..., :3, :3] = R
    out[..., 3:, 3:] = R
    out[..., 3:, :3] = skew(transform[..., :3, 3]) @ R
    return out


def ad(twist: np.ndarray) -> np.ndarray:
    """The Lie bracket matrix ``[ad_V] = [[[omega], 0], [[v], [omega]]]`` (eq 13).

    ``[ad_V1] V2`` is the Lie bracket of two twists; ``-[ad_V]^T`` acting on a momentum gives
    the gyroscopic wrench of the Newton-Euler equations (eq 14).

    Args:
        twist: (..., 6), angular part first.

    Returns:
        (..., 6, 6).
    """
    twist = np.asarray(twist, dtype=float)
    W = skew(twist[..., :3])
    out = np.zeros(twist.shape[:-1] + (6, 6))
    out[..., :3, :3] = W
    out[..., 3:, 3:] = W
    out[..., 3:, :3] = skew(twist[..., 3:])
    return out


def spatial_inertia(mass: float, com: np.ndarray, inertia: np.ndarray) -> np.ndarray:
    """The 6 x 6 spatial inertia (angular first) of a rigid body in a frame {b}.

    At the centre of mass, in axes parallel to {b}, it is ``diag(I_c, m I)`` (the report's
    ``G_b``); moved to the origin of {b} by ``G_b = Ad_{T_cb}^T G_c Ad_{T_cb}``, which is
    ``[[I_c - m [c]^2, m [c]], [-m [c], m I]]``.

    Args:
        mass: [kg].
        com: centre of mass in {b}, [m], shape (3,).
        inertia: rotational inertia about the centre of mass in {b}'s axes, [kg m^2], (3, 3).
    """
    C = skew(np.asarray(com, dtype=float))
    out = np.zeros((6, 6))
    out[:3, :3] = np.asarray(inertia, dtype=float) - mass * (C @ C)
    out[:3, 3:] = mass * C
    out[3:, :3] = -mass * C
    out[3:, 3:] = mass * np.eye(3)
    return out


def transform_inertia(transform: np.ndarray, inertia: np.ndarray) -> np.ndarray:
    """Re-express a spatial inertia: ``G_a = Ad_{T^-1}^T G_b Ad_{T^-1}`` for ``T = aTb``."""
    X = adjoint(inverse_transform(transform))
    return np.swapaxes(X, -1, -2) @ inertia @ X


def swap_twist_halves(twist: np.ndarray) -> np.ndarray:
    """Swap the angular and linear halves of 6-vectors, shape (..., 6).

    Maps a twist ``(omega, v)`` or wrench ``(m, f)`` of this package to Pinocchio's order
    ``(v, omega)`` / ``(f, m)``, and back.
    """
    twist = np.asarray(twist, dtype=float)
    return np.concatenate([twist[..., 3:], twist[..., :3]], axis=-1)


def swap_jacobian_rows(jacobian: np.ndarray) -> np.ndarray:
    """Swap the angular and linear row blocks of Jacobians, shape (..., 6, n).

    ``swap_jacobian_rows(J_space)`` is Pinocchio's WORLD frame Jacobian and
    ``swap_jacobian_rows(J_body)`` its LOCAL one (see :mod:`psm_model.backends.poe.kinematics`).
    """
    jacobian = np.asarray(jacobian, dtype=float)
    return np.concatenate([jacobian[..., 3:, :], jacobian[..., :3, :]], axis=-2)
