"""The MuJoCo-backed robot model (the third, independent implementation of the RobotModel protocol).

:class:`MujocoModel` loads an MJCF (normally the one :mod:`psm_model.mjcf` writes) into
``mujoco.MjModel`` and answers the :class:`~psm_model.backends.RobotModel` questions with
MuJoCo's own algorithms: ``mj_kinematics`` (poses), ``mj_jacBody`` (Jacobians), ``mj_crb`` and
``mj_fullM`` (mass matrix), ``mj_inverse`` (inverse dynamics).

MuJoCo simulates every joint of the tree (the parallelogram's four mimic joints are free joints
tied by joint equalities); psm-model's configuration holds only the actuated joints. The two are
related, **by joint name** (never by index), as

    qpos = G q + offset,   qvel = G v,   qacc = G a,   tau = G^T qfrc,   M = G^T M_mj G,

with G (MuJoCo's nq x nq_actuated) holding a 1 for each actuated joint and the multiplier for
each mimic joint, read from the MJCF's joint equalities (``polycoef`` of degree one, measured from
``qpos0``). The actuated joints are those driven by a ``<motor>``, in the order of the motors
unless ``joint_names`` are given.

Dynamics are those of the MuJoCo model with its constraints left out: joint armature (in M) and
damping (in the passive forces) are included when the MJCF has them (the packaged PSM has none
unless its parameter set gives them); friction loss, joint limits and the equalities are
constraints and take no part in these functions (``G^T`` removes the equality forces anyway). The
simulation plant (:mod:`psm_model.simulation.mujoco_plant`) keeps them all.

Conventions as for every RobotModel: SI units, world frame = the root body's frame (``rcm_link``
for the PSM), poses 4 x 4, Jacobian rows linear first, one sample (n,) or a batch (N, n).
"""

from __future__ import annotations

import logging
import os
from collections.abc import Mapping
from functools import cached_property
from pathlib import Path

import mujoco
import numpy as np

from psm_model._arrays import as_batch, as_batches, as_vector, finite_result
from psm_model.constants import DEFAULT_GRAVITY, TIP_FRAME
from psm_model.errors import (
    DescriptionError,
    InvalidChoiceError,
    UnknownFrameError,
    UnknownJointError,
)
from psm_model.mimic import MimicMap
from psm_model.backends.base import JACOBIAN_REFERENCES, RobotModelBase
from psm_model.description.variant import Variant, as_variant
from psm_model.mjcf import DEFAULT_TIMESTEP, mjcf_text

logger = logging.getLogger(__name__)


def _log_mujoco_warning(message: str) -> None:
    logger.warning("MuJoCo: %s", message)


# MuJoCo's own warnings (e.g. an unstable simulation) go to logging: by default MuJoCo appends
# them to MUJOCO_LOG.TXT in the working folder. A hook the application set first is kept.
if mujoco.get_mju_user_warning() is None:
    mujoco.set_mju_user_warning(_log_mujoco_warning)


def _load(xml: str, source: str, path: Path | None = None):
    try:
        # from a path, MuJoCo resolves mesh files relative to the file's folder
        return mujoco.MjModel.from_xml_path(str(path)) if path is not None else mujoco.MjModel.from_xml_string(xml)
    except ValueError as exc:
        raise DescriptionError(f"{source}: MuJoCo refused the MJCF: {str(exc).strip().splitlines()[0]}") from None


def _name(model, kind, i) -> str:
    """The name of MuJoCo object ``i`` of ``kind`` (an ``mjtObj``)."""
    return mujoco.mj_id2name(model, kind, i)


def _check_one_dof(model, source: str) -> None:
    """Refuse a joint that is not a hinge or a slide."""
    for j in range(model.njnt):
        if int(model.jnt_type[j]) not in (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE)):
            raise DescriptionError(f"{source}: joint {_name(model, mujoco.mjtObj.mjOBJ_JOINT, j)!r} is not a hinge "
                                   "or a slide; only 1-DoF joints are supported")


