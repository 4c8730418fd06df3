"""The PSM's dynamics as a linear function of its parameters: ``tau = Y(q, v, a) theta``.

``theta`` holds, for each link of a parameter set (:data:`PARAMETER_LINKS`, in order), its ten
*standard* inertial parameters in Pinocchio's order

    (m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz)

(mass [kg], first moment [kg m] and rotational inertia about the link-frame origin [kg m^2],
link-frame axes), then the coefficients of the actuation model
(:class:`psm_model.actuation.ActuationModel`, column order ``ActuationModel.labels``).

Pinocchio refuses regressors on models with mimic joints, so the rigid part is the torque
regressor of the all-independent tree reduced by the mimic map::

    Y_rigid(q, v, a) = G^T Y_full(G q + b, G v, G a) T

where T maps the set's link parameters to the tree's bodies: the identity for every link, and
for the full model's parallelogram the rule of the xacro: each of the five bodies carries the
fraction ``s_k`` of ``pitch_link``'s mass and rotational inertia with its centre of mass where
``pitch_link``'s would be, i.e. ``theta_k = s_k * shift(theta_pitch, d_k)`` with ``d_k`` minus
the body's origin in the pitch frame at zero pitch (the bodies' axes are parallel to the pitch
frame there). The fractions and offsets are read from the loaded model itself.
"""

from __future__ import annotations

import logging
from functools import cached_property

import numpy as np
import pinocchio as pin

from psm_model._arrays import as_batch
from psm_model.actuation import ActuationModel, axis_gravity
from psm_model.description.link_bodies import link_bodies
from psm_model.description.params import PARAMETER_LINKS, ParameterSet
from psm_model.description.urdf_statics import parse_chain
from psm_model.errors import DescriptionError

logger = logging.getLogger(__name__)

#: Names of the ten standard parameters of one link, in Pinocchio's order.
INERTIAL_NAMES = ("m", "mcx", "mcy", "mcz", "ixx", "ixy", "iyy", "ixz", "iyz", "izz")


def _skew(x: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -x[2], x[1]], [x[2], 0.0, -x[0]], [-x[1], x[0], 0.0]])


def inertia_matrix(values) -> np.ndarray:
    """The 3 x 3 symmetric matrix of (I_xx, I_xy, I_yy, I_xz, I_yz, I_zz)."""
    ixx, ixy, iyy, ixz, iyz, izz = values
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def inertia_values(matrix: np.ndarray) -> np.ndarray:
    """(I_xx, I_xy, I_yy, I_xz, I_yz, I_zz) of a 3 x 3 matrix."""
    m = np.asarray(matrix)
    return np.array([m[0, 0], m[0, 1], m[1, 1], m[0, 2], m[1, 2], m[2, 2]])


def standard_parameters(mass: float, com, inertia_com) -> np.ndarray:
    """The ten standard parameters of a body from mass [kg], com [m] and inertia about the com.

    The inertia about the frame origin is ``I_c + m S(c)^T S(c)`` (parallel axes).
    """
    c = np.asarray(com, dtype=float)
    s = _skew(c)
    origin = np.asarray(inertia_com, dtype=float) + mass * s.T @ s
    return np.concatenate([[mass], mass * c, inertia_values(origin)])


