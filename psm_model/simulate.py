"""Forward simulation of the PSM under feedforward efforts and computed-torque control.

The plant is the model's own forward dynamics, q'' = M(q)^-1 (tau - h(q, q')), of any
:class:`psm_model.robot_model.RobotModel` (for :class:`psm_model.model.PsmModel`: the CRBA
mass matrix with ``pin.Convention.WORLD``, exact on mimic models, and a Cholesky solve, since
``aba`` refuses mimic models). No joint limits, friction or actuator dynamics are modelled.

Integration: classical fixed-step Runge-Kutta 4. Each sample interval [t_k, t_k+1] is split
into ``ceil((t_k+1 - t_k) / max_step)`` equal steps (default ``max_step`` 1 ms), so every sample
is a step point. The reference q_r(t), v_r(t), a_r(t) is the piecewise quintic of
:class:`psm_model.derivatives.JointReference`, evaluated at every Runge-Kutta stage time (step
points and step midpoints), and the feedforward effort there is
``tau_ff(t) = rnea(q_r(t), v_r(t), a_r(t))`` of the same model, evaluated in one batch
before integrating. At the samples this is exactly the effort ``psm-id`` writes.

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

Errors are measured at every step point: joint error q - q_r, tool-tip position error
|p_tip(q) - p_tip(q_r)| [m] and orientation error (rotation angle of R_r^T R) [rad], both in
rcm_link.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np

from psm_model._arrays import root_mean_square
from psm_model.constants import TIP_FRAME
from psm_model.derivatives import JointReference
from psm_model.errors import DimensionError, InvalidChoiceError, InvalidValueError
from psm_model.poe.lie import pose_residuals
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


def _gains(value, name: str, size: int) -> np.ndarray:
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


def integrate(model: RobotModel, times: np.ndarray, stage_effort: np.ndarray, q0, v0,
              stage_q=None, stage_v=None, kp=None, kd=None,
              progress=None) -> tuple[np.ndarray, np.ndarray, float | None]:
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
    Returns:
        (q, v, diverged_at): states at the step points (M', nq) with M' = M unless the run
        diverged at ``diverged_at`` [s]: a state entry not finite or beyond
        :data:`DIVERGENCE_BOUND`, or the mass matrix not positive definite there.
    """
    forward_dynamics = model.forward_dynamics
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

    def acceleration(qk, vk, j):
        try:
            a = forward_dynamics(qk, vk, stage_effort[j])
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
            k1 = acceleration(q, v, j)
            q2, v2 = q + half * v, v + half * k1
            k2 = acceleration(q2, v2, j + 1)
            q3, v3 = q + half * v2, v + half * k2
            k3 = acceleration(q3, v3, j + 1)
            q4, v4 = q + h * v3, v + h * k3
            k4 = acceleration(q4, v4, j + 2)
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


def simulate_tracking(model: RobotModel, reference: JointReference, max_step: float = DEFAULT_MAX_STEP,
                      kp=DEFAULT_KP, kd=DEFAULT_KD, controllers=CONTROLLERS,
                      progress=None, controller_model: RobotModel | None = None,
                      engine: str = "model") -> dict[str, SimulationResult]:
    """Simulate the reference under feedforward and computed-torque control.

    Args:
        model: the plant (its forward dynamics and gravity are used).
        reference: the joint reference.
        max_step: the largest Runge-Kutta step [s].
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

        return simulate_on_mujoco(model, reference, max_step=max_step, kp=kp, kd=kd, controllers=controllers,
                                  progress=progress, controller_model=controller_model)
    unknown = [c for c in controllers if c not in CONTROLLERS]
    if unknown:
        raise InvalidChoiceError("controller", unknown[0], CONTROLLERS)
    kp = _gains(kp, "kp", model.nv)
    kd = _gains(kd, "kd", model.nv)
    if reference.q.shape[1] != model.nq:
        raise DimensionError(f"the reference must have {model.nq} joints, got {reference.q.shape[1]}")
    controller_model = model if controller_model is None else controller_model
    times, _ = step_grid(reference.t, max_step)
    stages = stage_times(times) if len(times) > 1 else times
    q_s, v_s, a_s = reference(stages)
    effort = np.asarray(controller_model.rnea(q_s, v_s, a_s), dtype=float)
    q_ref, v_ref = q_s[0::2], v_s[0::2]
    oMtip_reference = model.forward_kinematics(q_ref, TIP_FRAME)
    logger.info("simulating %d steps of at most %g s (%d stage efforts)", len(times) - 1, max_step, len(stages))
    results = {}
    for controller in controllers:
        closed = controller == "computed_torque"
        q, v, diverged = integrate(model, times, effort, q_ref[0], v_ref[0],
                                   q_s if closed else None, v_s if closed else None,
                                   kp if closed else None, kd if closed else None,
                                   None if progress is None else (lambda f, c=controller: progress(c, f)))
        position, angle = _tip_errors(model, q, oMtip_reference)
        results[controller] = SimulationResult(
            controller=controller, t=times[: len(q)], q=q, v=v, q_reference=q_ref[: len(q)],
            tip_position_error=position, tip_orientation_error=angle,
            kp=kp if closed else None, kd=kd if closed else None, diverged_at=diverged, max_step=max_step,
            left_limits=_first_outside_limits(model, times[: len(q)], q), joint_names=tuple(model.joint_names),
            units=tuple(model.joint_units))
    return results
