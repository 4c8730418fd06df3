"""The report's iterative IK (section 4.1) on any robot model, as named steps.

The method: gradient-like steps far from the target, the damped least-squares (DLS) step of
the report's eq 10 close to it, the iterate kept inside the joint limits, restarts from other
seeds when an attempt fails, and a reason for every sample that does not converge.

Conventions (every function below):

- The model is any :class:`~psm_model.backends.RobotModel`; the solver uses only
  ``nq``, ``joint_names``, ``lower_limits`` / ``upper_limits``, ``forward_kinematics(q,
  frame)`` and ``frame_jacobian(q, frame)`` (``LOCAL_WORLD_ALIGNED``), and, for restarts on a
  robot that is not a PSM, ``random_configuration``. A Pinocchio-backed
  :class:`~psm_model.backends.pinocchio.PsmModel` is evaluated through one ``pin.computeFrameJacobian``
  per iteration (the same pose and Jacobian, one call instead of two).
- Targets are poses of ``frame`` (default the tool tip, ``tool_tip_link``) in the model's
  world frame (the URDF root; ``rcm_link`` for the PSM): positions [m], rotations as 3 x 3
  matrices.
- The error is ``e = (p_target - p(q), log3(R_target R(q)^T))`` [m, rad] in the world frame,
  **linear part first** as in Pinocchio's Jacobian rows (this module never builds a twist);
  position-only IK uses the first three rows. ``|e|`` mixes metres and radians, as the
  report does.
- The Jacobian ``J`` is the frame's ``LOCAL_WORLD_ALIGNED`` Jacobian, restricted to the
  *solved joints* (:func:`solved_joints`; for the PSM's tip every joint but the jaw). Its
  linear rows are the report's analytic Jacobian of eq 9, ``J_v - [p] J_w``.
- Joint values are in the model's configuration order [rad, m for prismatic joints];
  joints the solver does not move keep their seed values.

The steps, in the order :func:`solve_iterative` runs them:

1. checks: :meth:`IterativeOptions.check`, :func:`check_targets`, :func:`solved_joints`,
   :func:`start_configuration`; then :func:`build_problem` fixes everything an attempt needs;
2. the step: :func:`dls_step` (eq 10), used as the near phase with the fixed damping
   ``lambda`` and as the far phase with an adaptive damping ``mu`` (Levenberg-Marquardt,
   default), or :func:`gradient_step` (the report's plain gradient far phase);
   :func:`next_iterate` keeps the iterate in the limits (:func:`projected_dls_step`);
3. one attempt from one seed: :func:`run_attempt` (stops on convergence, on the iteration
   cap, or when ``|e|`` stagnates);
4. restart seeds: :func:`restart_seeds`;
5. reasons for failure: :func:`failure_reason`, :func:`near_rcm_reason`.

The answer is never clamped afterwards: a sample that does not reach the tolerances (for
example because its solution is outside the limits) is reported as not converged, with its
error and the joints resting on a limit. Along a path each sample starts from the previous
sample's answer (warm start).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import partial

import numpy as np
import pinocchio as pin
from scipy.linalg.lapack import dposv as _posv

from psm_model.constants import ARM_JOINTS, TIP_FRAME
from psm_model.errors import DimensionError, InvalidChoiceError, InvalidValueError
from psm_model.ik.closed_form import ROTATION_TOLERANCE, _rotation_defect
from psm_model.ik.geometry import HOME_CONFIGURATION
from psm_model.ik.result import IKResult, IKStatus

logger = logging.getLogger(__name__)

#: The default iteration cap of one attempt (a sample may take ``1 + restarts`` attempts).
MAX_ITERATIONS = 100
#: The largest iteration cap accepted by :meth:`IterativeOptions.check` (a command-line
#: option can be checked against it up front): about 3 s of one attempt at ~30 us per iteration.
MAX_ITERATIONS_LIMIT = 100_000
#: Default stagnation window: an attempt stops when ``|e|`` has not fallen by the relative
#: amount :data:`STALL_DECREASE` over this many iterations (0 disables the stop).
STALL_ITERATIONS = 30
#: The relative decrease of ``|e|`` that counts as progress (0.1 %).
STALL_DECREASE = 1e-3
#: Targets closer than this to the RCM are refused [m] (as the dVRK controller does; PSMs only).
RCM_DISTANCE_MIN = 1e-3
#: Far-phase step kinds (see :class:`IterativeOptions`).
FAR_STEPS = ("levenberg-marquardt", "gradient")
#: The far phase's first damping, relative to the mean squared Jacobian entry per row.
MU_START = 1e-2
#: Factor on ``mu`` after a far step that did not reduce ``|e|`` (the step is rejected).
MU_GROW = 4.0
#: Divisor of ``mu`` after a far step that reduced ``|e|``.
MU_SHRINK = 3.0
#: Roll of the PSM's restart seeds [rad].
RESTART_ROLLS = (0.0, np.pi / 2, -np.pi / 2, np.pi)
#: A joint whose Jacobian column has no entry above this [m or rad per joint unit] does not
#: move the frame (:func:`solved_joints`).
MOVING_COLUMN = 1e-12
#: Joints within this of a limit [rad, m] count as resting on it.
LIMIT_MARGIN = 1e-12

_LOCAL_WORLD_ALIGNED = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


# ---------------------------------------------------------------------------------------------
# options and input checks
# ---------------------------------------------------------------------------------------------
@dataclass
class IterativeOptions:
    """Tolerances and caps of :func:`solve_iterative`.

    Attributes:
        position_tolerance: converged when the position error is below this [m].
        orientation_tolerance: ... and the orientation error below this [rad] (pose mode).
        max_iterations: iteration cap per attempt (1 .. :data:`MAX_ITERATIONS_LIMIT`).
        damping: lambda of eq 10 (``lambda^2`` is added to ``J J^T``) [dimensionless in the
            report; here in the units of J, about m].
        gradient_threshold: the far phase while ``|e|`` is above this (0.1 in the report)
            [m and rad mixed].
        far_step: the far phase's step: ``"levenberg-marquardt"`` (default: eq 10 with an
            adaptive damping mu, which grows towards the gradient step ``J^T e / mu`` when a
            step fails and shrinks when it succeeds) or ``"gradient"`` (the report's plain
            gradient step, with the Cauchy length; slow from far away).
        warm_start: start each sample from the previous answer, extrapolated linearly from
            the two before it when both converged (else every sample from the seed).
        restarts: when a sample does not converge, retry it this many times (the attempt
            with the smallest final error is kept); 0 disables. On a PSM the seeds are the
            straight tool aimed at the target with roll 0, pi/2, -pi/2, pi; on other robots
            uniform random configurations (see :func:`restart_seeds`).
        stall_iterations: stop an attempt when ``|e|`` has not fallen by
            :data:`STALL_DECREASE` (relative) over this many iterations; 0 disables.
        restart_seed: seed of the random restart configurations (robots other than the PSM);
            sample ``k`` draws from ``numpy.random.default_rng((restart_seed, k))``.
        record_history: keep the error norm of every iteration (the report's Fig. 8).
        progress: called as ``progress(done, total)`` after each sample, or None.
    """

    position_tolerance: float = 1e-11
    orientation_tolerance: float = 1e-11
    max_iterations: int = MAX_ITERATIONS
    damping: float = 1e-5
    gradient_threshold: float = 0.1
    far_step: str = "levenberg-marquardt"
    warm_start: bool = True
    restarts: int = 4
    stall_iterations: int = STALL_ITERATIONS
    restart_seed: int = 0
    record_history: bool = True
    progress: Callable[[int, int], None] | None = None

    def check(self) -> IterativeOptions:
        """Return self when every option is in its domain.

        Raises:
            InvalidValueError: a non-positive or non-finite tolerance or threshold, a negative
                damping, an iteration cap outside 1 .. :data:`MAX_ITERATIONS_LIMIT`, or a
                negative or non-integer ``restarts`` / ``stall_iterations``.
            InvalidChoiceError: an unknown ``far_step``.
        """
        for name in ("position_tolerance", "orientation_tolerance", "gradient_threshold"):
            value = getattr(self, name)
            if not (_is_real(value) and np.isfinite(value) and value > 0):
                raise InvalidValueError(f"{name} must be positive, got {value!r}")
        if not (_is_real(self.damping) and np.isfinite(self.damping) and self.damping >= 0):
            raise InvalidValueError(f"damping must be >= 0, got {self.damping!r}")
        if self.far_step not in FAR_STEPS:
            raise InvalidChoiceError("far step", self.far_step, FAR_STEPS)
        if not (_is_integer(self.max_iterations) and 1 <= self.max_iterations <= MAX_ITERATIONS_LIMIT):
            raise InvalidValueError(f"max_iterations must be an integer from 1 to {MAX_ITERATIONS_LIMIT:,}, "
                                    f"got {self.max_iterations!r}")
        for name in ("restarts", "stall_iterations"):
            value = getattr(self, name)
            if not (_is_integer(value) and value >= 0):
                raise InvalidValueError(f"{name} must be a non-negative integer, got {value!r}")
        if not _is_integer(self.restart_seed):
            raise InvalidValueError(f"restart_seed must be an integer, got {self.restart_seed!r}")
        return self


def _is_real(value) -> bool:
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)


def _is_integer(value) -> bool:
    return _is_real(value) and float(value).is_integer()


def check_targets(position, rotation=None) -> tuple[np.ndarray, np.ndarray | None]:
    """The targets as checked arrays.

    Args:
        position: frame positions in the world frame, (N, 3) or (3,) [m].
        rotation: frame orientations in the world frame, (N, 3, 3) or (3, 3), or None for
            position-only IK.

    Returns:
        (positions (N, 3), rotations (N, 3, 3) or None), float arrays.

    Raises:
        DimensionError: a wrong shape, or rotations whose count differs from the positions'.
        InvalidValueError: a non-finite entry, or a matrix that is not a rotation
            (``|R^T R - I|`` or ``|det R - 1|`` above the closed form's
            ``ROTATION_TOLERANCE``, 1e-6); the message names the first bad sample.
    """
    positions = np.atleast_2d(np.asarray(position, dtype=float))
    if positions.ndim != 2 or positions.shape[1] != 3:
        raise DimensionError(f"position must be a (3,) or (N, 3) array, got shape {np.shape(position)}")
    finite = np.isfinite(positions).all(axis=1)
    if not finite.all():
        raise InvalidValueError(f"position: sample {int(np.flatnonzero(~finite)[0])} has a non-finite entry")
    if rotation is None:
        return positions, None
    rotations = np.asarray(rotation, dtype=float)
    if rotations.shape[-2:] != (3, 3) or rotations.ndim not in (2, 3):
        raise DimensionError(f"rotation must be a (3, 3) or (N, 3, 3) array, got shape {rotations.shape}")
    rotations = rotations.reshape(-1, 3, 3)
    if len(rotations) != len(positions):
        raise DimensionError(f"rotation must have shape (N, 3, 3) matching position's N = {len(positions)}, "
                             f"got {np.shape(rotation)}")
    finite = np.isfinite(rotations).all(axis=(1, 2))
    if not finite.all():
        raise InvalidValueError(f"rotation: sample {int(np.flatnonzero(~finite)[0])} has a non-finite entry")
    defect = _rotation_defect(rotations.transpose(2, 1, 0))
    if not np.all(defect <= ROTATION_TOLERANCE):
        bad = int(np.flatnonzero(~(defect <= ROTATION_TOLERANCE))[0])
        raise InvalidValueError(f"rotation: sample {bad} is not a rotation (R^T R != I or det < 0)")
    return positions, rotations


def _short_names(model) -> tuple[str, ...]:
    """The model's joint names without its prefix."""
    prefix = getattr(model, "prefix", "") or ""
    return tuple(name[len(prefix):] if prefix and name.startswith(prefix) else name for name in model.joint_names)


def is_psm_arm(model) -> bool:
    """Whether the model's first joints are the PSM's yaw, pitch, insertion and roll (prefix
    ignored): then the world origin is the RCM, targets near it are refused and the restart
    seeds aim the shaft (:func:`restart_seeds`)."""
    return _short_names(model)[:4] == ARM_JOINTS[:4]


def default_configuration(model) -> np.ndarray:
    """The default first seed, (nq,) [rad, m].

    For a PSM (:func:`is_psm_arm`): :data:`~psm_model.ik.geometry.HOME_CONFIGURATION` on the
    arm joints it names (shaft along -z, 12 cm inserted), the other joints at 0, clipped into
    the limits. For any other robot: the middle of each joint's range (0 for a joint with an
    infinite limit).
    """
    lower, upper = np.asarray(model.lower_limits, dtype=float), np.asarray(model.upper_limits, dtype=float)
    if is_psm_arm(model):
        q = np.zeros(model.nq)
        home = dict(zip(ARM_JOINTS, HOME_CONFIGURATION))
        for index, name in enumerate(_short_names(model)):
            q[index] = home.get(name, 0.0)
    else:
        with np.errstate(invalid="ignore"):
            q = np.where(np.isfinite(lower) & np.isfinite(upper), 0.5 * (lower + upper), 0.0)
    return np.clip(q, lower, upper)


def solved_joints(model, frame: str = TIP_FRAME, joints: Sequence[str] | None = None,
                  q: np.ndarray | None = None) -> np.ndarray:
    """Indices (into the model's q) of the joints the solver moves, ascending.

    Args:
        model: a RobotModel.
        frame: the frame whose pose is solved for.
        joints: joint names (prefix optional) to solve for; None: every joint that moves
            ``frame``, i.e. whose column of the frame Jacobian at ``q`` has an entry above
            :data:`MOVING_COLUMN`. (A revolute joint's column holds its unit axis and a
            prismatic one's its unit direction, so a joint upstream of the frame never has a
            zero column; one that does not move it, such as the PSM's jaw for the tip, has
            an exactly zero column.)
        q: the configuration of that test (nq,); default :func:`default_configuration`.

    Raises:
        UnknownJointError: a name in ``joints`` is not a joint of the model.
        UnknownFrameError: ``frame`` is not a frame of the model.
        InvalidValueError: a joint named twice, an empty list, or no joint moves ``frame``.
    """
    if joints is not None:
        if isinstance(joints, str):
            joints = [joints]
        indices = [model.joint_index(name) for name in joints]
        if not indices:
            raise InvalidValueError("joints: no joint to solve for")
        if len(set(indices)) != len(indices):
            raise InvalidValueError(f"joints: a joint is named twice in {list(joints)}")
        return np.array(sorted(indices), dtype=int)
    q = default_configuration(model) if q is None else q
    jacobian = np.asarray(model.frame_jacobian(q, frame, "LOCAL_WORLD_ALIGNED"))
    moving = np.flatnonzero(np.abs(jacobian).max(axis=0) > MOVING_COLUMN)
    if not moving.size:
        raise InvalidValueError(f"no joint of the model moves frame {frame!r}")
    return moving


def start_configuration(model, solved: np.ndarray, q_previous=None) -> np.ndarray:
    """The first sample's seed as a full configuration (nq,), clipped into the limits.

    Args:
        model: a RobotModel.
        solved: indices of the solved joints (:func:`solved_joints`).
        q_previous: None (:func:`default_configuration`), a full configuration (nq,), the
            solved joints' values (len(solved),), or, on a PSM, the six arm joints (6,)
            [rad, m]. (When two of these lengths coincide, the full configuration wins, then
            the solved joints.)

    Raises:
        DimensionError: a vector of another length.
        InvalidValueError: a non-finite entry.
    """
    start = default_configuration(model)
    if q_previous is None:
        return start
    seed = np.asarray(q_previous, dtype=float)
    arm = len(ARM_JOINTS) if _short_names(model)[:len(ARM_JOINTS)] == ARM_JOINTS else None
    sizes = sorted({len(solved), model.nq} | ({arm} if arm else set()))
    if seed.ndim != 1 or seed.shape[0] not in sizes:
        raise DimensionError(f"q_previous must be a vector of {' or '.join(map(str, sizes))} joint values, "
                             f"got shape {seed.shape}")
    if not np.all(np.isfinite(seed)):
        raise InvalidValueError("q_previous has a non-finite entry")
    if seed.shape[0] == model.nq:
        start = seed.copy()
    elif seed.shape[0] == len(solved):
        start[solved] = seed
    else:
        start[:arm] = seed
    return np.clip(start, model.lower_limits, model.upper_limits)


# ---------------------------------------------------------------------------------------------
# the problem: what every attempt of one solve shares
# ---------------------------------------------------------------------------------------------
def frame_kinematics(model, frame: str = TIP_FRAME) -> Callable[[np.ndarray], tuple]:
    """``q (nq,) -> (R (3, 3), p (3,), J (6, nv))`` of ``frame`` in the world frame.

    ``J`` is the ``LOCAL_WORLD_ALIGNED`` frame Jacobian, rows linear first. The returned
    ``R`` and ``p`` may be views into the model's workspace, valid until the next call; ``J``
    is a fresh array. A :class:`~psm_model.backends.pinocchio.PsmModel` is evaluated with one
    ``pin.computeFrameJacobian`` (which also updates the frame placement); any other model
    through its ``forward_kinematics`` and ``frame_jacobian``.

    Raises:
        UnknownFrameError: ``frame`` is not a frame of the model.
    """
    from psm_model.backends.pinocchio import PsmModel

    if isinstance(model, PsmModel):
        return partial(_pinocchio_frame_state, model.model, model.data, model.frame_id(frame))
    return partial(_protocol_frame_state, model, frame)


def _pinocchio_frame_state(pin_model, data, frame_id: int, q: np.ndarray) -> tuple:
    """Pinocchio's frame Jacobian and, from the same pass, the frame placement ``oMf``."""
    jacobian = pin.computeFrameJacobian(pin_model, data, q, frame_id, _LOCAL_WORLD_ALIGNED)
    placement = data.oMf[frame_id]
    return placement.rotation, placement.translation, jacobian


def _protocol_frame_state(model, frame: str, q: np.ndarray) -> tuple:
    """The frame pose and Jacobian through the RobotModel protocol (two calls)."""
    pose = model.forward_kinematics(q, frame)
    return pose[:3, :3], pose[:3, 3], np.asarray(model.frame_jacobian(q, frame, "LOCAL_WORLD_ALIGNED"))


@dataclass(frozen=True)
class IterativeProblem:
    """What every attempt of one solve shares (built by :func:`build_problem`).

    Attributes:
        kinematics: ``q -> (R, p, J)`` of the target frame (:func:`frame_kinematics`).
        lower, upper: the model's joint limits, (nq,) [rad, m].
        columns: the solved joints (:func:`solved_joints`) as a slice when contiguous, else
            an index array: ``q[columns]`` and ``J[:, columns]`` select them.
        lower_solved, upper_solved: their limits moved inwards by :data:`LIMIT_MARGIN`: a
            joint at or beyond them rests on its limit.
        names: the solved joints' names (prefix removed), for reasons.
        rows: 6 (pose) or 3 (position) error rows.
        near_shift: ``lambda^2 I`` (rows, rows), the near phase's eq 10 damping [m^2].
        tolerance_p2, tolerance_w2: squared tolerances [m^2, rad^2].
        threshold: ``|e|`` above which the far phase runs.
        max_iterations: iteration cap per attempt.
        far_gradient: whether the far phase takes gradient steps (else Levenberg-Marquardt).
        stall_iterations: stagnation window (0: none).
        psm_arm: whether the model is a PSM (:func:`is_psm_arm`).
        bounds: (lower, upper) per joint as floats, for :func:`within_limits`.
        identity: the (rows, rows) identity (the far phase's shift is ``mu`` times it).
    """

    kinematics: Callable[[np.ndarray], tuple]
    lower: np.ndarray
    upper: np.ndarray
    columns: slice | np.ndarray
    lower_solved: np.ndarray
    upper_solved: np.ndarray
    names: tuple[str, ...]
    rows: int
    near_shift: np.ndarray
    tolerance_p2: float
    tolerance_w2: float
    threshold: float
    max_iterations: int
    far_gradient: bool
    stall_iterations: int
    psm_arm: bool
    bounds: tuple[tuple[float, float], ...]
    identity: np.ndarray


def build_problem(model, solved: np.ndarray, options: IterativeOptions, pose_mode: bool,
                  frame: str = TIP_FRAME) -> IterativeProblem:
    """Fix the limits, damping, tolerances and frame evaluation of one solve.

    Args:
        model: a RobotModel.
        solved: indices of the solved joints, ascending (:func:`solved_joints`).
        options: checked :class:`IterativeOptions`.
        pose_mode: pose (6 error rows) or position-only (3 rows) IK.
        frame: the target frame.
    """
    lower = np.asarray(model.lower_limits, dtype=float).copy()
    upper = np.asarray(model.upper_limits, dtype=float).copy()
    solved = np.asarray(solved, dtype=int)
    contiguous = bool(np.all(np.diff(solved) == 1))
    columns = slice(int(solved[0]), int(solved[-1]) + 1) if contiguous else solved
    rows = 6 if pose_mode else 3
    short = _short_names(model)
    return IterativeProblem(
        kinematics=frame_kinematics(model, frame), lower=lower, upper=upper, columns=columns,
        lower_solved=lower[solved] + LIMIT_MARGIN, upper_solved=upper[solved] - LIMIT_MARGIN,
        names=tuple(short[j] for j in solved), rows=rows,
        near_shift=float(options.damping) ** 2 * np.eye(rows),
        tolerance_p2=float(options.position_tolerance) ** 2, tolerance_w2=float(options.orientation_tolerance) ** 2,
        threshold=float(options.gradient_threshold), max_iterations=int(options.max_iterations),
        far_gradient=options.far_step == "gradient", stall_iterations=int(options.stall_iterations),
        psm_arm=is_psm_arm(model), bounds=tuple(zip(lower.tolist(), upper.tolist())), identity=np.eye(rows))


def within_limits(q: np.ndarray, bounds: Sequence[tuple[float, float]]) -> bool:
    """Whether every joint of q (nq,) is inside its (lower, upper) bounds (a Python loop:
    cheaper than numpy on a handful of joints)."""
    return all(low <= value <= high for (low, high), value in zip(bounds, q.tolist()))


def frame_error(problem: IterativeProblem, q: np.ndarray, p_target: np.ndarray, r_target: np.ndarray | None):
    """The Jacobian and the error of the frame at q.

    Args:
        problem: the solve's :class:`IterativeProblem`.
        q: a configuration (nq,) [rad, m].
        p_target: target position (3,) in the world frame [m].
        r_target: target rotation (3, 3) in the world frame, or None (position only).

    Returns:
        ``(J (6, nv), e (rows,), |e_p|^2 [m^2], |e_w|^2 [rad^2])`` with
        ``e = (p_target - p, log3(R_target R^T))`` (linear first, world frame).
    """
    rotation, position, jacobian = problem.kinematics(q)
    error = np.empty(problem.rows)
    error[:3] = p_target - position
    e_p2 = float(error[:3] @ error[:3])
    if r_target is None:
        return jacobian, error, e_p2, 0.0
    error[3:] = pin.log3(r_target @ rotation.T)
    return jacobian, error, e_p2, float(error[3:] @ error[3:])


# ---------------------------------------------------------------------------------------------
# the step
# ---------------------------------------------------------------------------------------------
def dls_step(jacobian: np.ndarray, error: np.ndarray, shift: np.ndarray) -> np.ndarray:
    """The damped least-squares step of eq 10, ``dq = J^T (J J^T + D)^-1 e``.

    Args:
        jacobian: ``J`` (rows, k), solved columns only [m or rad per joint unit].
        error: ``e`` (rows,) [m, rad].
        shift: ``D`` (rows, rows): ``lambda^2 I`` in the near phase, ``mu I`` in the far phase.

    Returns:
        ``dq`` (k,) [rad, m]. Solved by Cholesky; by least squares if ``J J^T + D`` is
        singular.
    """
    normal = jacobian @ jacobian.T + shift
    _, solution, info = _posv(normal, error)
    if info != 0:
        solution = np.linalg.lstsq(normal, error, rcond=None)[0]
    return jacobian.T @ solution


def _blocked(q_solved, step, lower_solved, upper_solved) -> np.ndarray:
    """Joints resting on a limit that the step pushes outwards, (k,) bools."""
    return ((q_solved <= lower_solved) & (step < 0.0)) | ((q_solved >= upper_solved) & (step > 0.0))


def projected_dls_step(jacobian, error, shift, q_solved, lower_solved, upper_solved) -> np.ndarray:
    """:func:`dls_step` with the joints that rest on a limit and are pushed outwards removed
    (their columns zeroed, so their step is 0 and the others make up for them).

    Args:
        jacobian, error, shift: as for :func:`dls_step`.
        q_solved: the solved joints' values (k,) [rad, m].
        lower_solved, upper_solved: their limits moved inwards by :data:`LIMIT_MARGIN`.
    """
    step = dls_step(jacobian, error, shift)
    blocked = _blocked(q_solved, step, lower_solved, upper_solved)
    if blocked.any():
        free = jacobian.copy()
        free[:, blocked] = 0.0
        step = dls_step(free, error, shift)
    return step


def gradient_step(jacobian, error, q_solved, lower_solved, upper_solved) -> np.ndarray:
    """The report's gradient step ``alpha g``, ``g = J^T e``, with the Cauchy length
    ``alpha = |g|^2 / |J g|^2`` (the exact minimum of the linearised error along ``g``), the
    joints resting on a limit and pushed outwards removed from ``g``.

    Arguments as for :func:`projected_dls_step`; returns ``dq`` (k,) [rad, m].
    """
    gradient = jacobian.T @ error
    gradient[_blocked(q_solved, gradient, lower_solved, upper_solved)] = 0.0
    along = jacobian @ gradient
    return (gradient @ gradient) / max(along @ along, 1e-300) * gradient


def far_damping(jacobian: np.ndarray) -> float:
    """The far phase's first ``mu``: :data:`MU_START` times the mean squared entry per row
    of ``J`` (rows, k) (``mu`` is added to ``J J^T``, so it is in its units) [m^2]."""
    return MU_START * float(np.einsum("ij,ij->", jacobian, jacobian)) / jacobian.shape[0]


def next_iterate(problem: IterativeProblem, q: np.ndarray, jacobian: np.ndarray, error: np.ndarray,
                 far: bool, mu: float) -> np.ndarray:
    """The trial configuration after one step from q, inside the limits.

    Args:
        problem: the solve's :class:`IterativeProblem`.
        q: the current configuration (nq,) [rad, m].
        jacobian: the frame Jacobian at q (6, nv) (all columns; the solved ones are used).
        error: the error at q (rows,).
        far: whether ``|e|`` is above the far-phase threshold.
        mu: the far phase's Levenberg-Marquardt damping (unused in the near phase and with
            gradient steps).

    Returns:
        A new configuration (nq,): the step of the phase (:func:`gradient_step`, or
        :func:`dls_step` with ``mu I`` far and ``lambda^2 I`` near); when it leaves the
        limits, the step recomputed without the blocked joints (:func:`projected_dls_step`)
        and the result clipped into the limits.
    """
    columns = problem.columns
    j_solved = jacobian[:problem.rows, columns]
    gradient = far and problem.far_gradient
    if gradient:
        step = gradient_step(j_solved, error, q[columns], problem.lower_solved, problem.upper_solved)
    else:
        shift = mu * problem.identity if far else problem.near_shift
        step = dls_step(j_solved, error, shift)
    trial = q.copy()
    trial[columns] += step
    if within_limits(trial, problem.bounds):
        return trial
    if not gradient:
        step = projected_dls_step(j_solved, error, shift, q[columns], problem.lower_solved, problem.upper_solved)
    trial = q.copy()
    trial[columns] += step
    np.clip(trial, problem.lower, problem.upper, out=trial)
    return trial


# ---------------------------------------------------------------------------------------------
# one attempt
# ---------------------------------------------------------------------------------------------
#: Why an attempt stopped.
STOPS = ("converged", "iteration cap", "stalled")


@dataclass
class Attempt:
    """The outcome of :func:`run_attempt`.

    Attributes:
        q: the last accepted iterate (nq,) [rad, m].
        converged: both tolerances met.
        iterations: iterations taken (rejected far steps count).
        position_error2: ``|p_target - p(q)|^2`` [m^2].
        orientation_error2: ``|log3(R_target R(q)^T)|^2`` [rad^2] (0 in position mode).
        stop: one of :data:`STOPS`.
    """

    q: np.ndarray
    converged: bool
    iterations: int
    position_error2: float
    orientation_error2: float
    stop: str

    @property
    def error2(self) -> float:
        """``|e|^2`` [m^2 + rad^2, mixed as in the report]."""
        return self.position_error2 + self.orientation_error2


def run_attempt(problem: IterativeProblem, q: np.ndarray, p_target: np.ndarray, r_target: np.ndarray | None,
                trace: list | None = None) -> Attempt:
    """Iterate from one seed until convergence, the iteration cap or stagnation.

    Each iteration: below the threshold, the eq 10 step with ``lambda^2 I`` (accepted);
    above it, the far step: Levenberg-Marquardt (``mu`` starts at :func:`far_damping`; a step
    that does not reduce ``|e|`` is rejected and ``mu`` grows by :data:`MU_GROW`, an accepted
    one divides it by :data:`MU_SHRINK`) or the gradient step (always accepted).
    Stagnation: when the smallest ``|e|`` so far has not fallen by the relative amount
    :data:`STALL_DECREASE` over ``problem.stall_iterations`` iterations, the attempt stops.

    Args:
        problem: the solve's :class:`IterativeProblem`.
        q: the seed (nq,) [rad, m], inside the limits.
        p_target: target position (3,) in the world frame [m].
        r_target: target rotation (3, 3), or None (position only).
        trace: when a list, ``|e|`` is appended before each iteration and after the last.
    """
    mu = 0.0
    jacobian, error, e_p2, e_w2 = frame_error(problem, q, p_target, r_target)
    size = math.sqrt(e_p2 + e_w2)
    best, best_iteration = size, 0
    iteration = 0
    cap, stall = problem.max_iterations, problem.stall_iterations
    lm_far = not problem.far_gradient
    while True:
        if trace is not None:
            trace.append(size)
        if e_p2 <= problem.tolerance_p2 and e_w2 <= problem.tolerance_w2:
            stop = "converged"
            break
        if iteration == cap:
            stop = "iteration cap"
            break
        if stall and iteration - best_iteration >= stall:
            stop = "stalled"
            break
        iteration += 1
        far = size > problem.threshold
        if far and lm_far and mu == 0.0:
            mu = far_damping(jacobian[:problem.rows, problem.columns])
        trial = next_iterate(problem, q, jacobian, error, far, mu)
        evaluated = frame_error(problem, trial, p_target, r_target)
        trial_size = math.sqrt(evaluated[2] + evaluated[3])
        if far and lm_far:
            if trial_size >= size:  # the step did not help: damp more (towards gradient) and retry
                mu *= MU_GROW
                continue
            mu /= MU_SHRINK
        q = trial
        jacobian, error, e_p2, e_w2 = evaluated
        size = trial_size
        if size < best * (1.0 - STALL_DECREASE):
            best, best_iteration = size, iteration
    return Attempt(q=q, converged=stop == "converged", iterations=iteration, position_error2=e_p2,
                   orientation_error2=e_w2, stop=stop)


# ---------------------------------------------------------------------------------------------
# restart seeds
# ---------------------------------------------------------------------------------------------
def aimed_seed(problem: IterativeProblem, start: np.ndarray, p_target: np.ndarray, roll: float) -> np.ndarray:
    """A PSM restart seed: the straight tool aimed at the target, with the given roll.

    Yaw and pitch point the shaft (through the RCM at the world origin) at ``p_target`` [m],
    insertion is its distance, roll is ``roll`` [rad]; the other solved joints are 0 and the
    unsolved ones keep ``start``'s values; clipped into the limits. Returns (nq,).
    """
    seed = start.copy()
    distance = float(np.linalg.norm(p_target))
    seed[0] = np.arctan2(p_target[0], -p_target[2])
    seed[1] = np.arcsin(np.clip(-p_target[1] / distance, -1.0, 1.0))
    seed[2] = distance
    seed[3] = roll
    after_roll = np.arange(problem.lower.shape[0])[problem.columns]
    seed[after_roll[after_roll > 3]] = 0.0
    return np.clip(seed, problem.lower, problem.upper)


def restart_seeds(problem: IterativeProblem, model, start: np.ndarray, p_target: np.ndarray, count: int,
                  rng: np.random.Generator | None = None) -> list[np.ndarray]:
    """The seeds (nq,) of up to ``count`` restarts of one sample.

    On a PSM (``problem.psm_arm``): :func:`aimed_seed` with roll 0, pi/2, -pi/2, pi in turn
    (cycling). On any other robot: the solved joints uniform in their limits
    (``model.random_configuration(rng)``), the others at ``start``.

    Args:
        problem: the solve's :class:`IterativeProblem`.
        model: the RobotModel (for its random configurations).
        start: the sample's first seed (nq,), whose unsolved joints are kept.
        p_target: the target position (3,) [m].
        count: the number of seeds.
        rng: the random generator (non-PSM robots); default seeded with 0.
    """
    if problem.psm_arm:
        return [aimed_seed(problem, start, p_target, RESTART_ROLLS[k % len(RESTART_ROLLS)]) for k in range(count)]
    rng = np.random.default_rng(0) if rng is None else rng
    seeds = []
    for _ in range(count):
        seed = start.copy()
        seed[problem.columns] = np.asarray(model.random_configuration(rng), dtype=float)[problem.columns]
        seeds.append(np.clip(seed, problem.lower, problem.upper))
    return seeds


# ---------------------------------------------------------------------------------------------
# reasons for failure
# ---------------------------------------------------------------------------------------------
def near_rcm_reason(p_target: np.ndarray) -> str:
    """The reason for refusing a PSM target (3,) [m] within :data:`RCM_DISTANCE_MIN` of the RCM."""
    distance = float(np.linalg.norm(p_target))
    return f"target {distance * 1000:.3g} mm from the RCM (minimum {RCM_DISTANCE_MIN * 1000:g} mm)"


def failure_reason(problem: IterativeProblem, attempt: Attempt, iterations: int, pose_mode: bool) -> str:
    """One line for a sample that did not converge.

    Args:
        problem: the solve's :class:`IterativeProblem`.
        attempt: the kept (smallest-error) attempt.
        iterations: the iterations of all the sample's attempts.
        pose_mode: whether to give the orientation error.

    Returns:
        e.g. ``"not converged after 500 iterations (position error 0.0798 m); insertion at
        its limit; best attempt stalled (|e| fell less than 0.1% in 30 iterations)"``.
    """
    text = (f"not converged after {iterations} iterations (position error {math.sqrt(attempt.position_error2):.3g} m"
            + (f", orientation error {math.sqrt(attempt.orientation_error2):.3g} rad" if pose_mode else "") + ")")
    q_solved = attempt.q[problem.columns]
    at_limit = [name for name, value, low, high in zip(problem.names, q_solved, problem.lower_solved,
                                                       problem.upper_solved) if value <= low or value >= high]
    if at_limit:
        text += f"; {', '.join(at_limit)} at {'its limit' if len(at_limit) == 1 else 'their limits'}"
    if attempt.stop == "stalled":
        text += (f"; best attempt stalled (|e| fell less than {STALL_DECREASE:.1%} in "
                 f"{problem.stall_iterations} iterations)")
    else:
        text += f"; best attempt reached the iteration cap ({problem.max_iterations})"
    return text


# ---------------------------------------------------------------------------------------------
# the solver
# ---------------------------------------------------------------------------------------------
@dataclass
class _Outputs:
    """The per-sample outputs :func:`solve_iterative` fills in, one row per target.

    Attributes:
        q: the solved joints of each sample (N, k) [rad, m].
        status: :class:`IKStatus` codes (N,), int8.
        iterations: iterations of all of a sample's attempts (N,).
        position_error: ``|p_target - p(q)|`` (N,) [m]; NaN for a refused target.
        orientation_error: ``|log3(R_target R(q)^T)|`` (N,) [rad]; NaN for a refused target.
        reasons: one line per sample that did not converge.
        history: each sample's ``|e|`` trace, or None when not recorded.
    """

    q: np.ndarray
    status: np.ndarray
    iterations: np.ndarray
    position_error: np.ndarray
    orientation_error: np.ndarray
    reasons: dict[int, str]
    history: list[np.ndarray] | None


def _empty_outputs(count: int, solved_count: int, record_history: bool) -> _Outputs:
    """The outputs of ``count`` samples of ``solved_count`` joints, before any is solved."""
    return _Outputs(q=np.empty((count, solved_count)), status=np.zeros(count, dtype=np.int8),
                    iterations=np.zeros(count, dtype=int), position_error=np.empty(count),
                    orientation_error=np.zeros(count), reasons={}, history=[] if record_history else None)


def _sample_seed(problem: IterativeProblem, options: IterativeOptions, outputs: _Outputs, k: int,
                 q: np.ndarray, start: np.ndarray, ok_code: int) -> np.ndarray:
    """Sample ``k``'s first seed (nq,) [rad, m]: ``start`` without warm start; else the previous
    answer ``q``, moved by the last step of the path when the two samples before converged
    (linear extrapolation), clipped into the limits."""
    if not options.warm_start:
        return start.copy()
    if k >= 2 and outputs.status[k - 1] == ok_code and outputs.status[k - 2] == ok_code:
        # along a path, start from the linear extrapolation of the last two answers
        q = q.copy()
        q[problem.columns] += outputs.q[k - 1] - outputs.q[k - 2]
        np.clip(q, problem.lower, problem.upper, out=q)
    return q


def _record_near_rcm(outputs: _Outputs, k: int, q_solved: np.ndarray, p_target: np.ndarray) -> None:
    """Record sample ``k`` as a target refused near the RCM: the seed's solved joints kept,
    NaN errors, the reason, an empty history."""
    outputs.q[k] = q_solved
    outputs.status[k] = IKStatus.NEAR_RCM
    outputs.position_error[k] = outputs.orientation_error[k] = np.nan
    outputs.reasons[k] = near_rcm_reason(p_target)
    if outputs.history is not None:
        outputs.history.append(np.zeros(0))


def _best_attempt(problem: IterativeProblem, model, options: IterativeOptions, k: int, q: np.ndarray,
                  start: np.ndarray, p_target: np.ndarray, r_target: np.ndarray | None,
                  trace: list | None) -> tuple[Attempt, int]:
    """Solve sample ``k`` from the seed ``q``, then from the restart seeds while it has not
    converged; returns the kept attempt (the first that converged, else the smallest ``|e|``)
    and the iterations of all the attempts."""
    best = run_attempt(problem, q, p_target, r_target, trace)
    used = best.iterations
    if not best.converged and options.restarts:
        rng = None if problem.psm_arm else np.random.default_rng((int(options.restart_seed), k))
        for seed in restart_seeds(problem, model, start, p_target, int(options.restarts), rng):
            candidate = run_attempt(problem, seed, p_target, r_target, trace)
            used += candidate.iterations
            if candidate.converged or candidate.error2 < best.error2:
                best = candidate
            if best.converged:
                break
    return best, used


def _record_attempt(problem: IterativeProblem, outputs: _Outputs, k: int, best: Attempt, used: int,
                    pose_mode: bool, trace: list | None) -> None:
    """Record sample ``k``'s kept attempt: its solved joints, iterations, errors [m, rad],
    status and reason when it did not converge, and its ``|e|`` trace."""
    outputs.q[k] = best.q[problem.columns]
    outputs.iterations[k] = used
    outputs.position_error[k] = math.sqrt(best.position_error2)
    outputs.orientation_error[k] = math.sqrt(best.orientation_error2)
    if not best.converged:
        outputs.status[k] = IKStatus.NOT_CONVERGED
        outputs.reasons[k] = failure_reason(problem, best, used, pose_mode)
    if outputs.history is not None and trace is not None:
        outputs.history.append(np.array(trace))


def _solve_samples(model, problem: IterativeProblem, options: IterativeOptions, start: np.ndarray,
                   targets_p: np.ndarray, targets_r: np.ndarray | None, outputs: _Outputs) -> None:
    """Solve every target in turn into ``outputs`` (each sample seeded by :func:`_sample_seed`),
    refusing PSM targets within :data:`RCM_DISTANCE_MIN` of the RCM, and report progress."""
    count = len(targets_p)
    pose_mode = targets_r is not None
    near_rcm = problem.psm_arm & ((targets_p * targets_p).sum(axis=1) < RCM_DISTANCE_MIN ** 2)
    q = start.copy()
    ok_code = int(IKStatus.OK)  # (an enum member lookup per sample is not free)
    for k in range(count):
        q = _sample_seed(problem, options, outputs, k, q, start, ok_code)
        p_target = targets_p[k]
        if near_rcm[k]:
            _record_near_rcm(outputs, k, q[problem.columns], p_target)
            continue
        r_target = targets_r[k] if targets_r is not None else None
        trace: list[float] | None = [] if outputs.history is not None else None
        best, used = _best_attempt(problem, model, options, k, q, start, p_target, r_target, trace)
        q = best.q
        _record_attempt(problem, outputs, k, best, used, pose_mode, trace)
        if options.progress is not None:
            options.progress(k + 1, count)


def solve_iterative(model, position, rotation=None, q_previous=None, options: IterativeOptions | None = None,
                    frame: str = TIP_FRAME, joints: Sequence[str] | None = None) -> IKResult:
    """Iterative IK for a batch (a path) of frame targets, on any RobotModel.

    Args:
        model: a :class:`~psm_model.backends.RobotModel`: a
            :class:`~psm_model.backends.pinocchio.PsmModel` (``full``, ``simplified``, any URDF) or a
            :class:`~psm_model.backends.poe.PoeModel`.
        position: target positions of ``frame`` in the world frame (rcm_link for the PSM),
            (N, 3) or (3,) [m].
        rotation: target orientations (N, 3, 3) or (3, 3) for pose IK; None for position-only.
        q_previous: the first seed: a full configuration (nq,), the solved joints, or on a
            PSM the six arm joints (6,) (see :func:`start_configuration`); default
            :func:`default_configuration` (for the PSM
            :data:`~psm_model.ik.geometry.HOME_CONFIGURATION`).
        options: :class:`IterativeOptions`.
        frame: the frame to place (default the tool tip, ``tool_tip_link``; prefix optional).
        joints: names of the joints to solve for; default every joint that moves ``frame``
            (:func:`solved_joints`). The others keep the seed's values.

    Returns:
        An :class:`IKResult` (method ``"iterative"``): ``q`` (N, k) holds the solved joints
        (``result.joint_names``; for the PSM's tip the six arm joints), with iterations and
        history; ``result.configurations()`` gives full configurations (N, nq).

    Raises:
        DimensionError: malformed targets or seed (shapes).
        InvalidValueError: non-finite targets or seed, a target matrix that is not a
            rotation, options out of their domain, or no joint that moves ``frame``.
        InvalidChoiceError: an unknown far step, frame or joint name.
    """
    options = (options or IterativeOptions()).check()
    targets_p, targets_r = check_targets(position, rotation)
    pose_mode = targets_r is not None
    solved = solved_joints(model, frame, joints)
    start = start_configuration(model, solved, q_previous)
    problem = build_problem(model, solved, options, pose_mode, frame)
    count = len(targets_p)
    outputs = _empty_outputs(count, len(solved), options.record_history)
    _solve_samples(model, problem, options, start, targets_p, targets_r, outputs)
    if outputs.status.any():
        logger.info("iterative IK: %d of %d samples did not converge", int(np.count_nonzero(outputs.status)), count)
    return IKResult(q=outputs.q, status=outputs.status, reasons=outputs.reasons,
                    position_error=outputs.position_error, orientation_error=outputs.orientation_error,
                    method="iterative", mode="pose" if pose_mode else "position", iterations=outputs.iterations,
                    history=outputs.history, joint_names=problem.names, template=start, columns=solved,
                    jaw_column=jaw_column(model, solved))


def jaw_column(model, solved: np.ndarray) -> int | None:
    """The index of a joint named ``jaw`` (prefix removed) that is not solved, else None: the
    joint :meth:`IKResult.configurations` sets to its ``jaw`` argument."""
    names = _short_names(model)
    if "jaw" in names and names.index("jaw") not in set(np.asarray(solved).tolist()):
        return names.index("jaw")
    return None
