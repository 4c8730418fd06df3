"""The actuation model: what the motors supply beside the rigid-body efforts.

A real PSM's measured joint efforts are the rigid-body efforts (RNEA) plus friction, rotor
inertia, cable springs and sensor offsets. This module models them per joint, linear in their
coefficients (so they join the inertial parameters in one regressor, see
:mod:`psm_model.identification.regressor`):

joint side, joint ``j`` (position q [rad or m], rate v, acceleration a)::

    tau_j = coulomb * tanh(v / smoothing) + viscous * v + offset + armature * a + spring * q + dahl * z

with z the state of a Dahl friction element (hysteresis: after a reversal the friction turns
over a travel of about 1 / dahl_shape rather than at once), ``dz/dt = dahl_shape (v - |v| z)``,
z in [-1, 1], integrated along the trajectory (:func:`dahl_state`; it needs the sample times,
and starts at ``sign(v)`` on the first sample);

motor side, the three wrist actuators that drive ``wrist_pitch``, ``wrist_yaw`` and ``jaw``
through the instrument's cables. With A the wrist block of the instrument's
actuator-to-joint position coupling (``q_wrist = A q_motor``), the motor rates are
``v_m = A^-1 v_wrist``, ``a_m = A^-1 a_wrist``, each motor needs::

    tau_m = coulomb * tanh(v_m / smoothing) + viscous * v_m + offset + armature * a_m
            + spring * q_m + dahl * z_m

(z_m the Dahl state of the motor's rate; a motor shares the smoothing and Dahl shape of the
joint it is named after), with ``q_m = A^-1 q_wrist``, and power balance gives the joint
efforts ``tau_wrist = A^-T tau_m`` (so ``tau_m = A^T tau``).
The wrist joints have no joint-side offset (it would duplicate the motor offsets) and the
joint-side spring acts on roll and the wrist joints only.

insertion counterbalance: the measured insertion effort of a dVRK PSM carries almost none of
the weight of the instrument and carriage (the arm balances it), so the insertion joint has one
more term, a counterbalancing mass ``m_c >= 0`` [kg] whose effort opposes the rigid-body
gravity effort along the insertion axis::

    tau_insertion += counterbalance * (g . z_insertion)

with ``z_insertion`` the insertion axis in the world frame and g the gravity vector
(:func:`axis_gravity` computes ``g . z`` from a model's kinematics).

Units: N m (insertion N); coulomb and offset in
N m, viscous N m s/rad, armature kg m^2 (insertion: N, N s/m, kg), spring N m/rad, dahl N m;
smoothing in the joint's rate unit, dahl_shape in 1/rad (insertion 1/m).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import math

import numpy as np

from psm_model._arrays import as_batch
from psm_model.constants import DEFAULT_TOOL, PSM_JOINTS
from psm_model.errors import InvalidChoiceError, InvalidValueError

logger = logging.getLogger(__name__)

#: The joints whose actuators sit behind the instrument's cable coupling (motor order).
WRIST_JOINTS: tuple[str, ...] = ("wrist_pitch", "wrist_yaw", "jaw")
#: The joints with a linear spring (the instrument's cables and the roll's).
SPRING_JOINTS: tuple[str, ...] = ("roll", "wrist_pitch", "wrist_yaw", "jaw")
#: Joint-side terms, in column order.
JOINT_TERMS: tuple[str, ...] = ("coulomb", "viscous", "offset", "armature", "spring", "dahl")
#: Motor-side terms, in column order.
MOTOR_TERMS: tuple[str, ...] = ("coulomb", "viscous", "offset", "armature", "spring", "dahl")
#: The joint with the gravity counterbalance term, and the term's name.
COUNTERBALANCE_JOINT = "insertion"
#: Terms that must be non-negative in a physical model.
NON_NEGATIVE_TERMS: tuple[str, ...] = ("coulomb", "viscous", "armature", "counterbalance", "dahl")

#: Default tanh smoothing of the Coulomb sign per joint and per motor, in rad/s (insertion m/s).
DEFAULT_SMOOTHING: dict[str, float] = {
    "yaw": 0.02, "pitch": 0.02, "insertion": 0.005, "roll": 0.05,
    "wrist_pitch": 0.05, "wrist_yaw": 0.05, "jaw": 0.05,
}


#: Default Dahl shape per joint [1/rad; 1/m for insertion]: the friction turns over a travel
#: of about 1/shape after a reversal (50 mrad; 2.5 mm for insertion).
DEFAULT_DAHL_SHAPE: dict[str, float] = {
    "yaw": 20.0, "pitch": 20.0, "insertion": 400.0, "roll": 20.0,
    "wrist_pitch": 20.0, "wrist_yaw": 20.0, "jaw": 20.0,
}


def dahl_state(t, v, shape) -> np.ndarray:
    """The Dahl friction state z (N, n) along a trajectory: ``dz/dt = shape (v - |v| z)``.

    Integrated exactly for a rate held constant over each sample interval (z relaxes toward
    ``sign(v)`` as ``exp(-shape |v| dt)``), starting at ``sign(v[0])``.

    Args:
        t: sample times [s], (N,), non-decreasing.
        v: joint rates, (N, n).
        shape: (n,) positive [1/rad; 1/m].
    """
    t = np.asarray(t, dtype=float)
    v = np.asarray(v, dtype=float)
    shape = np.asarray(shape, dtype=float)
    if t.ndim != 1 or v.ndim != 2 or len(t) != len(v):
        raise InvalidValueError(f"the Dahl state needs t (N,) and v (N, n), got {t.shape} and {v.shape}")
    if len(t) > 1 and np.any(np.diff(t) < 0):
        raise InvalidValueError("the Dahl state needs non-decreasing sample times")
    z = np.empty_like(v)
    if not len(t):
        return z
    sign = np.sign(v)
    decay = np.exp(-shape[None, :] * np.abs(v) * np.diff(t, prepend=t[0])[:, None])
    state = sign[0].copy()
    for k in range(len(t)):
        state = sign[k] + (state - sign[k]) * decay[k]
        z[k] = state
    return z


def instrument_coupling(tool: str | int = DEFAULT_TOOL) -> np.ndarray:
    """The instrument's actuator-to-joint position coupling over roll, wrist_pitch, wrist_yaw, jaw.

    ``q_joint = C q_actuator`` (4 x 4, dimensionless; rows and columns in the order roll,
    wrist_pitch, wrist_yaw, jaw), read from the instrument catalogue
    (:func:`psm_model.description.instruments.get_instrument`; for 400006, from
    sawIntuitiveResearchKit's LARGE_NEEDLE_DRIVER_400006.json:
    ``[[-1.5632, 0, 0, 0], [0, 1.0186, 0, 0], [0, -0.8306, 0.6089, 0.6089], [0, 0, -1.2177, 1.2177]]``).

    Raises:
        InvalidChoiceError: a part number the catalogue does not have.
    """
    from psm_model.description.instruments import get_instrument

    return np.array(get_instrument(tool).coupling, dtype=float)


def axis_gravity(model, q, joint: str = COUNTERBALANCE_JOINT) -> np.ndarray:
    """``g . z``: gravity [m/s^2] along a joint's axis (its child link's z, in the world frame).

    Args:
        model: a RobotModel (its ``forward_kinematics(q, frame=)`` and ``gravity`` are used).
        q: joint positions (N, nq) or (nq,).
    Returns:
        (N,) or a float.
    """
    frame = f"{joint}_link"
    poses = np.asarray(model.forward_kinematics(q, frame=frame))
    return poses[..., :3, 2] @ np.asarray(model.gravity, dtype=float)


def wrist_coupling(tool: str | int = DEFAULT_TOOL) -> np.ndarray:
    """The wrist block A of :func:`instrument_coupling` (wrist_pitch, wrist_yaw, jaw), 3 x 3."""
    return instrument_coupling(tool)[1:, 1:].copy()


@dataclass(frozen=True)
class Term:
    """One linear coefficient of the actuation model.

    Attributes:
        side: ``"joint"`` or ``"motor"``.
        name: the joint (or the joint a motor is named after).
        term: one of :data:`JOINT_TERMS` / :data:`MOTOR_TERMS`.
    """

    side: str
    name: str
    term: str

    @property
    def label(self) -> str:
        """``side.name.term``, e.g. ``motor.jaw.coulomb``."""
        return f"{self.side}.{self.name}.{self.term}"


def actuation_terms(joint_names=PSM_JOINTS) -> tuple[Term, ...]:
    """The model's coefficients in column order: joint-side terms per joint, then the motors.

    Motor-side terms exist only when every wrist joint is among ``joint_names``.
    """
    joint_names = tuple(joint_names)
    has_wrist = all(j in joint_names for j in WRIST_JOINTS)
    terms = []
    for joint in joint_names:
        for term in JOINT_TERMS:
            if term == "spring" and joint not in SPRING_JOINTS:
                continue
            if term == "offset" and has_wrist and joint in WRIST_JOINTS:
                continue
            terms.append(Term("joint", joint, term))
        if joint == COUNTERBALANCE_JOINT:
            terms.append(Term("joint", joint, "counterbalance"))
    if has_wrist:
        for motor in WRIST_JOINTS:
            terms.extend(Term("motor", motor, term) for term in MOTOR_TERMS)
    return tuple(terms)


def _finite_number(value) -> bool:
    """Whether ``value`` is an int or float (not a bool) that is a finite float."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return False
    try:
        return math.isfinite(float(value))
    except OverflowError:  # an integer of hundreds of digits
        return False


