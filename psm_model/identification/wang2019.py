"""Wang et al.'s signal pipeline (RA-L 2019), re-implemented from its description.

Wang, Banks, Fischer et al., "A Convex Optimization-based Dynamic Model Identification
Package for the da Vinci Research Kit", RA-L 2019 (WPI-AIM/dvrk_dynamics_identification,
``data_processing.diff_and_filt_data``), for a log sampled at ``h`` = 1/200 s:

- **filter**: a Butterworth low-pass of order 6 with normalised cut-off
  ``Wn = 2 pi 5.4 h`` (0.1696 of Nyquist, about 17 Hz at 200 Hz), applied forward and
  backward by their own ``filtfilt`` (:func:`wang_filtfilt`): each end padded with 20
  odd-reflected samples (``2 x[0] - x[21:1:-1]`` before, ``2 x[-1] - x[-1:-21:-1]`` after),
  ``lfilter`` started from ``lfilter_zi * first sample``, the result reversed and filtered the
  same way, reversed back and the padding cut;
- **signals**: q filtered; the velocity is the *recorded* velocity, filtered; the acceleration
  is the 5-point central difference of the recorded velocity (:func:`five_point_difference`),
  filtered; the efforts filtered;
- **comparison**: 200 samples cut at each end, then the relative error
  ``rms(pred - meas) / rms(meas)`` per metric row over the first 1,111 samples, the wrist in
  motor space (:func:`psm_model.identification.metric.to_metric_space`).

Units: SI (rad, m, s; N m, N).
"""

from __future__ import annotations

import numpy as np
from scipy.signal import butter, lfilter, lfilter_zi

from psm_model.errors import InputFileError
from psm_model.identification.logs import JointLog, check_log
from psm_model.identification.metric import DROP_SAMPLES, ProcessedLog

#: Their filter: order and cut-off frequency [Hz] that, times 2 pi h, gives Wn.
WANG_ORDER = 6
WANG_CUTOFF_HZ = 5.4
#: Samples padded at each end by their filtfilt (their edge 3 * (order + 1) = 21, minus one).
WANG_PADDING = 20


def wang_coefficients(sample_period: float) -> tuple[np.ndarray, np.ndarray]:
    """(b, a) of their Butterworth low-pass for a sample period ``h`` [s] (Wn = 2 pi 5.4 h)."""
    wn = 2.0 * np.pi * WANG_CUTOFF_HZ * sample_period
    if not 0.0 < wn < 1.0:
        raise ValueError(f"sample period {sample_period!r} s gives a normalised cut-off {wn:.4g} outside (0, 1)")
    return butter(WANG_ORDER, wn)


def _pad(x: np.ndarray) -> np.ndarray:
    n = WANG_PADDING
    before = 2.0 * x[0] - x[n + 1:1:-1]
    after = 2.0 * x[-1] - x[-1:-(n + 1):-1]
    return np.concatenate([before, x, after])


def _forward(b: np.ndarray, a: np.ndarray, x: np.ndarray) -> np.ndarray:
    zi = lfilter_zi(b, a)
    return lfilter(b, a, x, zi=zi * x[0])[0]


def wang_filtfilt(b: np.ndarray, a: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Their zero-phase filter of a 1-D signal (see the module docstring)."""
    x = np.asarray(x, dtype=float)
    if x.ndim != 1 or len(x) <= WANG_PADDING + 1:
        raise ValueError(f"a 1-D signal longer than {WANG_PADDING + 1} samples is needed, got shape {x.shape}")
    y = _forward(b, a, _pad(x))
    y = _forward(b, a, y[::-1])[::-1]
    return y[WANG_PADDING:-WANG_PADDING]


def five_point_difference(x: np.ndarray, h: float) -> np.ndarray:
    """The derivative along axis 0 by the 5-point central difference
    ``(-x[i+2] + 8 x[i+1] - 8 x[i-1] + x[i-2]) / (12 h)``; at the first and last sample a
    one-sided, at the second and last-but-one a two-sided difference. x (N, ...) with N >= 5."""
    x = np.asarray(x, dtype=float)
    d = np.empty_like(x)
    d[2:-2] = (-x[4:] + 8.0 * x[3:-1] - 8.0 * x[1:-3] + x[:-4]) / (12.0 * h)
    d[0] = (x[1] - x[0]) / h
    d[-1] = (x[-1] - x[-2]) / h
    d[1] = (x[2] - x[0]) / (2.0 * h)
    d[-2] = (x[-1] - x[-3]) / (2.0 * h)
    return d


def _filter_columns(b: np.ndarray, a: np.ndarray, values: np.ndarray) -> np.ndarray:
    return np.column_stack([wang_filtfilt(b, a, values[:, k]) for k in range(values.shape[1])])


def preprocess_wang(log: JointLog, drop: int = DROP_SAMPLES) -> ProcessedLog:
    """A log through Wang et al.'s pipeline (see the module docstring): filtered q, recorded
    velocity, its 5-point difference and the efforts, ``drop`` samples cut at each end.

    Raises:
        InputFileError: the log has no recorded velocities (``<joint>_vel`` columns).
    """
    check_log(log)
    if log.velocity is None:
        where = log.path if log.path is not None else "<memory>"
        raise InputFileError(where, None, "the wang2019 metric needs the recorded velocities (<joint>_vel columns)")
    h = 1.0 / log.sample_rate
    b, a = wang_coefficients(h)
    velocity = np.asarray(log.velocity, dtype=float)
    q = _filter_columns(b, a, np.asarray(log.q, dtype=float))
    v = _filter_columns(b, a, velocity)
    acc = _filter_columns(b, a, five_point_difference(velocity, h))
    effort = _filter_columns(b, a, np.asarray(log.effort, dtype=float))
    keep = slice(drop, len(log.t) - drop)
    return ProcessedLog(np.asarray(log.t, dtype=float)[keep], q[keep], v[keep], acc[keep], effort[keep], log.name,
                        "wang2019")
