"""The physical ranges of the wrench estimator's settings, and the check that an estimate is finite.

The command-line options of ``psm-wrench`` are bounded by these ranges before any work
(:data:`GAIN_RANGE`, :data:`CUTOFF_RANGE` are used there only; gravity by
:data:`psm_model.constants.MAX_GRAVITY`, each component). The library checks what the
settings must meet where they are used: a positive, finite observer gain below ``pi * rate``
(:func:`check_gain_rate`), a cut-off below half the rate (in the residual), a payload's point
(:func:`check_point`), gravity's norm (the model's variant); and it refuses an estimate that is
not finite (:func:`require_finite`, :func:`require_finite_series`) instead of returning NaN or
infinity.

- observer gain K [1/s]: :data:`GAIN_RANGE`; also below ``pi * rate`` (its bandwidth
  ``K / (2 pi)`` Hz below the Nyquist frequency): above it the observer is the raw numerical
  derivative of the momentum, i.e. no filter at all;
- residual cut-off [Hz]: :data:`CUTOFF_RANGE` (and below half the rate, in the residual);
- a payload's point [m]: each coordinate within :data:`POINT_LIMIT` of the RCM (rcm_link,
  arm at q = 0), the reach of the instrument.
"""

from __future__ import annotations

import math

import numpy as np

from psm_model.errors import InvalidValueError

#: The observer bandwidth's range [1/s] (time constants 100 s to 1 ms).
GAIN_RANGE = (0.01, 1000.0)
#: The residual low-pass cut-off's range [Hz].
CUTOFF_RANGE = (0.01, 1000.0)
#: The largest |coordinate| of a payload's point [m] (rcm_link at q = 0).
POINT_LIMIT = 2.0


def check_gain_rate(gain, sample_rate: float | None) -> None:
    """Refuse an observer gain [1/s] whose bandwidth reaches the Nyquist frequency of ``sample_rate`` [Hz].

    Raises:
        InvalidValueError: a gain of ``pi * sample_rate`` or more (one line, naming both).
    """
    if sample_rate is None or not math.isfinite(sample_rate) or sample_rate <= 0:
        return
    largest = float(np.max(np.asarray(gain, dtype=float)))
    if largest >= math.pi * sample_rate:
        raise InvalidValueError(f"the observer gain {largest:g} 1/s must lie below pi x the sample rate "
                                f"({math.pi * sample_rate:.4g} 1/s at {sample_rate:g} Hz): its bandwidth "
                                "would pass the Nyquist frequency, no filtering at all")


def check_point(point) -> np.ndarray:
    """A payload's point (3,) [m], each coordinate finite and within :data:`POINT_LIMIT`.

    Raises:
        InvalidValueError: another shape, a non-finite or a farther coordinate.
    """
    values = np.asarray(point, dtype=float)
    if values.shape != (3,) or not np.all(np.isfinite(values)) or np.any(np.abs(values) > POINT_LIMIT):
        raise InvalidValueError(f"the payload's point must be 3 coordinates within +-{POINT_LIMIT:g} m of the RCM, "
                                f"got {np.asarray(point).tolist()!r}"[:200])
    return values


def require_finite(what: str, values) -> None:
    """Refuse a non-finite estimate with one line naming it.

    Raises:
        InvalidValueError: any NaN or infinity in ``values``.
    """
    array = np.asarray(values, dtype=float)
    if not np.all(np.isfinite(array)):
        raise InvalidValueError(f"the {what} is not finite (an effort, rate or setting beyond the model's range): "
                                "not reported")


def require_finite_series(t, wrench, sigma_min) -> None:
    """Refuse a wrench series (N, 6) [N; N m] with sigma_min (N,) that is not finite, naming the
    first sample's time t [s] (a grip without a jaw is NaN by design and not checked here).

    Raises:
        InvalidValueError: any NaN or infinity, one line.
    """
    bad = np.flatnonzero(~(np.all(np.isfinite(np.asarray(wrench, dtype=float)), axis=1)
                           & np.isfinite(np.asarray(sigma_min, dtype=float))))
    if bad.size:
        raise InvalidValueError(f"the wrench estimate is not finite from t = {float(np.asarray(t)[bad[0]])!r} s "
                                "(an effort or rate beyond the model's range)")
