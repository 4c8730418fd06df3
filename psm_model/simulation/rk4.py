"""Forward simulation of the PSM under feedforward efforts and computed-torque control.

The plant is the model's own forward dynamics, q'' = M(q)^-1 (tau - h(q, q')), of any
:class:`psm_model.backends.RobotModel` (for :class:`psm_model.backends.pinocchio.PsmModel`: the CRBA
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

import numpy as np
from scipy.linalg.lapack import dposv

from psm_model.actuation import COUNTERBALANCE_JOINT, ActuationModel, ChannelForm, channel_form
from psm_model.backends.base import RobotModel
from psm_model.constants import TIP_FRAME
from psm_model.derivatives import JointReference
from psm_model.errors import DimensionError, InvalidChoiceError, InvalidValueError
from psm_model.lie import pose_residuals
from psm_model.simulation.common import (CONTROLLERS, DEFAULT_KD, DEFAULT_KP, DEFAULT_MAX_STEP, DIVERGENCE_BOUND,
                                         FROM_SET, STIFF_STEP_FACTOR, SimulationResult, Diverged, model_actuation,
                                         stage_times, step_grid, validate_gains)

logger = logging.getLogger(__name__)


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


def _stage_acceleration(forward_dynamics, stage_effort: np.ndarray, kp: np.ndarray | None, kd: np.ndarray | None,
                        pd_reference: np.ndarray | None):
    """The acceleration at Runge-Kutta stage ``j``: ``acceleration(qk, vk, j, zk=None)`` [rad/s^2; m/s^2].

    The plant's ``forward_dynamics`` under the feedforward ``stage_effort[j]`` (with the Dahl
    states ``zk`` when given), plus, when ``kp`` is not None, the computed-torque PD
    acceleration ``pd_reference[j] - kp qk - kd vk``. A failure of the forward dynamics
    (M(q) not positive definite, an overflow) raises :class:`Diverged`.
    """
    closed = kp is not None

    def acceleration(qk, vk, j, zk=None):
        try:
            a = forward_dynamics(qk, vk, stage_effort[j]) if zk is None else forward_dynamics(qk, vk, stage_effort[j], zk)
        except InvalidValueError as why:  # M(q) not positive definite, or an overflow
            raise Diverged(str(why)) from None
        if closed:
            a = a + pd_reference[j] - kp * qk - kd * vk
        return a

    return acceleration


def _rk4_step(acceleration, q: np.ndarray, v: np.ndarray, h: float, j: int) -> tuple[np.ndarray, np.ndarray]:
    """One Runge-Kutta 4 step of length ``h`` [s] of the rigid plant from (q, v), its stages
    at the stage indices ``j``, ``j + 1``, ``j + 1``, ``j + 2``; returns the next (q, v)."""
    half = 0.5 * h
    k1 = acceleration(q, v, j)
    q2, v2 = q + half * v, v + half * k1
    k2 = acceleration(q2, v2, j + 1)
    q3, v3 = q + half * v2, v + half * k2
    k3 = acceleration(q3, v3, j + 1)
    q4, v4 = q + h * v3, v + h * k3
    k4 = acceleration(q4, v4, j + 2)
    sixth = h / 6.0
    return q + sixth * (v + 2.0 * (v2 + v3) + v4), v + sixth * (k1 + 2.0 * (k2 + k3) + k4)


def _rk4_dahl_step(acceleration, dahl_rate, q: np.ndarray, v: np.ndarray, z: np.ndarray, h: float,
                   j: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One Runge-Kutta 4 step of length ``h`` [s] of the plant with Dahl states from (q, v, z),
    ``z`` integrated with ``dahl_rate(v, z)``; returns the next (q, v, z)."""
    half = 0.5 * h
    k1, l1 = acceleration(q, v, j, z), dahl_rate(v, z)
    q2, v2, z2 = q + half * v, v + half * k1, z + half * l1
    k2, l2 = acceleration(q2, v2, j + 1, z2), dahl_rate(v2, z2)
    q3, v3, z3 = q + half * v2, v + half * k2, z + half * l2
    k3, l3 = acceleration(q3, v3, j + 1, z3), dahl_rate(v3, z3)
    q4, v4, z4 = q + h * v3, v + h * k3, z + h * l3
    k4, l4 = acceleration(q4, v4, j + 2, z4), dahl_rate(v4, z4)
    z = z + (h / 6.0) * (l1 + 2.0 * (l2 + l3) + l4)
    sixth = h / 6.0
    return q + sixth * (v + 2.0 * (v2 + v3) + v4), v + sixth * (k1 + 2.0 * (k2 + k3) + k4), z


def _stepper(model: RobotModel, stage_effort, stage_q, stage_v, kp, kd, actuation: ActuationModel | None, v0):
    """The RK4 step ``step(q, v, z, h, j) -> (q, v, z)`` of :func:`integrate`'s plant, and the
    initial Dahl states ``z`` (None for a plant without them, whose arithmetic is untouched)."""
    pd_reference = None
    if kp is not None:
        kp = np.asarray(kp, dtype=float)
        kd = np.asarray(kd, dtype=float)
        # The PD acceleration Kp (q_r - q) + Kd (v_r - v) = pd_reference[j] - (Kp q + Kd v).
        pd_reference = kp * np.asarray(stage_q) + kd * np.asarray(stage_v)
    plant = None if actuation is None else ActuatedPlant(model, actuation)
    forward_dynamics = model.forward_dynamics if plant is None else plant.acceleration
    acceleration = _stage_acceleration(forward_dynamics, stage_effort, kp, kd, pd_reference)
    if plant is None or not plant.has_dahl:
        return (lambda q, v, z, h, j: (*_rk4_step(acceleration, q, v, h, j), None)), None
    dahl_rate = plant.form.dahl_rate
    return (lambda q, v, z, h, j: _rk4_dahl_step(acceleration, dahl_rate, q, v, z, h, j)), plant.form.initial_dahl(v0)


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
    step, z = _stepper(model, stage_effort, stage_q, stage_v, kp, kd, actuation, v)

    report_every = max(1, (count - 1) // 100)
    for i in range(count - 1):
        if progress is not None and i % report_every == 0:
            progress(i / (count - 1))
        h = times[i + 1] - times[i]
        try:
            q, v, z = step(q, v, z, h, 2 * i)
        except Diverged as why:
            logger.warning("simulation diverged at t = %.6g s: %s", times[i + 1], why)
            return q_out[: i + 1], v_out[: i + 1], float(times[i + 1])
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




def simulate_tracking_rk4(model: RobotModel, reference: JointReference, max_step: float = DEFAULT_MAX_STEP,
                          kp=DEFAULT_KP, kd=DEFAULT_KD, controllers=CONTROLLERS, progress=None,
                          controller_model: RobotModel | None = None,
                          actuation: ActuationModel | None | str = FROM_SET,
                          controller_actuation: ActuationModel | None | str = FROM_SET) -> dict[str, SimulationResult]:
    """:func:`psm_model.simulation.simulate_tracking` with the model's own plant (arguments as there)."""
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
