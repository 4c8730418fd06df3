"""Frame grids, interpolation and the real-time clock of a replay."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import assert_close

from psm_model.errors import DimensionError
from psm_model.viewer.timeline import animation_times, interpolate_joints, trajectory_time_at


def test_interpolation_is_exact_on_piecewise_linear_motion(rng):
    t = np.sort(rng.uniform(0, 5, size=12))
    slopes, offsets = rng.normal(size=7), rng.normal(size=7)
    q = offsets + np.outer(t, slopes)
    times = rng.uniform(t[0], t[-1], size=50)
    assert_close(interpolate_joints(t, q, times), offsets + np.outer(times, slopes), 1e-12, what="q(t)")
    assert_close(interpolate_joints(t, q, t), q, 0.0, what="at the samples")
    assert_close(interpolate_joints(t, q, [t[0] - 1, t[-1] + 1]), q[[0, -1]], 0.0, what="held ends")
    assert_close(interpolate_joints(t[:1], q[:1], [0.0, 3.0]), q[[0, 0]], 0.0, what="one sample")
    with pytest.raises(DimensionError):
        interpolate_joints(t, q[:-1], times)


@pytest.mark.parametrize("t0, t1, fps, speed", [(0.0, 3.0, 30, 1.0), (1.5, 4.0, 25, 2.0), (0.0, 1.01, 10, 0.5)])
def test_frame_grid(t0, t1, fps, speed):
    playback, trajectory = animation_times(np.array([t0, t1]), fps, speed)
    duration = (t1 - t0) / speed
    uniform = playback[:-1] if abs(duration * fps - round(duration * fps)) > 1e-9 else playback
    assert_close(uniform, np.arange(len(uniform)) / fps, 1e-15, what="frames at k / fps")
    assert_close(playback[-1], duration, 1e-12, what="last frame at the end")
    assert np.all(np.diff(playback) > 0) and np.all(np.diff(playback) <= 1 / fps + 1e-12)
    assert_close(trajectory, t0 + speed * playback, 1e-15, what="trajectory times")
    with pytest.raises(DimensionError):
        animation_times(np.array([t0, t1]), 0.0, speed)
    with pytest.raises(DimensionError):
        animation_times(np.array([t0, t1]), fps, -1.0)


def test_wall_clock_to_trajectory_time():
    t = np.array([2.0, 3.0, 6.0])
    assert trajectory_time_at(0.0, t, 1.0, False) == (2.0, False)
    assert trajectory_time_at(1.5, t, 2.0, False) == (5.0, False)
    assert trajectory_time_at(2.0, t, 2.0, False) == (6.0, True)
    assert trajectory_time_at(10.0, t, 1.0, False) == (6.0, True)
    time, finished = trajectory_time_at(9.0, t, 1.0, True)
    assert_close(time, 3.0, 1e-15, what="looped time")
    assert not finished
    assert trajectory_time_at(5.0, np.array([1.0]), 1.0, False) == (1.0, True)
