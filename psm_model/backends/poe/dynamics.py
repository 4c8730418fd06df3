"""Recursive Newton-Euler dynamics on a rigid-body tree (Lynch & Park ch. 8; the report's eq 14-18).

All functions work on the **full** tree coordinates (one value per body of a
:class:`~psm_model.backends.poe.tree.RigidBodyTree`) and on batches: ``q``, ``v``, ``a`` of shape
(N, nb) (or (nb,) for one sample) give (N, ...) results with no Python loop over samples;
the loops run over bodies only. Mimic coupling is applied by the caller
(:class:`psm_model.backends.poe.model.PoeModel`: ``tau = G^T tau_full``, ``M = G^T M_full G``).

Forward pass, parents before children, with ``T_{i,p}`` the pose of the parent frame in {i}:

    T_{p,i} = M_{p,i} exp([A_i] q_i)
    V_i     = Ad_{T_{i,p}} V_p + A_i qdot_i
    Vdot_i  = Ad_{T_{i,p}} Vdot_p + [ad_{V_i}] A_i qdot_i + A_i qddot_i

starting from ``V_0 = 0`` and ``Vdot_0 = (0, -g)`` (gravity as an upward acceleration of the
root; ``g`` the gravity vector in the world frame). Backward pass, children before parents:

    F_i   = G_i Vdot_i - [ad_{V_i}]^T G_i V_i + sum over children c of Ad_{T_{c,i}}^T F_c
    tau_i = A_i . F_i

Twists are (omega, v) and wrenches (moment, force), angular first, in the body frames. The
adjoints are applied without forming 6 x 6 matrices: ``Ad_{T_{i,p}} (w, v) = (R^T w,
R^T (v + w x p))`` and ``Ad_{T_{i,p}}^T (m, f) = (R m + p x R f, R f)`` for ``T_{p,i} = (R, p)``.

The mass matrix is not taken from RNE but assembled separately, as
``M = sum_i J_i^T G_i J_i`` (Lynch & Park eq 8.53) evaluated in the world frame: with
``S_k(q)`` the space screw of joint k (a column of the space Jacobian) and ``Ic_j`` the world
inertia of body j and everything it carries, ``M[j, k] = S_j^T Ic_j S_k`` for every joint k
that supports j. So ``M a = rnea(q, 0, a) - g(q)`` is a check between two algorithms.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from psm_model._arrays import as_batch
from psm_model.lie import ad, skew
from psm_model.backends.poe.tree import RigidBodyTree


# Inside this module, batches are stored component-first for speed: a 3-vector per sample is a
# (3, N) array, a 6-vector (6, N), a rotation (3, 3, N); every operation is then elementwise on
# contiguous length-N rows, or a product with a constant 6 x 6 matrix.


def _rotate(R: np.ndarray, x: np.ndarray) -> np.ndarray:
    """R x for R (3, 3, N) and x (..., 3, N)."""
    return np.einsum("ijn,...jn->...in", R, x)


def _rotate_t(R: np.ndarray, x: np.ndarray) -> np.ndarray:
    """R^T x for R (3, 3, N) and x (..., 3, N)."""
    return np.einsum("jin,...jn->...in", R, x)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b for (..., 3, N) arrays (broadcasting)."""
    a0, a1, a2 = a[..., 0:1, :], a[..., 1:2, :], a[..., 2:3, :]
    b0, b1, b2 = b[..., 0:1, :], b[..., 1:2, :], b[..., 2:3, :]
    return np.concatenate([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-2)


#: Batches are processed in chunks of this many samples, so the working arrays stay in cache.
CHUNK = 2048


@dataclass(frozen=True)
class _BodyConstants:
    """What the passes need of one body, computed once per tree."""

    prismatic: bool
    home_R: np.ndarray  # R of M_{p,i}, (3, 3, 1)
    home_p: np.ndarray  # p of M_{p,i}, (3, 1)
    R_W: np.ndarray  # R_M [w], (3, 3, 1)
    R_W2: np.ndarray  # R_M [w]^2, (3, 3, 1)
    lin_terms: tuple[np.ndarray, np.ndarray, np.ndarray] | None  # R_M v, R_M [w] v, R_M [w]^2 v, each (3, 1)
    constant_p: bool  # p of T_{p,i} does not depend on q
    minus_skew_p: np.ndarray  # -[p] for a constant p, so that w x p = -[p] w
    screw: np.ndarray  # A_i, (6,)
    screw_terms: tuple[tuple[int, float], ...]  # the non-zero components of A_i, for tau_i = A_i . F_i
    screw_column: np.ndarray  # A_i, (6, 1)
    bracket: np.ndarray  # -[ad_{A_i}], (6, 6): [ad_V] A = -[ad_A] V


@lru_cache(maxsize=64)
def _constants(tree: RigidBodyTree) -> tuple[_BodyConstants, ...]:
    out = []
    for i in range(tree.size):
        home_R, home_p = tree.home_in_parent[i, :3, :3], tree.home_in_parent[i, :3, 3]
        omega, lin = tree.screws[i, :3], tree.screws[i, 3:]
        prismatic = not np.any(omega)
        W = skew(omega)
        W2 = W @ W
        lin_terms = None
        if prismatic or np.any(lin):
            lin_terms = ((home_R @ lin)[:, None], (home_R @ W @ lin)[:, None], (home_R @ W2 @ lin)[:, None])
        out.append(_BodyConstants(
            prismatic=prismatic,
            home_R=home_R[:, :, None].copy(),
            home_p=home_p[:, None].copy(),
            R_W=(home_R @ W)[:, :, None],
            R_W2=(home_R @ W2)[:, :, None],
            lin_terms=lin_terms,
            constant_p=lin_terms is None,
            minus_skew_p=-skew(home_p),
            screw=tree.screws[i].copy(),
            screw_terms=tuple((int(k), float(tree.screws[i, k])) for k in np.flatnonzero(tree.screws[i]))
            or ((0, 0.0),),
            screw_column=tree.screws[i][:, None].copy(),
            bracket=-ad(tree.screws[i]),
        ))
    return tuple(out)


class _Motion:
    """Per-body joint transforms ``T_{p,i}(q) = M_{p,i} exp([A_i] q_i)`` of one batch, component-first."""

    def __init__(self, tree: RigidBodyTree, q: np.ndarray):
        count, nb = q.shape
        self.constants = _constants(tree)
        self.rotation = np.empty((nb, 3, 3, count))  # R of T_{p,i}
        self.translation = np.empty((nb, 3, count))  # p of T_{p,i}
        angles = np.ascontiguousarray(q.T)
        sin, cos = np.sin(angles), np.cos(angles)
        for i, body in enumerate(self.constants):
            theta = angles[i]
            if body.prismatic:  # exp = (I, v theta)
                self.rotation[i] = body.home_R
                np.add(body.home_p, body.lin_terms[0] * theta, out=self.translation[i])
                continue
            s = sin[i]
            c1 = 1.0 - cos[i]
            # R_M exp([w] t) = R_M + s R_M [w] + (1 - c) R_M [w]^2  (eq 2)
            np.add(body.home_R + body.R_W * s, body.R_W2 * c1, out=self.rotation[i])
            if body.lin_terms is None:
                self.translation[i] = body.home_p
            else:  # a screw off the frame origin (eq 4)
                Rv, RWv, RW2v = body.lin_terms
                self.translation[i] = body.home_p + Rv * theta + RWv * c1 + RW2v * (theta - s)


def _forward_pass(tree: RigidBodyTree, motion: _Motion, v, a, gravity):
    """Body twists and accelerations, (nb, 6, N) each; v and a are (nb, N)."""
    count = v.shape[1]
    nb = tree.size
    state = np.empty((nb, 2, 6, count))  # [body, twist / its rate, component, sample]
    V = state[:, 0]
    dV = state[:, 1]
    minus_gravity = -np.asarray(gravity, dtype=float)[:, None]
    for i, parent in enumerate(tree.parents):
        body = motion.constants[i]
        A = body.screw_column
        qd = v[i]
        qdd = a[i]
        R = motion.rotation[i]
        if parent < 0:
            # the root does not move: V_in = 0, Vdot_in = Ad_{T_{i,0}} (0, -g) = (0, R^T (-g)),
            # and [ad_V] A qd = 0 for V = A qd
            np.multiply(A, qd, out=V[i])
            np.multiply(A, qdd, out=dV[i])
            dV[i, 3:] += R[0] * minus_gravity[0] + R[1] * minus_gravity[1] + R[2] * minus_gravity[2]
            continue
        # Ad_{T_{i,p}} (w, v) = (R^T w, R^T (v + w x p)), for the twist and its rate at once
        parents = state[parent].reshape(2, 2, 3, count).copy()  # [twist / rate, angular / linear]
        if body.constant_p:
            parents[:, 1] += body.minus_skew_p @ parents[:, 0]
        else:
            parents[:, 1] += _cross(parents[:, 0], motion.translation[i])
        moved = _rotate_t(R, parents).reshape(2, 6, count)
        np.add(moved[0], A * qd, out=V[i])
        # [ad_{V_i}] A qd = [ad_{V_in}] A qd = -[ad_A] V_in qd  (the bracket of A with itself is zero)
        np.add(moved[1], (body.bracket @ moved[0]) * qd + A * qdd, out=dV[i])
    return V, dV


_W_V_W = [0, 1, 0]  # (w, v, w) out of a twist seen as (2, 3, N)
_PW_PV_PV = [0, 1, 1]  # (Pw, Pv, Pv) out of a momentum


def _backward_pass(tree: RigidBodyTree, motion: _Motion, V, dV) -> np.ndarray:
    nb = tree.size
    count = V.shape[2]
    wrench = np.zeros((nb, 6, count))  # children's wrenches, summed, in each body frame
    tau = np.empty((nb, count))
    for i in range(nb - 1, -1, -1):
        body = motion.constants[i]
        G = tree.inertias[i]
        momentum = G @ V[i]
        # F = G Vdot - [ad_V]^T G V + children,  -[ad_V]^T (Pw, Pv) = (w x Pw + v x Pv, w x Pv)
        products = _cross(V[i].reshape(2, 3, count)[_W_V_W], momentum.reshape(2, 3, count)[_PW_PV_PV])
        F = wrench[i]
        F += G @ dV[i]
        F[:3] += products[0] + products[1]
        F[3:] += products[2]
        # A_i . F_i over A_i's non-zero components: a (6,) @ (6, N) product would be a BLAS
        # call big enough to start OpenBLAS's threads
        (k, component), rest = body.screw_terms[0], body.screw_terms[1:]
        np.multiply(F[k], component, out=tau[i])
        for k, component in rest:
            tau[i] += F[k] * component
        parent = tree.parents[i]
        if parent >= 0:
            # Ad_{T_{i,p}}^T F_i, the wrench in the parent frame: f' = R f, m' = R m + p x f'
            moved = _rotate(motion.rotation[i], F.reshape(2, 3, count))
            if body.constant_p:
                moved[0] -= body.minus_skew_p @ moved[1]
            else:
                moved[0] += _cross(motion.translation[i], moved[1])
            wrench[parent] += moved.reshape(6, count)
    return tau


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
    q, single = as_batch(q_full, tree.size, "q")
    v, _ = as_batch(v_full, tree.size, "v")
    a, _ = as_batch(a_full, tree.size, "a")
    tau = np.empty_like(q)
    for start in range(0, len(q), CHUNK):
        part = slice(start, start + CHUNK)
        motion = _Motion(tree, q[part])
        V, dV = _forward_pass(tree, motion, np.ascontiguousarray(v[part].T), np.ascontiguousarray(a[part].T), gravity)
        tau[part] = _backward_pass(tree, motion, V, dV).T
    return tau[0] if single else tau


def _world_poses(tree: RigidBodyTree, motion: _Motion) -> tuple[np.ndarray, np.ndarray]:
    """World rotations (nb, 3, 3, N) and positions (nb, 3, N) of the body frames."""
    R = np.empty_like(motion.rotation)
    p = np.empty_like(motion.translation)
    for i, parent in enumerate(tree.parents):
        if parent < 0:
            R[i], p[i] = motion.rotation[i], motion.translation[i]
        else:
            np.einsum("ijn,jkn->ikn", R[parent], motion.rotation[i], out=R[i])
            np.add(p[parent], _rotate(R[parent], motion.translation[i]), out=p[i])
    return R, p


@lru_cache(maxsize=64)
def _body_parameters(tree: RigidBodyTree):
    """Mass (nb,), centre of mass in the body frame (nb, 3) and inertia about it (nb, 3, 3)."""
    G = tree.inertias
    mass = G[:, 5, 5]
    first_moment = np.stack([G[:, 4, 2], G[:, 5, 0], G[:, 3, 1]], axis=1)  # G[3:, :3] = -m [c]
    com = np.divide(first_moment, mass[:, None], out=np.zeros_like(first_moment), where=mass[:, None] > 0)
    C = skew(com)
    inertia_at_com = G[:, :3, :3] + mass[:, None, None] * (C @ C)  # I_o = I_c - m [c]^2
    return mass, com, inertia_at_com


def mass_matrix(tree: RigidBodyTree, q_full) -> np.ndarray:
    """Joint-space inertia of the full tree, ``M = sum_i J_i^T G_i J_i`` (see the module docstring).

    Args:
        tree: the rigid-body tree.
        q_full: (nb,) or (N, nb).

    Returns:
        (nb, nb) or (N, nb, nb) [kg m^2] / [kg m] / [kg].
    """
    q, single = as_batch(q_full, tree.size, "q")
    M = np.empty((len(q), tree.size, tree.size))
    for start in range(0, len(q), CHUNK):
        part = slice(start, start + CHUNK)
        M[part] = _mass_matrix(tree, q[part])
    return M[0] if single else M


def _mass_matrix(tree: RigidBodyTree, q: np.ndarray) -> np.ndarray:
    nb = tree.size
    R, p = _world_poses(tree, _Motion(tree, q))
    mass, com, inertia_at_com = _body_parameters(tree)
    # each body's spatial inertia in the world frame as (mass m, first moment h = m c_w,
    # rotational inertia about the world origin I_o = R I_c R^T - m [c_w]^2), all bodies at once
    c_world = np.einsum("bijn,bj->bin", R, com) + p
    h = mass[:, None, None] * c_world
    I_o = np.einsum("bikn,blkn->biln", np.einsum("bijn,bjk->bikn", R, inertia_at_com), R)
    squared = np.einsum("bin,bin->bn", c_world, c_world)
    I_o += mass[:, None, None, None] * (squared[:, None, None, :] * np.eye(3)[None, :, :, None]
                                        - c_world[:, :, None, :] * c_world[:, None, :, :])
    # composite inertias: each body plus everything it carries
    comp_m = np.broadcast_to(mass[:, None], (nb, q.shape[0])).copy()
    for i in range(nb - 1, -1, -1):
        parent = tree.parents[i]
        if parent >= 0:
            comp_m[parent] += comp_m[i]
            h[parent] += h[i]
            I_o[parent] += I_o[i]
    # the space screws S_k(q) = Ad_{T_k} A_k = (R w, p x R w + R v)
    w = np.einsum("bijn,bj->bin", R, tree.screws[:, :3])
    v = _cross(p, w) + np.einsum("bijn,bj->bin", R, tree.screws[:, 3:])
    # Ic_j S_j = (I_o w + h x v, m v - h x w)
    F_w = np.einsum("bijn,bjn->bin", I_o, w) + _cross(h, v)
    F_v = comp_m[:, None, :] * v - _cross(h, w)
    # [j, k] = S_k . Ic_j S_j for every k supporting j; the rest follows by symmetry
    pairs = np.einsum("jin,kin->njk", F_w, w) + np.einsum("jin,kin->njk", F_v, v)
    lower = np.where(tree.support_mask, pairs, 0.0)
    return lower + np.swapaxes(lower, 1, 2) - lower * np.eye(nb)


def kinetic_energy(tree: RigidBodyTree, q_full, v_full) -> np.ndarray:
    """``sum_i 1/2 V_i^T G_i V_i`` from the forward pass's body twists, [J].

    Args:
        tree: the rigid-body tree.
        q_full: (nb,) or (N, nb).
        v_full: same shape.

    Returns:
        A float or an (N,) array.
    """
    q, single = as_batch(q_full, tree.size, "q")
    v, _ = as_batch(v_full, tree.size, "v")
    motion = _Motion(tree, q)
    rates = np.ascontiguousarray(v.T)
    V, _ = _forward_pass(tree, motion, rates, np.zeros_like(rates), np.zeros(3))
    energy = 0.5 * np.einsum("bin,bij,bjn->n", V, tree.inertias, V)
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
    q, single = as_batch(q_full, tree.size, "q")
    R, p = _world_poses(tree, _Motion(tree, q))
    mass, com, _ = _body_parameters(tree)
    energy = np.zeros(len(q))
    gravity = np.asarray(gravity, dtype=float)
    for i in range(tree.size):
        c_world = _rotate(R[i], com[i][:, None]) + p[i]  # (3, N)
        energy -= mass[i] * (gravity @ c_world)
    return float(energy[0]) if single else energy


def coriolis_matrix(tree: RigidBodyTree, q_full, v_full) -> np.ndarray:
    """A Coriolis matrix of the full tree with ``C v = h(q, v) - g(q)`` and ``dM/dt - 2 C`` skew.

    In the world frame, with ``S_k(q)`` the space screw of joint k, ``V_i = sum S_k v_k`` the
    space twist of body i (k over the joints supporting i), ``I_i(q)`` its world spatial inertia
    and ``J_i`` its space Jacobian (columns ``S_k``):

        C = sum_i J_i^T (I_i dJ_i/dt - [ad_{V_i}]^T I_i J_i),   dS_k/dt = [ad_{V_k}] S_k

    ``C v`` is the Newton-Euler bias ``sum J_i^T (I_i dJ_i/dt v - ad_{V_i}^T I_i V_i)``, and
    with ``dI_i/dt = -ad^T I - I ad``, ``dM/dt - 2C = sum (dJ^T I J - J^T I dJ) +
    J^T (ad^T I - I ad) J`` is skew-symmetric. Independent of Pinocchio's algorithm (a
    Coriolis matrix is not unique; both satisfy these two properties).

    Args:
        tree: the rigid-body tree.
        q_full: (nb,) or (N, nb) joint values.
        v_full: the same shape, joint velocities.

    Returns:
        (nb, nb) or (N, nb, nb), [kg m^2/s] (units of effort per unit of velocity).
    """
    from psm_model.backends.poe.kinematics import body_poses
    from psm_model.lie import adjoint, inverse_transform

    q, single = as_batch(q_full, tree.size, "q")
    v, _ = as_batch(v_full, tree.size, "v")
    T = body_poses(tree, q)                                           # (N, nb, 4, 4)
    S = np.einsum("nbij,bj->nbi", adjoint(T), tree.screws)           # space screws (N, nb, 6)
    X = adjoint(inverse_transform(T))                                 # world -> body twists
    inertia = np.einsum("nbji,bjk,nbkl->nbil", X, tree.inertias, X)  # world inertias (N, nb, 6, 6)
    V = np.zeros_like(S)
    for i, parent in enumerate(tree.parents):
        V[:, i] = S[:, i] * v[:, i, None] + (V[:, parent] if parent >= 0 else 0.0)
    adV = ad(V)                                                       # (N, nb, 6, 6)
    dS = np.einsum("nbij,nbj->nbi", adV, S)
    C = np.zeros((len(q), tree.size, tree.size))
    for i, support in enumerate(tree.supports):
        k = np.asarray(support, dtype=int)
        J, dJ = S[:, k], dS[:, k]                                     # (N, m, 6)
        I_i = inertia[:, i]
        inner = (np.einsum("nij,nkj->nik", I_i, dJ)
                 - np.einsum("nji,njl,nkl->nik", adV[:, i], I_i, J))  # (N, 6, m)
        C[:, k[:, None], k[None, :]] += np.einsum("nki,nil->nkl", J, inner)
    return C[0] if single else C