def _motor_joint_names(model, source: str) -> list[str]:
    """The joints the actuators drive, in the order of the actuators (each must drive a joint)."""
    joint_names = []
    for u in range(model.nu):
        if int(model.actuator_trntype[u]) != int(mujoco.mjtTrn.mjTRN_JOINT):
            raise DescriptionError(f"{source}: actuator {_name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, u)!r} does not "
                                   "drive a joint")
        joint_names.append(_name(model, mujoco.mjtObj.mjOBJ_JOINT, int(model.actuator_trnid[u, 0])))
    return joint_names


def _joint_ids(model, joint_names: tuple[str, ...]) -> list[int]:
    """MuJoCo's joint id of each name (UnknownJointError for a name the model lacks)."""
    ids = []
    for joint in joint_names:
        j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, joint)
        if j < 0:
            raise UnknownJointError(joint, [_name(model, mujoco.mjtObj.mjOBJ_JOINT, k) for k in range(model.njnt)])
        ids.append(j)
    return ids


def _joint_equalities(model, source: str) -> dict[int, tuple[int, float, float]]:
    """The active joint equalities as joint1 -> (joint2, c0, c1): q1 - q1_0 = c0 + c1 (q2 - q2_0);
    refuses one that is not linear, fixes a joint, or a joint in two."""
    equalities = {}
    for e in range(model.neq):
        if int(model.eq_type[e]) != int(mujoco.mjtEq.mjEQ_JOINT) or not model.eq_active0[e]:
            continue
        first, second = int(model.eq_obj1id[e]), int(model.eq_obj2id[e])
        coefficients = model.eq_data[e, :5]
        if np.any(coefficients[2:] != 0.0):
            raise DescriptionError(f"{source}: equality {_name(model, mujoco.mjtObj.mjOBJ_EQUALITY, e)!r} is not "
                                   "linear")
        if second < 0:
            raise DescriptionError(f"{source}: equality {_name(model, mujoco.mjtObj.mjOBJ_EQUALITY, e)!r} fixes a "
                                   "joint")
        if first in equalities:
            raise DescriptionError(f"{source}: joint {_name(model, mujoco.mjtObj.mjOBJ_JOINT, first)!r} is in two "
                                   "equalities")
        equalities[first] = (second, float(coefficients[0]), float(coefficients[1]))
    return equalities


def _joint_rows(model, ids: list[int], equalities: Mapping[int, tuple[int, float, float]],
                source: str) -> list[tuple[np.ndarray, float]]:
    """Per MuJoCo joint in qpos order, its row of G and its offset [rad; m]: a unit row for an
    actuated joint, the primary's scaled (through chains of equalities) for a tied one."""
    nq = len(ids)
    rows: dict[int, tuple[np.ndarray, float]] = {}
    qpos0 = model.qpos0

    def resolve(j: int, seen: tuple[int, ...]) -> tuple[np.ndarray, float]:
        if j in rows:
            return rows[j]
        address = int(model.jnt_qposadr[j])
        if j in ids:
            row = np.zeros(nq)
            row[ids.index(j)] = 1.0
            rows[j] = (row, 0.0)
        elif j in equalities and j not in seen:
            primary, c0, c1 = equalities[j]
            primary_row, primary_offset = resolve(primary, seen + (j,))
            x0 = float(qpos0[model.jnt_qposadr[primary]])
            rows[j] = (c1 * primary_row, float(qpos0[address]) + c0 + c1 * (primary_offset - x0))
        else:
            raise DescriptionError(f"{source}: joint {_name(model, mujoco.mjtObj.mjOBJ_JOINT, j)!r} is neither "
                                   "actuated nor tied to an actuated joint by an equality")
        return rows[j]

    return [resolve(j, ()) for j in _qpos_order(model)]


def _qpos_order(model) -> list[int]:
    """MuJoCo's joint ids in the order of their qpos addresses."""
    return sorted(range(model.njnt), key=lambda j: model.jnt_qposadr[j])


