"""The uniform grid: local cubic interpolation, the stamps' report, segments at gaps, time units."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from helpers import assert_close

from psm_model.errors import InputFileError
from psm_model.recordings.joint_log import RecordedJoints
from psm_model.recordings.resample import GAP_STEPS, lagrange4, resample, timing
from psm_model.recordings.timebase import detect_time_unit


def _cubic(x, coefficients):
    """A cubic polynomial per column, evaluated directly (the reference)."""
    return np.column_stack([np.polyval(c, x) for c in coefficients])


def test_local_cubic_is_exact_for_cubics_on_irregular_stamps(rng):
    t = np.sort(rng.uniform(0, 2, 60))
    coefficients = rng.normal(size=(3, 4))
    grid = np.linspace(t[0], t[-1], 333)
    assert_close(lagrange4(t, _cubic(t, coefficients), grid), _cubic(grid, coefficients), atol=1e-10,
                 what="cubic through irregular stamps")


def test_local_cubic_reproduces_the_samples_at_their_stamps(rng):
    t = np.cumsum(rng.uniform(0.5, 1.5, 40))
    values = rng.normal(size=(40, 2))
    assert_close(lagrange4(t, values, t), values, atol=1e-12, what="values at the stamps")


def test_smooth_signal_error_falls_as_h4():
    errors = []
    for step in (0.02, 0.01):
        t = np.arange(0, 2 + step / 2, step)
        grid = np.arange(0, 2, step / 3)
        errors.append(np.max(np.abs(lagrange4(t, np.sin(3 * t)[:, None], grid)[:, 0] - np.sin(3 * grid))))
    assert 12 < errors[0] / errors[1] < 20, errors  # 2^4 = 16


def _log(t, columns=None):
    q = np.column_stack([np.sin(t + k) for k in range(7)]) if columns is None else columns
    return RecordedJoints(t=t, q=q, velocity=None, effort=np.cos(q), has_jaw=True, path=Path("rec.bag"), kind="ros1")


def test_timing_counts_drops_and_gaps_built_in(rng):
    step = 0.005
    t = np.arange(2000) * step
    keep = np.ones(len(t), dtype=bool)
    keep[[100, 300, 301, 900]] = False  # three holes: 1, 2 and 1 messages missing
    keep[1500:1520] = False  # a 21-step pause: a gap
    report = timing(t[keep] + rng.uniform(-0.1, 0.1, keep.sum()) * step)
    assert report.dropped == 4
    assert len(report.gaps) == 1 and report.gaps[0][1] == pytest.approx(21 * step, abs=0.2 * step)
    assert report.rate == pytest.approx(200, rel=1e-4)
    assert 0 < report.jitter_max <= 0.2 * step


def test_gaps_split_or_are_refused_naming_their_time():
    step = 0.01
    t = np.r_[np.arange(300) * step, 3.5 + np.arange(300) * step]
    parts, report = resample(_log(t))
    assert len(parts) == 2 and [len(p) for p in parts] == [300, 300]
    assert parts[1].t[0] == pytest.approx(3.5)
    with pytest.raises(InputFileError) as caught:
        resample(_log(t), gaps="refuse")
    assert "a gap of 0.51 s (51 steps) at t = 2.99 s" in str(caught.value)
    assert GAP_STEPS < 51


def test_uniform_stamps_are_kept_exactly_and_another_rate_interpolates():
    t = 1.5e3 + np.arange(500) * 0.002
    log = _log(t)
    (same,), _ = resample(log)
    assert np.array_equal(same.q, log.q) and np.array_equal(same.t, log.t)  # untouched: exact by construction
    (half,), _ = resample(log, rate=250.0)
    assert_close(half.t - half.t[0], np.arange(len(half)) / 250.0, atol=1e-9, what="the 250 Hz grid")
    assert_close(half.q, np.column_stack([np.sin(half.t + k) for k in range(7)]), atol=1e-9, what="sin at 250 Hz")


@pytest.mark.parametrize("step, unit", [(5e6, "ns"), (1e6, "ns"), (1e3, "us"), (5.0, "ms"), (0.005, "s")])
def test_time_units_from_the_steps(step, unit):
    t = np.arange(200) * step
    found, note = detect_time_unit(t, "x.csv", "timestamp")
    assert found == unit
    assert note is not None and note.startswith("timestamp read in ")


def test_an_ambiguous_or_unknown_step_is_refused_with_the_choices():
    with pytest.raises(InputFileError) as caught:
        detect_time_unit(np.arange(200) * 60.0, "x.csv", "timestamp")
    assert "could be milliseconds (16.67 Hz) or microseconds (1.667e+04 Hz); give --time-unit ms|us" \
        in str(caught.value)
    with pytest.raises(InputFileError) as caught:
        detect_time_unit(np.arange(200) * 1e12, "x.csv", "timestamp")
    assert "give --time-unit s|ms|us|ns" in str(caught.value)


def test_psm_model_t_is_seconds_unless_its_steps_say_otherwise():
    assert detect_time_unit(np.arange(200) * 1.0, "j.csv", "t", seconds_declared=True) == ("s", None)
    assert detect_time_unit(np.arange(3) * 1e6, "j.csv", "t", seconds_declared=True) == ("s", None)  # a toy
    unit, note = detect_time_unit(np.arange(200) * 5e6, "j.csv", "t", seconds_declared=True)
    assert unit == "ns" and "t read in nanoseconds: its median step 5e+06 is 200 Hz" in note
