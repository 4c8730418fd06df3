"""Product-of-exponentials kinematics (Lynch & Park ch. 4 and 5; the report's eq 6, 8, 9).

Chain functions take the screw axes of the joints that move one frame, from the root outward
(its *support*), with joint values ``q`` of shape (n,) or (N, n), and return one result per
sample without a Python loop over samples:

- :func:`forward_kinematics_space`: ``T(q) = exp([S_1] q_1) ... exp([S_n] q_n) M`` with space
  screws ``S_i`` (world frame, zero configuration) and the home pose ``M``;
- :func:`forward_kinematics_body`: ``T(q) = M exp([B_1] q_1) ... exp([B_n] q_n)`` with body
  screws ``B_i = Ad_{M^-1} S_i`` (:func:`body_screws`);
- :func:`space_jacobian`: columns ``J_s,i = Ad_{exp([S_1] q_1) ... exp([S_{i-1}] q_{i-1})} S_i``,
  so that the space twist is ``V_s = J_s(q) qdot``;
- :func:`body_jacobian`: ``J_b = Ad_{T^-1} J_s``, the body twist ``V_b = J_b(q) qdot``;
- :func:`position_jacobian`: the analytic Jacobian of the frame origin,
  ``pdot = J_a qdot`` with ``J_a = J_v - [p] J_w`` (eq 9).
- :func:`space_jacobian_and_pose`: ``J_s`` and ``T`` from one pass over the chain.

The exponentials of a chain are evaluated together (:func:`psm_model.lie.exp_screws`,
whose per-screw constants are cached), then multiplied out.

Twists and Jacobian rows are **angular first**. Pinocchio's frame Jacobians are linear first:

- Pinocchio ``WORLD``  = ``swap_jacobian_rows(J_s)`` (the space twist; its linear part is the
  velocity of the body point at the world origin);
- Pinocchio ``LOCAL``  = ``swap_jacobian_rows(J_b)`` (the body twist in the frame's axes);
- Pinocchio ``LOCAL_WORLD_ALIGNED`` = ``[J_a; J_w]`` (origin velocity and angular velocity in
  world axes).

:func:`body_poses` evaluates the poses of every body of a :class:`~psm_model.backends.poe.tree.RigidBodyTree`
by the recursion ``T_i = T_parent(i) M_{p,i} exp([A_i] q_i)``, the form the dynamics uses.
"""

from __future__ import annotations

import numpy as np

from psm_model.lie import adjoint, cross, exp_screws, inverse_transform, skew
from psm_model.backends.poe.tree import RigidBodyTree


def _batch(q, n: int) -> tuple[np.ndarray, bool]:
    q = np.asarray(q, dtype=float)
    single = q.ndim == 1
    q = q.reshape(-1, n) if single else q
    return q, single


def _product(factors: np.ndarray) -> np.ndarray:
    """``factors[:, 0] @ factors[:, 1] @ ...`` for (N, n, 4, 4) with n >= 1: (N, 4, 4)."""
    T = factors[:, 0]
    for i in range(1, factors.shape[1]):
        T = T @ factors[:, i]
    return T


def _moved_screw(T: np.ndarray, screw: np.ndarray) -> np.ndarray:
    """``Ad_T S = (R w, p x R w + R v)`` for poses T (N, 4, 4) and a screw S (6,): (N, 6)."""
    rotated = T[:, :3, :3] @ screw.reshape(2, 3).T  # (N, 3, 2): R w, R v
    w = rotated[:, :, 0]
    return np.concatenate([w, cross(T[:, :3, 3], w) + rotated[:, :, 1]], axis=1)


def body_screws(space_screws: np.ndarray, home: np.ndarray) -> np.ndarray:
    """``B_i = Ad_{M^-1} S_i``: the screw axes in the home end-effector frame, (n, 6)."""
    return np.asarray(space_screws, dtype=float) @ adjoint(inverse_transform(home)).T


def forward_kinematics_space(space_screws: np.ndarray, home: np.ndarray, q) -> np.ndarray:
    """Pose of a frame by the space-form product of exponentials (eq 6).

    Args:
        space_screws: (n, 6) screw axes in the world frame at zero joints, angular first.
        home: (4, 4) pose of the frame in the world at zero joints, ``M``.
        q: joint values (n,) or (N, n), [rad] / [m].

    Returns:
        (4, 4) or (N, 4, 4): ``transform_frame_to_world``.
    """
    space_screws = np.asarray(space_screws, dtype=float)
    q, single = _batch(q, len(space_screws))
    home = np.asarray(home, dtype=float)
    if len(space_screws):
        T = _product(exp_screws(space_screws, q)) @ home
    else:
        T = np.repeat(home[None], len(q), axis=0)
    return T[0] if single else T


