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
Pinocchio's order, **linear part first** (the ``psm_model.backends.poe`` module uses angular first);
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
from scipy.linalg.lapack import dposv

from psm_model._arrays import as_batch, as_batches, as_vector, finite_result, finite_vector, is_float_vector, is_sample
from psm_model.constants import DEFAULT_GRAVITY, TIP_FRAME
from psm_model.description.official import load_urdf_text_for_pinocchio
from psm_model.description.render import variant_urdf
from psm_model.backends.base import RobotModelBase
from psm_model.description.variant import Variant, as_variant
from psm_model.errors import DescriptionError, InvalidChoiceError, InvalidValueError, UnknownFrameError
from psm_model.mimic import MimicMap, mimic_map
from psm_model.lie import skew

logger = logging.getLogger(__name__)

#: The most worker threads :attr:`PsmModel.threads` accepts.
MAX_THREADS = 64

#: The single-sample calls' Pinocchio functions, looked up once (the attribute lookups cost a
#: tenth of a bare call).
_forward_kinematics = pin.forwardKinematics
_update_frame_placement = pin.updateFramePlacement
_crba, _WORLD = pin.crba, pin.Convention.WORLD
_frame_jacobian, _rnea = pin.computeFrameJacobian, pin.rnea
_gravity, _nonlinear_effects = pin.computeGeneralizedGravity, pin.nonLinearEffects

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


