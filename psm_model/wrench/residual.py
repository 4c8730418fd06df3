"""The direct residual: the model's effort less the measured one, through causal filters.

``tau_ext = (M(q) + J_rotor) a + h(q, v) + tau_act(q, v, z) - tau``: what the environment
supplies (``J^T F``). Accelerations from differentiated rates are noisy, so every signal goes
through one causal low-pass F (a Butterworth of order 2 at ``cutoff`` Hz, ``scipy.signal``):
with F linear and M(q) slow beside it, ::

    r = M_r(q) d/dt F(v) + F(h + tau_act) - F(tau)

(``d/dt`` the backward difference): r is tau_ext through F, **causal** (r at t uses samples up
to t). The filters start at rest at the first sample's values. :meth:`DirectResidual.update`
streams it, :meth:`DirectResidual.run` batches it (the same numbers); Dahl states carried.
Efforts in N m (insertion N).
"""

from __future__ import annotations

import logging

import numpy as np
from scipy.signal import butter, sosfilt, sosfilt_zi

from psm_model.errors import InvalidValueError
from psm_model.wrench.observer import batch_actuation
from psm_model.wrench.plant_model import EstimatorModel

logger = logging.getLogger(__name__)

#: Default cut-off [Hz] and order of the causal low-pass.
DEFAULT_CUTOFF_HZ = 8.0
FILTER_ORDER = 2


def causal_lowpass(cutoff: float, sample_rate: float, order: int = FILTER_ORDER) -> np.ndarray:
    """The second-order sections of a causal Butterworth low-pass.

    Raises:
        InvalidValueError: a cut-off outside (0, sample_rate / 2).
    """
    if not (np.isfinite(cutoff) and 0 < cutoff < sample_rate / 2):
        raise InvalidValueError(f"the cut-off {cutoff!r} Hz must lie in (0, {sample_rate / 2:g}) Hz "
                                f"at {sample_rate:g} Hz")
    return butter(order, cutoff, btype="low", fs=sample_rate, output="sos")


class DirectResidual:
    """The causal direct residual (see the module docstring).

    Args:
        estimator_model: the arm's model with its actuation.
        sample_rate: the recording's rate [Hz] (the filter is designed for it).
        cutoff: the low-pass cut-off [Hz].
    """

    def __init__(self, estimator_model: EstimatorModel, sample_rate: float, cutoff: float = DEFAULT_CUTOFF_HZ):
        self.plant = estimator_model
        self.sample_rate = float(sample_rate)
        self.cutoff = float(cutoff)
        self.sos = causal_lowpass(self.cutoff, self.sample_rate)
        self.reset()

    def reset(self) -> None:
        """Forget the history."""
        self._t: float | None = None
        self._state: np.ndarray | None = None
        self._z = np.zeros(self.plant.channels)
        self._vf = np.zeros(self.plant.nq)

    def _filter(self, x: np.ndarray) -> np.ndarray:
        """One sample (3 nq,) through the filter; the state is kept."""
        assert self._state is not None
        y, self._state = sosfilt(self.sos, x[:, None], axis=1, zi=self._state)
        return y[:, 0]

    def update(self, t: float, q, v, tau) -> np.ndarray:
        """One sample (q, v, measured tau, each (nq,)); returns the residual r (nq,) [N m; N]."""
        q, v, tau = (np.asarray(x, dtype=float) for x in (q, v, tau))
        plant = self.plant
        if self._t is None:
            self._z = plant.initial_dahl(v)
        else:
            dt = float(t) - self._t
            if not dt > 0:
                raise InvalidValueError(f"the residual needs increasing times: {t!r} after {self._t!r}")
            self._z = plant.dahl_step(self._z, v, dt)
        nonlinear = np.asarray(plant.model.nonlinear_effects(q, v), dtype=float) + plant.actuation_effort(q, v, self._z)
        signals = np.concatenate([v, nonlinear, tau])
        if self._t is None:
            zi = sosfilt_zi(self.sos)
            self._state = zi[:, None, :] * signals[None, :, None]
            self._t = float(t)
            self._vf = v.copy()
            return np.asarray(nonlinear - tau)
        filtered = self._filter(signals)
        n = plant.nq
        vf = filtered[:n]
        accel = (vf - self._vf) / (float(t) - self._t)
        self._t, self._vf = float(t), vf
        return plant.momentum_matrix(q) @ accel + filtered[n:2 * n] - filtered[2 * n:]

    def run(self, t, q, v, tau) -> np.ndarray:
        """The residual over a recording in one batch (from a fresh start), (N, nq)."""
        t = np.asarray(t, dtype=float)
        q, v, tau = (np.asarray(x, dtype=float) for x in (q, v, tau))
        if len(t) == 0:
            return np.zeros((0, self.plant.nq))
        if np.any(np.diff(t) <= 0):
            raise InvalidValueError("the residual needs strictly increasing times")
        plant = self.plant
        nonlinear = np.asarray(plant.model.nonlinear_effects(q, v), dtype=float) + batch_actuation(plant, t, q, v)
        signals = np.concatenate([v, nonlinear, tau], axis=1)
        zi = sosfilt_zi(self.sos)[:, :, None] * signals[0][None, None, :]
        filtered, _ = sosfilt(self.sos, signals, axis=0, zi=zi)
        n = plant.nq
        vf = filtered[:, :n]
        accel = np.zeros_like(vf)
        accel[1:] = np.diff(vf, axis=0) / np.diff(t)[:, None]
        mass = np.asarray(plant.model.mass_matrix(q), dtype=float) + plant.form.inertia
        out = np.einsum("nij,nj->ni", mass, accel) + filtered[:, n:2 * n] - filtered[:, 2 * n:]
        return out
