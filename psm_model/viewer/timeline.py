"""Time bases of a replay: trajectory time, wall-clock time and animation frames.

A joints CSV gives samples ``q(t_k)``. The viewer shows it at ``speed`` times real time, so a
trajectory time ``t`` is shown at playback time ``(t - t_0) / speed``. Between samples the joints
are interpolated linearly (per joint; angles are not wrapped, as the joints have limits below pi
in magnitude except roll, which the CSV already gives unwrapped).
"""

from __future__ import annotations

import numpy as np

from psm_model.errors import DimensionError

#: At most this many animation frames per replay (an HTML export takes about 5 kB per frame).
MAX_FRAMES = 100_000


def interpolate_joints(t: np.ndarray, q: np.ndarray, times) -> np.ndarray:
    """Joint positions at ``times`` by linear interpolation of the samples.

    Args:
        t: sample times [s], (N,), strictly increasing.
        q: joint positions at ``t``, (N, n) [rad] / [m].
        times: query times [s], (M,); values outside [t_0, t_N-1] hold the end samples.

    Returns:
        (M, n) joint positions.
    """
    t = np.asarray(t, dtype=float)
    q = np.asarray(q, dtype=float)
    times = np.atleast_1d(np.asarray(times, dtype=float))
    if q.ndim != 2 or q.shape[0] != t.shape[0]:
        raise DimensionError(f"q must have shape (N, n) with N = len(t) = {t.shape[0]}, got {q.shape}")
    if len(t) == 1:
        return np.repeat(q, len(times), axis=0)
    return np.column_stack([np.interp(times, t, q[:, j]) for j in range(q.shape[1])])


def frame_count(t: np.ndarray, fps: float, speed: float = 1.0) -> float:
    """The number of frames :func:`animation_times` makes (a float: it may be huge)."""
    t = np.asarray(t, dtype=float)
    with np.errstate(over="ignore"):
        return float(np.floor((t[-1] - t[0]) / speed * fps + 1e-9)) + 2.0 if len(t) > 1 else 1.0


def animation_times(t: np.ndarray, fps: float, speed: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """A uniform frame grid over a trajectory.

    Args:
        t: sample times of the trajectory [s], (N,).
        fps: frames per second of playback time [1/s].
        speed: playback speed (2 plays twice as fast as real time).

    Returns:
        ``(playback, trajectory)``: frame k is shown at playback time ``playback[k] = k / fps``
        and shows the trajectory at ``trajectory[k] = t_0 + speed * playback[k]``; the last
        frame is the last sample (so its playback time may be less than 1/fps after the one
        before).

    Raises:
        DimensionError: a non-positive fps or speed, or more than :data:`MAX_FRAMES` frames.
    """
    if not (fps > 0 and np.isfinite(fps)):
        raise DimensionError(f"fps must be positive and finite, got {fps!r}")
    if not (speed > 0 and np.isfinite(speed)):
        raise DimensionError(f"speed must be positive and finite, got {speed!r}")
    t = np.asarray(t, dtype=float)
    frames = frame_count(t, fps, speed)
    if not frames <= MAX_FRAMES:
        raise DimensionError(f"about {frames:.4g} animation frames at {fps:g} fps over {t[-1] - t[0]:g} s at speed "
                             f"{speed:g}: more than {MAX_FRAMES}; use a lower fps or a higher speed")
    duration = (t[-1] - t[0]) / speed
    count = int(np.floor(duration * fps + 1e-9)) + 1
    playback = np.arange(count) / fps
    if playback[-1] < duration - 1e-12:
        playback = np.append(playback, duration)
    return playback, t[0] + speed * playback


def trajectory_time_at(elapsed: float, t: np.ndarray, speed: float, loop: bool) -> tuple[float, bool]:
    """The trajectory time shown ``elapsed`` seconds of wall-clock time after playback started.

    Args:
        elapsed: wall-clock seconds since the start [s].
        t: sample times of the trajectory [s], (N,).
        speed: playback speed.
        loop: start again at t_0 after the end.

    Returns:
        ``(time, finished)``: the trajectory time [s], and whether a non-looping playback has
        reached its end (then ``time`` is the last sample's).
    """
    t0, t1 = float(t[0]), float(t[-1])
    span = t1 - t0
    position = elapsed * speed
    if span <= 0:
        return t0, not loop
    if loop:
        return t0 + position % span, False
    if position >= span:
        return t1, True
    return t0 + position, False
