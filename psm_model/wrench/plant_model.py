"""The estimators' model of the arm: rigid bodies plus a parameter set's actuation model.

Per sample, what the observer and the residual need, in the model's joint order, SI units
(efforts N m, insertion N):

- ``momentum_matrix(q)``: ``M(q) + J_rotor`` [kg m^2; kg], J_rotor the constant joint-space
  rotor inertia of :class:`psm_model.actuation.ChannelForm`;
- ``beta(q, v, tau, z)``: ``tau + C(q, v)^T v - g(q) - tau_act(q, v, z)``, the momentum's rate
  without the external effort (``dp/dt = beta + tau_ext``);
- ``effort(q, v, a, z)``: the effort the motors must supply, ``rnea(q, v, a) + J_rotor a +
  tau_act(q, v, z)``;
- the Dahl friction states z carried causally from sample to sample (:meth:`dahl_step`, the
  exact update of :func:`psm_model.actuation.dahl_state` for a rate held over the interval).
"""

from __future__ import annotations

import logging

import numpy as np

from psm_model.actuation import COUNTERBALANCE_JOINT, ActuationModel, channel_form
from psm_model.errors import DimensionError

logger = logging.getLogger(__name__)


class EstimatorModel:
    """A RobotModel with an actuation model, evaluated one sample at a time.

    Args:
        model: a RobotModel (``psm_model.load_model(...)``).
        actuation: an :class:`~psm_model.actuation.ActuationModel` over the model's joints, or
            None for the rigid bodies alone.
    Raises:
        DimensionError: an actuation model over another number of joints.
    """

    def __init__(self, model, actuation: ActuationModel | None = None):
        if actuation is None:
            actuation = ActuationModel.zero(model.joint_names)
        if len(actuation.joint_names) != model.nq:
            raise DimensionError(f"the actuation model has {len(actuation.joint_names)} joints, the model {model.nq}")
        self.model = model
        self.actuation = actuation
        self.form = channel_form(actuation)
        self._gravity = np.asarray(model.gravity, dtype=float).copy()
        self._axis_frame = f"{COUNTERBALANCE_JOINT}_link" if self.form.counterbalance != 0.0 else None

    @property
    def nq(self) -> int:
        return int(self.model.nq)

    @property
    def channels(self) -> int:
        """The number of friction channels (joints, then wrist motors): the Dahl states' length."""
        return int(self.form.selection.shape[0])

    def gravity_along_axis(self, q) -> float:
        """``g . z_insertion`` [m/s^2] (0 without a counterbalance)."""
        if self._axis_frame is None:
            return 0.0
        return float(self.model.forward_kinematics(q, frame=self._axis_frame)[:3, 2] @ self._gravity)

    def initial_dahl(self, v) -> np.ndarray:
        """The Dahl states at the first sample: ``sign`` of the channel rates (n_channels,)."""
        return self.form.initial_dahl(v)

    def dahl_step(self, z, v, dt: float) -> np.ndarray:
        """The Dahl states after ``dt`` [s] at joint rates ``v`` held constant (exact)."""
        w = self.form.selection @ v
        sign = np.sign(w)
        return sign + (z - sign) * np.exp(-self.form.dahl_shape * np.abs(w) * dt)

    def momentum_matrix(self, q) -> np.ndarray:
        """``M(q) + J_rotor`` (nq, nq)."""
        return np.asarray(self.model.mass_matrix(q), dtype=float) + self.form.inertia

    def actuation_effort(self, q, v, z) -> np.ndarray:
        """``tau_act(q, v, z)`` at zero acceleration (nq,) [N m; N]."""
        return self.form.effort(q, v, z if self.form.has_dahl else None, self.gravity_along_axis(q))

    def beta(self, q, v, tau, z) -> np.ndarray:
        """``tau + C^T v - g - tau_act`` (nq,) [N m; N]: dp/dt less the external effort."""
        coriolis = np.asarray(self.model.coriolis_matrix(q, v), dtype=float)
        gravity = np.asarray(self.model.gravity_torque(q), dtype=float)
        return tau + coriolis.T @ v - gravity - self.actuation_effort(q, v, z)

    def effort(self, q, v, a, z) -> np.ndarray:
        """``rnea(q, v, a) + J_rotor a + tau_act(q, v, z)`` (nq,) [N m; N]."""
        return (np.asarray(self.model.rnea(q, v, a), dtype=float) + self.form.inertia @ a
                + self.actuation_effort(q, v, z))
