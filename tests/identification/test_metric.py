"""The metric: filtering, rates, the motor-space comparison."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import assert_close

from psm_model.actuation import wrist_coupling
from psm_model.errors import InputFileError
from psm_model.identification.logs import JointLog
from psm_model.identification.metric import (
    DROP_SAMPLES,
    evaluate,
    preprocess,
    to_metric_space,
)


def _sine_log(count=1200, rate=200.0, noise=0.0, rng=None):
    t = np.arange(count) / rate
    freq = np.linspace(0.2, 0.8, 7)
    q = np.sin(2 * np.pi * freq * t[:, None])
    effort = np.cos(2 * np.pi * freq * t[:, None])
    if noise:
        effort = effort + noise * rng.normal(size=effort.shape)
    return JointLog(t=t, q=q, effort=effort), freq


def test_preprocess_rates_of_a_smooth_log():
    log, freq = _sine_log()
    out = preprocess(log)
    assert len(out) == len(log) - 2 * DROP_SAMPLES
    assert_close(out.t, log.t[DROP_SAMPLES:-DROP_SAMPLES], atol=0, what="times")
    w = 2 * np.pi * freq
    assert_close(out.q, np.sin(w * out.t[:, None]), atol=2e-3, what="filtered q (below the cut-off)")
    assert_close(out.velocity, w * np.cos(w * out.t[:, None]), atol=5e-3 * w.max(), what="velocity")
    assert_close(out.acceleration, -w**2 * np.sin(w * out.t[:, None]), atol=1e-2 * w.max() ** 2, what="acceleration")


def test_filter_removes_noise_above_the_cutoff(rng):
    log, _ = _sine_log(noise=0.1, rng=rng)
    clean, _ = _sine_log()
    out, ref = preprocess(log), preprocess(clean)
    assert np.sqrt(np.mean((out.effort - ref.effort) ** 2)) < 0.03  # white noise: about sqrt(4/100) of it passes


def test_metric_space_and_errors(rng):
    tau = rng.normal(size=(50, 7))
    A = wrist_coupling()
    metric = to_metric_space(tau)
    assert_close(metric[:, :4], tau[:, :4], atol=0, what="arm joints")
    assert_close(metric[:, 4:], tau[:, 4:] @ A, atol=1e-15, what="wrist motors A^T tau")
    table = evaluate(tau, tau)
    assert_close(table.relative, 0.0, atol=0, what="perfect prediction")
    table = evaluate(tau, 0.9 * tau, window=10)
    assert_close(table.relative, 0.1, atol=1e-14, what="10 % scale error")
    assert_close(table.window_rms, np.sqrt(np.mean((0.1 * metric[:10]) ** 2, axis=0)), atol=1e-15, what="window rms")
    assert "wrist_motor_3" in table.format()


def test_bad_logs_are_refused():
    log, _ = _sine_log(count=500)
    with pytest.raises(InputFileError, match="too short"):
        preprocess(log)
    log, _ = _sine_log()
    log.t[300] = log.t[299]
    with pytest.raises(InputFileError, match="increase strictly"):
        preprocess(log)
    log, _ = _sine_log()
    log.effort[10, 2] = np.nan
    with pytest.raises(InputFileError, match="sample 10: the effort of insertion is nan, not finite"):
        preprocess(log)
    log, _ = _sine_log()
    log.t[600:] += 0.5
    with pytest.raises(InputFileError, match="uniformly spaced"):
        preprocess(log)
