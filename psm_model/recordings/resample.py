"""Recorded samples onto a uniform grid, with what the stamps looked like reported.

The controller samples at a fixed rate but stamps jitter, messages get dropped and recordings
pause. :func:`timing` describes the stamps (median step, jitter, dropped messages, gaps);
:func:`resample` cuts the recording at every gap longer than :data:`GAP_STEPS` median steps
into segments and interpolates each segment onto its own grid ``t0 + k / rate`` with a local
cubic (four-point Lagrange, exact at the stamps, error O(h^4) for smooth signals). Stamps that
are already uniform (within :data:`UNIFORM_TOLERANCE` of the step) at the requested rate are
kept as they are, so a clean recording round-trips exactly. Times are seconds.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, replace

import numpy as np

from psm_model.errors import InputFileError
from psm_model.recordings.joint_log import RecordedJoints
from psm_model.recordings.timebase import PLAUSIBLE_STEP

logger = logging.getLogger(__name__)

#: An interval longer than this many median steps is a gap (not a few dropped messages).
GAP_STEPS = 5.0
#: Stamps within this fraction of the step from a uniform grid are used as they are.
UNIFORM_TOLERANCE = 1e-6
#: The fastest grid a recording is resampled onto [Hz]: the fastest plausible recording, one over
#: the shortest plausible interval (:data:`psm_model.recordings.timebase.PLAUSIBLE_STEP`: 20 kHz).
MAX_RATE = 1.0 / PLAUSIBLE_STEP[0]
#: Grid points per interpolation block (bounds the temporary memory).
_BLOCK = 65536


@dataclass
class Timing:
    """What a recording's stamps look like.

    Attributes:
        samples: number of stamps.
        duration: last minus first stamp [s].
        step: the sample interval [s] (:func:`fitted_step`).
        jitter_rms: rms deviation of the intervals (gaps and drops left out) from the step [s].
        jitter_max: their largest deviation [s].
        dropped: messages missing between stamps up to GAP_STEPS steps apart.
        gaps: ``(start, length)`` of every longer pause [s, s], start relative to the first stamp.
    """

    samples: int
    duration: float
    step: float
    jitter_rms: float
    jitter_max: float
    dropped: int
    gaps: list[tuple[float, float]]

    @property
    def rate(self) -> float:
        """The sampling rate [Hz]."""
        return 1.0 / self.step if self.step > 0 else 0.0

    def describe(self) -> str:
        """One line: samples, duration, rate, jitter, drops and gaps."""
        gaps = f", {len(self.gaps)} gap(s), the longest {max(g[1] for g in self.gaps):.4g} s" if self.gaps else ""
        return (f"{self.samples:,} samples over {self.duration:.4g} s at {self.rate:.5g} Hz, jitter rms "
                f"{self.jitter_rms * 1e3:.3g} ms (max {self.jitter_max * 1e3:.3g} ms), {self.dropped:,} dropped{gaps}")


def fitted_step(t: np.ndarray, median: float) -> float:
    """The sample interval [s] as the slope of the stamps against their sample numbers.

    The numbers count a dropped message's place (an interval of about k steps adds k); the
    fit runs over the longest stretch between gaps. Jitter of a fraction j of the step leaves
    an error of about j / N^1.5 steps, where the median of the intervals errs by about j / N^0.5.
    """
    bounds = segment_bounds(t, median)
    first, stop = max(bounds, key=lambda b: b[1] - b[0])
    stretch = t[first:stop]
    if len(stretch) < 3:
        return median
    counts = np.maximum(1, np.round(np.diff(stretch) / median))
    number = np.r_[0.0, np.cumsum(counts)]
    slope = np.polyfit(number, stretch - stretch[0], 1)[0]
    return float(slope) if slope > 0 else median


def timing(t: np.ndarray) -> Timing:
    """Describe stamps ``t`` [s] (sorted, strictly increasing)."""
    t = np.asarray(t, dtype=float)
    dt = np.diff(t)
    if not dt.size:
        return Timing(len(t), 0.0, 0.0, 0.0, 0.0, 0, [])
    step = fitted_step(t, float(np.median(dt)))
    ratio = dt / step
    regular = ratio < 1.5
    deviation = dt[regular] - step
    held = (ratio >= 1.5) & (ratio <= GAP_STEPS)
    gap_index = np.flatnonzero(ratio > GAP_STEPS)
    return Timing(
        samples=len(t), duration=float(t[-1] - t[0]), step=step,
        jitter_rms=float(np.sqrt(np.mean(deviation ** 2))) if deviation.size else 0.0,
        jitter_max=float(np.max(np.abs(deviation))) if deviation.size else 0.0,
        dropped=int(np.round(ratio[held]).sum() - held.sum()),
        gaps=[(float(t[k] - t[0]), float(dt[k])) for k in gap_index])


def segment_bounds(t: np.ndarray, step: float) -> list[tuple[int, int]]:
    """``(first, stop)`` sample indices of the runs between gaps."""
    cuts = np.flatnonzero(np.diff(t) > GAP_STEPS * step) + 1
    starts = np.r_[0, cuts]
    stops = np.r_[cuts, len(t)]
    return [(int(a), int(b)) for a, b in zip(starts, stops)]


def lagrange4(t: np.ndarray, values: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """Values (N, k) at stamps t (N,) interpolated at ``grid`` (M,) by local four-point Lagrange.

    Each grid point uses the four stamps around it (shifted inward at the ends); with fewer than
    four stamps, the polynomial through all of them. Exact at the stamps.
    """
    n = len(t)
    width = min(4, n)
    out = np.empty((len(grid), values.shape[1]))
    for begin in range(0, len(grid), _BLOCK):
        x = grid[begin:begin + _BLOCK]
        k = np.searchsorted(t, x, side="right") - 1
        first = np.clip(k - (width // 2 - 1), 0, n - width)
        nodes = first[:, None] + np.arange(width)[None, :]
        tn = t[nodes]  # (m, width)
        weights = np.ones_like(tn)
        for i in range(width):
            for j in range(width):
                if i != j:
                    weights[:, i] *= (x - tn[:, j]) / (tn[:, i] - tn[:, j])
        out[begin:begin + len(x)] = np.einsum("mw,mwk->mk", weights, values[nodes])
    return out


def grid_count(duration: float, rate: float) -> int:
    """Points of the grid ``t0 + k / rate`` over ``duration`` [s] at ``rate`` [Hz]."""
    return int(np.floor(duration * rate * (1 + 1e-12) + 1e-9)) + 1


def check_grid(log: RecordedJoints, bounds: list[tuple[int, int]], rate: float, requested: bool) -> None:
    """Refuse, before any work, a grid of more rows than :data:`psm_model.io.MAX_ROWS`, a
    requested rate beyond :data:`MAX_RATE` [Hz], or a segment left with fewer than two samples.

    Raises:
        InputFileError: naming the rate, the duration and the rows it would make.
    """
    from psm_model.io import MAX_ROWS

    if requested and rate > MAX_RATE:
        raise InputFileError(log.path, None, f"--rate {rate:g} Hz is beyond {MAX_RATE:g} Hz, faster than any "
                             "recording of the arm (its controller samples at 1 kHz at most)")
    spans = [float(log.t[b - 1] - log.t[a]) for a, b in bounds if b - a >= 2]
    rows = sum(grid_count(span, rate) for span in spans)
    if rows > MAX_ROWS:
        raise InputFileError(log.path, None, f"{rate:g} Hz over {sum(spans):.6g} s makes {rows:,} rows, more than "
                             f"{MAX_ROWS:,}, the limit of a joints CSV: give a lower --rate or --start/--end")
    short = [k for k, span in enumerate(spans) if grid_count(span, rate) < 2]
    if short:
        k = short[0]
        raise InputFileError(log.path, None, f"{rate:g} Hz leaves fewer than 2 samples in "
                             f"{'the recording' if len(spans) == 1 else f'segment {k + 1}'} ({spans[k]:.6g} s long): "
                             f"give a --rate above {1 / spans[k]:.4g} Hz")


def _on_grid(log: RecordedJoints, rate: float) -> RecordedJoints:
    """One segment's samples at ``t0 + k / rate``."""
    t = log.t
    count = grid_count(t[-1] - t[0], rate)
    grid_offsets = np.arange(count) / rate
    steps = np.diff(t)
    if (len(t) == count and steps.size
            and np.max(np.abs((t - t[0]) - grid_offsets)) <= UNIFORM_TOLERANCE / rate):
        return log  # already uniform at this rate: the samples as they are
    grid = t[0] + grid_offsets
    moved = {name: lagrange4(t, values, grid) for name, values in log.channels()}
    return replace(log, t=grid, q=moved["position"], velocity=moved.get("velocity"), effort=moved.get("effort"),
                   acceleration=moved.get("acceleration"), lines=None, notes=list(log.notes))


