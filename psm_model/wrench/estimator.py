"""The wrench estimator: a causal joint residual mapped to a wrench, streaming or in batch.

:class:`WrenchEstimator` joins a joint-residual method (``"observer"``,
:class:`~psm_model.wrench.observer.MomentumObserver`; ``"residual"``,
:class:`~psm_model.wrench.residual.DirectResidual`), the map to a frame
(:class:`~psm_model.wrench.mapping.WrenchMapper`) and, given bands, contact detection. Its
wrench is the one the environment applies to the instrument at the frame (forces [N] and
moments [N m] in rcm_link axes), as a wrist force sensor would read it. Given contact bands,
the wrench is tared: the free-space centre and the contact detector's baseline (frozen in
contact) are taken off, what a model error leaves in free space, as a force sensor's bias is.
Given a :class:`~psm_model.wrench.correction.FreeSpaceCorrection` (learned with the bands by
:func:`calibrate`), its ``Y(q, v) theta`` is taken off the joint residual first.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from psm_model.constants import ARM_JOINTS
from psm_model.errors import InvalidChoiceError
from psm_model.wrench.bounds import check_gain_rate, require_finite_series
from psm_model.wrench.contact import DEFAULT_DETECT, ContactBands, ContactDetector, detect_contact, learn_bands
from psm_model.wrench.correction import FreeSpaceCorrection
from psm_model.wrench.mapping import DEFAULT_FRAME, WrenchMapper
from psm_model.wrench.observer import DEFAULT_GAIN, MomentumObserver
from psm_model.wrench.plant_model import EstimatorModel
from psm_model.wrench.residual import DEFAULT_CUTOFF_HZ, DirectResidual

logger = logging.getLogger(__name__)

METHODS = ("observer", "residual")


@dataclass
class WrenchSample:
    """One estimate: wrench (6,) [N; N m], grip [N m], sigma_min, observable, contact (None without bands)."""

    wrench: np.ndarray
    grip: float
    sigma_min: float
    observable: bool
    contact: bool | None


@dataclass
class WrenchSeries:
    """Estimates along a recording: wrench (N, 6), grip, sigma_min, observable, contact (N,), residual (N, nq)."""

    t: np.ndarray
    wrench: np.ndarray
    grip: np.ndarray
    sigma_min: np.ndarray
    observable: np.ndarray
    contact: np.ndarray | None
    residual: np.ndarray


class WrenchEstimator:
    """A causal wrench estimator over any RobotModel and an actuation model.

    Args:
        model: a RobotModel; actuation: its set's ActuationModel, or None (rigid bodies only).
        method: ``"observer"`` (default) or ``"residual"``.
        frame: where the wrench acts (default ``tool_cp_link``).
        gain: the observer's bandwidth [1/s]; cutoff: the residual's low-pass [Hz].
        sample_rate: the residual's design rate [Hz] (needed for ``"residual"``).
        bands: contact bands, or None.
        correction: a free-space correction of the joint residual, or None.
    """

    def __init__(self, model, actuation=None, method: str = "observer", frame: str = DEFAULT_FRAME,
                 gain=DEFAULT_GAIN, cutoff: float = DEFAULT_CUTOFF_HZ, sample_rate: float | None = None,
                 bands: ContactBands | None = None, damping: float | None = None, threshold: float | None = None,
                 correction: FreeSpaceCorrection | None = None):
        if method not in METHODS:
            raise InvalidChoiceError("method", method, METHODS)
        self.plant = EstimatorModel(model, actuation)
        kwargs = {k: v for k, v in (("damping", damping), ("threshold", threshold)) if v is not None}
        self.mapper = WrenchMapper(model, frame, **kwargs)
        self.method = method
        self.bands = bands
        self.correction = correction
        self._detector = ContactDetector(bands) if bands is not None else None
        if method == "observer":
            check_gain_rate(gain, sample_rate)
            self.joint: MomentumObserver | DirectResidual = MomentumObserver(self.plant, gain)
        else:
            self.joint = DirectResidual(self.plant, 1000.0 if sample_rate is None else sample_rate, cutoff)

    def reset(self) -> None:
        """Start afresh (the next sample is the first)."""
        self.joint.reset()
        if self._detector is not None:
            self._detector.reset()

    def update(self, t: float, q, v, tau) -> WrenchSample:
        """One sample (causal); see :meth:`MomentumObserver.update` for the units."""
        residual = self.joint.update(t, q, v, tau)
        if self.correction is not None:
            residual = residual - self.correction.correction(self.plant.model, np.asarray(q, dtype=float),
                                                             np.asarray(v, dtype=float))
        mapped = self.mapper.map(np.asarray(q, dtype=float), residual)
        contact, wrench = None, mapped.wrench
        if self._detector is not None:
            contact = self._detector.update(t, mapped.wrench, bool(mapped.observable))
            wrench = self._detector.tare(mapped.wrench)
        return WrenchSample(wrench, float(mapped.grip), float(mapped.sigma_min), bool(mapped.observable),
                            contact)

    def run(self, t, q, v, tau) -> WrenchSeries:
        """The estimates along a recording in one batch (from a fresh start).

        Raises:
            InvalidValueError: an estimate that is not finite (naming its first time).
        """
        self.reset()
        residual = self.joint.run(t, q, v, tau)
        if self.correction is not None and len(residual):
            residual = residual - self.correction.correction(self.plant.model, q, v)
        mapped = self.mapper.map(np.asarray(q, dtype=float).reshape(len(residual), -1), residual)
        contact, wrench = None, mapped.wrench
        require_finite_series(t, mapped.wrench, mapped.sigma_min)
        if self.bands is not None:
            contact, wrench = detect_contact(t, mapped.wrench, self.bands, mapped.observable)
        return WrenchSeries(np.asarray(t, dtype=float), wrench, mapped.grip, mapped.sigma_min,
                            mapped.observable, contact, residual)


def calibrate(estimator: WrenchEstimator, t, q, v, tau, settle: float | None = None,
              correct: bool = True, detect=DEFAULT_DETECT) -> tuple[ContactBands, FreeSpaceCorrection | None]:
    """Bands (and the free-space correction) from a free-space recording.

    The first ``settle`` seconds (default 5 / the observer's smallest gain, or 5 / (2 pi
    cutoff)) are left out while the estimator settles. The estimator itself is not changed.

    Raises:
        InvalidValueError: too few samples after the settling time.
    """
    t = np.asarray(t, dtype=float)
    q, v = np.asarray(q, dtype=float), np.asarray(v, dtype=float)
    if settle is None:
        joint = estimator.joint
        settle = 5.0 / float(np.min(joint.gain)) if isinstance(joint, MomentumObserver) else \
            5.0 / (2 * np.pi * joint.cutoff)
    residual = estimator.joint.run(t, q, v, tau)  # a fresh start, no correction, no bands
    keep = t >= (t[0] + settle if len(t) else 0.0)
    correction = None
    if correct:
        correction = FreeSpaceCorrection.learn(estimator.plant.model, q[keep], v[keep], residual[keep],
                                               _arm_smoothing(estimator))
        residual = residual - correction.correction(estimator.plant.model, q, v)
    mapped = estimator.mapper.map(q, residual)
    bands = learn_bands(t[keep], mapped.wrench[keep], mapped.observable[keep], detect=detect)
    return bands, correction


def _arm_smoothing(estimator: WrenchEstimator) -> np.ndarray:
    return np.array([estimator.plant.actuation.smoothing[j] for j in ARM_JOINTS])