def _short(value) -> str:
    text = repr(value)
    return text if len(text) <= 40 else f"{text[:40]}... ({len(text)} characters)"


@dataclass
class ActuationModel:
    """Friction, rotor inertia, springs and offsets of every joint (see the module docstring).

    Attributes:
        joint_names: the model's joints in configuration order.
        coefficients: ``Term.label`` -> value (missing labels are 0).
        smoothing: joint name -> tanh smoothing [rad/s or m/s] for the joint and its motor.
        dahl_shape: joint name -> Dahl shape [1/rad or 1/m].
        coupling: the wrist block A (3 x 3) of the instrument's actuator-to-joint coupling.
        tool: the instrument the coupling is of.
    """

    joint_names: tuple[str, ...] = PSM_JOINTS
    coefficients: dict[str, float] = field(default_factory=dict)
    smoothing: dict[str, float] = field(default_factory=lambda: dict(DEFAULT_SMOOTHING))
    dahl_shape: dict[str, float] = field(default_factory=lambda: dict(DEFAULT_DAHL_SHAPE))
    coupling: np.ndarray = field(default_factory=wrist_coupling)
    tool: str = DEFAULT_TOOL

    def __post_init__(self):
        self.joint_names = tuple(self.joint_names)
        labels = {t.label for t in self.terms}
        unknown = sorted(set(self.coefficients) - labels)
        if unknown:
            raise InvalidValueError(f"unknown actuation coefficient {unknown[0]!r}")
        for joint in self.joint_names:
            eps = float(self.smoothing.get(joint, DEFAULT_SMOOTHING.get(joint, 0.05)))
            if not np.isfinite(eps) or eps <= 0.0:
                raise InvalidValueError(f"actuation smoothing of {joint!r} must be positive, got {eps!r}")
            self.smoothing[joint] = eps
            shape = float(self.dahl_shape.get(joint, DEFAULT_DAHL_SHAPE.get(joint, 20.0)))
            if not np.isfinite(shape) or shape <= 0.0:
                raise InvalidValueError(f"actuation dahl_shape of {joint!r} must be positive, got {shape!r}")
            self.dahl_shape[joint] = shape
        self.coupling = np.asarray(self.coupling, dtype=float)
        if self.coupling.shape != (3, 3) or abs(np.linalg.det(self.coupling)) < 1e-9:
            raise InvalidValueError(f"the wrist coupling must be an invertible 3 x 3 matrix, got {self.coupling.tolist()}")

    @classmethod
    def zero(cls, joint_names=PSM_JOINTS, tool: str | int = DEFAULT_TOOL) -> ActuationModel:
        """A model with every coefficient 0 (no actuation effort)."""
        return cls(joint_names=tuple(joint_names), coupling=wrist_coupling(tool), tool=str(tool))

    # ------------------------------------------------------------------ structure
    @property
    def terms(self) -> tuple[Term, ...]:
        """The coefficients in column order (:func:`actuation_terms`)."""
        return actuation_terms(self.joint_names)

    @property
    def labels(self) -> tuple[str, ...]:
        """The coefficient labels in column order."""
        return tuple(t.label for t in self.terms)

    @property
    def vector(self) -> np.ndarray:
        """The coefficients in column order, (n_terms,)."""
        return np.array([float(self.coefficients.get(label, 0.0)) for label in self.labels])

    def with_vector(self, values) -> ActuationModel:
        """A copy with the coefficients set from a vector in column order."""
        values = np.asarray(values, dtype=float)
        if values.shape != (len(self.labels),):
            raise InvalidValueError(f"expected {len(self.labels)} actuation coefficients, got shape {values.shape}")
        return ActuationModel(joint_names=self.joint_names, coefficients=dict(zip(self.labels, values.tolist())),
                              smoothing=dict(self.smoothing), dahl_shape=dict(self.dahl_shape),
                              coupling=self.coupling.copy(), tool=self.tool)

    @property
    def _wrist_index(self) -> list[int] | None:
        if all(j in self.joint_names for j in WRIST_JOINTS):
            return [self.joint_names.index(j) for j in WRIST_JOINTS]
        return None

    # ------------------------------------------------------------------ evaluation
    def dahl_states(self, v, t) -> tuple[np.ndarray | None, np.ndarray | None]:
        """The Dahl states (:func:`dahl_state`) along a trajectory: of the joints with a joint-side
        Dahl term (N, k), in term order, and of the three wrist motors (N, 3); None for either
        the model does not have.

        Args:
            v: joint rates (N, nq) [rad/s; m/s]; t: the sample times [s] (N,).
        """
        vb, _ = as_batch(v, len(self.joint_names), "v")
        t = np.atleast_1d(np.asarray(t, dtype=float))
        terms = self.terms
        dahl = [t_.name for t_ in terms if t_.term == "dahl" and t_.side == "joint"]
        z = None
        if dahl:
            index = [self.joint_names.index(j) for j in dahl]
            z = dahl_state(t, vb[:, index], [self.dahl_shape[j] for j in dahl])
        wrist = self._wrist_index
        z_motor = None
        if wrist is not None and any(t_.term == "dahl" and t_.side == "motor" for t_ in terms):
            v_motor = vb[:, wrist] @ np.linalg.inv(self.coupling).T
            z_motor = dahl_state(t, v_motor, [self.dahl_shape[j] for j in WRIST_JOINTS])
        return z, z_motor

    def regressor(self, q, v, a, gravity_along_axis=None, t=None, dahl=None) -> np.ndarray:
        """Columns of the actuation efforts: ``effort = regressor @ vector``.

        Args:
            q, v, a: joint positions, rates, accelerations, (N, nq) or (nq,).
            gravity_along_axis: ``g . z_insertion`` [m/s^2], (N,) or a float
                (:func:`axis_gravity`); None gives the counterbalance column zeros.
            t: the sample times [s] (N,) of the trajectory, for the Dahl state; None gives the
                Dahl columns zeros.
            dahl: instead of ``t``, these samples' rows of :meth:`dahl_states` of the whole
                trajectory (so that a trajectory can be taken in pieces).
        Returns:
            (N, nq, n_terms), or (nq, n_terms) for unbatched input; joint-space efforts.
        """
        nq = len(self.joint_names)
        qb, single = as_batch(q, nq, "q")
        vb, _ = as_batch(v, nq, "v")
        ab, _ = as_batch(a, nq, "a")
        count = len(qb)
        terms = self.terms
        out = np.zeros((count, nq, len(terms)))
        wrist = self._wrist_index
        if wrist is not None:
            inverse = np.linalg.inv(self.coupling)
            q_motor = qb[:, wrist] @ inverse.T
            v_motor = vb[:, wrist] @ inverse.T
            a_motor = ab[:, wrist] @ inverse.T
            to_joint = inverse.T  # tau_wrist = A^-T tau_motor
        if dahl is None and t is not None:
            dahl = self.dahl_states(vb, t)
        z, z_motor = (None, None) if dahl is None else dahl
        joint_dahl = [t_.name for t_ in terms if t_.term == "dahl" and t_.side == "joint"]
        for column, term in enumerate(terms):
            if term.term == "dahl":
                if z is not None and term.side == "joint":
                    out[:, self.joint_names.index(term.name), column] = z[:, joint_dahl.index(term.name)]
                elif z_motor is not None and term.side == "motor":
                    m = WRIST_JOINTS.index(term.name)
                    out[:, wrist, column] = z_motor[:, m][:, None] * to_joint[:, m][None, :]
                continue
            if term.term == "counterbalance":
                if gravity_along_axis is not None:
                    j = self.joint_names.index(term.name)
                    out[:, j, column] = np.broadcast_to(np.asarray(gravity_along_axis, dtype=float).ravel()
                                                        if np.ndim(gravity_along_axis) else gravity_along_axis,
                                                        (count,))
                continue
            if term.side == "joint":
                j = self.joint_names.index(term.name)
                out[:, j, column] = self._basis(term.term, qb[:, j], vb[:, j], ab[:, j], self.smoothing[term.name])
            else:
                m = WRIST_JOINTS.index(term.name)
                motor_effort = self._basis(term.term, q_motor[:, m], v_motor[:, m], a_motor[:, m],
                                           self.smoothing[term.name])
                out[:, wrist, column] = motor_effort[:, None] * to_joint[:, m][None, :]
        return out[0] if single else out

    @staticmethod
    def _basis(term: str, q, v, a, eps: float) -> np.ndarray:
        if term == "coulomb":
            return np.tanh(v / eps)
        if term == "viscous":
            return v
        if term == "offset":
            return np.ones_like(v)
        if term == "armature":
            return a
        if term == "spring":
            return q
        raise InvalidValueError(f"unknown actuation term {term!r}")

    def effort(self, q, v, a, gravity_along_axis=None, t=None) -> np.ndarray:
        """Actuation efforts in joint space, [N m] (insertion [N]), (N, nq) or (nq,).

        Args:
            q, v, a, gravity_along_axis, t: as for :meth:`regressor`.
        Raises:
            InvalidValueError: a non-zero counterbalance without ``gravity_along_axis``, or a
                non-zero Dahl term without the sample times ``t``.
        """
        if gravity_along_axis is None and self.counterbalance != 0.0:
            raise InvalidValueError("the insertion counterbalance needs gravity along the insertion axis "
                                    "(psm_model.actuation.axis_gravity)")
        if t is None and self.has_dahl:
            raise InvalidValueError("the Dahl friction terms need the trajectory's sample times")
        return self.regressor(q, v, a, gravity_along_axis, t) @ self.vector

    @property
    def has_dahl(self) -> bool:
        """Whether any Dahl coefficient is non-zero (the efforts then depend on the history)."""
        return any(self.coefficients.get(t.label, 0.0) != 0.0 for t in self.terms if t.term == "dahl")

    @property
    def counterbalance(self) -> float:
        """The insertion counterbalance mass [kg] (0 when absent)."""
        return float(self.coefficients.get(Term("joint", COUNTERBALANCE_JOINT, "counterbalance").label, 0.0))

    def model_effort(self, model, q, v, a, t=None) -> np.ndarray:
        """:meth:`effort` with the counterbalance's gravity taken from ``model`` (a RobotModel)."""
        along = axis_gravity(model, q) if self.counterbalance != 0.0 else None
        return self.effort(q, v, a, along, t)

    # ------------------------------------------------------------------ export
    def to_dict(self) -> dict:
        """The ``actuation:`` section of a parameter set (plain floats, YAML-ready)."""
        joints: dict[str, dict[str, float]] = {}
        motors: dict[str, dict[str, float]] = {}
        for term in self.terms:
            target = joints if term.side == "joint" else motors
            target.setdefault(term.name, {})[term.term] = float(self.coefficients.get(term.label, 0.0))
        for name, entry in list(joints.items()) + list(motors.items()):
            entry["smoothing"] = float(self.smoothing[name])
        for name, entry in joints.items():
            entry["dahl_shape"] = float(self.dahl_shape[name])
        return {"tool": self.tool, "joints": joints, "motors": motors}

    @classmethod
    def from_dict(cls, section: dict, joint_names=PSM_JOINTS, where: str = "actuation") -> ActuationModel:
        """Build from an ``actuation:`` section (see :meth:`to_dict`); missing terms are 0.

        Raises:
            InvalidValueError: an unknown joint, motor or term, a non-number, a negative
                friction or armature, a non-positive smoothing; the message names the field.
        """
        if not isinstance(section, dict):
            raise InvalidValueError(f"{where}: expected a mapping with 'joints' and optionally 'motors' and 'tool'")
        unknown = sorted(set(section) - {"tool", "joints", "motors"})
        if unknown:
            raise InvalidValueError(f"{where}: unknown key {unknown[0]!r}; valid: tool, joints, motors")
        tool = str(section.get("tool", DEFAULT_TOOL))
        try:
            coupling = wrist_coupling(tool)
        except InvalidChoiceError as exc:
            raise InvalidValueError(f"{where}.tool: {exc}") from None
        joint_names = tuple(joint_names)
        coefficients: dict[str, float] = {}
        smoothing = dict(DEFAULT_SMOOTHING)
        dahl_shape = dict(DEFAULT_DAHL_SHAPE)
        valid = {(t.side, t.name, t.term) for t in actuation_terms(joint_names)}
        for side, key in (("joint", "joints"), ("motor", "motors")):
            entries = section.get(key, {}) or {}
            if not isinstance(entries, dict):
                raise InvalidValueError(f"{where}.{key}: expected a mapping of name -> terms")
            names = joint_names if side == "joint" else WRIST_JOINTS
            for name, terms in entries.items():
                if name not in names:
                    raise InvalidValueError(f"{where}.{key}: unknown name {name!r}; valid: {', '.join(names)}")
                if not isinstance(terms, dict):
                    raise InvalidValueError(f"{where}.{key}.{name}: expected a mapping of term -> number")
                for term, value in terms.items():
                    field_name = f"{where}.{key}.{name}.{term}"
                    if not _finite_number(value):
                        raise InvalidValueError(f"{field_name}: must be a finite number, got {_short(value)}")
                    if term == "smoothing" or (term == "dahl_shape" and side == "joint"):
                        if value <= 0:
                            raise InvalidValueError(f"{field_name}: must be positive, got {value!r}")
                        (smoothing if term == "smoothing" else dahl_shape)[name] = float(value)
                        continue
                    if (side, name, term) not in valid:
                        choices = [t.term for t in actuation_terms(joint_names) if (t.side, t.name) == (side, name)]
                        choices += ["smoothing"] + (["dahl_shape"] if side == "joint" else [])
                        raise InvalidValueError(f"{field_name}: unknown term; valid: {', '.join(choices)}")
                    if term in NON_NEGATIVE_TERMS and value < 0:
                        raise InvalidValueError(f"{field_name}: must be non-negative, got {value!r}")
                    coefficients[Term(side, name, term).label] = float(value)
        return cls(joint_names=joint_names, coefficients=coefficients, smoothing=smoothing, dahl_shape=dahl_shape,
                   coupling=coupling, tool=tool)


