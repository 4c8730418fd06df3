"""The hand-written model (the ``poe`` backend): a URDF's tree, its mimic coupling, gravity.

:class:`PoeModel` offers the same quantities as the Pinocchio-backed
:class:`psm_model.model.PsmModel`, computed by :mod:`psm_model.poe.kinematics` and
:mod:`psm_model.poe.dynamics` on the tree that :mod:`psm_model.poe.from_urdf` builds with
yourdfpy. Every method takes one sample ((nq,) arrays) or a batch ((N, nq) arrays, sample
index first) and returns one result or N results; there is no Python loop over samples.

Conventions: SI units; joint order :attr:`PoeModel.joint_names` (for the PSM: yaw, pitch,
insertion, roll, wrist_pitch, wrist_yaw, jaw, as in Pinocchio); the world frame is the URDF
root (``rcm_link`` for the PSM) and gravity a vector in it; twists, wrenches and Jacobian rows
are **angular first** (Lynch & Park). Pinocchio's frame Jacobians are linear first:

    pinocchio WORLD               = swap_jacobian_rows(space_jacobian(q, link))
    pinocchio LOCAL               = swap_jacobian_rows(body_jacobian(q, link))
    pinocchio LOCAL_WORLD_ALIGNED = [position_jacobian(q, link); space_jacobian(q, link)[:3]]

and :meth:`PoeModel.frame_jacobian` returns them in Pinocchio's layout directly.

Mimic coupling (the PSM's parallelogram): ``q_full = G q + b``, ``v_full = G v``,
``a_full = G a``, ``tau = G^T tau_full``, ``M = G^T M_full G``, ``J = J_full G``. The
configurations, rates and efforts go through :class:`psm_model.poe.coupling.IndexCoupling`
(indexing, no BLAS: a batch's (N, nq) x (nq, nb) products would start OpenBLAS threads).
"""

from __future__ import annotations

import functools
import os
from functools import cached_property
from pathlib import Path

import numpy as np

from psm_model._arrays import as_batches, as_vector, finite_result
from psm_model.constants import DEFAULT_GRAVITY, TIP_FRAME
from psm_model.errors import InvalidChoiceError, UnknownFrameError, UnknownJointError
from psm_model.mimic import MimicMap
from psm_model.poe import dynamics, kinematics
from psm_model.poe.coupling import IndexCoupling
from psm_model.poe.from_urdf import UrdfTree, build_tree, load_urdf
from psm_model.poe.lie import adjoint, inverse_transform, swap_jacobian_rows
from psm_model.poe.tree import RigidBodyTree

from psm_model.robot_model import JACOBIAN_REFERENCES as REFERENCES


def _finite_efforts(method):
    """Run a dynamics method with numpy's overflow warnings off and refuse a non-finite result
    (finite but huge rates overflow; the caller gets an InvalidValueError, not NaN)."""

    @functools.wraps(method)
    def wrapper(self, *args):
        with np.errstate(over="ignore", invalid="ignore"):
            out = method(self, *args)
        return finite_result(np.asarray(out, dtype=float), method.__name__.replace("_", " ") + " results")

    return wrapper