def forward_kinematics_body(body_screw_axes: np.ndarray, home: np.ndarray, q) -> np.ndarray:
    """Pose of a frame by the body-form product of exponentials, ``M exp([B_1] q_1) ...``.

    Args:
        body_screw_axes: (n, 6) screw axes in the home end-effector frame (:func:`body_screws`).
        home: (4, 4) home pose ``M``.
        q: (n,) or (N, n).

    Returns:
        (4, 4) or (N, 4, 4).
    """
    body_screw_axes = np.asarray(body_screw_axes, dtype=float)
    q, single = _batch(q, len(body_screw_axes))
    home = np.asarray(home, dtype=float)
    if len(body_screw_axes):
        T = home @ _product(exp_screws(body_screw_axes, q))
    else:
        T = np.repeat(home[None], len(q), axis=0)
    return T[0] if single else T


def space_jacobian(space_screws: np.ndarray, q) -> np.ndarray:
    """The space Jacobian (eq 8): ``V_s = J_s(q) qdot``, rows (omega, v) in the world frame.

    Args:
        space_screws: (n, 6) screw axes in the world frame at zero joints.
        q: (n,) or (N, n).

    Returns:
        (6, n) or (N, 6, n).
    """
    space_screws = np.asarray(space_screws, dtype=float)
    q, single = _batch(q, len(space_screws))
    J, _ = _space_jacobian_and_product(space_screws, q)
    return J[0] if single else J


def _space_jacobian_and_product(space_screws: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
    """J_s (N, 6, n) and ``exp([S_1] q_1) ... exp([S_n] q_n)`` (N, 4, 4) (None for n = 0)."""
    n = len(space_screws)
    J = np.empty((len(q), 6, n))
    if n == 0:
        return J, None
    factors = exp_screws(space_screws, q)
    J[:, :, 0] = space_screws[0]
    T = factors[:, 0]
    for i in range(1, n):
        J[:, :, i] = _moved_screw(T, space_screws[i])
        T = T @ factors[:, i]
    return J, T


def space_jacobian_and_pose(space_screws: np.ndarray, home: np.ndarray, q) -> tuple[np.ndarray, np.ndarray]:
    """:func:`space_jacobian` and :func:`forward_kinematics_space` from one pass over the chain.

    Args:
        space_screws: (n, 6) screw axes in the world frame at zero joints.
        home: (4, 4) home pose ``M``.
        q: (n,) or (N, n).

    Returns:
        ``(J_s, T)``: (6, n) and (4, 4), or (N, 6, n) and (N, 4, 4).
    """
    space_screws = np.asarray(space_screws, dtype=float)
    q, single = _batch(q, len(space_screws))
    home = np.asarray(home, dtype=float)
    J, product = _space_jacobian_and_product(space_screws, q)
    T = np.repeat(home[None], len(q), axis=0) if product is None else product @ home
    return (J[0], T[0]) if single else (J, T)


def body_jacobian(body_screw_axes: np.ndarray, q) -> np.ndarray:
    """The body Jacobian: ``V_b = J_b(q) qdot``, rows (omega, v) in the end-effector frame.

    Column i is ``Ad_{(exp([B_{i+1}] q_{i+1}) ... exp([B_n] q_n))^-1} B_i``.

    Args:
        body_screw_axes: (n, 6) screw axes in the home end-effector frame.
        q: (n,) or (N, n).

    Returns:
        (6, n) or (N, 6, n).
    """
    body_screw_axes = np.asarray(body_screw_axes, dtype=float)
    n = len(body_screw_axes)
    q, single = _batch(q, n)
    J = np.empty((len(q), 6, n))
    if n:
        factors = exp_screws(-body_screw_axes, q)  # exp(-[B_i] q_i)
        J[:, :, n - 1] = body_screw_axes[n - 1]
        T = factors[:, n - 1]  # exp(-[B_n] q_n) ... exp(-[B_{i+1}] q_{i+1}), accumulated from the tip
        for i in range(n - 2, -1, -1):
            J[:, :, i] = _moved_screw(T, body_screw_axes[i])
            T = T @ factors[:, i]
    return J[0] if single else J


def position_jacobian(jacobian_space: np.ndarray, position: np.ndarray) -> np.ndarray:
    """The analytic Jacobian of a point, ``J_a = J_v - [p] J_w`` (eq 9), so ``pdot = J_a qdot``.

    Args:
        jacobian_space: (6, n) or (N, 6, n) space Jacobian, angular rows first.
        position: the point in the world frame, [m], (3,) or (N, 3).

    Returns:
        (3, n) or (N, 3, n): the velocity of the point in world axes per unit joint rate.
    """
    J = np.asarray(jacobian_space, dtype=float)
    return J[..., 3:, :] - skew(position) @ J[..., :3, :]


def body_poses(tree: RigidBodyTree, q_full) -> np.ndarray:
    """Poses of every body frame in the world by the tree recursion.

    Args:
        tree: the rigid-body tree.
        q_full: (nb,) or (N, nb) values of every joint of the tree.

    Returns:
        (nb, 4, 4) or (N, nb, 4, 4): ``transform_body_to_world`` for each body.
    """
    q, single = _batch(q_full, tree.size)
    out = np.empty((len(q), tree.size, 4, 4))
    local = tree.home_in_parent @ exp_screws(tree.screws, q)  # M_{p,i} exp([A_i] q_i), (N, nb, 4, 4)
    for i, parent in enumerate(tree.parents):
        out[:, i] = local[:, i] if parent < 0 else out[:, parent] @ local[:, i]
    return out[0] if single else out