def physical_parameters(theta10) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass [kg], com [m] and inertia about the com [kg m^2] from ten standard parameters.

    The mass must be positive.
    """
    theta10 = np.asarray(theta10, dtype=float)
    mass = float(theta10[0])
    com = theta10[1:4] / mass
    s = _skew(com)
    inertia = inertia_matrix(theta10[4:]) - mass * s.T @ s
    return mass, com, inertia


def pseudo_inertia(theta10) -> np.ndarray:
    """The 4 x 4 pseudo-inertia [[0.5 tr(I) 1 - I, h], [h^T, m]] (PSD iff the body is physical)."""
    theta10 = np.asarray(theta10, dtype=float)
    inertia = inertia_matrix(theta10[4:])
    out = np.zeros((4, 4))
    out[:3, :3] = 0.5 * np.trace(inertia) * np.eye(3) - inertia
    out[:3, 3] = theta10[1:4]
    out[3, :3] = theta10[1:4]
    out[3, 3] = theta10[0]
    return out


def shift_matrix(d) -> np.ndarray:
    """The 10 x 10 map from a body's standard parameters to those of the same mass distribution
    moved by ``d`` [m] in its frame (com c -> c + d)."""
    d = np.asarray(d, dtype=float)
    sd = _skew(d)
    out = np.zeros((10, 10))
    for k in range(10):
        e = np.zeros(10)
        e[k] = 1.0
        m, h = e[0], e[1:4]
        sh = _skew(h)
        inertia = inertia_matrix(e[4:]) - sh @ sd - sd @ sh - m * sd @ sd
        out[:, k] = np.concatenate([[m], h + m * d, inertia_values(inertia)])
    return out


def parameter_set_vector(parameter_set: ParameterSet) -> np.ndarray:
    """The 70 standard parameters of a parameter set, links in :data:`PARAMETER_LINKS` order."""
    return np.concatenate([standard_parameters(parameter_set.links[name].mass, parameter_set.links[name].com,
                                               parameter_set.links[name].inertia) for name in PARAMETER_LINKS])


class Regressor:
    """``tau = Y(q, v, a) theta`` for a packaged PSM variant (Pinocchio model) and an actuation model.

    Args:
        psm: a :class:`psm_model.backends.pinocchio.PsmModel` of the packaged PSM (full or simplified).
        actuation: the actuation structure (its smoothing and coupling are used; its
            coefficients are not). Default: :meth:`ActuationModel.zero` for the model's joints.

    Attributes:
        n_inertial: 10 per link of :data:`PARAMETER_LINKS` (70).
        n_actuation: the actuation model's coefficient count.
    """

    def __init__(self, psm, actuation: ActuationModel | None = None):
        self.psm = psm
        names = tuple(n[len(psm.prefix):] if psm.prefix and n.startswith(psm.prefix) else n for n in psm.joint_names)
        self.joint_names = names
        self.actuation = actuation if actuation is not None else ActuationModel.zero(names)
        if tuple(self.actuation.joint_names) != names:
            raise DescriptionError(f"actuation joints {self.actuation.joint_names} differ from the model's {names}")
        self.n_inertial = 10 * len(PARAMETER_LINKS)
        self.n_actuation = len(self.actuation.labels)
        self._body_map = self._map_bodies()

    @property
    def n_parameters(self) -> int:
        """Total column count."""
        return self.n_inertial + self.n_actuation

    @cached_property
    def labels(self) -> tuple[str, ...]:
        """Column labels: ``link.m`` ... then the actuation labels."""
        inertial = tuple(f"{link}.{p}" for link in PARAMETER_LINKS for p in INERTIAL_NAMES)
        return inertial + self.actuation.labels

    def _map_bodies(self) -> np.ndarray:
        """T: (10 * n_bodies, 70) from link parameters to the full tree's body parameters
        (:func:`psm_model.description.link_bodies.link_bodies`, the xacro's rule)."""
        full = self.psm.full_model
        carriers = link_bodies(parse_chain(self.psm.urdf_text, self.psm.source), self.psm.prefix)
        joint_of = {}
        for frame in full.frames:
            if frame.type == pin.FrameType.BODY and frame.parentJoint != 0:
                joint_of[frame.name] = (frame.parentJoint, frame.placement)
        T = np.zeros((10 * (full.njoints - 1), self.n_inertial))
        for column, link in enumerate(PARAMETER_LINKS):
            for body, fraction, offset in carriers[link]:
                if body not in joint_of:
                    raise DescriptionError(f"link {body!r} is not a body of the model's tree; unsupported")
                joint, placement = joint_of[body]
                if not np.allclose(placement.homogeneous, np.eye(4), atol=1e-12):
                    raise DescriptionError(f"link {body!r} is not at its joint frame; unsupported")
                rows = slice(10 * (joint - 1), 10 * joint)
                T[rows, 10 * column:10 * column + 10] = fraction * shift_matrix(-offset)
        for joint in range(1, full.njoints):
            if full.inertias[joint].mass > 0 and not T[10 * (joint - 1)].any():
                raise DescriptionError(f"body of joint {full.names[joint]!r} has mass but no parameter-set link")
        return T

    def rigid(self, q, v, a) -> np.ndarray:
        """The rigid-body columns, (N, nq, 70) or (nq, 70)."""
        psm = self.psm
        qb, single = as_batch(q, psm.nq, "q")
        vb, _ = as_batch(v, psm.nv, "v")
        ab, _ = as_batch(a, psm.nv, "a")
        G = psm.mimic_map.matrix
        qf = psm.mimic_map.full_configuration(qb)
        vf = vb @ G.T
        af = ab @ G.T
        full = psm.full_model
        full.gravity = pin.Motion(psm.gravity, np.zeros(3))
        data = full.createData()
        out = np.empty((len(qb), psm.nv, self.n_inertial))
        GT_T = None
        for k in range(len(qb)):
            Y = pin.computeJointTorqueRegressor(full, data, qf[k], vf[k], af[k])
            if GT_T is None:
                GT_T = self._body_map
            out[k] = G.T @ (Y @ GT_T)
        return out[0] if single else out

    @property
    def uses_axis_gravity(self) -> bool:
        """Whether the actuation has a counterbalance term (its column needs :func:`axis_gravity`)."""
        return any(term.term == "counterbalance" for term in self.actuation.terms)

    def matrix(self, q, v, a, t=None, rigid=None, dahl=None, along=None) -> np.ndarray:
        """The whole regressor Y, (N, nq, n_parameters) or (nq, n_parameters).

        Args:
            q, v, a: (N, nq) joint positions, rates, accelerations (SI).
            t: the sample times [s] (N,) when the samples are a trajectory (the Dahl friction
                columns need them; without, those columns are zero).
            rigid: :meth:`rigid` of the same samples, when already computed.
            dahl: instead of ``t``, these samples' rows of the actuation's ``dahl_states`` of
                the whole trajectory (a trajectory taken in pieces).
            along: :func:`psm_model.actuation.axis_gravity` of the same samples [m/s^2], when
                already computed (used only by a counterbalance term).
        """
        rigid = self.rigid(q, v, a) if rigid is None else rigid
        if self.uses_axis_gravity and along is None:
            along = axis_gravity(self.psm, q)
        act = self.actuation.regressor(q, v, a, along if self.uses_axis_gravity else None, t, dahl=dahl)
        return np.concatenate([rigid, act], axis=-1)

    def parameters(self, parameter_set: ParameterSet, actuation: ActuationModel | None = None) -> np.ndarray:
        """theta of a parameter set and actuation coefficients (0 when None)."""
        act = np.zeros(self.n_actuation) if actuation is None else actuation.vector
        return np.concatenate([parameter_set_vector(parameter_set), act])