class PsmModel(RobotModelBase):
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

    backend = "pinocchio"

    def __init__(self, urdf_text: str, *, source: str, urdf_file: Path | None = None,
                 variant: Variant | None = None, gravity=DEFAULT_GRAVITY, prefix: str = "", threads: int = 2):
        self.urdf_text = urdf_text
        self.urdf_path = urdf_file
        self.variant = variant
        self.prefix = prefix
        self.source = source
        self.model = _build(urdf_text, source, mimic=True)
        self.data = self.model.createData()
        self._nq, self._nv = self.model.nq, self.model.nv
        self._frame_ids: dict[str, int] = {}  # name as asked -> frame id, filled by frame_id
        self.gravity = gravity
        self.threads = threads

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_variant(cls, variant: Variant | str | None = None, **options) -> "PsmModel":
        """Load the packaged PSM.

        Args:
            variant: a :class:`~psm_model.description.variant.Variant`, or a model name with
                the variant's other fields as keywords (``tool``, ``params``, ``prefix``,
                ``arm``, ``gravity``), as for :func:`psm_model.load_model`.
        """
        chosen = as_variant(variant, **options)  # reads the parameter file once
        path, text = variant_urdf(chosen)
        return cls(text, source=str(path), urdf_file=path, variant=chosen, gravity=chosen.gravity,
                   prefix=chosen.prefix)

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
        return self._nq

    @property
    def nv(self) -> int:
        """Number of actuated joint velocities."""
        return self._nv

    @cached_property
    def joint_names(self) -> tuple[str, ...]:
        """Actuated joint names in configuration order."""
        return self.mimic_map.joint_names

    @cached_property
    def joint_units(self) -> tuple[str, ...]:
        """Each actuated joint's position unit: ``"rad"`` or ``"m"`` (prismatic)."""
        units = []
        for joint in self.model.joints[1:]:
            if joint.nq:  # mimic joints have no configuration of their own
                units.append("m" if "P" in joint.shortname().replace("JointModel", "") else "rad")
        return tuple(units)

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
        fid = self._frame_ids.get(name) if isinstance(name, str) else None
        if fid is not None:
            return fid
        if not isinstance(name, str):
            raise UnknownFrameError(name, self.link_names)
        for candidate in (name, self.prefix + name):
            if self.model.existFrame(candidate):
                fid = self._frame_ids[name] = self.model.getFrameId(candidate)
                return fid
        raise UnknownFrameError(name, self.link_names)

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
    def forward_kinematics(self, q, frame: str = TIP_FRAME) -> np.ndarray:
        """Pose of ``frame`` in the world frame (``oMf``) as a 4 x 4 matrix.

        Args:
            q: joint positions (nq,), or a batch (N, nq), [rad] / [m].
            frame: a frame name (prefix optional).
        Returns:
            (4, 4), or (N, 4, 4) for a batch.
        """
        try:  # a name asked before: its cached id (frame_id checks and caches the others)
            fid = self._frame_ids[frame]
        except (KeyError, TypeError):
            fid = self.frame_id(frame)
        model, data = self.model, self.data
        if is_sample(q, self._nq):
            _forward_kinematics(model, data, q)
            return _update_frame_placement(model, data, fid).homogeneous
        batch, single = as_batch(q, self.nq, "q")
        out = np.empty((len(batch), 4, 4))
        for k, qk in enumerate(batch):
            pin.forwardKinematics(model, data, qk)
            out[k] = pin.updateFramePlacement(model, data, fid).homogeneous
        return out[0] if single else out

    def link_poses(self, q) -> dict[str, np.ndarray]:
        """Poses (4 x 4, in the world frame) of every link: name -> (4, 4), or (N, 4, 4) for a batch."""
        batch, single = as_batch(q, self.nq, "q")
        links = [(i, f.name) for i, f in enumerate(self.model.frames) if f.type == pin.FrameType.BODY]
        out = {name: np.empty((len(batch), 4, 4)) for _, name in links}
        for k, qk in enumerate(batch):
            pin.framesForwardKinematics(self.model, self.data, qk)
            for i, name in links:
                out[name][k] = self.data.oMf[i].homogeneous
        return {name: pose[0] for name, pose in out.items()} if single else out

    def frame_jacobian(self, q, frame: str = TIP_FRAME, reference: str = "LOCAL_WORLD_ALIGNED") -> np.ndarray:
        """The frame Jacobian, rows (linear, angular) as in Pinocchio: (6, nv) or (N, 6, nv).

        Args:
            q: joint positions (nq,) or (N, nq).
            frame: a frame name.
            reference: ``"LOCAL"``, ``"WORLD"`` or ``"LOCAL_WORLD_ALIGNED"``.
        """
        try:  # known names first (the checked lookups raise for the others)
            ref = REFERENCE_FRAMES[reference]
            fid = self._frame_ids[frame]
        except (KeyError, TypeError):
            ref = self._reference(reference)
            fid = self.frame_id(frame)
        model, data = self.model, self.data
        if is_sample(q, self._nq):
            return _frame_jacobian(model, data, q, fid, ref)
        batch, single = as_batch(q, self.nq, "q")
        out = np.empty((len(batch), 6, self.nv))
        for k, qk in enumerate(batch):
            out[k] = pin.computeFrameJacobian(model, data, qk, fid, ref)
        return out[0] if single else out

    def frame_jacobian_time_variation(self, q, v, frame: str = TIP_FRAME,
                                      reference: str = "LOCAL_WORLD_ALIGNED") -> np.ndarray:
        """d/dt of :meth:`frame_jacobian` along velocity v, 6 x nv (one sample).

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
        lin = dJ_world[:3] - skew(p) @ dJ_world[3:] - skew(p_dot) @ J_world[3:]
        dJ_lwa = np.vstack([lin, dJ_world[3:]])
        if ref == pin.ReferenceFrame.LOCAL_WORLD_ALIGNED:
            return dJ_lwa
        J_lwa = np.vstack([J_world[:3] - skew(p) @ J_world[3:], J_world[3:]])
        # LOCAL = blockdiag(R^T, R^T) J_lwa, and dR^T/dt = -R^T [w]
        Rt = R.T
        return np.vstack([Rt @ dJ_lwa[:3] - Rt @ skew(w) @ J_lwa[:3],
                          Rt @ dJ_lwa[3:] - Rt @ skew(w) @ J_lwa[3:]])

    @staticmethod
    def _reference(reference: str):
        try:
            return REFERENCE_FRAMES[reference]
        except (KeyError, TypeError):
            raise InvalidChoiceError("reference frame", reference, REFERENCE_FRAMES) from None

    # ------------------------------------------------------------------ dynamics
    @property
    def threads(self) -> int:
        """Worker threads of ``pin.rneaInParallel`` for batched :meth:`rnea` (1 = a plain loop)."""
        return self._threads

    @threads.setter
    def threads(self, value: int) -> None:
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not 1 <= value <= MAX_THREADS:
            raise InvalidValueError(f"threads must be an integer from 1 to {MAX_THREADS}, got {value!r}")
        self._threads = int(value)

    def rnea(self, q, v, a) -> np.ndarray:
        """Inverse dynamics tau = M(q) a + h(q, v), [N m] / [N]: (nv,), or (N, nv) for a batch.

        A batch runs on ``pin.rneaInParallel`` with :attr:`threads` workers.

        Raises:
            InvalidValueError: the efforts overflow (rates too large to be physical).
        """
        n = self._nv
        if is_float_vector(q, n) and is_float_vector(v, n) and is_float_vector(a, n):
            tau = _rnea(self.model, self.data, q, v, a)
            if finite_vector(tau):  # else a non-finite input, or an overflow: the checked path says which
                return tau  # a new array: the binding copies (tested: results do not alias)
        (qb, vb, ab), single = as_batches(n, (q, "q"), (v, "v"), (a, "a"))
        if single or self._threads == 1:
            out = np.empty((len(qb), n))
            for k in range(len(qb)):
                out[k] = pin.rnea(self.model, self.data, qb[k], vb[k], ab[k])
        else:
            out = np.zeros((n, len(qb)), order="F")
            pin.rneaInParallel(self._threads, self._pool(self._threads), np.asfortranarray(qb.T),
                               np.asfortranarray(vb.T), np.asfortranarray(ab.T), out)
            out = out.T.copy()
        finite_result(out, "rnea efforts")
        return out[0] if single else out

    def _pool(self, threads: int):
        cached = self.__dict__.get("_pool_cache")
        gravity = tuple(self.gravity)
        if cached is None or cached[0] != threads or cached[1] != gravity:
            cached = (threads, gravity, pin.ModelPool(self.model, threads))
            self.__dict__["_pool_cache"] = cached
        return cached[2]

    def _mass_matrix(self, q: np.ndarray) -> np.ndarray:
        # crba fills the upper triangle only: one gather mirrors it (symmetric by construction)
        return _crba(self.model, self.data, q, _WORLD).take(self._symmetric_index)

    def mass_matrix(self, q) -> np.ndarray:
        """Joint-space inertia M(q), symmetric (CRBA with ``pin.Convention.WORLD``): (nv, nv) or (N, nv, nv)."""
        if is_sample(q, self._nq):
            return self._mass_matrix(q)
        batch, single = as_batch(q, self.nq, "q")
        out = np.array([self._mass_matrix(qk) for qk in batch]).reshape(len(batch), self.nv, self.nv)
        return out[0] if single else out

    @cached_property
    def _symmetric_index(self) -> np.ndarray:
        """(nv, nv) flat indices into an nv x nv matrix: entry (i, j) reads (min(i, j), max(i, j))."""
        rows, columns = np.indices((self.nv, self.nv))
        return np.minimum(rows, columns) * self.nv + np.maximum(rows, columns)

    def gravity_torque(self, q) -> np.ndarray:
        """Generalized gravity g(q) = rnea(q, 0, 0): (nv,) or (N, nv)."""
        if is_float_vector(q, self._nq):
            tau = _gravity(self.model, self.data, q)
            if finite_vector(tau):  # else a non-finite q: the checked path names it
                return tau  # a new array, as in rnea
        batch, single = as_batch(q, self.nq, "q")
        out = np.array([pin.computeGeneralizedGravity(self.model, self.data, qk) for qk in batch])
        out = out.reshape(len(batch), self.nv)
        return out[0] if single else out

    def nonlinear_effects(self, q, v) -> np.ndarray:
        """h(q, v) = C(q, v) v + g(q) = rnea(q, v, 0): (nv,) or (N, nv)."""
        n = self._nv
        if is_float_vector(q, n) and is_float_vector(v, n):
            h = _nonlinear_effects(self.model, self.data, q, v)
            if finite_vector(h):  # else a non-finite input, or an overflow: the checked path says which
                return h  # a new array, as in rnea
        (qb, vb), single = as_batches(n, (q, "q"), (v, "v"))
        out = np.array([pin.nonLinearEffects(self.model, self.data, qk, vk) for qk, vk in zip(qb, vb)])
        out = finite_result(out.reshape(len(qb), n), "nonlinear effects")
        return out[0] if single else out

    def coriolis_matrix(self, q, v) -> np.ndarray:
        """C(q, v) with C v + g = h and dM/dt - 2 C skew, as G^T C_full(G q + b, G v) G: (nv, nv) or (N, nv, nv).

        ``pin.computeCoriolisMatrix`` is silently wrong on mimic models, so it runs on the
        all-independent tree.
        """
        (qb, vb), single = as_batches(self.nv, (q, "q"), (v, "v"))
        G = self.mimic_map.matrix
        q_full = self.mimic_map.full_configuration(qb)
        v_full = vb @ G.T
        out = np.array([G.T @ pin.computeCoriolisMatrix(self.full_model, self.full_data, qk, vk) @ G
                        for qk, vk in zip(q_full, v_full)])
        return out[0] if single else out

    def forward_dynamics(self, q, v, tau) -> np.ndarray:
        """Joint accelerations a solving M(q) a = tau - h(q, v): (nv,) or (N, nv).

        ``pin.aba`` refuses mimic models, so the CRBA mass matrix is factorised (Cholesky,
        upper triangle).

        Raises:
            InvalidValueError: M(q) is not positive definite (a non-physical parameter set).
        """
        n = self._nv
        if is_sample(q, n) and is_sample(v, n) and is_sample(tau, n):
            return self._forward_dynamics(q, v, tau)
        (qb, vb, tb), single = as_batches(n, (q, "q"), (v, "v"), (tau, "tau"))
        out = np.array([self._forward_dynamics(*x) for x in zip(qb, vb, tb)]).reshape(len(qb), n)
        return out[0] if single else out

    def _forward_dynamics(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        M = pin.crba(self.model, self.data, q, pin.Convention.WORLD)
        _, a, info = dposv(M, tau - pin.nonLinearEffects(self.model, self.data, q, v), lower=0)
        if info != 0:
            raise InvalidValueError(f"the mass matrix is not positive definite at q = {q.tolist()}")
        return finite_result(a, "forward-dynamics accelerations")

    def kinetic_energy(self, q, v):
        """1/2 v^T M(q) v, [J]: a float, or (N,) for a batch (``pin.computeKineticEnergy`` refuses mimic models)."""
        (qb, vb), single = as_batches(self.nv, (q, "q"), (v, "v"))
        energy = np.array([0.5 * float(vk @ self._mass_matrix(qk) @ vk) for qk, vk in zip(qb, vb)])
        return float(energy[0]) if single else energy

    def total_mass(self) -> float:
        """Sum of the link masses, [kg]."""
        return float(pin.computeTotalMass(self.model))
