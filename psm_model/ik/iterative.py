"""The report's iterative IK (section 4.1): gradient steps far away, damped Newton close by.

Per iteration, with the tip pose from Pinocchio (``pin.computeFrameJacobian`` on the model's
mimic-aware chain, which also updates the tip placement):

- the error ``e`` is the position error ``p_target - p(q)`` [m], stacked (pose mode) over the
  orientation error ``log3(R_target R(q)^T)`` [rad], both in rcm_link. Note the order:
  **linear part first**, as Pinocchio's Jacobian rows; this module never builds a twist;
- the Jacobian ``J_a`` is the tip's ``LOCAL_WORLD_ALIGNED`` frame Jacobian (arm columns only):
  its linear rows are the report's analytic Jacobian of eq 9, ``J_v - [p] J_w`` built from
  the space Jacobian, and its angular rows ``J_w``;
- while ``|e| > gradient_threshold`` (0.1 as in the report; m and rad mixed, as there) the
  step is a gradient step ``dq = alpha J_a^T e`` with the Cauchy step length
  ``alpha = |g|^2 / |J_a g|^2`` (``g = J_a^T e``, the exact line minimum of the linearised
  error); below it, the damped least-squares (Levenberg-Marquardt) step of eq 10,
  ``dq = J_a^T (J_a J_a^T + lambda^2 I)^-1 e``;
- the iterate is kept inside the joint limits (projected after each step). The answer is
  never clamped afterwards: a sample that does not reach the tolerances within the
  iteration cap (for example because its solution is outside the limits) is reported as not
  converged, with its error and the joints resting on a limit.

Along a path each sample starts from the previous sample's answer (warm start).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from scipy.linalg.lapack import dposv as _posv

from psm_model.errors import DescriptionError, DimensionError, InvalidChoiceError
from psm_model.ik.closed_form import ROTATION_TOLERANCE, _rotation_defect
from psm_model.ik.geometry import ARM_JOINTS, HOME_CONFIGURATION
from psm_model.ik.result import IKResult, IKStatus

logger = logging.getLogger(__name__)

#: Targets closer than this to the RCM are refused [m] (as the dVRK controller does).
RCM_DISTANCE_MIN = 1e-3
#: Far-phase step kinds (see :class:`IterativeOptions`).
FAR_STEPS = ("levenberg-marquardt", "gradient")
#: The far phase's first damping, relative to the mean squared Jacobian entry per row.
MU_START = 1e-2
#: Roll of the restart seeds [rad].
RESTART_ROLLS = (0.0, np.pi / 2, -np.pi / 2, np.pi)


@dataclass
class IterativeOptions:
    """Tolerances and caps of :func:`solve_iterative`.

    Attributes:
        position_tolerance: converged when the position error is below this [m].
        orientation_tolerance: ... and the orientation error below this [rad] (pose mode).
        max_iterations: iteration cap per sample.
        damping: lambda of eq 10 (``lambda^2`` is added to ``J J^T``) [dimensionless in the
            report; here in the units of J, about m].
        gradient_threshold: the far phase while ``|e|`` is above this (0.1 in the report).
        far_step: the far phase's step: ``"levenberg-marquardt"`` (default: eq 10 with an
            adaptive damping mu, which grows towards the gradient step ``J^T e / mu`` when a
            step fails and shrinks when it succeeds) or ``"gradient"`` (the report's plain
            gradient step, with the Cauchy length; slow from far away).
        warm_start: start each sample from the previous answer, extrapolated linearly from
            the two before it when both converged (else every sample from the seed).
        restarts: when a sample does not converge, retry it this many times from the
            straight tool aimed at the target with roll 0, pi/2, -pi/2, pi (the attempt with
            the smallest final error is kept); 0 disables.
        record_history: keep the error norm of every iteration (the report's Fig. 8).
        progress: called as ``progress(done, total)`` after each sample, or None.
    """

    position_tolerance: float = 1e-11
    orientation_tolerance: float = 1e-11
    max_iterations: int = 100
    damping: float = 1e-5
    gradient_threshold: float = 0.1
    far_step: str = "levenberg-marquardt"
    warm_start: bool = True
    restarts: int = 4
    record_history: bool = True
    progress: Callable[[int, int], None] | None = None

    def check(self) -> "IterativeOptions":
        """Raise DimensionError for a non-positive tolerance, cap or negative damping."""
        for name in ("position_tolerance", "orientation_tolerance", "gradient_threshold"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise DimensionError(f"{name} must be positive, got {value!r}")
        if not (np.isfinite(self.damping) and self.damping >= 0):
            raise DimensionError(f"damping must be >= 0, got {self.damping!r}")
        if self.far_step not in FAR_STEPS:
            raise InvalidChoiceError("far step", self.far_step, FAR_STEPS)
        if int(self.max_iterations) != self.max_iterations or self.max_iterations < 1:
            raise DimensionError(f"max_iterations must be a positive integer, got {self.max_iterations!r}")
        return self


def _dls_step(j_arm, error, shift):
    """Eq 10: ``J^T (J J^T + D)^-1 e`` (Cholesky; least squares if J J^T + D is singular)."""
    _, solution, info = _posv(j_arm @ j_arm.T + shift, error)
    if info != 0:
        solution = np.linalg.lstsq(j_arm @ j_arm.T + shift, error, rcond=None)[0]
    return j_arm.T @ solution


def _projected_dls_step(j_arm, error, shift, q_arm, lower_arm, upper_arm):
    """:func:`_dls_step` without the joints resting on a limit and pushed outwards."""
    step = _dls_step(j_arm, error, shift)
    blocked = ((q_arm <= lower_arm) & (step < 0.0)) | ((q_arm >= upper_arm) & (step > 0.0))
    if blocked.any():
        j_free = j_arm.copy()
        j_free[:, blocked] = 0.0
        step = _dls_step(j_free, error, shift)
    return step


def _projected_gradient_step(j_arm, error, q_arm, lower_arm, upper_arm):
    """The gradient step ``alpha J^T e`` with the Cauchy length, blocked joints removed."""
    gradient = j_arm.T @ error
    blocked = ((q_arm <= lower_arm) & (gradient < 0.0)) | ((q_arm >= upper_arm) & (gradient > 0.0))
    gradient[blocked] = 0.0
    along = j_arm @ gradient
    return (gradient @ gradient) / max(along @ along, 1e-300) * gradient


def solve_iterative(psm, position, rotation=None, q_previous=None, options: IterativeOptions | None = None,
                    frame: str = "tool_tip_link") -> IKResult:
    """Iterative IK for a batch (a path) of tip targets, with Pinocchio FK and Jacobians.

    Args:
        psm: a :class:`~psm_model.model.PsmModel` (``full`` or ``simplified``).
        position: tip positions in rcm_link, (N, 3) or (3,) [m].
        rotation: tip orientations (N, 3, 3) or (3, 3) for pose IK; None for position-only.
        q_previous: the first seed, arm joints (6,) (or (7,)); default
            :data:`~psm_model.ik.geometry.HOME_CONFIGURATION`.
        options: :class:`IterativeOptions`.
        frame: the tip frame.

    Returns:
        An :class:`IKResult` (method ``"iterative"``) with iterations and history.

    Raises:
        DimensionError: malformed targets, seed or options.
    """
    options = (options or IterativeOptions()).check()
    targets_p = np.atleast_2d(np.asarray(position, dtype=float))
    if targets_p.ndim != 2 or targets_p.shape[1] != 3 or not np.all(np.isfinite(targets_p)):
        raise DimensionError(f"position must be a finite (N, 3) array, got shape {np.shape(position)}")
    pose_mode = rotation is not None
    if pose_mode:
        targets_r = np.asarray(rotation, dtype=float).reshape(-1, 3, 3)
        if len(targets_r) != len(targets_p) or not np.all(np.isfinite(targets_r)):
            raise DimensionError(f"rotation must be finite with shape (N, 3, 3) matching position, "
                                 f"got {np.shape(rotation)}")
        defect = _rotation_defect(targets_r.transpose(2, 1, 0))
        if not np.all(defect <= ROTATION_TOLERANCE):
            bad = int(np.flatnonzero(~(defect <= ROTATION_TOLERANCE))[0])
            raise DimensionError(f"rotation: sample {bad} is not a rotation (R^T R != I or det < 0)")
    seed = np.array(HOME_CONFIGURATION if q_previous is None else q_previous, dtype=float).ravel()
    if seed.shape[0] not in (6, 7) or not np.all(np.isfinite(seed)):
        raise DimensionError(f"q_previous must be a finite (6,) or (7,) vector, got {seed.shape}")

    names = tuple(name[len(psm.prefix):] if psm.prefix and name.startswith(psm.prefix) else name
                  for name in psm.joint_names[: len(ARM_JOINTS)])
    if names != ARM_JOINTS:
        raise DescriptionError(f"{psm.source}: the iterative IK needs the joints {', '.join(ARM_JOINTS)} first, "
                               f"got {', '.join(names)}")
    model, data = psm.model, psm.data
    fid = psm.frame_id(frame)
    lower = model.lowerPositionLimit.copy()
    upper = model.upperPositionLimit.copy()
    arm = len(ARM_JOINTS)
    rows = 6 if pose_mode else 3
    lower_arm, upper_arm = lower[:arm] + 1e-12, upper[:arm] - 1e-12
    damping = float(options.damping) ** 2 * np.eye(rows)
    identity = np.eye(rows)
    tol_p2, tol_w2 = float(options.position_tolerance) ** 2, float(options.orientation_tolerance) ** 2
    threshold = float(options.gradient_threshold)
    cap = int(options.max_iterations)
    far_gradient = options.far_step == "gradient"
    reference = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    compute_jacobian = pin.computeFrameJacobian
    log3 = pin.log3
    sqrt = math.sqrt
    placements = data.oMf  # updated in place by computeFrameJacobian
    bounds = list(zip(lower.tolist(), upper.tolist()))

    def within(q):
        return all(low <= value <= high for (low, high), value in zip(bounds, q.tolist()))

    def evaluate(q, p_target, r_target):
        """Jacobian (6, nv), error (rows,), squared position and orientation errors at q."""
        jacobian = compute_jacobian(model, data, q, fid, reference)
        placement = placements[fid]
        error = np.empty(rows)
        error[:3] = p_target - placement.translation
        e_p2 = error[:3] @ error[:3]
        if r_target is None:
            return jacobian, error, e_p2, 0.0
        error[3:] = log3(r_target @ placement.rotation.T)
        return jacobian, error, e_p2, error[3:] @ error[3:]

    def attempt(q, p_target, r_target, trace):
        """One run from q; returns (q, converged, iterations, e_p2, e_w2)."""
        converged = False
        mu = 0.0
        jacobian, error, e_p2, e_w2 = evaluate(q, p_target, r_target)
        size = sqrt(e_p2 + e_w2)
        iteration = 0
        while True:
            if trace is not None:
                trace.append(size)
            if e_p2 <= tol_p2 and e_w2 <= tol_w2:
                converged = True
                break
            if iteration == cap:
                break
            iteration += 1
            far = size > threshold
            j_arm = jacobian[:rows, :arm]
            if far and far_gradient:
                step = _projected_gradient_step(j_arm, error, q[:arm], lower_arm, upper_arm)
            else:
                if far:
                    if mu == 0.0:
                        mu = MU_START * float(np.einsum("ij,ij->", j_arm, j_arm)) / rows
                    shift = mu * identity
                else:
                    shift = damping
                step = _dls_step(j_arm, error, shift)
            trial = q.copy()
            trial[:arm] += step
            if not within(trial):
                if not (far and far_gradient):
                    step = _projected_dls_step(j_arm, error, shift, q[:arm], lower_arm, upper_arm)
                trial = q.copy()
                trial[:arm] += step
                np.clip(trial, lower, upper, out=trial)
            evaluated = evaluate(trial, p_target, r_target)
            trial_size = sqrt(evaluated[2] + evaluated[3])
            if far and not far_gradient:
                if trial_size >= size:  # the step did not help: damp more (towards gradient) and retry
                    mu *= 4.0
                    continue
                mu /= 3.0
            q = trial
            jacobian, error, e_p2, e_w2 = evaluated
            size = trial_size
        return q, converged, iteration, e_p2, e_w2

    def aimed_seed(p_target, roll):
        """A restart seed: the straight tool aimed at the target, with the given roll."""
        seed = start.copy()
        distance = float(np.linalg.norm(p_target))
        seed[0] = np.arctan2(p_target[0], -p_target[2])
        seed[1] = np.arcsin(np.clip(-p_target[1] / distance, -1.0, 1.0))
        seed[2] = distance
        seed[3] = roll
        seed[4:6] = 0.0
        return np.clip(seed, lower, upper)

    count = len(targets_p)
    q_out = np.empty((count, arm))
    status = np.zeros(count, dtype=np.int8)
    iterations = np.zeros(count, dtype=int)
    position_error = np.empty(count)
    orientation_error = np.zeros(count)
    history = [] if options.record_history else None
    start = np.zeros(model.nq)
    start[: len(seed)] = seed
    np.clip(start, lower, upper, out=start)
    q = start.copy()
    near_rcm = (targets_p * targets_p).sum(axis=1) < RCM_DISTANCE_MIN ** 2

    for k in range(count):
        if not options.warm_start:
            q = start.copy()
        elif k >= 2 and status[k - 1] == IKStatus.OK and status[k - 2] == IKStatus.OK:
            # along a path, start from the linear extrapolation of the last two answers
            q = q.copy()
            q[:arm] += q_out[k - 1] - q_out[k - 2]
            np.clip(q, lower, upper, out=q)
        p_target = targets_p[k]
        if near_rcm[k]:
            q_out[k] = q[:arm]
            status[k] = IKStatus.NEAR_RCM
            position_error[k] = np.nan
            orientation_error[k] = np.nan
            if history is not None:
                history.append(np.zeros(0))
            continue
        r_target = targets_r[k] if pose_mode else None
        trace = [] if history is not None else None
        q, converged, iteration, e_p2, e_w2 = attempt(q, p_target, r_target, trace)
        for restart in range(options.restarts if not converged else 0):
            retry = aimed_seed(p_target, RESTART_ROLLS[restart % len(RESTART_ROLLS)])
            candidate = attempt(retry, p_target, r_target, trace)
            iteration += candidate[2]
            if candidate[1] or candidate[3] + candidate[4] < e_p2 + e_w2:
                q, converged, _, e_p2, e_w2 = candidate
            if converged:
                break
        q_out[k] = q[:arm]
        iterations[k] = iteration
        position_error[k] = sqrt(e_p2)
        orientation_error[k] = sqrt(e_w2)
        if not converged:
            status[k] = IKStatus.NOT_CONVERGED
        if trace is not None:
            history.append(np.array(trace))
        if options.progress is not None:
            options.progress(k + 1, count)

    reasons = {}
    for k in np.flatnonzero(status):
        if status[k] == IKStatus.NEAR_RCM:
            distance = float(np.linalg.norm(targets_p[k]))
            reasons[int(k)] = f"target {distance * 1000:.3g} mm from the RCM (minimum {RCM_DISTANCE_MIN * 1000:g} mm)"
            continue
        at_limit = [ARM_JOINTS[j] for j in range(arm)
                    if q_out[k, j] <= lower[j] + 1e-12 or q_out[k, j] >= upper[j] - 1e-12]
        text = (f"not converged after {iterations[k]} iterations (position error {position_error[k]:.3g} m"
                + (f", orientation error {orientation_error[k]:.3g} rad" if pose_mode else "") + ")")
        if at_limit:
            text += f"; {', '.join(at_limit)} at {'its limit' if len(at_limit) == 1 else 'their limits'}"
        reasons[int(k)] = text
    if status.any():
        logger.info("iterative IK: %d of %d samples did not converge", int(np.count_nonzero(status)), count)
    return IKResult(q=q_out, status=status, reasons=reasons, position_error=position_error,
                    orientation_error=orientation_error, method="iterative",
                    mode="pose" if pose_mode else "position", iterations=iterations, history=history)
