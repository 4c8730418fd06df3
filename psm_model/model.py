"""The Pinocchio-backed PSM model (the ``pinocchio`` backend).

:class:`PsmModel` loads a URDF with ``mimic=True`` and wraps the algorithms that are exact on
mimic models, with workarounds where Pinocchio 4.1 is silently wrong or refuses them (see
docs/model.md, "Pinocchio and mimic joints"):

- the mass matrix uses ``crba(..., pin.Convention.WORLD)`` (the default convention is wrong
  when a non-mimic joint sits below a mimic joint, as insertion does below the parallelogram);
- forward dynamics solves ``M(q) a = tau - h(q, v)`` (``aba`` refuses mimic joints);
- the Coriolis matrix is ``G^T C_full G`` on the all-independent tree (``computeCoriolisMatrix``
  is wrong on mimic models);
- Jacobian time derivatives are taken in WORLD and rotated (LOCAL and LOCAL_WORLD_ALIGNED are
  wrong below a mimic joint);
- frame names are checked before ``getFrameId`` (a missing name gives an id that can crash).

Conventions: SI units; joint order of :attr:`PsmModel.joint_names`; spatial vectors in
Pinocchio's order, **linear part first** (the ``psm_model.poe`` module uses angular first);
poses as 4 x 4 homogeneous matrices, ``transform_frame_to_world`` = ``oMf``. The world frame is
the URDF root, ``rcm_link`` for the PSM, and gravity is a vector in it.
"""

from __future__ import annotations

import logging
import os
from functools import cached_property
from pathlib import Path

import numpy as np
import pinocchio as pin

from psm_model._arrays import as_batch, as_vector
from psm_model.description.official import load_urdf_text_for_pinocchio
from psm_model.description.render import Variant, urdf_path
from psm_model.errors import DescriptionError, DimensionError, InvalidChoiceError, UnknownFrameError, UnknownJointError
from psm_model.mimic import MimicMap, mimic_map

logger = logging.getLogger(__name__)

#: Default gravity in the world (rcm_link) frame, [m/s^2].
DEFAULT_GRAVITY = (0.0, 0.0, -9.81)

#: PSM joint names in order.
PSM_JOINTS = ("yaw", "pitch", "insertion", "roll", "wrist_pitch", "wrist_yaw", "jaw")

REFERENCE_FRAMES = {
    "LOCAL": pin.ReferenceFrame.LOCAL,
    "WORLD": pin.ReferenceFrame.WORLD,
    "LOCAL_WORLD_ALIGNED": pin.ReferenceFrame.LOCAL_WORLD_ALIGNED,
}


def _build(urdf_text: str, source: str, mimic: bool):
    try:
        return pin.buildModelFromXML(urdf_text, mimic=mimic)
    except (RuntimeError, ValueError) as exc:
        raise DescriptionError(f"{source}: Pinocchio refused the URDF: {str(exc).strip().splitlines()[0]}") from None


