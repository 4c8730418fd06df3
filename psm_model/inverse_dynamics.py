"""Inverse dynamics along a joint trajectory: the efforts that make the robot follow it.

For each sample, tau = M(q) a + C(q, v) v + g(q) (RNEA), with gravity a vector in the model's
world frame (rcm_link for the PSM). Any :class:`psm_model.backends.RobotModel` evaluates
it, a whole batch at once: the Pinocchio-backed :class:`psm_model.backends.pinocchio.PsmModel` runs
``pin.rneaInParallel`` on its :attr:`~psm_model.backends.pinocchio.PsmModel.threads` workers, the
hand-written :class:`psm_model.backends.poe.PoeModel` its batched Newton-Euler (they agree to 1e-8
relative, tested). Load either with ``psm_model.load_model(..., backend=...)``.

Efforts are in N m for revolute joints and N for prismatic ones (insertion), in the model's
joint order (:attr:`~psm_model.backends.RobotModel.joint_names`). Velocities and
accelerations come from the trajectory's rate columns when present, else from
:func:`psm_model.derivatives.complete_rates`.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from psm_model._arrays import as_batch, as_batches, as_vector, root_mean_square
from psm_model.derivatives import complete_rates
from psm_model.backends import RobotModel

logger = logging.getLogger(__name__)


def backend_name(model: RobotModel) -> str:
    """The backend name of a model (``"pinocchio"``, ``"poe"``, ...), for reports."""
    return getattr(model, "backend", type(model).__name__)


@dataclass
class EffortProfile:
    """Joint efforts along a trajectory.

    Attributes:
        t: sample times [s], (N,).
        effort: joint efforts [N m; N for prismatic joints], (N, nv).
        q: joint positions [rad; m], (N, nq).
        velocity: joint velocities used, (N, nv).
        acceleration: joint accelerations used, (N, nv).
        gravity_only: whether the efforts are gravity compensation only (v = a = 0).
        rates: where the velocities and accelerations came from.
        backend: the backend name.
        joint_names: the model's joint names, in column order.
    """

    t: np.ndarray
    effort: np.ndarray
    q: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    gravity_only: bool
    rates: str
    backend: str
    joint_names: tuple[str, ...] = ()

    @property
    def peak(self) -> np.ndarray:
        """max |effort| per joint, (nv,)."""
        return np.max(np.abs(self.effort), axis=0)

    @property
    def rms(self) -> np.ndarray:
        """Root mean square effort per joint, (nv,)."""
        return root_mean_square(self.effort, axis=0)

    def summary(self, joints=None) -> str:
        """One line: the sample count, then peak and RMS effort of each of ``joints`` (default all)."""
        joints = self.joint_names if joints is None else tuple(joints)
        index = [self.joint_names.index(j) for j in joints]
        parts = [f"{j} {self.peak[i]:.4g}/{self.rms[i]:.4g}" for j, i in zip(joints, index)]
        kind = "gravity efforts" if self.gravity_only else "efforts"
        count = f"{len(self.t)} sample{'s' if len(self.t) != 1 else ''}"
        return f"{count}; {kind} peak/RMS [N m, N for prismatic]: " + ", ".join(parts)


def inverse_dynamics(model: RobotModel, q, v, a) -> np.ndarray:
    """Efforts tau = rnea(q, v, a) for batches (N, nq), [N m] / [N]: (N, nv).

    Raises:
        DimensionError: shapes, or batch sizes that differ.
    """
    (qb, vb, ab), _ = as_batches(model.nq, (q, "q"), (v, "v"), (a, "a"))
    return np.asarray(model.rnea(qb, vb, ab), dtype=float)


def gravity_efforts(model: RobotModel, q) -> np.ndarray:
    """Gravity-compensation efforts g(q) = rnea(q, 0, 0) for a batch (N, nq): (N, nv)."""
    qb, _ = as_batch(q, model.nq, "q")
    return np.asarray(model.gravity_torque(qb), dtype=float).reshape(len(qb), model.nv)


def effort_profile(model: RobotModel, t, q, velocity=None, acceleration=None,
                   gravity_only: bool = False, actuation=None) -> EffortProfile:
    """Efforts along a sampled trajectory.

    Args:
        model: any :class:`~psm_model.backends.RobotModel` (its gravity is used).
        t: sample times [s], strictly increasing, (N,).
        q: joint positions, (N, nq).
        velocity: (N, nv) used exactly, or None to derive it.
        acceleration: (N, nv) used exactly, or None to derive it.
        gravity_only: return g(q) instead (the rates are still derived, for the record).
        actuation: a :class:`psm_model.actuation.ActuationModel` whose efforts (friction,
            rotor inertia, springs, offsets, counterbalance) are added to the rigid-body ones,
            or None (rigid bodies only). With ``gravity_only`` its static efforts (v = a = 0).
    Returns:
        The :class:`EffortProfile`.
    """
    t = as_vector(t, len(np.asarray(t)), "t")
    qb, _ = as_batch(q, model.nq, "q")
    v, a, rates = complete_rates(t, qb, velocity, acceleration)
    if gravity_only:
        effort = gravity_efforts(model, qb)
    else:
        effort = inverse_dynamics(model, qb, v, a)
    if actuation is not None:
        rest = np.zeros_like(qb)
        effort = effort + (actuation.model_effort(model, qb, rest, rest, t) if gravity_only
                           else actuation.model_effort(model, qb, v, a, t))
    name = backend_name(model)
    logger.info("inverse dynamics (%s): %d samples, rates from %s", name, len(t), rates)
    return EffortProfile(t=t, effort=effort, q=qb, velocity=v, acceleration=a, gravity_only=gravity_only,
                         rates=rates, backend=name, joint_names=tuple(model.joint_names))