def _joint_map(model, joint_names, source: str) -> MimicMap:
    """G and offset of ``qpos = G q + offset`` from the motors and the joint equalities."""
    _check_one_dof(model, source)
    if joint_names is None:
        joint_names = _motor_joint_names(model, source)
    joint_names = tuple(joint_names)
    ids = _joint_ids(model, joint_names)
    equalities = _joint_equalities(model, source)
    rows = _joint_rows(model, ids, equalities, source)
    order = _qpos_order(model)
    matrix = np.array([row for row, _ in rows]).reshape(model.nq, len(ids))
    offset = np.array([value for _, value in rows])
    return MimicMap(matrix=matrix, offset=offset,
                    full_joint_names=tuple(_name(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in order),
                    joint_names=joint_names)


class MujocoModel(RobotModelBase):
    """A robot in MuJoCo, seen through its actuated joints (see the module docstring).

    Build one with :meth:`from_variant` (the packaged PSM), :meth:`from_urdf_text` or
    :meth:`from_xml` (any MJCF whose non-actuated joints are tied by joint equalities).

    Attributes:
        mj_model: the ``mujoco.MjModel`` as written (constraints active; the plant uses it).
        mj_data: a ``mujoco.MjData`` for the model's own computations.
        xml: the MJCF text.
        path: the MJCF file it was read from (mesh paths are relative to its folder), or None.
        source: where the model came from.
        prefix: the link and joint name prefix.
    """

    #: The backend's name (as ``PsmModel.backend`` is ``"pinocchio"``).
    backend = "mujoco"

    def __init__(self, xml: str, *, source: str = "<mjcf>", prefix: str = "", joint_names=None, gravity=None,
                 path: Path | None = None):
        self.xml = xml
        self.source = source
        self.prefix = prefix
        self.path = path
        self.mj_model = _load(xml, source, path)
        # The same model with its constraints off: the rigid-body questions below.
        self._model = _load(xml, source, path)
        self._model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)
        self.mj_data = mujoco.MjData(self._model)
        names = None if joint_names is None else [self._joint_name(n) for n in joint_names]
        self._map = _joint_map(self._model, names, source)
        self._columns = np.array([self._model.jnt_dofadr[mujoco.mj_name2id(self._model, mujoco.mjtObj.mjOBJ_JOINT, n)]
                                  for n in self._map.joint_names])
        if gravity is not None:
            self.gravity = gravity

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_variant(cls, variant: Variant | str | None = None, *, timestep: float = DEFAULT_TIMESTEP,
                     **options) -> MujocoModel:
        """The packaged PSM through the MJCF writer (arguments as for :func:`psm_model.mjcf.mjcf_text`)."""
        chosen = as_variant(variant, **options)
        xml = mjcf_text(chosen, timestep=timestep)
        model = cls(xml, source=f"psm {chosen.model} {chosen.tool} (MJCF)", prefix=chosen.prefix)
        model.variant = chosen
        return model

    @classmethod
    def from_urdf_text(cls, urdf_text: str, *, source: str = "<urdf>", prefix: str = "", gravity=DEFAULT_GRAVITY,
                       timestep: float = DEFAULT_TIMESTEP, base_directory=None) -> MujocoModel:
        """Any URDF, translated by :func:`psm_model.mjcf.urdf_to_mjcf`."""
        from psm_model.mjcf import urdf_to_mjcf

        xml = urdf_to_mjcf(urdf_text, source=source, gravity=gravity, timestep=timestep,
                           base_directory=base_directory)
        return cls(xml, source=f"{source} (MJCF)", prefix=prefix)

    @classmethod
    def from_xml(cls, path: str | os.PathLike, prefix: str = "", joint_names=None) -> MujocoModel:
        """An MJCF file (mesh paths relative to its folder are resolved, as MuJoCo does)."""
        path = Path(path)
        try:
            xml = path.read_text()
        except OSError as exc:
            raise DescriptionError(f"{path}: cannot read: {exc.strerror}") from None
        return cls(xml, source=str(path), prefix=prefix, joint_names=joint_names, path=path)

    # ------------------------------------------------------------------ names and sizes
    @cached_property
    def joint_units(self) -> tuple[str, ...]:
        """Each actuated joint's position unit: ``"rad"`` (hinge) or ``"m"`` (slide)."""
        slide = int(mujoco.mjtJoint.mjJNT_SLIDE)
        return tuple("m" if int(self._model.jnt_type[mujoco.mj_name2id(self._model, mujoco.mjtObj.mjOBJ_JOINT, n)])
                     == slide else "rad" for n in self.joint_names)

    @property
    def mimic_map(self) -> MimicMap:
        """G and offset of ``qpos = G q + offset`` (rows in MuJoCo's qpos order)."""
        return self._map

    @cached_property
    def link_names(self) -> tuple[str, ...]:
        """The bodies (URDF links), each usable as ``frame``; sites are accepted too."""
        return tuple(mujoco.mj_id2name(self._model, mujoco.mjtObj.mjOBJ_BODY, b) for b in range(1, self._model.nbody))

    def _joint_name(self, name: str) -> str:
        for candidate in (name, self.prefix + name):
            if mujoco.mj_name2id(self._model, mujoco.mjtObj.mjOBJ_JOINT, candidate) >= 0:
                return candidate
        raise UnknownJointError(name, [mujoco.mj_id2name(self._model, mujoco.mjtObj.mjOBJ_JOINT, j)
                                       for j in range(self._model.njnt)])

    def _frame(self, frame: str) -> tuple[str, int]:
        """("body" | "site", id) of a body or site name (prefix optional)."""
        if isinstance(frame, str):
            for candidate in (frame, self.prefix + frame):
                body = mujoco.mj_name2id(self._model, mujoco.mjtObj.mjOBJ_BODY, candidate)
                if body > 0:
                    return "body", body
                site = mujoco.mj_name2id(self._model, mujoco.mjtObj.mjOBJ_SITE, candidate)
                if site >= 0:
                    return "site", site
        raise UnknownFrameError(frame, self.link_names)

    # ------------------------------------------------------------------ limits and gravity
    def _limits(self) -> np.ndarray:
        out = np.empty((self.nq, 2))
        for k, joint in enumerate(self.joint_names):
            j = mujoco.mj_name2id(self._model, mujoco.mjtObj.mjOBJ_JOINT, joint)
            out[k] = self._model.jnt_range[j] if self._model.jnt_limited[j] else (-np.pi, np.pi)
        return out

    @property
    def lower_limits(self) -> np.ndarray:
        """Lower position limits (nq,), [rad] / [m] (-pi for an unlimited hinge)."""
        return self._limits()[:, 0]

    @property
    def upper_limits(self) -> np.ndarray:
        """Upper position limits (nq,), [rad] / [m] (pi for an unlimited hinge)."""
        return self._limits()[:, 1]

    @property
    def gravity(self) -> np.ndarray:
        """Gravity in the world frame, (3,), [m/s^2]; settable (also on :attr:`mj_model`)."""
        return self._model.opt.gravity.copy()

    @gravity.setter
    def gravity(self, value) -> None:
        vector = as_vector(value, 3, "gravity")
        self._model.opt.gravity[:] = vector
        self.mj_model.opt.gravity[:] = vector

    # ------------------------------------------------------------------ state
    def qpos(self, q) -> np.ndarray:
        """MuJoCo's qpos (all joints) of actuated positions q: ``G q + offset``, (nq_mj,) or (N, nq_mj)."""
        return self._map.full_configuration(q)

    def actuated(self, qpos) -> np.ndarray:
        """The actuated positions (or velocities) read from MuJoCo's qpos (qvel), by joint name."""
        return np.asarray(qpos)[..., self._columns]

    def _set(self, q, v=None, a=None) -> None:
        data = self.mj_data
        data.qpos[:] = self._map.full_configuration(q)
        data.qvel[:] = 0.0 if v is None else self._map.full_rate(v)
        if a is not None:
            data.qacc[:] = self._map.full_rate(a)

    # ------------------------------------------------------------------ kinematics
    def _pose(self, kind: str, index: int) -> np.ndarray:
        pose = np.eye(4)
        if kind == "body":
            pose[:3, :3] = self.mj_data.xmat[index].reshape(3, 3)
            pose[:3, 3] = self.mj_data.xpos[index]
        else:
            pose[:3, :3] = self.mj_data.site_xmat[index].reshape(3, 3)
            pose[:3, 3] = self.mj_data.site_xpos[index]
        return pose

    def forward_kinematics(self, q, frame: str = TIP_FRAME) -> np.ndarray:
        """Pose of a body or site in the world frame: (4, 4) or (N, 4, 4)."""
        kind, index = self._frame(frame)
        batch, single = as_batch(q, self.nq, "q")
        out = np.empty((len(batch), 4, 4))
        for k, qk in enumerate(batch):
            self._set(qk)
            mujoco.mj_kinematics(self._model, self.mj_data)
            out[k] = self._pose(kind, index)
        return out[0] if single else out

    def link_poses(self, q) -> dict[str, np.ndarray]:
        """Pose of every body in the world: name -> (4, 4) or (N, 4, 4)."""
        batch, single = as_batch(q, self.nq, "q")
        out = {name: np.empty((len(batch), 4, 4)) for name in self.link_names}
        for k, qk in enumerate(batch):
            self._set(qk)
            mujoco.mj_kinematics(self._model, self.mj_data)
            for b, name in enumerate(self.link_names, start=1):
                out[name][k] = self._pose("body", b)
        return {name: pose[0] for name, pose in out.items()} if single else out

    def frame_jacobian(self, q, frame: str = TIP_FRAME, reference: str = "LOCAL_WORLD_ALIGNED") -> np.ndarray:
        """Frame Jacobian ``J_mj G``, rows (linear, angular): (6, nv) or (N, 6, nv).

        ``mj_jacBody`` / ``mj_jacSite`` give the velocity of the frame origin and the angular
        velocity in world axes (LOCAL_WORLD_ALIGNED); WORLD moves the point to the world origin,
        LOCAL rotates both into the frame.
        """
        if reference not in JACOBIAN_REFERENCES:
            raise InvalidChoiceError("reference frame", reference, JACOBIAN_REFERENCES)
        kind, index = self._frame(frame)
        batch, single = as_batch(q, self.nq, "q")
        out = np.empty((len(batch), 6, self.nv))
        nv_mj = self._model.nv
        jacp, jacr = np.empty((3, nv_mj)), np.empty((3, nv_mj))
        G = self._dof_matrix
        for k, qk in enumerate(batch):
            self._set(qk)
            mujoco.mj_kinematics(self._model, self.mj_data)
            mujoco.mj_comPos(self._model, self.mj_data)
            (mujoco.mj_jacBody if kind == "body" else mujoco.mj_jacSite)(self._model, self.mj_data, jacp, jacr, index)
            linear, angular = jacp @ G, jacr @ G
            pose = self._pose(kind, index)
            if reference == "WORLD":
                linear = linear + np.cross(pose[:3, 3], angular, axis=0)
            elif reference == "LOCAL":
                linear, angular = pose[:3, :3].T @ linear, pose[:3, :3].T @ angular
            out[k, :3], out[k, 3:] = linear, angular
        return out[0] if single else out

    @cached_property
    def _dof_matrix(self) -> np.ndarray:
        """G in MuJoCo's dof order (equal to the qpos order for 1-DoF joints)."""
        G = np.zeros((self._model.nv, self.nq))
        for row, joint in enumerate(self._map.full_joint_names):
            j = mujoco.mj_name2id(self._model, mujoco.mjtObj.mjOBJ_JOINT, joint)
            G[self._model.jnt_dofadr[j]] = self._map.matrix[row]
        return G

    # ------------------------------------------------------------------ dynamics
    def rnea(self, q, v, a) -> np.ndarray:
        """Inverse dynamics ``G^T mj_inverse(G q + b, G v, G a)``, [N m] / [N]: (nv,) or (N, nv)."""
        (qb, vb, ab), single = as_batches(self.nq, (q, "q"), (v, "v"), (a, "a"))
        G = self._dof_matrix
        out = np.empty((len(qb), self.nv))
        for k in range(len(qb)):
            self._set(qb[k], vb[k], ab[k])
            mujoco.mj_inverse(self._model, self.mj_data)
            out[k] = self.mj_data.qfrc_inverse @ G
        finite_result(out, "rnea efforts")
        return out[0] if single else out

    def mass_matrix(self, q) -> np.ndarray:
        """Joint-space inertia ``G^T M_mj(q) G`` (armature included): (nv, nv) or (N, nv, nv)."""
        batch, single = as_batch(q, self.nq, "q")
        G = self._dof_matrix
        full = np.empty((self._model.nv, self._model.nv))
        out = np.empty((len(batch), self.nv, self.nv))
        for k, qk in enumerate(batch):
            self._set(qk)
            mujoco.mj_kinematics(self._model, self.mj_data)
            mujoco.mj_comPos(self._model, self.mj_data)
            mujoco.mj_crb(self._model, self.mj_data)
            mujoco.mj_fullM(self._model, self.mj_data, full)
            reduced = G.T @ full @ G
            # symmetric by construction: G^T M G is symmetric in exact arithmetic, and rounding of
            # the two triple products differs with the BLAS kernel (AVX-512 or not)
            out[k] = 0.5 * (reduced + reduced.T)
        return out[0] if single else out

    def coriolis_matrix(self, q, v) -> np.ndarray:
        """The Christoffel Coriolis matrix: ``C v = h - g`` and ``dM/dt - 2 C`` skew.

        The velocity terms ``c(v) = h(q, v) - g(q)`` are a quadratic form ``c(v) = B(v, v)`` with
        B symmetric (the Christoffel symbols of the first kind); column j of the Christoffel
        matrix is ``B(e_j, v) = (c(v + e_j) - c(v - e_j)) / 4``, exact for a quadratic form.
        Joint damping D, when the model has any, is left out of C (the difference above holds
        ``D e_j / 2``, which is subtracted), so then ``h - g = C v + D v``.
        """
        (qb, vb), single = as_batches(self.nq, (q, "q"), (v, "v"))
        n = self.nv
        out = np.empty((len(qb), n, n))
        eye = np.eye(n)
        G = self._dof_matrix
        damping = G.T @ (self._model.dof_damping[:, None] * G)
        for k in range(len(qb)):
            qs = np.repeat(qb[k][None], 2 * n, axis=0)
            vs = np.concatenate([vb[k] + eye, vb[k] - eye])
            h = self.rnea(qs, vs, np.zeros_like(vs))
            out[k] = ((h[:n] - h[n:]) / 4.0).T - 0.5 * damping  # g(q) cancels in the difference
        return out[0] if single else out

    def forward_dynamics(self, q, v, tau) -> np.ndarray:
        """Accelerations solving ``M(q) a = tau - h(q, v)`` on the reduced model: (nv,) or (N, nv)."""
        (qb, vb, tb), single = as_batches(self.nq, (q, "q"), (v, "v"), (tau, "tau"))
        M = self.mass_matrix(qb)
        h = self.nonlinear_effects(qb, vb)
        out = finite_result(np.linalg.solve(M, (tb - h)[..., None])[..., 0], "forward-dynamics accelerations")
        return out[0] if single else out

    def kinetic_energy(self, q, v):
        """``1/2 v^T M(q) v`` [J]: a float or (N,)."""
        (qb, vb), single = as_batches(self.nq, (q, "q"), (v, "v"))
        energy = 0.5 * np.einsum("ni,nij,nj->n", vb, self.mass_matrix(qb), vb)
        return float(energy[0]) if single else energy