class PsmModel:
    """A robot loaded into Pinocchio with its mimic joints, plus the full-tree map.

    Build one with :meth:`from_variant` (the packaged PSM) or :meth:`from_urdf` (any URDF,
    e.g. the official dVRK file).

    Attributes:
        model: the ``pinocchio.Model`` (mimic joints followed; nq = nv = actuated joints).
        data: its ``pinocchio.Data``.
        urdf_path: the URDF file the model was built from.
        variant: the xacro arguments, or None for a foreign URDF.
        prefix: the link and joint name prefix.
    """

    def __init__(self, urdf_text: str, *, source: str, urdf_file: Path | None = None,
                 variant: Variant | None = None, gravity=DEFAULT_GRAVITY, prefix: str = ""):
        self.urdf_text = urdf_text
        self.urdf_path = urdf_file
        self.variant = variant
        self.prefix = prefix
        self.source = source
        self.model = _build(urdf_text, source, mimic=True)
        self.data = self.model.createData()
        self.gravity = gravity

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_variant(
        cls,
        model: str = "full",
        tool: str | int = "400006",
        params: str | os.PathLike | None = None,
        prefix: str = "",
        gravity=DEFAULT_GRAVITY,
        arm: str = "classic",
    ) -> "PsmModel":
        """Load the packaged PSM.

        Args:
            model: ``"full"`` (parallelogram as mimic joints) or ``"simplified"``.
            tool: a catalogued instrument part (``psm_model.TOOLS``; default ``"400006"``).
            params: inertial parameter set, by name or YAML path (default ``rbe501``).
            prefix: link and joint name prefix.
            gravity: gravity vector in rcm_link, [m/s^2].
            arm: ``"classic"`` (default) or ``"si"``.
        """
        path = urdf_path(model, tool, prefix, params, arm)
        variant = Variant.make(model, tool, prefix, params, arm)
        return cls(path.read_text(), source=str(path), urdf_file=path, variant=variant,
                   gravity=gravity, prefix=prefix)

    @classmethod
    def from_urdf(cls, path: str | os.PathLike, gravity=DEFAULT_GRAVITY, prefix: str = "") -> "PsmModel":
        """Load any URDF file, declaring continuous mimic joints revolute first (logged).

        Args:
            path: the URDF file.
            gravity: gravity vector in the URDF's root frame, [m/s^2].
            prefix: the prefix of the PSM link and joint names, if any (e.g. ``"PSM1_"``).
        """
        path = Path(path)
        return cls(load_urdf_text_for_pinocchio(path), source=str(path), urdf_file=path,
                   gravity=gravity, prefix=prefix)

    # ------------------------------------------------------------------ names and sizes
    @property
    def nq(self) -> int:
        """Number of actuated joint positions."""
        return self.model.nq

    @property
    def nv(self) -> int:
        """Number of actuated joint velocities."""
        return self.model.nv

    @cached_property
    def joint_names(self) -> tuple[str, ...]:
        """Actuated joint names in configuration order."""
        return self.mimic_map.joint_names

    @cached_property
    def frame_names(self) -> tuple[str, ...]:
        """Every frame (link and joint frames) of the model."""
        return tuple(frame.name for frame in self.model.frames)

    @cached_property
    def link_names(self) -> tuple[str, ...]:
        """The frames that are URDF links."""
        return tuple(f.name for f in self.model.frames if f.type == pin.FrameType.BODY)

    def frame_id(self, name: str) -> int:
        """The id of a frame, checked (with and without the prefix).

        Raises:
            UnknownFrameError: no such frame; the message lists the links.
        """
        if not isinstance(name, str):
            raise UnknownFrameError(name, self.link_names)
        for candidate in (name, self.prefix + name):
            if self.model.existFrame(candidate):
                return self.model.getFrameId(candidate)
        raise UnknownFrameError(name, self.link_names)

    def joint_index(self, name: str) -> int:
        """The index of an actuated joint in q (with and without the prefix).

        Raises:
            UnknownJointError: no such actuated joint; the message lists them.
        """
        if not isinstance(name, str):
            raise UnknownJointError(name, self.joint_names)
        for candidate in (name, self.prefix + name):
            if candidate in self.joint_names:
                return self.joint_names.index(candidate)
        raise UnknownJointError(name, self.joint_names)

    # ------------------------------------------------------------------ limits and gravity
    @property
    def lower_limits(self) -> np.ndarray:
        """Lower joint limits, [rad] or [m] (insertion), shape (nq,)."""
        return self.model.lowerPositionLimit.copy()

    @property
    def upper_limits(self) -> np.ndarray:
        """Upper joint limits, shape (nq,)."""
        return self.model.upperPositionLimit.copy()

    @property
    def velocity_limits(self) -> np.ndarray:
        """Velocity limits as declared in the URDF, shape (nv,).

        For the packaged PSM these are placeholders (0.4 on every joint, as in the official
        dvrk_model URDF), not the hardware's limits, which no public source gives per joint;
        nothing in psm-model enforces them.
        """
        return self.model.velocityLimit.copy()

    @property
    def effort_limits(self) -> np.ndarray:
        """Effort limits as declared in the URDF, shape (nv,).

        For the packaged PSM these are placeholders (1000 on every joint, as in the official
        dvrk_model URDF); nothing in psm-model enforces them.
        """
        return self.model.effortLimit.copy()

    def within_limits(self, q, tolerance: float = 0.0) -> np.ndarray:
        """Whether each configuration is inside the limits (widened by ``tolerance``).

        Args:
            q: (nq,) or (N, nq).
        Returns:
            A bool, or a bool array of shape (N,).
        """
        batch, single = as_batch(q, self.nq, "q")
        inside = np.all((batch >= self.lower_limits - tolerance) & (batch <= self.upper_limits + tolerance), axis=1)
        return bool(inside[0]) if single else inside

    @property
    def gravity(self) -> np.ndarray:
        """Gravity in the world (rcm_link) frame, [m/s^2], shape (3,)."""
        return self.model.gravity.linear.copy()

    @gravity.setter
    def gravity(self, value) -> None:
        vector = as_vector(value, 3, "gravity")
        self.model.gravity = pin.Motion(vector, np.zeros(3))
        if "full_model" in self.__dict__:
            self.full_model.gravity = pin.Motion(vector, np.zeros(3))

    def random_configuration(self, rng: np.random.Generator, size: int | None = None) -> np.ndarray:
        """Uniform samples within the joint limits: (nq,) or (size, nq)."""
        shape = (self.nq,) if size is None else (size, self.nq)
        return rng.uniform(self.lower_limits, self.upper_limits, size=shape)

    # ------------------------------------------------------------------ mimic map
    @cached_property
    def full_model(self):
        """The same URDF with every joint independent (``mimic=False``)."""
        full = _build(self.urdf_text, self.source, mimic=False)
        full.gravity = pin.Motion(self.gravity, np.zeros(3))
        return full

    @cached_property
    def full_data(self):
        """Data for :attr:`full_model`."""
        return self.full_model.createData()

    @cached_property
    def mimic_map(self) -> MimicMap:
        """G and b of ``q_full = G q + b`` (see :mod:`psm_model.mimic`)."""
        return mimic_map(self.model, _build(self.urdf_text, self.source, mimic=False))

    # ------------------------------------------------------------------ kinematics
    def forward_kinematics(self, q, frame: str = "tool_tip_link") -> np.ndarray:
        """Pose of ``frame`` in the world frame (``oMf``) as a 4 x 4 matrix.

        Args:
            q: joint positions (nq,), or a batch (N, nq).
            frame: a frame name (prefix optional).
        Returns:
            (4, 4), or (N, 4, 4) for a batch.
        """
        fid = self.frame_id(frame)
        batch, single = as_batch(q, self.nq, "q")
        out = np.empty((len(batch), 4, 4))
        for k, qk in enumerate(batch):
            pin.forwardKinematics(self.model, self.data, qk)
            out[k] = pin.updateFramePlacement(self.model, self.data, fid).homogeneous
        return out[0] if single else out

    def frame_placements(self, q) -> dict[str, np.ndarray]:
        """Poses (4 x 4, in the world frame) of every link at one configuration."""
        q = as_vector(q, self.nq, "q")
        pin.framesForwardKinematics(self.model, self.data, q)
        return {f.name: self.data.oMf[i].homogeneous.copy() for i, f in enumerate(self.model.frames)
                if f.type == pin.FrameType.BODY}

    def frame_jacobian(self, q, frame: str = "tool_tip_link", reference: str = "LOCAL_WORLD_ALIGNED") -> np.ndarray:
        """The frame Jacobian, 6 x nv, rows (linear, angular) as in Pinocchio.

        Args:
            q: joint positions (nq,).
            frame: a frame name.
            reference: ``"LOCAL"``, ``"WORLD"`` or ``"LOCAL_WORLD_ALIGNED"``.
        """
        ref = self._reference(reference)
        fid = self.frame_id(frame)
        q = as_vector(q, self.nq, "q")
        return pin.computeFrameJacobian(self.model, self.data, q, fid, ref).copy()

    def frame_jacobian_time_variation(self, q, v, frame: str = "tool_tip_link",
                                      reference: str = "LOCAL_WORLD_ALIGNED") -> np.ndarray:
        """d/dt of :meth:`frame_jacobian` along velocity v, 6 x nv.

        Computed in WORLD (exact on mimic models) and mapped to the other frames analytically.
        """
        ref = self._reference(reference)
        fid = self.frame_id(frame)
        q = as_vector(q, self.nq, "q")
        v = as_vector(v, self.nv, "v")
        pin.computeJointJacobiansTimeVariation(self.model, self.data, q, v)
        pin.updateFramePlacements(self.model, self.data)
        dJ_world = pin.getFrameJacobianTimeVariation(self.model, self.data, fid, pin.ReferenceFrame.WORLD)
        if ref == pin.ReferenceFrame.WORLD:
            return dJ_world.copy()
        J_world = pin.getFrameJacobian(self.model, self.data, fid, pin.ReferenceFrame.WORLD)
        oMf = self.data.oMf[fid]
        R, p = oMf.rotation, oMf.translation
        twist = J_world @ v  # spatial velocity in WORLD: (v_o, w)
        v_o, w = twist[:3], twist[3:]
        p_dot = v_o + np.cross(w, p)  # velocity of the frame origin
        # LOCAL_WORLD_ALIGNED: J_lwa = [I, -[p]; 0, I] J_world
        lin = dJ_world[:3] - _skew(p) @ dJ_world[3:] - _skew(p_dot) @ J_world[3:]
        dJ_lwa = np.vstack([lin, dJ_world[3:]])
        if ref == pin.ReferenceFrame.LOCAL_WORLD_ALIGNED:
            return dJ_lwa
        J_lwa = np.vstack([J_world[:3] - _skew(p) @ J_world[3:], J_world[3:]])
        # LOCAL = blockdiag(R^T, R^T) J_lwa, and dR^T/dt = -R^T [w]
        Rt = R.T
        return np.vstack([Rt @ dJ_lwa[:3] - Rt @ _skew(w) @ J_lwa[:3],
                          Rt @ dJ_lwa[3:] - Rt @ _skew(w) @ J_lwa[3:]])

    @staticmethod
    def _reference(reference: str):
        try:
            return REFERENCE_FRAMES[reference]
        except KeyError:
            raise InvalidChoiceError("reference frame", reference, REFERENCE_FRAMES) from None

    # ------------------------------------------------------------------ dynamics
    def rnea(self, q, v, a) -> np.ndarray:
        """Inverse dynamics tau = M(q) a + h(q, v), [N m] / [N], shape (nv,) or (N, nv)."""
        qb, single = as_batch(q, self.nq, "q")
        vb, _ = as_batch(v, self.nv, "v")
        ab, _ = as_batch(a, self.nv, "a")
        _check_batch_sizes(qb, vb, ab)
        out = np.empty((len(qb), self.nv))
        for k in range(len(qb)):
            out[k] = pin.rnea(self.model, self.data, qb[k], vb[k], ab[k])
        return out[0] if single else out

    def rnea_batch(self, q, v, a, threads: int = 2) -> np.ndarray:
        """Inverse dynamics over a batch with ``pin.rneaInParallel``; arrays (N, nq), returns (N, nv)."""
        qb, _ = as_batch(q, self.nq, "q")
        vb, _ = as_batch(v, self.nv, "v")
        ab, _ = as_batch(a, self.nv, "a")
        count = len(qb)
        _check_batch_sizes(qb, vb, ab)
        pool = self._pool(threads)
        tau = np.zeros((self.nv, count), order="F")
        pin.rneaInParallel(threads, pool, np.asfortranarray(qb.T), np.asfortranarray(vb.T),
                           np.asfortranarray(ab.T), tau)
        return tau.T.copy()

    def _pool(self, threads: int):
        cached = self.__dict__.get("_pool_cache")
        gravity = tuple(self.gravity)
        if cached is None or cached[0] != threads or cached[1] != gravity:
            cached = (threads, gravity, pin.ModelPool(self.model, threads))
            self.__dict__["_pool_cache"] = cached
        return cached[2]

    def mass_matrix(self, q) -> np.ndarray:
        """Joint-space inertia M(q), nv x nv, symmetric (CRBA with ``pin.Convention.WORLD``)."""
        q = as_vector(q, self.nq, "q")
        M = pin.crba(self.model, self.data, q, pin.Convention.WORLD).copy()
        lower = self._lower_indices
        M[lower] = M.T[lower]  # crba fills the upper triangle only
        return M

    @cached_property
    def _lower_indices(self):
        return np.tril_indices(self.nv, -1)

    def gravity_torque(self, q) -> np.ndarray:
        """Generalized gravity g(q) = rnea(q, 0, 0), shape (nv,)."""
        q = as_vector(q, self.nq, "q")
        return pin.computeGeneralizedGravity(self.model, self.data, q).copy()

    def nonlinear_effects(self, q, v) -> np.ndarray:
        """h(q, v) = C(q, v) v + g(q) = rnea(q, v, 0), shape (nv,)."""
        q = as_vector(q, self.nq, "q")
        v = as_vector(v, self.nv, "v")
        return pin.nonLinearEffects(self.model, self.data, q, v).copy()

    def coriolis_matrix(self, q, v) -> np.ndarray:
        """C(q, v) with C v + g = h, nv x nv, as G^T C_full(G q + b, G v) G.

        ``pin.computeCoriolisMatrix`` is silently wrong on mimic models, so it runs on the
        all-independent tree.
        """
        q = as_vector(q, self.nq, "q")
        v = as_vector(v, self.nv, "v")
        G = self.mimic_map.matrix
        C_full = pin.computeCoriolisMatrix(self.full_model, self.full_data,
                                           self.mimic_map.full_configuration(q), G @ v)
        return G.T @ C_full @ G

    def forward_dynamics(self, q, v, tau) -> np.ndarray:
        """Joint accelerations a solving M(q) a = tau - h(q, v), shape (nv,).

        ``pin.aba`` refuses mimic models, so the CRBA mass matrix is factorised.
        """
        tau = as_vector(tau, self.nv, "tau")
        M = self.mass_matrix(q)
        h = self.nonlinear_effects(q, v)
        return np.linalg.solve(M, tau - h)

    def kinetic_energy(self, q, v) -> float:
        """1/2 v^T M(q) v, [J] (``pin.computeKineticEnergy`` refuses mimic models)."""
        v = as_vector(v, self.nv, "v")
        return 0.5 * float(v @ self.mass_matrix(q) @ v)

    def total_mass(self) -> float:
        """Sum of the link masses, [kg]."""
        return float(pin.computeTotalMass(self.model))


def _check_batch_sizes(q: np.ndarray, v: np.ndarray, a: np.ndarray) -> None:
    if not (len(q) == len(v) == len(a)):
        raise DimensionError(
            f"q, v and a must hold the same number of samples, got {len(q)}, {len(v)} and {len(a)}"
        )


def _skew(w: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def load_model(model: str = "full", tool: str | int = "400006", params=None, prefix: str = "",
               gravity=DEFAULT_GRAVITY, arm: str = "classic") -> PsmModel:
    """Shorthand for :meth:`PsmModel.from_variant`."""
    return PsmModel.from_variant(model=model, tool=tool, params=params, prefix=prefix, gravity=gravity, arm=arm)