class PoeModel:
    """Product-of-exponentials kinematics and recursive Newton-Euler dynamics of a URDF.

    Build one with :meth:`from_variant` (the packaged PSM) or :meth:`from_urdf` (any URDF
    with revolute, continuous, prismatic, fixed and mimic joints).

    Attributes:
        urdf_tree: the parsed tree and its bookkeeping.
        prefix: link and joint name prefix (names are accepted with or without it).
        source: where the model came from (a path).
    """

    backend = "poe"

    def __init__(self, urdf_tree: UrdfTree, gravity=DEFAULT_GRAVITY, prefix: str = ""):
        self.urdf_tree = urdf_tree
        self.prefix = prefix
        self.source = urdf_tree.source
        self.gravity = gravity
        self._chains: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_urdf(cls, path: str | os.PathLike, gravity=DEFAULT_GRAVITY, prefix: str = "") -> "PoeModel":
        """Parse a URDF file with yourdfpy and build the model.

        Args:
            path: the URDF file.
            gravity: gravity vector in the URDF's root frame, [m/s^2].
            prefix: a link and joint name prefix to accept in names (e.g. ``"PSM1_"``).

        Raises:
            DescriptionError: the file cannot be read, or its tree is not supported.
        """
        path = Path(path)
        return cls(build_tree(load_urdf(path), source=str(path)), gravity=gravity, prefix=prefix)

    @classmethod
    def from_variant(cls, model: str = "full", tool: str | int = "400006", params=None, prefix: str = "",
                     gravity=DEFAULT_GRAVITY, arm: str = "classic") -> "PoeModel":
        """Build the packaged PSM (rendered by :func:`psm_model.description.urdf_path`).

        Args:
            model: ``"full"`` (parallelogram as mimic joints) or ``"simplified"``.
            tool: a catalogued instrument part (``psm_model.TOOLS``; default ``"400006"``).
            params: inertial parameter set, by name or YAML path (default
                :data:`psm_model.constants.DEFAULT_PARAMETER_SET`, the identified arm).
            prefix: link and joint name prefix.
            gravity: gravity vector in rcm_link, [m/s^2].
            arm: ``"classic"`` (default) or ``"si"``.
        """
        from psm_model.description import urdf_path

        return cls.from_urdf(urdf_path(model, tool, prefix, params, arm), gravity=gravity, prefix=prefix)

    # ------------------------------------------------------------------ names and sizes
    @property
    def tree(self) -> RigidBodyTree:
        """The full tree (one body per movable joint, mimics included)."""
        return self.urdf_tree.tree

    @property
    def mimic_map(self) -> MimicMap:
        """G and b of ``q_full = G q + b``."""
        return self.urdf_tree.coupling

    @property
    def nq(self) -> int:
        """Number of actuated joints."""
        return len(self.mimic_map.joint_names)

    @property
    def nv(self) -> int:
        """Number of actuated joint velocities (= nq)."""
        return self.nq

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Actuated joint names in configuration order."""
        return self.mimic_map.joint_names

    @cached_property
    def joint_units(self) -> tuple[str, ...]:
        """Each actuated joint's position unit: ``"rad"`` or ``"m"`` (prismatic)."""
        kind = dict(zip(self.mimic_map.full_joint_names, self.urdf_tree.joint_types))
        return tuple("m" if kind[name] == "prismatic" else "rad" for name in self.joint_names)

    @property
    def full_joint_names(self) -> tuple[str, ...]:
        """Every movable joint (mimics included), in the full tree's order."""
        return self.mimic_map.full_joint_names

    @cached_property
    def link_names(self) -> tuple[str, ...]:
        """Every URDF link."""
        return tuple(self.urdf_tree.attachments)

    @property
    def lower_limits(self) -> np.ndarray:
        """Lower limits of the actuated joints, [rad] / [m] (continuous joints: -pi)."""
        return self.urdf_tree.lower_limits.copy()

    @property
    def upper_limits(self) -> np.ndarray:
        """Upper limits of the actuated joints (continuous joints: +pi)."""
        return self.urdf_tree.upper_limits.copy()

    @property
    def gravity(self) -> np.ndarray:
        """Gravity in the world frame, [m/s^2], shape (3,)."""
        return self._gravity.copy()

    @gravity.setter
    def gravity(self, value) -> None:
        self._gravity = as_vector(value, 3, "gravity")

    def within_limits(self, q, tolerance: float = 0.0):
        """Whether each configuration is inside the limits widened by ``tolerance``: a bool or (N,) bools."""
        (qb,), single = self._inputs((q, "q"))
        inside = np.all((qb >= self.lower_limits - tolerance) & (qb <= self.upper_limits + tolerance), axis=1)
        return bool(inside[0]) if single else inside

    def random_configuration(self, rng: np.random.Generator, size: int | None = None) -> np.ndarray:
        """Uniform samples within the joint limits: (nq,) or (size, nq)."""
        shape = (self.nq,) if size is None else (size, self.nq)
        return rng.uniform(self.lower_limits, self.upper_limits, size=shape)

    def _link(self, name: str) -> str:
        for candidate in (name, self.prefix + name):
            if candidate in self.urdf_tree.attachments:
                return candidate
        raise UnknownFrameError(name, self.link_names)

    def joint_index(self, name: str) -> int:
        """The index of an actuated joint in q (with or without the prefix)."""
        for candidate in (name, self.prefix + name):
            if candidate in self.joint_names:
                return self.joint_names.index(candidate)
        raise UnknownJointError(name, self.joint_names)

    # ------------------------------------------------------------------ coupling
    @cached_property
    def _coupling(self) -> IndexCoupling:
        return IndexCoupling(self.mimic_map.matrix, self.mimic_map.offset)

    def full_configuration(self, q) -> np.ndarray:
        """``q_full = G q + b``: (nq,) -> (nb,) or (N, nq) -> (N, nb)."""
        q = np.asarray(q, dtype=float)
        if q.ndim == 1:
            return self._coupling.full_configuration(q[None])[0]
        if q.ndim == 2:
            return self._coupling.full_configuration(q)
        return self.mimic_map.full_configuration(q)

    def _inputs(self, *arrays_and_names):
        return as_batches(self.nq, *arrays_and_names)

    # ------------------------------------------------------------------ kinematics
    def link_chain(self, link: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The product-of-exponentials data of a link frame.

        Returns:
            ``support`` (k,) full-tree joint indices from the root out, ``screws`` (k, 6) their
            space screw axes at zero joints (world frame, angular first), and ``home`` (4, 4)
            the link's pose in the world at zero joints, so that
            ``T(q) = exp([S_1] q_full[support[0]]) ... M``.
        """
        link = self._link(link)
        if link not in self._chains:
            body, link_in_body = self.urdf_tree.attachments[link]
            tree = self.tree
            if body < 0:
                support = np.zeros(0, dtype=int)
                home = link_in_body
            else:
                support = np.array(tree.supports[body], dtype=int)
                home = tree.home_poses[body] @ link_in_body
            self._chains[link] = (support, tree.space_screws[support], home)
        return self._chains[link]

    def home_pose(self, frame: str = TIP_FRAME) -> np.ndarray:
        """The pose ``M`` of a link in the world at zero joints (q_full = 0), 4 x 4."""
        return self.link_chain(frame)[2].copy()

    def forward_kinematics(self, q, frame: str = TIP_FRAME) -> np.ndarray:
        """Pose of a link in the world frame, ``transform_link_to_world`` (space-form PoE, eq 6).

        Args:
            q: (nq,) or (N, nq) actuated joint values, [rad] / [m].
            frame: a URDF link name (the frame).

        Returns:
            (4, 4) or (N, 4, 4).
        """
        (qb,), single = self._inputs((q, "q"))
        support, screws, home = self.link_chain(frame)
        q_full = self.full_configuration(qb)
        T = kinematics.forward_kinematics_space(screws, home, q_full[:, support])
        return T[0] if single else T

    def link_poses(self, q) -> dict[str, np.ndarray]:
        """Poses of every link in the world by the tree recursion: name -> (4, 4) or (N, 4, 4)."""
        (qb,), single = self._inputs((q, "q"))
        poses = kinematics.body_poses(self.tree, self.full_configuration(qb))
        out = {}
        for name, (body, link_in_body) in self.urdf_tree.attachments.items():
            T = np.broadcast_to(link_in_body, (len(qb), 4, 4)) if body < 0 else poses[:, body] @ link_in_body
            out[name] = T[0].copy() if single else np.array(T)
        return out

    def space_jacobian(self, q, frame: str = TIP_FRAME) -> np.ndarray:
        """The space Jacobian of a link, ``V_s = J_s qdot``, rows (omega, v) in the world frame.

        Pinocchio's WORLD frame Jacobian is ``swap_jacobian_rows`` of this (linear rows first).

        Args:
            q: (nq,) or (N, nq).
            frame: a URDF link name (the frame).

        Returns:
            (6, nq) or (N, 6, nq).
        """
        (qb,), single = self._inputs((q, "q"))
        support, screws, _ = self.link_chain(frame)
        q_full = self.full_configuration(qb)
        J_full = np.zeros((len(qb), 6, self.tree.size))
        if len(support):
            J_full[:, :, support] = kinematics.space_jacobian(screws, q_full[:, support])
        J = J_full @ self.mimic_map.matrix
        return J[0] if single else J

    def body_jacobian(self, q, frame: str = TIP_FRAME) -> np.ndarray:
        """The body Jacobian of a link, ``V_b = J_b qdot``, rows (omega, v) in the link frame.

        Pinocchio's LOCAL frame Jacobian is ``swap_jacobian_rows`` of this.

        Returns:
            (6, nq) or (N, 6, nq).
        """
        (qb,), single = self._inputs((q, "q"))
        support, screws, home = self.link_chain(frame)
        q_full = self.full_configuration(qb)
        J_full = np.zeros((len(qb), 6, self.tree.size))
        if len(support):
            J_full[:, :, support] = kinematics.body_jacobian(kinematics.body_screws(screws, home), q_full[:, support])
        J = J_full @ self.mimic_map.matrix
        return J[0] if single else J

    def position_jacobian(self, q, frame: str = TIP_FRAME) -> np.ndarray:
        """The analytic Jacobian of the link origin, ``pdot = J_a qdot`` (world axes), eq 9.

        Returns:
            (3, nq) or (N, 3, nq).
        """
        (qb,), single = self._inputs((q, "q"))
        J_s, p = self._space_jacobian_and_position(qb, frame)
        J = kinematics.position_jacobian(J_s, p)
        return J[0] if single else J

    def _space_jacobian_and_position(self, qb: np.ndarray, frame: str) -> tuple[np.ndarray, np.ndarray]:
        """The space Jacobian (N, 6, nq) and the link origin in the world (N, 3), from one pass."""
        support, screws, home = self.link_chain(frame)
        q_full = self.full_configuration(qb)
        J_chain, T = kinematics.space_jacobian_and_pose(screws, home, q_full[:, support])
        J_full = np.zeros((len(qb), 6, self.tree.size))
        J_full[:, :, support] = J_chain
        return J_full @ self.mimic_map.matrix, T[:, :3, 3]

    def frame_jacobian(self, q, frame: str = TIP_FRAME, reference: str = "LOCAL_WORLD_ALIGNED") -> np.ndarray:
        """A link Jacobian in **Pinocchio's layout** (rows linear first), as PsmModel.frame_jacobian.

        Args:
            q: (nq,) or (N, nq).
            frame: a URDF link name (the frame).
            reference: ``"WORLD"`` (space twist), ``"LOCAL"`` (body twist) or
                ``"LOCAL_WORLD_ALIGNED"`` (origin velocity and angular velocity, world axes).

        Returns:
            (6, nq) or (N, 6, nq).
        """
        if reference not in REFERENCES:
            raise InvalidChoiceError("reference frame", reference, REFERENCES)
        if reference == "WORLD":
            return swap_jacobian_rows(self.space_jacobian(q, frame))
        if reference == "LOCAL":
            return swap_jacobian_rows(self.body_jacobian(q, frame))
        (qb,), single = self._inputs((q, "q"))
        J_s, p = self._space_jacobian_and_position(qb, frame)
        J = np.concatenate([kinematics.position_jacobian(J_s, p), J_s[:, :3, :]], axis=1)
        return J[0] if single else J

    def twist_to_world(self, q, frame: str = TIP_FRAME) -> np.ndarray:
        """``Ad_T`` of the link pose: maps the body twist to the space twist, (6, 6) or (N, 6, 6)."""
        return adjoint(self.forward_kinematics(q, frame))

    def twist_to_link(self, q, frame: str = TIP_FRAME) -> np.ndarray:
        """``Ad_{T^-1}``: maps the space twist to the body twist (eq 11)."""
        return adjoint(inverse_transform(self.forward_kinematics(q, frame)))

    # ------------------------------------------------------------------ dynamics
    @_finite_efforts
    def rnea(self, q, v, a) -> np.ndarray:
        """Inverse dynamics ``tau = M(q) a + h(q, v)`` by recursive Newton-Euler.

        Args:
            q: (nq,) or (N, nq) positions, [rad] / [m].
            v: velocities, same shape, [rad/s] / [m/s].
            a: accelerations, same shape, [rad/s^2] / [m/s^2].

        Returns:
            (nq,) or (N, nq) efforts, [N m] (revolute) / [N] (prismatic).
        """
        (qb, vb, ab), single = self._inputs((q, "q"), (v, "v"), (a, "a"))
        coupling = self._coupling
        tau_full = dynamics.inverse_dynamics(self.tree, coupling.full_configuration(qb), coupling.full_rate(vb),
                                             coupling.full_rate(ab), self._gravity)
        tau = coupling.reduce_effort(tau_full)
        return tau[0] if single else tau

    def mass_matrix(self, q) -> np.ndarray:
        """Joint-space inertia ``M(q) = G^T M_full G``, [kg m^2] / [kg]: (nq, nq) or (N, nq, nq)."""
        (qb,), single = self._inputs((q, "q"))
        G = self.mimic_map.matrix
        M = G.T @ dynamics.mass_matrix(self.tree, self.full_configuration(qb)) @ G
        M = 0.5 * (M + np.swapaxes(M, -1, -2))  # symmetric by construction, whatever the BLAS rounds
        return M[0] if single else M

    def gravity_torque(self, q) -> np.ndarray:
        """Generalized gravity ``g(q) = rnea(q, 0, 0)``: (nq,) or (N, nq)."""
        zeros = np.zeros_like(np.asarray(q, dtype=float))
        return self.rnea(q, zeros, zeros)

    def nonlinear_effects(self, q, v) -> np.ndarray:
        """``h(q, v) = C(q, v) v + g(q) = rnea(q, v, 0)``: (nq,) or (N, nq)."""
        return self.rnea(q, v, np.zeros_like(np.asarray(v, dtype=float)))

    @_finite_efforts
    def coriolis_matrix(self, q, v) -> np.ndarray:
        """``C(q, v) = G^T C_full(G q + b, G v) G`` with ``C v = h - g`` and ``dM/dt - 2C`` skew.

        See :func:`psm_model.poe.dynamics.coriolis_matrix`. Returns (nq, nq) or (N, nq, nq).
        """
        (qb, vb), single = self._inputs((q, "q"), (v, "v"))
        G = self.mimic_map.matrix
        C = G.T @ dynamics.coriolis_matrix(self.tree, self.full_configuration(qb), self._coupling.full_rate(vb)) @ G
        return C[0] if single else C

    @_finite_efforts
    def forward_dynamics(self, q, v, tau) -> np.ndarray:
        """Joint accelerations solving ``M(q) a = tau - h(q, v)``: (nq,) or (N, nq).

        Args:
            q: positions, (nq,) or (N, nq).
            v: velocities, same shape.
            tau: efforts, same shape, [N m] / [N].
        """
        (qb, vb, tb), single = self._inputs((q, "q"), (v, "v"), (tau, "tau"))
        M = self.mass_matrix(qb)
        h = self.nonlinear_effects(qb, vb)
        a = np.linalg.solve(M, (tb - h)[:, :, None])[:, :, 0]
        return a[0] if single else a

    def kinetic_energy(self, q, v) -> float | np.ndarray:
        """``sum_i 1/2 V_i^T G_i V_i`` over the bodies, [J]: a float or (N,)."""
        (qb, vb), single = self._inputs((q, "q"), (v, "v"))
        energy = dynamics.kinetic_energy(self.tree, self.full_configuration(qb), self._coupling.full_rate(vb))
        return float(energy[0]) if single else energy

    def potential_energy(self, q) -> float | np.ndarray:
        """Gravitational potential energy ``-sum_i m_i g . c_i``, [J], zero at the world origin: a float or (N,)."""
        (qb,), single = self._inputs((q, "q"))
        energy = dynamics.potential_energy(self.tree, self.full_configuration(qb), self._gravity)
        return float(energy[0]) if single else energy

    def total_mass(self) -> float:
        """Sum of the moving bodies' masses, [kg] (links fixed to the root are not counted)."""
        return float(self.tree.inertias[:, 5, 5].sum())
