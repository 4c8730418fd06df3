"""Synthetic identification: logs simulated from a known consistent set (tests/identification/
synthetic_arm.py), no shared data needed: the fit recovers the base parameters without noise
and predicts within the noise with it."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import assert_close

from identification.synthetic_arm import DAHL_SHAPE, PERIOD, RATE, SMOOTHING, make_arm
from identification.synthetic_arm import excitation as _excitation
from identification.synthetic_arm import true_efforts as _true_efforts
from psm_model.identification import JointLog, ProcessedLog, identify, preprocess
from psm_model.identification.fit import prior_parameters


@pytest.fixture(scope="module")
def arm(tmp_path_factory):
    """The synthetic arm's model and true actuation model."""
    return make_arm(tmp_path_factory.mktemp("synthetic"))


def test_noise_free_fit_recovers_the_base_parameters(arm):
    psm, actuation = arm
    rng = np.random.default_rng(7)
    t = np.arange(0, 2 * PERIOD, 1 / RATE)
    q, v, a = _excitation(psm, t, rng)
    log = ProcessedLog(t, q, v, a, _true_efforts(psm, actuation, t, q, v, a), "synthetic")
    fit = identify([log], model="simplified", consistent=False, smoothing=SMOOTHING, dahl_shape=DAHL_SHAPE)
    theta_true = np.concatenate([prior_parameters(), actuation.vector])
    beta_true = fit.base.of(theta_true)
    assert_close(fit.wls.beta, beta_true, atol=1e-8, rtol=1e-8, what="base parameters")
    assert_close(fit.predict(log), log.effort, atol=1e-9, what="efforts")


def _fresh_error(psm, actuation, fit):
    t2 = np.arange(0, 2 * PERIOD, 1 / RATE)
    q2, v2, a2 = _excitation(psm, t2, np.random.default_rng(9))
    truth = _true_efforts(psm, actuation, t2, q2, v2, a2)
    predicted = fit.predict(ProcessedLog(t2, q2, v2, a2, truth))
    return np.sqrt(np.mean((predicted - truth) ** 2, axis=0))


def test_noisy_efforts_fit_predicts_well_within_the_noise(arm):
    """Exact states, 5 % white noise on the efforts: the consistent fit's prediction error on
    fresh states is a fraction of the noise (the noise averages out over the samples)."""
    psm, actuation = arm
    rng = np.random.default_rng(8)
    t = np.arange(0, 3 * PERIOD, 1 / RATE)
    q, v, a = _excitation(psm, t, rng)
    clean = _true_efforts(psm, actuation, t, q, v, a)
    noise = 0.05 * np.sqrt(np.mean(clean**2, axis=0))
    log = ProcessedLog(t, q, v, a, clean + noise * rng.normal(size=clean.shape), "noisy")
    fit = identify([log], model="simplified", smoothing=SMOOTHING, dahl_shape=DAHL_SHAPE)
    assert fit.estimate.status == "optimal"
    error = _fresh_error(psm, actuation, fit)
    assert np.all(error < noise / 3), f"rms prediction error {error} vs the noise {noise}"


def test_noisy_raw_log_through_the_metric_preprocessing(arm):
    """The whole path: a raw log (positions with 1e-5 noise, efforts with 5 %) filtered and
    differentiated by the metric's preprocessing. The 4 Hz filter also rounds the friction's
    turn-overs in the measured efforts, which the model evaluated on the filtered rates does
    not see: that bias is measured on the noise-free log, and the noise adds at most its own
    level to it."""
    psm, actuation = arm
    rng = np.random.default_rng(8)
    t = np.arange(0, 3 * PERIOD, 1 / RATE)
    q, v, a = _excitation(psm, t, rng)
    clean = _true_efforts(psm, actuation, t, q, v, a)
    noise = 0.05 * np.sqrt(np.mean(clean**2, axis=0))
    errors = []
    for level in (0.0, 1.0):
        raw = JointLog(t=t, q=q + level * 1e-5 * rng.normal(size=q.shape),
                       effort=clean + level * noise * rng.normal(size=clean.shape))
        fit = identify([raw], model="simplified", smoothing=SMOOTHING, dahl_shape=DAHL_SHAPE)
        errors.append(_fresh_error(psm, actuation, fit))
    bias, noisy = errors
    assert len(preprocess(raw)) == len(t) - 400
    assert np.all(bias < 3 * noise), f"the preprocessing's bias {bias} vs the noise {noise}"
    assert np.all(noisy < bias + noise), f"rms prediction error {noisy}: bias {bias} + noise {noise}"
