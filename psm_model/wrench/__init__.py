"""Sensorless tip wrench, contact detection and payload from joint efforts (docs/wrench.md).

- :mod:`~psm_model.wrench.plant_model`: the arm's model with a set's actuation, per sample;
- :mod:`~psm_model.wrench.observer`: the generalized-momentum observer (causal);
- :mod:`~psm_model.wrench.residual`: the direct residual through causal filters;
- :mod:`~psm_model.wrench.mapping`: joint efforts -> a wrench at a frame (damped pseudo-inverse);
- :mod:`~psm_model.wrench.contact`: free-space bands and detection with hysteresis;
- :mod:`~psm_model.wrench.correction`: the free-space correction of the residual (gravity, friction);
- :mod:`~psm_model.wrench.payload`: a point mass on a link, and the free-location fit;
- :mod:`~psm_model.wrench.estimator`: the pieces joined, streaming (``update``) and batch (``run``);
- :mod:`~psm_model.wrench.recording`: the one reader of recordings.

Example::

    import psm_model
    from psm_model.wrench import WrenchEstimator, read_recording
    arm = psm_model.load_model("simplified", params="wpi2018")
    estimator = WrenchEstimator(arm, arm.variant.parameter_set.actuation)
    rec = read_recording("free_space.csv")
    series = estimator.run(rec.t, rec.q, rec.v, rec.effort)   # series.wrench (N, 6) [N; N m]
"""

from psm_model.wrench.contact import ContactBands, ContactDetector, detect_contact, learn_bands
from psm_model.wrench.correction import FreeSpaceCorrection
from psm_model.wrench.estimator import METHODS, WrenchEstimator, WrenchSample, WrenchSeries, calibrate
from psm_model.wrench.mapping import DEFAULT_FRAME, WRENCH_AXES, WrenchMap, WrenchMapper
from psm_model.wrench.observer import MomentumObserver
from psm_model.wrench.payload import (FreeLocationFit, PayloadEstimate, estimate_payload, fit_free_location,
                                      point_mass_regressor)
from psm_model.wrench.plant_model import EstimatorModel
from psm_model.wrench.recording import Recording, read_recording
from psm_model.wrench.residual import DirectResidual

__all__ = [
    "DEFAULT_FRAME", "METHODS", "WRENCH_AXES", "ContactBands", "ContactDetector", "DirectResidual", "EstimatorModel",
    "FreeLocationFit", "FreeSpaceCorrection", "MomentumObserver", "PayloadEstimate", "Recording", "WrenchEstimator", "WrenchMap",
    "WrenchMapper", "WrenchSample", "WrenchSeries", "calibrate", "detect_contact", "estimate_payload", "fit_free_location",
    "learn_bands", "point_mass_regressor", "read_recording",
]