def crop(log: RecordedJoints, start: float | None, end: float | None) -> RecordedJoints:
    """The samples from ``start`` to ``end`` seconds after the first stamp (either may be None).

    Raises:
        InputFileError: nothing left (naming the recording's duration).
    """
    if start is None and end is None:
        return log
    offset = log.t - log.t[0]
    keep = np.ones(len(log.t), dtype=bool)
    if start is not None:
        keep &= offset >= start - 1e-12
    if end is not None:
        keep &= offset <= end + 1e-12
    if keep.sum() < 2:
        raise InputFileError(log.path, None, f"--start/--end leave {int(keep.sum())} samples of a recording "
                             f"{float(offset[-1]):.6g} s long")
    return log.take(keep)


def resample(log: RecordedJoints, rate: float | None = None, gaps: str = "split") -> tuple[list[RecordedJoints], Timing]:
    """The recording on uniform grids, one per segment between gaps.

    Args:
        log: sorted samples.
        rate: the grid's rate [Hz] (None: the stamps' own, :func:`fitted_step`).
        gaps: ``"split"`` (each gap starts a new segment) or ``"refuse"``.

    Returns:
        ``(segments, timing)``: the segments (times still on the recording's clock) and the timing
        report of the stamps.

    Raises:
        InputFileError: a gap with ``gaps="refuse"`` (naming its time and length), fewer than
            two samples, a grid too large or too coarse (:func:`check_grid`).
    """
    if len(log) < 2:
        raise InputFileError(log.path, None, f"{len(log)} sample(s): a recording needs at least two")
    report = timing(log.t)
    bounds = segment_bounds(log.t, report.step)
    if len(bounds) > 1 and gaps == "refuse":
        start, length = report.gaps[0]
        raise InputFileError(log.path, None, f"a gap of {length:.4g} s ({length / report.step:.0f} steps) at "
                             f"t = {start:.6g} s; use --start/--end to take one side, or --gaps split")
    requested = rate is not None
    rate = report.rate if rate is None else rate
    check_grid(log, bounds, rate, requested)
    segments = [_on_grid(log.take(slice(a, b)), rate) for a, b in bounds if b - a >= 2]
    if not segments:
        raise InputFileError(log.path, None, "no two consecutive samples without a gap between them")
    logger.info("%s: %s", log.path, report.describe())
    return segments, report
