"""Synthetic identification: logs simulated from a known consistent set (tests/identification/
synthetic_arm.py), no shared data needed: the fit recovers the base parameters without noise
and predicts within the noise with it."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import assert_close

from identification.synthetic_arm import PERIOD, RATE, SMOOTHING, make_arm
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
    log = ProcessedLog(t, q, v, a, _true_efforts(psm, actuation, q, v, a), "synthetic")
    fit = identify([log], model="simplified", consistent=False, smoothing=SMOOTHING)
    theta_true = np.concatenate([prior_parameters(), actuation.vector])
    beta_true = fit.base.of(theta_true)
    assert_close(fit.wls.beta, beta_true, atol=1e-8, rtol=1e-8, what="base parameters")
    assert_close(fit.predict(log), log.effort, atol=1e-9, what="efforts")


def test_noisy_log_fit_predicts_within_the_noise(arm):
    psm, actuation = arm
    rng = np.random.default_rng(8)
    t = np.arange(0, 3 * PERIOD, 1 / RATE)
    q, v, a = _excitation(psm, t, rng)
    clean = _true_efforts(psm, actuation, q, v, a)
    noise = 0.05 * np.sqrt(np.mean(clean**2, axis=0))  # 5 % of each joint's rms, white
    raw = JointLog(t=t, q=q + 1e-5 * rng.normal(size=q.shape), effort=clean + noise * rng.normal(size=clean.shape))
    fit = identify([raw], model="simplified", smoothing=SMOOTHING)
    assert fit.estimate.status == "optimal"
    # fresh, noise-free states of the same arm: the prediction error stays within the noise
    t2 = np.arange(0, 2 * PERIOD, 1 / RATE)
    q2, v2, a2 = _excitation(psm, t2, np.random.default_rng(9))
    truth = _true_efforts(psm, actuation, q2, v2, a2)
    predicted = fit.predict(ProcessedLog(t2, q2, v2, a2, truth))
    error = np.sqrt(np.mean((predicted - truth) ** 2, axis=0))
    assert np.all(error < noise), f"rms prediction error {error} exceeds the noise {noise}"
    # the preprocessing alone (filter, central differences) is not the limit here
    processed = preprocess(raw)
    assert len(processed) == len(t) - 400