@dataclass
class ChannelForm:
    """An :class:`ActuationModel` as one set of friction channels, for fast single-sample use.

    The channels are the joints (rows of the identity) followed, when the model has the wrist
    motors, by the three motors (rows of A^-1 over the wrist columns): channel positions
    ``p = S q``, rates ``w = S v`` and accelerations ``S a`` (S the (n_channels, nq) matrix
    :attr:`selection`). Each channel's effort is
    ``coulomb tanh(w / smoothing) + viscous w + offset + armature (S a) + spring p + dahl z``
    and the joint efforts are ``S^T`` of them (power balance), plus the insertion
    counterbalance ``counterbalance (g . z_insertion)`` on :attr:`counterbalance_index`.
    This is :meth:`ActuationModel.effort` term by term (tested), rearranged so that

    - the rotor inertia is a constant joint-space matrix :attr:`inertia` = ``S^T diag(armature) S``
      [kg m^2; kg]: ``effort(q, v, a) = inertia @ a + effort(q, v, 0)``;
    - the Dahl states z (one per channel) obey ``dz/dt = dahl_shape (w - |w| z)``.

    Attributes:
        selection: S, (n_channels, nq), dimensionless.
        coulomb, viscous, offset, armature, spring, dahl: per channel, (n_channels,), units as in
            the module docstring.
        smoothing: per channel [rad/s; m/s].
        dahl_shape: per channel [1/rad; 1/m].
        inertia: ``S^T diag(armature) S``, (nq, nq).
        counterbalance: the insertion counterbalance mass [kg].
        counterbalance_index: the insertion joint's column, or None.
    """

    selection: np.ndarray
    coulomb: np.ndarray
    viscous: np.ndarray
    offset: np.ndarray
    armature: np.ndarray
    spring: np.ndarray
    dahl: np.ndarray
    smoothing: np.ndarray
    dahl_shape: np.ndarray
    inertia: np.ndarray
    counterbalance: float
    counterbalance_index: int | None

    @property
    def has_dahl(self) -> bool:
        """Whether any channel has a non-zero Dahl coefficient."""
        return self._has_dahl

    def initial_dahl(self, v) -> np.ndarray:
        """The Dahl state at the start of a trajectory: ``sign`` of the channel rates (as
        :func:`dahl_state` starts), (n_channels,)."""
        return np.sign(self.selection @ np.asarray(v, dtype=float))

    def dahl_rate(self, v, z) -> np.ndarray:
        """dz/dt [1/s] for joint rates ``v`` (nq,) and Dahl states ``z`` (n_channels,)."""
        w = self.selection @ v
        return self.dahl_shape * (w - np.abs(w) * z)

    def effort(self, q, v, z=None, gravity_along_axis=0.0) -> np.ndarray:
        """Joint efforts at zero acceleration [N m; N]: (nq,) for one sample, (N, nq) for a batch.

        Args:
            q, v: joint positions and rates, (nq,) or (N, nq).
            z: the Dahl states (n_channels,) or (N, n_channels), or None (Dahl terms left out).
            gravity_along_axis: ``g . z_insertion`` [m/s^2] for the counterbalance, a float or (N,).
        """
        out = (np.tanh(v @ self._rate_scaled) @ self._coulomb_rows + v @ self._viscous_matrix
               + q @ self._spring_matrix + self._offset_effort)
        if z is not None:
            out = out + z @ self._dahl_rows
        if self._counterbalance_on:
            out[..., self.counterbalance_index] += self.counterbalance * gravity_along_axis
        return out

    def __post_init__(self):
        # the channel terms folded into joint-space matrices, once: the effort is
        # tanh(v @ rate_scaled) @ coulomb_rows + v @ viscous + q @ spring + offset + z @ dahl_rows
        S = self.selection
        self._rate_scaled = np.ascontiguousarray((S / self.smoothing[:, None]).T)
        self._coulomb_rows = self.coulomb[:, None] * S
        self._viscous_matrix = S.T @ (self.viscous[:, None] * S)
        self._spring_matrix = S.T @ (self.spring[:, None] * S)
        self._offset_effort = self.offset @ S
        self._dahl_rows = self.dahl[:, None] * S
        self._has_dahl = bool(np.any(self.dahl != 0.0))
        self._counterbalance_on = self.counterbalance_index is not None and self.counterbalance != 0.0


