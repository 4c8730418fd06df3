"""Forward simulation of the PSM under feedforward efforts and computed-torque control.

The plant is the Pinocchio mimic model: q'' = M(q)^-1 (tau - h(q, q')), with M from
``crba(..., pin.Convention.WORLD)`` (exact on mimic models; only its upper triangle is read:
the Cholesky solve ``LAPACK dposv`` with ``lower=0``) and h from ``nonLinearEffects``
(``aba`` refuses mimic models). No joint limits, friction or actuator dynamics are modelled.

Integration: classical fixed-step Runge-Kutta 4. Each sample interval [t_k, t_k+1] is split
into ``ceil((t_k+1 - t_k) / max_step)`` equal steps (default ``max_step`` 1 ms), so every sample
is a step point. The reference q_r(t), v_r(t), a_r(t) is the piecewise quintic of
:class:`psm_model.derivatives.JointReference`, evaluated at every Runge-Kutta stage time (step
points and step midpoints), and the feedforward effort there is
``tau_ff(t) = rnea(q_r(t), v_r(t), a_r(t))`` from the chosen backend, evaluated in one batch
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
import pinocchio as pin
from scipy.linalg.lapack import dposv

from psm_model._arrays import root_mean_square
from psm_model.derivatives import JointReference
from psm_model.errors import DimensionError, InvalidChoiceError
from psm_model.model import PSM_JOINTS, PsmModel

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
        DimensionError: more than :data:`MAX_STEPS` steps.
    """
    t = np.asarray(t, dtype=float)
    if not (isinstance(max_step, (int, float)) and math.isfinite(max_step) and max_step > 0):
        raise InvalidChoiceError("integration step", max_step, ["a positive number of seconds"])
    if len(t) < 2:
        return t.copy(), np.zeros(len(t), dtype=int)
    count = step_count(t, max_step)
    if not count <= MAX_STEPS:
        raise DimensionError(f"{count:.4g} Runge-Kutta steps of at most {max_step:g} s over {t[-1] - t[0]:g} s: "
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


def _gains(value, name: str) -> np.ndarray:
    try:
        gains = np.array(value, dtype=float)
    except (TypeError, ValueError):
        gains = None
    if gains is not None and gains.shape in ((), (1,)):
        gains = np.full(7, float(gains.reshape(-1)[0]))
    if gains is None or gains.shape != (7,) or not np.all(np.isfinite(gains)) or np.any(gains < 0):
        raise InvalidChoiceError(name, value, ["one or 7 finite non-negative numbers"])
    return gains


@dataclass
class SimulationResult:
    """One simulated run.

    Attributes:
        controller: ``"feedforward"`` or ``"computed_torque"``.
        t: step points [s], (M,).
        q: simulated positions, (M, 7).
        v: simulated velocities, (M, 7).
        q_reference: reference positions at the step points, (M, 7).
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
        engine: the plant, ``"model"`` or ``"mujoco"``.
        closure_error: MuJoCo only: the parallelogram's closure error max |q_mimic - (m q + b)|
            [rad] at each step point, (M,) (exactly 0 in the model plant, which has no loop).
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
    engine: str = "model"
    closure_error: np.ndarray | None = None
    limit_overshoot: dict[str, float] = field(default_factory=dict)

    @property
    def joint_error(self) -> np.ndarray:
        """q - q_r, (M, 7) [rad; m for insertion]."""
        return self.q - self.q_reference

    def metrics(self, joints=PSM_JOINTS) -> dict:
        """Max and RMS joint and tip errors, as a JSON-ready dict."""
        error = np.abs(self.joint_error)
        out = {
            "controller": self.controller,
            "engine": self.engine,
            "steps": int(len(self.t) - 1),
            "joint_error_max": {j: float(error[:, PSM_JOINTS.index(j)].max()) for j in joints},
            "joint_error_rms": {j: float(root_mean_square(error[:, PSM_JOINTS.index(j)])) for j in joints},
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
        if self.controller == "computed_torque":
            out["law"] = COMPUTED_TORQUE_LAW
            out["kp_per_s2"] = self.kp.tolist()
            out["kd_per_s"] = self.kd.tolist()
        return out

    def first_outside_limits(self, joints=PSM_JOINTS) -> tuple[float | None, str | None]:
        """The earliest time [s] one of ``joints`` left its limits, and that joint (or None, None)."""
        left = {name: t for name, t in self.left_limits.items() if name in joints}
        if not left:
            return None, None
        name = min(left, key=lambda j: (left[j], PSM_JOINTS.index(j)))
        return left[name], name

    def summary(self, joints=PSM_JOINTS) -> str:
        """One line: the largest tip errors and the largest error among ``joints``."""
        index = [PSM_JOINTS.index(name) for name in joints]
        worst = np.abs(self.joint_error[:, index]).max(axis=0)
        j = int(np.argmax(worst))
        text = (f"{self.controller}: tip error max {self.tip_position_error.max():.3g} m "
                f"(RMS {root_mean_square(self.tip_position_error):.3g} m), "
                f"orientation max {self.tip_orientation_error.max():.3g} rad, "
                f"largest joint error {worst[j]:.3g} {'m' if joints[j] == 'insertion' else 'rad'} ({joints[j]})")
        if self.closure_error is not None and len(self.closure_error):
            text += f", loop closure max {self.closure_error.max():.3g} rad"
        left_at, left_joint = self.first_outside_limits(joints)
        if left_at is not None:
            text += f"; {left_joint} left its limits at t = {left_at:.6g} s"
        if self.diverged_at is not None:
            text += f"; diverged at t = {self.diverged_at:.6g} s"
        return text


def integrate(psm: PsmModel, times: np.ndarray, stage_effort: np.ndarray, q0, v0,
              stage_q=None, stage_v=None, kp=None, kd=None,
              progress=None) -> tuple[np.ndarray, np.ndarray, float | None]:
    """Runge-Kutta 4 of the forward dynamics on fixed step points.

    Args:
        psm: the model (its gravity is used).
        times: step points [s], (M,).
        stage_effort: feedforward efforts at :func:`stage_times` (2 M - 1, 7).
        q0, v0: the initial state, (7,) each.
        stage_q, stage_v: reference positions and velocities at the stage times (computed
            torque), or None (feedforward only).
        kp, kd: gains (7,), or None.
        progress: called now and then with the fraction of steps done (0 to 1), or None.
    Returns:
        (q, v, diverged_at): states at the step points (M', 7) with M' = M unless the run
        diverged at ``diverged_at`` [s]: a state entry not finite or beyond
        :data:`DIVERGENCE_BOUND`, or the mass matrix not positive definite there.
    """
    model, data = psm.model, psm.data
    crba, nle, world = pin.crba, pin.nonLinearEffects, pin.Convention.WORLD
    count = len(times)
    q_out = np.empty((count, 7))
    v_out = np.empty((count, 7))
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
        # M(q) a = tau_ff - h(q, v); dposv reads M's upper triangle only (crba fills that).
        _, a, info = dposv(crba(model, data, qk, world), stage_effort[j] - nle(model, data, qk, vk), lower=0)
        if info != 0:
            raise _Diverged(f"mass matrix not positive definite at q = {qk.tolist()}")
        if closed:
            a += pd_reference[j] - kp * qk - kd * vk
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


def _tip_errors(psm: PsmModel, q: np.ndarray, oMtip_reference: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    oMtip = psm.forward_kinematics(q, "tool_tip_link")
    position = np.linalg.norm(oMtip[:, :3, 3] - oMtip_reference[: len(q), :3, 3], axis=1)
    # |R - R_r|_F = 2 sqrt(2) sin(angle / 2): accurate for small angles, unlike acos of the trace.
    chord = np.linalg.norm(oMtip[:, :3, :3] - oMtip_reference[: len(q), :3, :3], axis=(1, 2))
    angle = 2.0 * np.arcsin(np.clip(chord / (2.0 * math.sqrt(2.0)), 0.0, 1.0))
    return position, angle


def _first_outside_limits(psm: PsmModel, times: np.ndarray, q: np.ndarray) -> dict[str, float]:
    """Joint name -> the first step time at which q leaves the model's limits (joints that do)."""
    outside = (q < psm.lower_limits) | (q > psm.upper_limits)
    return {PSM_JOINTS[j]: float(times[int(np.argmax(outside[:, j]))])
            for j in range(outside.shape[1]) if outside[:, j].any()}


def simulate_tracking(psm: PsmModel, reference: JointReference, backend, max_step: float = DEFAULT_MAX_STEP,
                      kp=DEFAULT_KP, kd=DEFAULT_KD, controllers=CONTROLLERS,
                      progress=None, engine: str = "model") -> dict[str, SimulationResult]:
    """Simulate the reference under feedforward and computed-torque control.

    Args:
        psm: the plant (Pinocchio mimic model; its gravity is used).
        reference: the joint reference.
        backend: computes the feedforward efforts (``.rnea(Q, V, A)``, see
            :func:`psm_model.inverse_dynamics.make_backend`).
        max_step: the largest Runge-Kutta step [s].
        kp: position gain(s) [1/s^2], one or 7 values.
        kd: velocity gain(s) [1/s], one or 7 values.
        controllers: which of :data:`CONTROLLERS` to run.
        progress: called now and then as ``progress(controller, fraction)``, or None.
        engine: ``"model"`` (Runge-Kutta 4 of the model's forward dynamics) or ``"mujoco"``
            (:func:`psm_model.mujoco.plant.simulate_tracking`: MuJoCo steps the MJCF, efforts
            held over each step; needs the ``mujoco`` package).
    Returns:
        controller name -> :class:`SimulationResult`.
    """
    if engine not in ENGINES:
        raise InvalidChoiceError("simulation engine", engine, ENGINES)
    if engine == "mujoco":
        from psm_model.mujoco.plant import simulate_tracking as simulate_on_mujoco

        return simulate_on_mujoco(psm, reference, max_step=max_step, kp=kp, kd=kd, controllers=controllers,
                                  progress=progress)
    unknown = [c for c in controllers if c not in CONTROLLERS]
    if unknown:
        raise InvalidChoiceError("controller", unknown[0], CONTROLLERS)
    kp = _gains(kp, "kp")
    kd = _gains(kd, "kd")
    if reference.q.shape[1] != 7:
        raise DimensionError(f"the reference must have 7 joints, got {reference.q.shape[1]}")
    times, _ = step_grid(reference.t, max_step)
    stages = stage_times(times) if len(times) > 1 else times
    q_s, v_s, a_s = reference(stages)
    effort = np.asarray(backend.rnea(q_s, v_s, a_s), dtype=float)
    q_ref, v_ref = q_s[0::2], v_s[0::2]
    oMtip_reference = psm.forward_kinematics(q_ref, "tool_tip_link")
    logger.info("simulating %d steps of at most %g s (%d stage efforts)", len(times) - 1, max_step, len(stages))
    results = {}
    for controller in controllers:
        closed = controller == "computed_torque"
        q, v, diverged = integrate(psm, times, effort, q_ref[0], v_ref[0],
                                   q_s if closed else None, v_s if closed else None,
                                   kp if closed else None, kd if closed else None,
                                   None if progress is None else (lambda f, c=controller: progress(c, f)))
        position, angle = _tip_errors(psm, q, oMtip_reference)
        results[controller] = SimulationResult(
            controller=controller, t=times[: len(q)], q=q, v=v, q_reference=q_ref[: len(q)],
            tip_position_error=position, tip_orientation_error=angle,
            kp=kp if closed else None, kd=kd if closed else None, diverged_at=diverged, max_step=max_step,
            left_limits=_first_outside_limits(psm, times[: len(q)], q))
    return results
