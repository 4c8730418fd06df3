"""The generalized-momentum observer: the external joint effort without accelerations.

With ``p = (M(q) + J_rotor) v`` the generalized momentum and
``beta = tau + C(q, v)^T v - g(q) - tau_act(q, v, z)`` (:class:`EstimatorModel`), the arm obeys
``dp/dt = beta + tau_ext``, ``tau_ext`` the effort the environment applies to the joints
(``J^T F``). The observer ::

    r = K (p - p0 - integral of (beta + r) dt)

gives ``dr/dt = K (tau_ext - r)``: r is tau_ext through a first-order low-pass of bandwidth K
[1/s] per joint, from positions, rates and measured efforts only. Discretized exactly for
``tau_ext`` held over a sample interval::

    r_k = a r_(k-1) + (1 - a) ((p_k - p_(k-1)) / dt - (beta_k + beta_(k-1)) / 2),  a = exp(-K dt)

which is **causal** (r_k uses samples up to k). :meth:`MomentumObserver.update` runs it one
sample at a time (a 1 kHz loop); :meth:`MomentumObserver.run` over a whole recording gives
the same numbers. The Dahl friction states are carried along (their exact update per interval).
Efforts in N m (insertion N).
"""

from __future__ import annotations

import logging

import numpy as np
from scipy.signal import lfilter

from psm_model.actuation import dahl_state
from psm_model.errors import InvalidValueError
from psm_model.wrench.plant_model import EstimatorModel

logger = logging.getLogger(__name__)

#: Default observer bandwidth [1/s] (a time constant of 50 ms; the real free-space logs at
#: 200 Hz see 0.82 N rms with it, 1.3 N at 50 1/s).
DEFAULT_GAIN = 20.0


def gain_vector(gain, nq: int) -> np.ndarray:
    """A gain [1/s] as (nq,): one positive finite value or one per joint."""
    values = np.broadcast_to(np.asarray(gain, dtype=float), (nq,)).copy() if np.ndim(gain) == 0 else \
        np.asarray(gain, dtype=float)
    if values.shape != (nq,) or not np.all(np.isfinite(values)) or np.any(values <= 0):
        raise InvalidValueError(f"the observer gain must be positive and finite, one value or {nq}, got {gain!r}")
    return values


class MomentumObserver:
    """The causal generalized-momentum observer (see the module docstring).

    Args:
        estimator_model: the arm's model with its actuation (:class:`EstimatorModel`).
        gain: K [1/s], one value or one per joint.
    """

    def __init__(self, estimator_model: EstimatorModel, gain=DEFAULT_GAIN):
        self.plant = estimator_model
        self.gain = gain_vector(gain, estimator_model.nq)
        self.reset()

    def reset(self) -> None:
        """Forget the history: the next sample starts the observer (r = 0 there)."""
        self._t: float | None = None
        self._p = np.zeros(self.plant.nq)
        self._beta = np.zeros(self.plant.nq)
        self._z = np.zeros(self.plant.channels)
        self.residual = np.zeros(self.plant.nq)

    @property
    def dahl(self) -> np.ndarray:
        """The Dahl states carried (n_channels,)."""
        return self._z.copy()

    def update(self, t: float, q, v, tau) -> np.ndarray:
        """One sample: time [s], q [rad; m], v [rad/s; m/s], measured tau [N m; N], each (nq,).

        Returns:
            the external joint effort estimate r (nq,) [N m; N] (a copy).
        Raises:
            InvalidValueError: a time that does not increase.
        """
        q = np.asarray(q, dtype=float)
        v = np.asarray(v, dtype=float)
        tau = np.asarray(tau, dtype=float)
        plant = self.plant
        if self._t is None:
            self._z = plant.initial_dahl(v)
            self._p = plant.momentum_matrix(q) @ v
            self._beta = plant.beta(q, v, tau, self._z)
            self._t = float(t)
            self.residual = np.zeros(plant.nq)
            return self.residual.copy()
        dt = float(t) - self._t
        if not dt > 0:
            raise InvalidValueError(f"the observer needs increasing times: {t!r} after {self._t!r}")
        self._z = plant.dahl_step(self._z, v, dt)
        p = plant.momentum_matrix(q) @ v
        beta = plant.beta(q, v, tau, self._z)
        a = np.exp(-self.gain * dt)
        self.residual = a * self.residual + (1.0 - a) * ((p - self._p) / dt - 0.5 * (beta + self._beta))
        self._t, self._p, self._beta = float(t), p, beta
        return self.residual.copy()

    def run(self, t, q, v, tau) -> np.ndarray:
        """The observer over a recording in one batch (from a fresh start), (N, nq).

        Args:
            t: (N,) strictly increasing [s]; q, v, tau: (N, nq).
        """
        t = np.asarray(t, dtype=float)
        q, v, tau = (np.asarray(x, dtype=float) for x in (q, v, tau))
        if len(t) == 0:
            return np.zeros((0, self.plant.nq))
        dt = np.diff(t)
        if np.any(dt <= 0):
            raise InvalidValueError("the observer needs strictly increasing times")
        plant = self.plant
        momentum = np.einsum("nij,nj->ni", np.asarray(plant.model.mass_matrix(q)) + plant.form.inertia, v)
        beta = batch_beta(plant, t, q, v, tau)
        drive = (np.diff(momentum, axis=0) / dt[:, None]) - 0.5 * (beta[1:] + beta[:-1])
        out = np.zeros_like(q)
        if np.allclose(dt, dt[0], rtol=1e-9, atol=0.0):
            a = np.exp(-self.gain * dt[0])
            for j in range(plant.nq):
                out[1:, j] = lfilter([1.0 - a[j]], [1.0, -a[j]], drive[:, j])
            return out
        decay = np.exp(-self.gain[None, :] * dt[:, None])
        r = np.zeros(plant.nq)
        for k in range(len(dt)):
            r = decay[k] * r + (1.0 - decay[k]) * drive[k]
            out[k + 1] = r
        return out


def batch_dahl(plant: EstimatorModel, t: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The Dahl states along a recording (N, n_channels), as :meth:`MomentumObserver.update` carries them."""
    w = v @ plant.form.selection.T
    return dahl_state(t, w, plant.form.dahl_shape)


def batch_beta(plant: EstimatorModel, t, q, v, tau) -> np.ndarray:
    """``tau + C^T v - g - tau_act`` along a recording, (N, nq)."""
    coriolis = np.asarray(plant.model.coriolis_matrix(q, v), dtype=float)
    gravity = np.asarray(plant.model.gravity_torque(q), dtype=float)
    return tau + np.einsum("nji,nj->ni", coriolis, v) - gravity - batch_actuation(plant, t, q, v)


def batch_actuation(plant: EstimatorModel, t, q, v) -> np.ndarray:
    """``tau_act(q, v, z)`` at zero acceleration along a recording, (N, nq)."""
    z = batch_dahl(plant, t, v) if plant.form.has_dahl else None
    along: float | np.ndarray = 0.0
    if plant.form.counterbalance != 0.0:
        from psm_model.actuation import axis_gravity

        along = axis_gravity(plant.model, q)
    return plant.form.effort(q, v, z, along)