def channel_form(actuation: ActuationModel) -> ChannelForm:
    """The :class:`ChannelForm` of an actuation model (the same efforts, evaluated per sample)."""
    names = actuation.joint_names
    nq = len(names)
    rows = [np.eye(nq)]
    channel_names = list(names)
    wrist = actuation._wrist_index
    if wrist is not None:
        motor_rows = np.zeros((3, nq))
        motor_rows[:, wrist] = np.linalg.inv(actuation.coupling)
        rows.append(motor_rows)
        channel_names += list(WRIST_JOINTS)
    selection = np.vstack(rows)
    sides = ["joint"] * nq + ["motor"] * (len(channel_names) - nq)

    def values(term: str) -> np.ndarray:
        return np.array([float(actuation.coefficients.get(Term(side, name, term).label, 0.0))
                         for side, name in zip(sides, channel_names)])

    armature = values("armature")
    index = names.index(COUNTERBALANCE_JOINT) if COUNTERBALANCE_JOINT in names else None
    return ChannelForm(
        selection=selection, coulomb=values("coulomb"), viscous=values("viscous"), offset=values("offset"),
        armature=armature, spring=values("spring"), dahl=values("dahl"),
        smoothing=np.array([actuation.smoothing[name] for name in channel_names]),
        dahl_shape=np.array([actuation.dahl_shape[name] for name in channel_names]),
        inertia=selection.T @ (armature[:, None] * selection),
        counterbalance=actuation.counterbalance, counterbalance_index=index)
