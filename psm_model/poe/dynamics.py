"""Recursive Newton-Euler dynamics on a rigid-body tree (Lynch & Park ch. 8; the report's eq 14-18).

All functions work on the **full** tree coordinates (one value per body of a
:class:`~psm_model.poe.tree.RigidBodyTree`) and on batches: ``q``, ``v``, ``a`` of shape
(N, nb) (or (nb,) for one sample) give (N, ...) results with no Python loop over samples;
the loops run over bodies only. Mimic coupling is applied by the caller
(:class:`psm_model.poe.model.PoeModel`: ``tau = G^T tau_full``, ``M = G^T M_full G``).

Forward pass, parents before children, with ``T_{i,p}`` the pose of the parent frame in {i}:

    T_{p,i} = M_{p,i} exp([A_i] q_i)
    V_i     = Ad_{T_{i,p}} V_p + A_i qdot_i
    Vdot_i  = Ad_{T_{i,p}} Vdot_p + [ad_{V_i}] A_i qdot_i + A_i qddot_i

starting from ``V_0 = 0`` and ``Vdot_0 = (0, -g)`` (gravity as an upward acceleration of the
root; ``g`` the gravity vector in the world frame). Backward pass, children before parents:

    F_i   = G_i Vdot_i - [ad_{V_i}]^T G_i V_i + sum over children c of Ad_{T_{c,i}}^T F_c
    tau_i = A_i . F_i

Twists are (omega, v) and wrenches (moment, force), angular first, in the body frames.

The mass matrix is not taken from RNE but assembled independently from the bodies' Jacobians,
``M(q) = sum_i J_i^T G_i J_i`` (Lynch & Park eq 8.53), with ``J_i`` the body Jacobian of body
i, so ``M a = rnea(q, 0, a) - g(q)`` is a check between two algorithms.
"""

from __future__ import annotations

import numpy as np

from psm_model.poe.lie import adjoint, cross, inverse_transform
from psm_model.poe.tree import RigidBodyTree


def _batch(x, n: int, name: str) -> tuple[np.ndarray, bool]:
    from psm_model._arrays import as_batch

    return as_batch(x, n, name)


def _rotate_t(R: np.ndarray, x: np.ndarray) -> np.ndarray:
    """R^T x for (N, 3, 3) and (N, 3)."""
    return np.einsum("nji,nj->ni", R, x)


def _rotate(R: np.ndarray, x: np.ndarray) -> np.ndarray:
    """R x for (N, 3, 3) and (N, 3)."""
    return np.einsum("nij,nj->ni", R, x)


