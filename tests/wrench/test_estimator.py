"""The wrench estimator on simulated contact: streaming equals batch, a known wrench recovered,
contact detected; the plant is tests/wrench/contact_sim.py (the model's RK4 with the whole
actuation model), independent of psm_model.wrench."""

from __future__ import annotations

import numpy as np
import pytest

import psm_model
from helpers import assert_close
from psm_model.wrench import WrenchEstimator, calibrate

from wrench.contact_sim import load_pair, simulate

#: Effort noise per joint [N m; N]: the high-pass (above 20 Hz) spread of the real 2019 log.
NOISE = np.array([0.0116, 0.0081, 0.0486, 0.0005, 0.0008, 0.0007, 0.0006])


def steps(t: float) -> np.ndarray:
    """Steps and a ramp of 0.5 - 3 N and a moment step at tool_cp_link [N; N m]."""
    w = np.zeros(6)
    if 0.6 <= t < 1.0:
        w[0] = 1.5
    if 1.3 <= t < 1.8:
        w[2] = -3.0 * min(1.0, (t - 1.3) / 0.2)
    if 2.1 <= t < 2.4:
        w[1] = 0.5
    if 0.3 <= t < 0.5:
        w[5] = 0.05  # a moment about the shaft [N m]
    return w


@pytest.fixture(scope="module")
def nominal():
    arm = psm_model.load_model("simplified", params="wpi2018")
    return arm, arm.variant.parameter_set.actuation


@pytest.mark.parametrize("method", ["observer", "residual"])
def test_streaming_update_equals_the_batch(nominal, method):
    arm, actuation = nominal
    t, q, v, tau, _ = simulate(arm, arm, actuation, steps, 0.25, noise=NOISE, rng=np.random.default_rng(5))
    estimator = WrenchEstimator(arm, actuation, method=method, gain=60.0, sample_rate=1000.0)
    batch = estimator.run(t, q, v, tau)
    estimator.reset()
    streamed = np.array([estimator.update(t[k], q[k], v[k], tau[k]).wrench for k in range(len(t))])
    assert_close(streamed, batch.wrench, atol=1e-9, what=f"{method}: streamed vs batch wrench [N; N m]")


def test_a_known_wrench_is_recovered_with_the_exact_model(nominal):
    """Plant = estimator's model, no noise: after the observer's settling (5 / K) the force is the applied one."""
    arm, actuation = nominal
    constant = np.array([1.0, -2.0, 1.5, 0.0, 0.0, 0.0])
    t, q, v, tau, applied = simulate(arm, arm, actuation, lambda s: constant * (s >= 0.1), 0.4)
    for method in ("observer", "residual"):
        series = WrenchEstimator(arm, actuation, method=method, gain=100.0, cutoff=20.0, sample_rate=1000.0).run(t, q, v, tau)
        settled = t >= 0.2
        error = series.wrench[settled, :3] - applied[settled, :3]
        assert np.sqrt(np.mean(error ** 2)) < 0.05, f"{method}: force rms error {np.sqrt(np.mean(error ** 2)):.3f} N"


@pytest.fixture(scope="module")
def perturbed_runs(nominal, tmp_path_factory):
    """A free-space run and a contact run of a plant 10 % off the estimator's set, with noise."""
    arm, actuation = nominal
    _, plant = load_pair(tmp_path_factory.mktemp("perturbed"))
    free = simulate(plant, arm, actuation, lambda s: np.zeros(6), 2.6, noise=NOISE, rng=np.random.default_rng(1))
    run = simulate(plant, arm, actuation, steps, 2.6, noise=NOISE, rng=np.random.default_rng(2))
    return free, run


GAIN = 100.0
SETTLE = 5.0 / GAIN


def _contact_series(nominal, perturbed_runs):
    """Bands and the free-space correction from the free run, the estimate of the contact run."""
    arm, actuation = nominal
    free, run = perturbed_runs
    bands, correction = calibrate(WrenchEstimator(arm, actuation, gain=GAIN), *free[:4])
    return run, WrenchEstimator(arm, actuation, gain=GAIN, bands=bands, correction=correction).run(*run[:4])


def test_synthetic_contact_force_error_with_a_perturbed_plant(nominal, perturbed_runs):
    """10 % perturbed masses and friction, effort noise: the tared force's rms error.

    The bands and the correction come from a separate free-space run (another noise draw) over
    the same workspace.
    """
    run, series = _contact_series(nominal, perturbed_runs)
    t, applied = run[0], run[4]
    keep = t >= 0.1
    error = series.wrench[keep] - applied[keep]
    rms = float(np.sqrt(np.mean(np.sum(error[:, :3] ** 2, axis=1))))
    assert rms <= 0.5, f"force rms error {rms:.3f} N"
    moment = float(np.sqrt(np.mean(np.sum(error[:, 3:] ** 2, axis=1))))
    assert moment <= 0.01, f"moment rms error {moment:.4f} N m"


def test_synthetic_contact_detected_in_time_and_never_falsely(nominal, perturbed_runs):
    """Steps within 20 ms, the 3 N / 0.2 s ramp within 40 ms; no contact outside the applied
    wrench and the observer's settling after it (5 / K)."""
    run, series = _contact_series(nominal, perturbed_runs)
    t, applied = run[0], run[4]
    truth = np.any(applied[:, :3] != 0, axis=1)  # contact is judged on the forces
    starts = np.flatnonzero(np.diff(truth.astype(int)) == 1) + 1
    ends = np.flatnonzero(np.diff(truth.astype(int)) == -1) + 1
    for start, limit in zip(starts, (0.020, 0.040, 0.020)):
        assert series.contact[start:].any()
        delay = t[start + int(np.argmax(series.contact[start:]))] - t[start]
        assert delay <= limit, f"contact at t = {t[start]:.3f} s detected after {1000 * delay:.0f} ms"
    allowed = np.any(applied != 0, axis=1)  # a moment applied is a contact too (judged on forces, may show)
    for end in ends:
        allowed |= (t >= t[end]) & (t < t[end] + SETTLE)
    false = series.contact & ~allowed & (t >= SETTLE)
    assert not false.any(), f"false contact at t = {t[false][:5]} s"


def test_streaming_with_bands_and_correction_equals_the_batch(nominal, perturbed_runs):
    arm, actuation = nominal
    free, run = perturbed_runs
    bands, correction = calibrate(WrenchEstimator(arm, actuation, gain=GAIN), *free[:4])
    estimator = WrenchEstimator(arm, actuation, gain=GAIN, bands=bands, correction=correction)
    part = slice(0, 700)  # through the first step's onset
    t, q, v, tau = (x[part] for x in run[:4])
    batch = estimator.run(t, q, v, tau)
    estimator.reset()
    samples = [estimator.update(t[k], q[k], v[k], tau[k]) for k in range(len(t))]
    assert_close(np.array([s.wrench for s in samples]), batch.wrench, atol=1e-9, what="streamed vs batch wrench")
    assert [s.contact for s in samples] == batch.contact.tolist()
    assert batch.contact.any() and not batch.contact.all()
