"""Forward simulation of the PSM under feedforward efforts and computed-torque control.

The plant is the model's own forward dynamics, q'' = M(q)^-1 (tau - h(q, q')), of any
:class:`psm_model.robot_model.RobotModel` (for :class:`psm_model.model.PsmModel`: the CRBA
mass matrix with ``pin.Convention.WORLD``, exact on mimic models, and a Cholesky solve, since
``aba`` refuses mimic models). No joint limits are modelled.

With an actuation model (:class:`psm_model.actuation.ActuationModel`; by default the one of the
plant's parameter set, when it has an ``actuation:`` section) the plant solves

    (M(q) + J_rotor) q'' = tau - h(q, q') - tau_act(q, q', z)

with J_rotor the rotor inertia in joint space (the joints' armature on the diagonal plus, on
the wrist block, ``A^-T diag(J_motor) A^-1`` through the instrument coupling A), tau_act the
actuation efforts at zero acceleration (Coulomb tanh, viscous, offset, spring, Dahl,
counterbalance; :class:`psm_model.actuation.ChannelForm`), so that ``rnea(q, v, a) +
actuation.effort(q, v, a)`` and this forward dynamics are exact inverses. The Dahl states z (one
per joint and wrist motor) are integrated as extra state by the same Runge-Kutta 4 steps,
``z' = dahl_shape (w - |w| z)`` with w the joint or motor rate, from ``sign(w(t_0))``. A set
without an ``actuation:`` section runs the rigid plant exactly as before.

Integration: classical fixed-step Runge-Kutta 4. Each sample interval [t_k, t_k+1] is split
into ``ceil((t_k+1 - t_k) / max_step)`` equal steps (default ``max_step`` 1 ms), so every sample
is a step point. The reference q_r(t), v_r(t), a_r(t) is the piecewise quintic of
:class:`psm_model.derivatives.JointReference`, evaluated at every Runge-Kutta stage time (step
points and step midpoints), and the feedforward effort there is
``tau_ff(t) = rnea(q_r(t), v_r(t), a_r(t))`` of the same model, evaluated in one batch
before integrating, plus the controller's actuation efforts there (by default the plant's
actuation model). At the samples this is the effort ``psm-id`` writes, but for the Dahl terms:
the feedforward's Dahl states are integrated along the reference rates by the plant's own
Runge-Kutta 4 steps (at a step midpoint, the mean of the second and third stage states),
while ``psm-id`` integrates them exactly for a rate held over each sample interval
(:func:`psm_model.actuation.dahl_state`); the two agree to first order in the interval.

Two controllers, from the reference's initial state q_r(t_0), v_r(t_0):

- ``feedforward``: tau = tau_ff(t), open loop. Any integration or model error drifts freely
  (the PSM under gravity is not stable), so this drift is reported, not bounded.
- ``computed_torque``: tau = tau_ff(t) + M(q) (Kp e + Kd e'), e = q_r - q, per-joint gains Kp
  [1/s^2] and Kd [1/s]. Because the correction is scaled by M(q), the acceleration is
  q'' = M^-1 (tau_ff - h) + Kp e + Kd e', and the error obeys
  e'' + Kd e' + Kp e = M(q)^-1 (tau_ff - M(q) a_r - h(q, q')), which vanishes on the reference
  but is not cancelled near it: linearised, gravity adds M^-1 dg/dq, whose unstable modes reach
  about 44 rad/s on the PSM (the light wrist and jaw), so the gains must be well above that.
  Defaults Kp = 1e4, Kd = 200: critically damped at 100 rad/s (400 and 40 are unstable).
  With an actuation model the correction is scaled by the plant's M(q) + J_rotor (the PD
  acceleration is added to the plant's), so the same error equation holds.

Errors are measured at every step point: joint error q - q_r, tool-tip position error
|p_tip(q) - p_tip(q_r)| [m] and orientation error (rotation angle of R_r^T R) [rad], both in
rcm_link.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np

from scipy.linalg.lapack import dposv

from psm_model._arrays import root_mean_square
from psm_model.actuation import COUNTERBALANCE_JOINT, ActuationModel, ChannelForm, channel_form
from psm_model.constants import TIP_FRAME
from psm_model.derivatives import JointReference
from psm_model.errors import DimensionError, InvalidChoiceError, InvalidValueError
from psm_model.lie import pose_residuals
from psm_model.robot_model import RobotModel

logger = logging.getLogger(__name__)

#: Default largest Runge-Kutta step [s].
DEFAULT_MAX_STEP = 1e-3
#: Default computed-torque position gain [1/s^2].
DEFAULT_KP = 1.0e4
#: Default computed-torque velocity gain [1/s].
DEFAULT_KD = 200.0
#: The control laws.
CONTROLLERS = ("feedforward", "computed_torque")
#: The plants: the model's own forward dynamics (Runge-Kutta 4, no limits), or MuJoCo on the
#: MJCF (joint limits active; :mod:`psm_model.mujoco.plant`).
ENGINES = ("model", "mujoco")
#: The computed-torque law, as written into reports.
COMPUTED_TORQUE_LAW = "tau = tau_ff + M(q) (Kp (q_r - q) + Kd (v_r - v))"


#: At most this many Runge-Kutta steps per run (about 1.2 kB of memory and 0.1 ms of time per
#: step for the two controllers); :func:`step_grid` refuses more.
MAX_STEPS = 1_000_000

#: A run whose joint positions [rad, m] or velocities exceed this has diverged.
DIVERGENCE_BOUND = 1e6

#: The default of :func:`simulate_tracking`'s ``actuation``: the plant's parameter-set actuation.
FROM_SET = "set"

#: With an actuation model, steps are at most this over the plant's fastest friction rate
#: (:meth:`ActuatedPlant.fastest_rate`): Runge-Kutta 4 is stable to 2.79 on the negative real
#: axis and 2.83 on the imaginary one. A light joint with friction is stiff: wpi2018's roll
#: (4e-6 kg m^2, no identified rotor inertia) has a friction time constant of 0.36 ms, so 1 ms
#: steps leave it at the edge of stability (0.02 rad of error on the crown).
STIFF_STEP_FACTOR = 1.5


class _Diverged(Exception):
    """Internal: the integration cannot go on (see :func:`integrate`)."""


def step_count(t, max_step: float = DEFAULT_MAX_STEP) -> float:
    """The number of Runge-Kutta steps :func:`step_grid` makes, computed without making them.

    Args:
        t: sample times [s], strictly increasing, (N,).
        max_step: the largest step [s], > 0.
    Returns:
        The step count, as a float (it may be too large for an integer array).
    """
    t = np.asarray(t, dtype=float)
    if len(t) < 2:
        return 0.0
    with np.errstate(over="ignore"):
        return float(np.sum(np.maximum(1.0, np.ceil(np.diff(t) / max_step * (1 - 1e-12)))))


def step_grid(t, max_step: float = DEFAULT_MAX_STEP) -> tuple[np.ndarray, np.ndarray]:
    """Step points that split every sample interval into equal steps no longer than ``max_step``.

    Args:
        t: sample times [s], strictly increasing, (N,).
        max_step: the largest step [s], > 0.
    Returns:
        (times, sample_index): the step points (M,), starting at t[0] and ending at t[-1], and
        the index in ``times`` of each sample (N,).
    Raises:
        InvalidValueError: more than :data:`MAX_STEPS` steps.
    """
    t = np.asarray(t, dtype=float)
    if not (isinstance(max_step, (int, float)) and math.isfinite(max_step) and max_step > 0):
        raise InvalidChoiceError("integration step", max_step, ["a positive number of seconds"])
    if len(t) < 2:
        return t.copy(), np.zeros(len(t), dtype=int)
    count = step_count(t, max_step)
    if not count <= MAX_STEPS:
        raise InvalidValueError(f"{count:.4g} Runge-Kutta steps of at most {max_step:g} s over {t[-1] - t[0]:g} s: "
                             f"more than {MAX_STEPS}; use a larger step")
    dt = np.diff(t)
    counts = np.maximum(1, np.ceil(dt / max_step * (1 - 1e-12)).astype(int))
    sample_index = np.concatenate([[0], np.cumsum(counts)])
    interval = np.repeat(np.arange(len(dt)), counts)
    within = np.arange(sample_index[-1]) - sample_index[:-1][interval]
    times = np.empty(sample_index[-1] + 1)
    times[:-1] = t[:-1][interval] + dt[interval] * within / counts[interval]
    times[-1] = t[-1]
    times[sample_index[:-1]] = t[:-1]
    return times, sample_index


def stage_times(times: np.ndarray) -> np.ndarray:
    """Step points interleaved with step midpoints: (2 M - 1,), the Runge-Kutta 4 stage times."""
    out = np.empty(2 * len(times) - 1)
    out[0::2] = times
    out[1::2] = 0.5 * (times[:-1] + times[1:])
    return out


def validate_gains(value, name: str, size: int) -> np.ndarray:
    """One or ``size`` finite non-negative gains as a (size,) array (InvalidChoiceError otherwise)."""
    try:
        gains = np.array(value, dtype=float)
    except (TypeError, ValueError):
        gains = None
    if gains is not None and gains.shape in ((), (1,)):
        gains = np.full(size, float(gains.reshape(-1)[0]))
    if gains is None or gains.shape != (size,) or not np.all(np.isfinite(gains)) or np.any(gains < 0):
        raise InvalidChoiceError(name, value, [f"one or {size} finite non-negative numbers"])
    return gains


@dataclass
class SimulationResult:
    """One simulated run.

    Attributes:
        controller: ``"feedforward"`` or ``"computed_torque"``.
        t: step points [s], (M,).
        q: simulated positions, (M, nq).
        v: simulated velocities, (M, nv).
        q_reference: reference positions at the step points, (M, nq).
        tip_position_error: |p_tip(q) - p_tip(q_r)| in rcm_link [m], (M,).
        tip_orientation_error: angle of R_r^T R [rad], (M,).
        kp, kd: the gains [1/s^2], [1/s] (computed torque), else None.
        diverged_at: the time [s] where the run diverged (the arrays end there; see
            :func:`integrate`), or None.
        max_step: the largest Runge-Kutta step used [s].
        left_limits: joint name -> the first step time [s] at which that simulated joint is
            outside its limits (the model plant does not enforce them; MuJoCo's limits are soft
            and let a joint past by up to about one step of travel); joints that stayed inside
            are absent.
        joint_names: the model's joint names, in column order.
        units: each joint's position unit, ``"rad"`` or ``"m"``.
        engine: the plant, ``"model"`` or ``"mujoco"``.
        closure_error: MuJoCo only: the parallelogram's closure error max |q_mimic - (m q + b)|
            [rad] at each step point, (M,) (the model plant has no loop to open).
        limit_overshoot: MuJoCo only: joint name -> the largest distance past its limits [rad, m].
    """

    controller: str
    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    q_reference: np.ndarray
    tip_position_error: np.ndarray
    tip_orientation_error: np.ndarray
    kp: np.ndarray | None = None
    kd: np.ndarray | None = None
    diverged_at: float | None = None
    max_step: float = DEFAULT_MAX_STEP
    left_limits: dict[str, float] = field(default_factory=dict)
    joint_names: tuple[str, ...] = ()
    units: tuple[str, ...] = ()
    engine: str = "model"
    closure_error: np.ndarray | None = None
    limit_overshoot: dict[str, float] = field(default_factory=dict)

    @property
    def joint_error(self) -> np.ndarray:
        """q - q_r, (M, nq) [rad; m for prismatic joints]."""
        return self.q - self.q_reference

    def metrics(self, joints=None) -> dict:
        """Max and RMS joint and tip errors (of ``joints``, default all), as a JSON-ready dict."""
        joints = self.joint_names if joints is None else tuple(joints)
        index = self.joint_names.index
        error = np.abs(self.joint_error)
        out = {
            "controller": self.controller,
            "engine": self.engine,
            "steps": int(len(self.t) - 1),
            "joint_error_max": {j: float(error[:, index(j)].max()) for j in joints},
            "joint_error_rms": {j: float(root_mean_square(error[:, index(j)])) for j in joints},
            "tip_position_error_max_m": float(self.tip_position_error.max()),
            "tip_position_error_rms_m": float(root_mean_square(self.tip_position_error)),
            "tip_orientation_error_max_rad": float(self.tip_orientation_error.max()),
            "tip_orientation_error_rms_rad": float(root_mean_square(self.tip_orientation_error)),
            "diverged_at_s": self.diverged_at,
        }
        out["left_joint_limits_at_s"], out["left_joint_limits_joint"] = self.first_outside_limits(joints)
        if self.closure_error is not None:
            out["closure_error_max_rad"] = float(self.closure_error.max()) if len(self.closure_error) else 0.0
        if self.limit_overshoot:
            out["joint_limit_overshoot_max"] = {j: self.limit_overshoot.get(j, 0.0) for j in joints}
        if self.controller == "computed_torque" and self.kp is not None and self.kd is not None:
            out["law"] = COMPUTED_TORQUE_LAW
            out["kp_per_s2"] = self.kp.tolist()
            out["kd_per_s"] = self.kd.tolist()
        return out

    def first_outside_limits(self, joints=None) -> tuple[float | None, str | None]:
        """The earliest time [s] one of ``joints`` (default all) left its limits, and that joint (or None, None)."""
        joints = self.joint_names if joints is None else tuple(joints)
        left = {name: t for name, t in self.left_limits.items() if name in joints}
        if not left:
            return None, None
        name = min(left, key=lambda j: (left[j], self.joint_names.index(j)))
        return left[name], name

    def summary(self, joints=None) -> str:
        """One line: the largest tip errors and the largest error among ``joints`` (default all)."""
        joints = self.joint_names if joints is None else tuple(joints)
        index = [self.joint_names.index(name) for name in joints]
        worst = np.abs(self.joint_error[:, index]).max(axis=0)
        j = int(np.argmax(worst))
        text = (f"{self.controller}: tip error max {self.tip_position_error.max():.3g} m "
                f"(RMS {root_mean_square(self.tip_position_error):.3g} m), "
                f"orientation max {self.tip_orientation_error.max():.3g} rad, "
                f"largest joint error {worst[j]:.3g} {self.units[index[j]]} ({joints[j]})")
        if self.closure_error is not None and len(self.closure_error):
            text += f", loop closure max {self.closure_error.max():.3g} rad"
        left_at, left_joint = self.first_outside_limits(joints)
        if left_at is not None:
            text += f"; {left_joint} left its limits at t = {left_at:.6g} s"
        if self.diverged_at is not None:
            text += f"; diverged at t = {self.diverged_at:.6g} s"
        return text


def model_actuation(model) -> ActuationModel | None:
    """The actuation model of a RobotModel's parameter set, or None.

    A model of the packaged PSM (one with a ``variant``, e.g. :class:`psm_model.model.PsmModel`
    from :func:`psm_model.load_model`) has its set's ``actuation:`` section; any other model
    (a foreign URDF, :class:`psm_model.poe.PoeModel`) has none.
    """
    variant = getattr(model, "variant", None)
    parameter_set = getattr(variant, "parameter_set", None)
    return getattr(parameter_set, "actuation", None)


class ActuatedPlant:
    """Forward dynamics of a RobotModel with an actuation model (see the module docstring).

    ``(M(q) + J_rotor) a = tau - h(q, v) - tau_act(q, v, z)``, the exact inverse of
    :meth:`inverse_dynamics` ``rnea(q, v, a) + J_rotor a + tau_act(q, v, z)``.

    Args:
        model: the rigid-body model (its ``mass_matrix``, ``nonlinear_effects`` and gravity).
        actuation: the actuation model over the model's joints (in the model's joint order).
    Raises:
        DimensionError: an actuation model over another number of joints.
    """

    def __init__(self, model: RobotModel, actuation: ActuationModel):
        if len(actuation.joint_names) != model.nq:
            raise DimensionError(f"the actuation model has {len(actuation.joint_names)} joints, the model {model.nq}")
        self.model = model
        self.actuation = actuation
        self.form: ChannelForm = channel_form(actuation)
        self._frame = f"{COUNTERBALANCE_JOINT}_link" if self.form.counterbalance != 0.0 else None
        self._gravity = np.asarray(model.gravity, dtype=float).copy()

    @property
    def has_dahl(self) -> bool:
        """Whether the plant carries Dahl states."""
        return self.form.has_dahl

    def gravity_along_axis(self, q) -> float:
        """``g . z_insertion`` [m/s^2] at q (0 without a counterbalance)."""
        if self._frame is None:
            return 0.0
        pose = self.model.forward_kinematics(q, frame=self._frame)
        return float(pose[:3, 2] @ self._gravity)

    def acceleration(self, q, v, tau, z=None) -> np.ndarray:
        """Joint accelerations (nv,) for one sample; ``z`` the Dahl states or None.

        Raises:
            InvalidValueError: M(q) + J_rotor is not positive definite.
        """
        form = self.form
        M = self.model.mass_matrix(q) + form.inertia
        along = 0.0 if self._frame is None else self.gravity_along_axis(q)
        rhs = tau - self.model.nonlinear_effects(q, v) - form.effort(q, v, z, along)
        _, a, info = dposv(M, rhs, lower=0)
        if info != 0:
            raise InvalidValueError(f"the mass matrix with the rotor inertia is not positive definite at q = {q.tolist()}")
        return a

    def fastest_rate(self, q) -> float:
        """The spectral radius [1/s] of the plant's friction and Dahl dynamics at rest at q.

        The Jacobian of (v', z') with respect to (v, z) at v = 0, z = 0:
        ``[[-M_r^-1 D, -M_r^-1 S^T diag(dahl)], [diag(dahl_shape) S, 0]]``, with
        ``M_r = M(q) + J_rotor`` and ``D = S^T diag(coulomb / smoothing + viscous) S`` the
        friction's steepest slope (the tanh's at zero rate).
        """
        form = self.form
        S = form.selection
        inverse = np.linalg.inv(self.model.mass_matrix(q) + form.inertia)
        damping = S.T @ ((form.coulomb / form.smoothing + form.viscous)[:, None] * S)
        n, c = S.shape[1], S.shape[0]
        jacobian = np.zeros((n + c, n + c))
        jacobian[:n, :n] = -inverse @ damping
        jacobian[:n, n:] = -inverse @ (S.T * form.dahl[None, :])
        jacobian[n:, :n] = form.dahl_shape[:, None] * S * (form.dahl[:, None] != 0.0)
        return float(np.abs(np.linalg.eigvals(jacobian)).max())

    def inverse_dynamics(self, q, v, a, z=None) -> np.ndarray:
        """``rnea(q, v, a) + J_rotor a + tau_act(q, v, z)`` for one sample, (nv,) [N m; N]."""
        form = self.form
        return (np.asarray(self.model.rnea(q, v, a), dtype=float) + form.inertia @ a
                + form.effort(q, v, z, self.gravity_along_axis(q)))


def reference_dahl(form: ChannelForm, times: np.ndarray, stage_v: np.ndarray) -> np.ndarray:
    """Dahl states along a reference at the Runge-Kutta 4 stage times, (2 M - 1, n_channels).

    The plant's own steps on ``z' = dahl_shape (w - |w| z)`` with the reference rates w at the
    stage times, from ``sign(w(t_0))``; at a step midpoint, the mean of the second and third
    stage states (their errors then cancel in the step's weighted sum to first order).

    Args:
        form: the actuation model's :class:`~psm_model.actuation.ChannelForm`.
        times: step points [s], (M,).
        stage_v: reference joint rates at :func:`stage_times`, (2 M - 1, nv).
    """
    w = np.asarray(stage_v, dtype=float) @ form.selection.T
    shape = form.dahl_shape
    out = np.empty_like(w)
    z = np.sign(w[0])
    out[0] = z
    for i in range(len(times) - 1):
        h = times[i + 1] - times[i]
        w0, wm, w1 = w[2 * i], w[2 * i + 1], w[2 * i + 2]
        l1 = shape * (w0 - np.abs(w0) * z)
        z2 = z + 0.5 * h * l1
        l2 = shape * (wm - np.abs(wm) * z2)
        z3 = z + 0.5 * h * l2
        l3 = shape * (wm - np.abs(wm) * z3)
        l4 = shape * (w1 - np.abs(w1) * (z + h * l3))
        out[2 * i + 1] = 0.5 * (z2 + z3)
        z = z + h / 6.0 * (l1 + 2.0 * (l2 + l3) + l4)
        out[2 * i + 2] = z
    return out


def actuation_feedforward(model: RobotModel, actuation: ActuationModel, times: np.ndarray, q_s, v_s, a_s) -> np.ndarray:
    """The actuation efforts of the feedforward at the stage times, (2 M - 1, nv) [N m; N].

    ``J_rotor a_r + tau_act(q_r, v_r, z_r)`` with z_r from :func:`reference_dahl` and the
    counterbalance's gravity from ``model``'s kinematics.
    """
    form = channel_form(actuation)
    z = reference_dahl(form, times, v_s) if form.has_dahl else None
    along: float | np.ndarray = 0.0
    if form.counterbalance != 0.0:
        from psm_model.actuation import axis_gravity

        along = axis_gravity(model, q_s)
    return np.asarray(a_s, dtype=float) @ form.inertia + form.effort(np.asarray(q_s, dtype=float),
                                                                     np.asarray(v_s, dtype=float), z, along)


def integrate(model: RobotModel, times: np.ndarray, stage_effort: np.ndarray, q0, v0,
              stage_q=None, stage_v=None, kp=None, kd=None,
              progress=None, actuation: ActuationModel | None = None) -> tuple[np.ndarray, np.ndarray, float | None]:
    """Runge-Kutta 4 of the model's forward dynamics on fixed step points.

    Args:
        model: the plant (its gravity is used).
        times: step points [s], (M,).
        stage_effort: feedforward efforts at :func:`stage_times` (2 M - 1, nv).
        q0, v0: the initial state, (nq,) and (nv,).
        stage_q, stage_v: reference positions and velocities at the stage times (computed
            torque), or None (feedforward only).
        kp, kd: gains (nv,), or None.
        progress: called now and then with the fraction of steps done (0 to 1), or None.
        actuation: the plant's actuation model (:class:`ActuatedPlant`; its Dahl states
            integrated with q and v from ``sign`` of the initial joint and motor rates), or None
            (the rigid plant, ``model.forward_dynamics``).
    Returns:
        (q, v, diverged_at): states at the step points (M', nq) with M' = M unless the run
        diverged at ``diverged_at`` [s]: a state entry not finite or beyond
        :data:`DIVERGENCE_BOUND`, or the mass matrix not positive definite there.
    """
    count = len(times)
    q_out = np.empty((count, model.nq))
    v_out = np.empty((count, model.nv))
    q = np.array(q0, dtype=float)
    v = np.array(v0, dtype=float)
    q_out[0], v_out[0] = q, v
    closed = kp is not None
    if closed:
        kp = np.asarray(kp, dtype=float)
        kd = np.asarray(kd, dtype=float)
        # The PD acceleration Kp (q_r - q) + Kd (v_r - v) = pd_reference[j] - (Kp q + Kd v).
        pd_reference = kp * np.asarray(stage_q) + kd * np.asarray(stage_v)

    plant = None if actuation is None else ActuatedPlant(model, actuation)
    forward_dynamics = model.forward_dynamics if plant is None else plant.acceleration
    # The Dahl states: None for the rigid plant (its arithmetic is untouched).
    z = plant.form.initial_dahl(v) if plant is not None and plant.has_dahl else None
    dahl_rate = plant.form.dahl_rate if plant is not None else (lambda vk, zk: zk)

    def acceleration(qk, vk, j, zk=None):
        try:
            a = forward_dynamics(qk, vk, stage_effort[j]) if zk is None else forward_dynamics(qk, vk, stage_effort[j], zk)
        except InvalidValueError as why:  # M(q) not positive definite, or an overflow
            raise _Diverged(str(why)) from None
        if closed:
            a = a + pd_reference[j] - kp * qk - kd * vk
        return a

    report_every = max(1, (count - 1) // 100)
    for i in range(count - 1):
        if progress is not None and i % report_every == 0:
            progress(i / (count - 1))
        h = times[i + 1] - times[i]
        half = 0.5 * h
        j = 2 * i
        try:
            if z is None:
                k1 = acceleration(q, v, j)
                q2, v2 = q + half * v, v + half * k1
                k2 = acceleration(q2, v2, j + 1)
                q3, v3 = q + half * v2, v + half * k2
                k3 = acceleration(q3, v3, j + 1)
                q4, v4 = q + h * v3, v + h * k3
                k4 = acceleration(q4, v4, j + 2)
            else:
                k1, l1 = acceleration(q, v, j, z), dahl_rate(v, z)
                q2, v2, z2 = q + half * v, v + half * k1, z + half * l1
                k2, l2 = acceleration(q2, v2, j + 1, z2), dahl_rate(v2, z2)
                q3, v3, z3 = q + half * v2, v + half * k2, z + half * l2
                k3, l3 = acceleration(q3, v3, j + 1, z3), dahl_rate(v3, z3)
                q4, v4, z4 = q + h * v3, v + h * k3, z + h * l3
                k4, l4 = acceleration(q4, v4, j + 2, z4), dahl_rate(v4, z4)
                z = z + (h / 6.0) * (l1 + 2.0 * (l2 + l3) + l4)
        except _Diverged as why:
            logger.warning("simulation diverged at t = %.6g s: %s", times[i + 1], why)
            return q_out[: i + 1], v_out[: i + 1], float(times[i + 1])
        sixth = h / 6.0
        q = q + sixth * (v + 2.0 * (v2 + v3) + v4)
        v = v + sixth * (k1 + 2.0 * (k2 + k3) + k4)
        size = max(abs(q).max(), abs(v).max())
        if not size <= DIVERGENCE_BOUND:  # also catches NaN
            logger.warning("simulation diverged at t = %.6g s: |state| = %g", times[i + 1], size)
            return q_out[: i + 1], v_out[: i + 1], float(times[i + 1])
        q_out[i + 1] = q
        v_out[i + 1] = v
    if progress is not None:
        progress(1.0)
    return q_out, v_out, None


def _tip_errors(model: RobotModel, q: np.ndarray, oMtip_reference: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return pose_residuals(model.forward_kinematics(q, TIP_FRAME), oMtip_reference[: len(q)])


def _first_outside_limits(model: RobotModel, times: np.ndarray, q: np.ndarray) -> dict[str, float]:
    """Joint name -> the first step time at which q leaves the model's limits (joints that do)."""
    outside = (q < model.lower_limits) | (q > model.upper_limits)
    return {model.joint_names[j]: float(times[int(np.argmax(outside[:, j]))])
            for j in range(outside.shape[1]) if outside[:, j].any()}


def _stable_step(plant: ActuatedPlant, reference: JointReference, max_step: float) -> float:
    """``max_step``, or less where the plant's friction is too fast for it (:data:`STIFF_STEP_FACTOR`),
    judged at up to 11 samples of the reference."""
    q = reference.q[np.unique(np.linspace(0, len(reference.q) - 1, 11).astype(int))]
    rate = max(plant.fastest_rate(qk) for qk in q)
    if rate * max_step <= STIFF_STEP_FACTOR:
        return max_step
    step = STIFF_STEP_FACTOR / rate
    logger.info("the actuated plant's fastest friction rate is %.4g 1/s: Runge-Kutta steps of at most %.4g s "
                "instead of %g s", rate, step, max_step)
    return step


def simulate_tracking(model: RobotModel, reference: JointReference, max_step: float = DEFAULT_MAX_STEP,
                      kp=DEFAULT_KP, kd=DEFAULT_KD, controllers=CONTROLLERS,
                      progress=None, controller_model: RobotModel | None = None,
                      engine: str = "model", actuation: ActuationModel | None | str = FROM_SET,
                      controller_actuation: ActuationModel | None | str = FROM_SET) -> dict[str, SimulationResult]:
    """Simulate the reference under feedforward and computed-torque control.

    Args:
        model: the plant (its forward dynamics and gravity are used).
        reference: the joint reference.
        max_step: the largest Runge-Kutta step [s]; with an actuation model whose friction is
            faster, less (:data:`STIFF_STEP_FACTOR`; the results' ``max_step`` says what was used).
        kp: position gain(s) [1/s^2], one or nv values.
        kd: velocity gain(s) [1/s], one or nv values.
        controllers: which of :data:`CONTROLLERS` to run.
        progress: called now and then as ``progress(controller, fraction)``, or None.
        controller_model: the model the controller believes in, which computes the
            feedforward efforts ``rnea(q_r, v_r, a_r)`` (default: the plant itself; another
            model, e.g. with another gravity or parameter set, measures robustness to model
            error).
        engine: ``"model"`` (Runge-Kutta 4 of ``model``'s forward dynamics) or ``"mujoco"``
            (:func:`psm_model.mujoco.plant.simulate_tracking`: MuJoCo steps the MJCF of
            ``model``, joint limits active, efforts held over each step; needs ``mujoco``).
        actuation: the plant's actuation model (:class:`psm_model.actuation.ActuationModel`),
            None for the rigid plant, or :data:`FROM_SET` (default): the actuation of
            ``model``'s parameter set (:func:`model_actuation`; None when it has none). The
            mujoco engine ignores it: its plant has what the MJCF says (docs/mujoco.md).
        controller_actuation: the actuation efforts the feedforward adds, None for none, or
            :data:`FROM_SET` (default): the plant's ``actuation``.
    Returns:
        controller name -> :class:`SimulationResult`.
    """
    if engine not in ENGINES:
        raise InvalidChoiceError("simulation engine", engine, ENGINES)
    if engine == "mujoco":
        from psm_model.mujoco import available

        if not available():
            raise InvalidValueError("the mujoco engine needs the mujoco package: pip install 'psm-model[mujoco]'")
        from psm_model.mujoco.plant import simulate_tracking as simulate_on_mujoco

        plant_actuation = model_actuation(model) if isinstance(actuation, str) else actuation
        return simulate_on_mujoco(model, reference, max_step=max_step, kp=kp, kd=kd, controllers=controllers,
                                  progress=progress, controller_model=controller_model,
                                  controller_actuation=plant_actuation if isinstance(controller_actuation, str)
                                  else controller_actuation)
    unknown = [c for c in controllers if c not in CONTROLLERS]
    if unknown:
        raise InvalidChoiceError("controller", unknown[0], CONTROLLERS)
    kp = validate_gains(kp, "kp", model.nv)
    kd = validate_gains(kd, "kd", model.nv)
    if reference.q.shape[1] != model.nq:
        raise DimensionError(f"the reference must have {model.nq} joints, got {reference.q.shape[1]}")
    controller_model = model if controller_model is None else controller_model
    if isinstance(actuation, str):
        if actuation != FROM_SET:
            raise InvalidChoiceError("actuation", actuation, [FROM_SET, "an ActuationModel", "None"])
        actuation = model_actuation(model)
    if isinstance(controller_actuation, str):
        if controller_actuation != FROM_SET:
            raise InvalidChoiceError("controller actuation", controller_actuation, [FROM_SET, "an ActuationModel", "None"])
        controller_actuation = actuation
    if actuation is not None:
        max_step = _stable_step(ActuatedPlant(model, actuation), reference, max_step)
    times, _ = step_grid(reference.t, max_step)
    stages = stage_times(times) if len(times) > 1 else times
    q_s, v_s, a_s = reference(stages)
    effort = np.asarray(controller_model.rnea(q_s, v_s, a_s), dtype=float)
    if controller_actuation is not None:
        effort = effort + actuation_feedforward(controller_model, controller_actuation, times, q_s, v_s, a_s)
    q_ref, v_ref = q_s[0::2], v_s[0::2]
    oMtip_reference = model.forward_kinematics(q_ref, TIP_FRAME)
    logger.info("simulating %d steps of at most %g s (%d stage efforts)", len(times) - 1, max_step, len(stages))
    results = {}
    for controller in controllers:
        closed = controller == "computed_torque"
        q, v, diverged = integrate(model, times, effort, q_ref[0], v_ref[0],
                                   q_s if closed else None, v_s if closed else None,
                                   kp if closed else None, kd if closed else None,
                                   None if progress is None else (lambda f, c=controller: progress(c, f)),
                                   actuation=actuation)
        position, angle = _tip_errors(model, q, oMtip_reference)
        results[controller] = SimulationResult(
            controller=controller, t=times[: len(q)], q=q, v=v, q_reference=q_ref[: len(q)],
            tip_position_error=position, tip_orientation_error=angle,
            kp=kp if closed else None, kd=kd if closed else None, diverged_at=diverged, max_step=max_step,
            left_limits=_first_outside_limits(model, times[: len(q)], q), joint_names=tuple(model.joint_names),
            units=tuple(model.joint_units))
    return results