def joint_transforms(tree: RigidBodyTree, q_full: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rotations and translations of ``T_{p,i}(q) = M_{p,i} exp([A_i] q_i)`` for every body.

    Args:
        tree: the rigid-body tree.
        q_full: (N, nb) joint values.

    Returns:
        ``R`` of shape (nb, N, 3, 3) and ``p`` of shape (nb, N, 3): body i's frame in its
        parent's frame.
    """
    count = len(q_full)
    nb = tree.size
    R = np.empty((nb, count, 3, 3))
    p = np.empty((nb, count, 3))
    for i in range(nb):
        home = tree.home_in_parent[i]
        omega, lin = tree.screws[i, :3], tree.screws[i, 3:]
        theta = q_full[:, i]
        if not np.any(omega):  # prismatic: exp = (I, lin theta)
            R[i] = home[:3, :3]
            p[i] = home[:3, 3] + np.outer(theta, home[:3, :3] @ lin)
            continue
        # Rodrigues on the home-rotated axis: R_M exp([w] t) = (I + s [w'] + (1 - c) [w']^2) R_M, w' = R_M w
        s = np.sin(theta)[:, None, None]
        c1 = (1.0 - np.cos(theta))[:, None, None]
        W = _skew3(omega)
        W2 = W @ W
        rot = np.eye(3) + s * W + c1 * W2  # (N, 3, 3)
        R[i] = home[:3, :3] @ rot
        if np.any(lin):
            trans = (theta[:, None] * lin + c1[:, :, 0] * (W @ lin) + (theta[:, None] - s[:, :, 0]) * (W2 @ lin))
            p[i] = home[:3, 3] + trans @ home[:3, :3].T
        else:
            p[i] = home[:3, 3]
    return R, p


def _skew3(w: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def _forward_pass(tree, R, p, v, a, gravity):
    """Body twists and accelerations (angular, linear halves), each a list of (N, 3) arrays."""
    count = v.shape[0]
    nb = tree.size
    w_list, vl_list, dw_list, dv_list = [None] * nb, [None] * nb, [None] * nb, [None] * nb
    zero = np.zeros((count, 3))
    root_dv = np.broadcast_to(-np.asarray(gravity, dtype=float), (count, 3))
    for i, parent in enumerate(tree.parents):
        Ri, pi = R[i], p[i]
        A_w, A_v = tree.screws[i, :3], tree.screws[i, 3:]
        qd = v[:, i : i + 1]
        qdd = a[:, i : i + 1]
        if parent < 0:
            # the root is still: Ad_{T_{i,0}} V_0 = 0; Vdot_0 = (0, -g)
            w = zero + A_w * qd
            vl = A_v * qd
            dw = A_w * qdd
            dv = _rotate_t(Ri, root_dv) + A_v * qdd
            # [ad_V] A qd with V = A qd is zero
        else:
            wp, vp, dwp, dvp = w_list[parent], vl_list[parent], dw_list[parent], dv_list[parent]
            # Ad_{T_{i,p}} (w, v) = (R^T w, R^T (v + w x p))
            w_in = _rotate_t(Ri, wp)
            v_in = _rotate_t(Ri, vp + cross(wp, pi))
            dw_in = _rotate_t(Ri, dwp)
            dv_in = _rotate_t(Ri, dvp + cross(dwp, pi))
            w = w_in + A_w * qd
            vl = v_in + A_v * qd
            # [ad_V] (A qd) = (w x A_w qd, v x A_w qd + w x A_v qd); V x V = 0 so use V_in
            Aw_qd = A_w * qd
            Av_qd = A_v * qd
            dw = dw_in + cross(w_in, Aw_qd) + A_w * qdd
            dv = dv_in + cross(v_in, Aw_qd) + cross(w_in, Av_qd) + A_v * qdd
        w_list[i], vl_list[i], dw_list[i], dv_list[i] = w, vl, dw, dv
    return w_list, vl_list, dw_list, dv_list


def inverse_dynamics(tree: RigidBodyTree, q_full, v_full, a_full, gravity) -> np.ndarray:
    """Joint efforts of the full tree by recursive Newton-Euler, tau = M(q) a + C(q, v) v + g(q).

    Args:
        tree: the rigid-body tree.
        q_full: joint positions (nb,) or (N, nb), [rad] / [m].
        v_full: joint velocities, same shape, [rad/s] / [m/s].
        a_full: joint accelerations, same shape, [rad/s^2] / [m/s^2].
        gravity: gravity vector in the world frame, [m/s^2], (3,).

    Returns:
        (nb,) or (N, nb) efforts, [N m] for revolute and [N] for prismatic joints.
    """
    q, single = _batch(q_full, tree.size, "q")
    v, _ = _batch(v_full, tree.size, "v")
    a, _ = _batch(a_full, tree.size, "a")
    R, p = joint_transforms(tree, q)
    tau = _rnea(tree, R, p, v, a, gravity)
    return tau[0] if single else tau


def _rnea(tree, R, p, v, a, gravity):
    w_list, vl_list, dw_list, dv_list = _forward_pass(tree, R, p, v, a, gravity)
    nb = tree.size
    count = v.shape[0]
    moments = [None] * nb
    forces = [None] * nb
    tau = np.empty((count, nb))
    for i in range(nb - 1, -1, -1):
        G = tree.inertias[i]
        w, vl, dw, dv = w_list[i], vl_list[i], dw_list[i], dv_list[i]
        # momentum P = G V and G Vdot, angular blocks first
        Pw = w @ G[:3, :3].T + vl @ G[:3, 3:].T
        Pv = w @ G[3:, :3].T + vl @ G[3:, 3:].T
        # F = G Vdot - ad_V^T P,  -ad_V^T (Pw, Pv) = (w x Pw + v x Pv, w x Pv)
        m = dw @ G[:3, :3].T + dv @ G[:3, 3:].T + cross(w, Pw) + cross(vl, Pv)
        f = dw @ G[3:, :3].T + dv @ G[3:, 3:].T + cross(w, Pv)
        if moments[i] is not None:
            m = m + moments[i]
            f = f + forces[i]
        tau[:, i] = m @ tree.screws[i, :3] + f @ tree.screws[i, 3:]
        parent = tree.parents[i]
        if parent >= 0:
            # Ad_{T_{i,p}}^T F_i in the parent frame: f' = R f, m' = R m + p x f'
            f_parent = _rotate(R[i], f)
            m_parent = _rotate(R[i], m) + cross(p[i], f_parent)
            if moments[parent] is None:
                moments[parent], forces[parent] = m_parent, f_parent
            else:
                moments[parent] = moments[parent] + m_parent
                forces[parent] = forces[parent] + f_parent
    return tau


def body_jacobians(tree: RigidBodyTree, q_full) -> np.ndarray:
    """Body Jacobians of every body frame in the full coordinates.

    Args:
        tree: the rigid-body tree.
        q_full: (N, nb).

    Returns:
        (N, nb, 6, nb): ``J[:, i]`` maps joint rates to body i's twist in {i} (angular first);
        columns of joints that do not move body i are zero.
    """
    from psm_model.poe.kinematics import body_poses

    q = np.asarray(q_full, dtype=float)
    poses = body_poses(tree, q)  # (N, nb, 4, 4)
    Ad_world = adjoint(poses)  # (N, nb, 6, 6)
    columns = np.einsum("nkij,kj->nik", Ad_world, tree.screws)  # space screws S_k(q): (N, 6, nb)
    Ad_inv = adjoint(inverse_transform(poses))  # (N, nb, 6, 6)
    J = np.einsum("nbij,njk->nbik", Ad_inv, columns)
    return J * tree.support_mask[None, :, None, :]


def mass_matrix(tree: RigidBodyTree, q_full) -> np.ndarray:
    """Joint-space inertia of the full tree, ``M = sum_i J_i^T G_i J_i``.

    Args:
        tree: the rigid-body tree.
        q_full: (nb,) or (N, nb).

    Returns:
        (nb, nb) or (N, nb, nb), symmetric.
    """
    q, single = _batch(q_full, tree.size, "q")
    J = body_jacobians(tree, q)
    M = np.einsum("nbji,bjk,nbkl->nil", J, tree.inertias, J, optimize=True)
    M = 0.5 * (M + np.swapaxes(M, -1, -2))
    return M[0] if single else M


def kinetic_energy(tree: RigidBodyTree, q_full, v_full) -> np.ndarray:
    """``sum_i 1/2 V_i^T G_i V_i`` from the forward pass's body twists, [J].

    Args:
        tree: the rigid-body tree.
        q_full: (nb,) or (N, nb).
        v_full: same shape.

    Returns:
        A float or an (N,) array.
    """
    q, single = _batch(q_full, tree.size, "q")
    v, _ = _batch(v_full, tree.size, "v")
    R, p = joint_transforms(tree, q)
    zeros = np.zeros_like(v)
    w_list, vl_list, _, _ = _forward_pass(tree, R, p, v, zeros, np.zeros(3))
    energy = np.zeros(len(q))
    for i in range(tree.size):
        V = np.concatenate([w_list[i], vl_list[i]], axis=1)
        energy += 0.5 * np.einsum("ni,ij,nj->n", V, tree.inertias[i], V)
    return float(energy[0]) if single else energy


def potential_energy(tree: RigidBodyTree, q_full, gravity) -> np.ndarray:
    """Gravitational potential energy ``-sum_i m_i g . c_i`` (c_i the centre of mass in the world), [J].

    Args:
        tree: the rigid-body tree.
        q_full: (nb,) or (N, nb).
        gravity: gravity vector in the world frame, [m/s^2].

    Returns:
        A float or an (N,) array.
    """
    from psm_model.poe.kinematics import body_poses

    q, single = _batch(q_full, tree.size, "q")
    poses = body_poses(tree, q)
    masses = tree.inertias[:, 5, 5]
    # the lower-left block of G is -m [c]: m c = (G[4, 2], G[5, 0], G[3, 1])
    first_moments = np.stack([tree.inertias[:, 4, 2], tree.inertias[:, 5, 0], tree.inertias[:, 3, 1]], axis=1)
    com_world = np.einsum("nbij,bj->nbi", poses[..., :3, :3], first_moments) + masses[None, :, None] * poses[..., :3, 3]
    energy = -com_world @ np.asarray(gravity, dtype=float)
    energy = energy.sum(axis=1)
    return float(energy[0]) if single else energy
