"""What every simulation plant shares: defaults, the step grid, gains, the result type.

The plants (:mod:`psm_model.simulation.rk4`, the model's own forward dynamics, and
:mod:`psm_model.simulation.mujoco_plant`, MuJoCo on the MJCF) both build on this module;
:func:`psm_model.simulation.simulate_tracking` chooses between them.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np

from psm_model._arrays import root_mean_square
from psm_model.actuation import ActuationModel
from psm_model.errors import InvalidChoiceError, InvalidValueError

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
#: MJCF (joint limits active; :mod:`psm_model.simulation.mujoco_plant`).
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


class Diverged(Exception):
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

    A model of the packaged PSM (one with a ``variant``, e.g. :class:`psm_model.backends.pinocchio.PsmModel`
    from :func:`psm_model.load_model`) has its set's ``actuation:`` section; any other model
    (a foreign URDF, :class:`psm_model.backends.poe.PoeModel`) has none.
    """
    variant = getattr(model, "variant", None)
    parameter_set = getattr(variant, "parameter_set", None)
    return getattr(parameter_set, "actuation", None)


