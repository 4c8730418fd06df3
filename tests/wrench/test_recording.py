"""wrench.recording: a Recording from an identification JointLog, rates given or differenced."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from helpers import assert_close

from psm_model.identification.logs import JointLog
from psm_model.wrench.recording import Recording


def _log(rng, velocity: bool) -> JointLog:
    t = np.sort(rng.uniform(0.0, 1.0, 20))
    q = rng.normal(size=(20, 7))
    return JointLog(t=t, q=q, effort=rng.normal(size=(20, 7)), velocity=rng.normal(size=(20, 7)) if velocity else None,
                    path=Path("log.csv"))


def test_a_logs_own_rates_are_kept(rng):
    log = _log(rng, velocity=True)
    recording = Recording.from_log(log)
    assert_close(recording.v, log.velocity, atol=0, what="the recorded rates")
    assert_close(recording.effort, log.effort, atol=0, what="the efforts")
    assert recording.path == Path("log.csv") and len(recording) == 20


def test_without_rates_they_are_backward_differences(rng):
    log = _log(rng, velocity=False)
    recording = Recording.from_log(log)
    expected = np.empty_like(log.q)
    for k in range(1, len(log.t)):  # (q_k - q_{k-1}) / (t_k - t_{k-1}), the first sample the first forward one
        expected[k] = (log.q[k] - log.q[k - 1]) / (log.t[k] - log.t[k - 1])
    expected[0] = expected[1]
    assert_close(recording.v, expected, rtol=1e-12, atol=0, what="the causal rates")
