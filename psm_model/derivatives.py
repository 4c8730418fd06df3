"""Joint velocities and accelerations from sampled positions, and the interpolated reference.

A joints CSV may carry only positions. :func:`spline_rates` then derives the velocities and
accelerations by differentiating the **quintic interpolating spline** through the samples
(``scipy.interpolate.make_interp_spline(t, q, k=5)``, not-a-knot end conditions: no end
derivative is assumed, the first and last interior knots are dropped). The spline is C4, so
the derived accelerations are continuous, and on smooth trajectories its errors shrink like
h^5 (velocity) and h^4 (acceleration) with the sample interval h; docs/dynamics.md states the
measured errors. Fewer than six samples use the highest degree they support (a single sample
is at rest).

:class:`JointReference` is the continuous reference q(t), v(t), a(t) between samples, used
to evaluate the feedforward efforts and the tracking error at integration sub-steps: on each
sample interval the unique quintic matching q, v and a at both ends (``BPoly.from_derivatives``).
When v and a come from the spline above, this is the spline itself (a quintic on each interval
is fixed by those six conditions); when the CSV gives rate columns, they are used exactly.

Shapes: times (N,), joint arrays (N, n) with the sample index first; units those of the joints
(rad or m), per second and per second squared.
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import BPoly, make_interp_spline

from psm_model.errors import DimensionError, InvalidValueError

#: Degree of the interpolating spline used to derive rates from positions.
SPLINE_DEGREE = 5

#: One-line description of the derivative method, for reports and logs.
SPLINE_METHOD = "quintic interpolating spline (not-a-knot) through the positions"


def _check_samples(t, q) -> tuple[np.ndarray, np.ndarray]:
    t = np.asarray(t, dtype=float)
    q = np.asarray(q, dtype=float)
    if t.ndim != 1 or q.ndim != 2 or len(t) != len(q) or len(t) == 0:
        raise DimensionError(f"t must have shape (N,) and q (N, n) with N >= 1, got {t.shape} and {q.shape}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(q))):
        raise InvalidValueError("t and q must be finite")
    if np.any(np.diff(t) <= 0):
        raise InvalidValueError("t must increase strictly")
    return t, q


def spline_degree(count: int) -> int:
    """The spline degree used for ``count`` samples: 5, or ``count - 1`` below six samples."""
    return max(0, min(SPLINE_DEGREE, count - 1))


def spline_rates(t, q) -> tuple[np.ndarray, np.ndarray]:
    """Velocities and accelerations of the quintic interpolating spline through (t, q).

    Args:
        t: sample times [s], strictly increasing, shape (N,).
        q: positions [rad or m], shape (N, n).
    Returns:
        (v, a): first and second derivatives at the samples, each (N, n), [unit/s], [unit/s^2].
    Raises:
        DimensionError: bad shapes.
        InvalidValueError: non-finite values or t not strictly increasing.
    """
    t, q = _check_samples(t, q)
    degree = spline_degree(len(t))
    if degree == 0:
        return np.zeros_like(q), np.zeros_like(q)
    spline = make_interp_spline(t, q, k=degree, axis=0)
    v = spline(t, nu=1)
    a = spline(t, nu=2) if degree >= 2 else np.zeros_like(q)
    return v, a


def velocity_rates(t, v) -> np.ndarray:
    """Accelerations from sampled velocities: the derivative of the quintic spline through v.

    Args:
        t: sample times [s], (N,).
        v: velocities, (N, n).
    Returns:
        a: (N, n).
    """
    t, v = _check_samples(t, v)
    degree = spline_degree(len(t))
    if degree == 0:
        return np.zeros_like(v)
    return make_interp_spline(t, v, k=degree, axis=0)(t, nu=1)


def complete_rates(t, q, v=None, a=None) -> tuple[np.ndarray, np.ndarray, str]:
    """Use given rates exactly and derive the missing ones.

    Missing velocities come from the position spline; missing accelerations from the spline
    through the given velocities, or else from the position spline.

    Args:
        t: sample times [s], (N,).
        q: positions, (N, n).
        v: velocities (N, n) or None.
        a: accelerations (N, n) or None.
    Returns:
        (v, a, method): the rates and a short description of where they came from.
    """
    t, q = _check_samples(t, q)
    if v is not None and a is not None:
        return np.asarray(v, dtype=float), np.asarray(a, dtype=float), "velocity and acceleration columns"
    if v is not None:
        v = np.asarray(v, dtype=float)
        return v, velocity_rates(t, v), "velocity columns; accelerations from a quintic spline through them"
    v_spline, a_spline = spline_rates(t, q)
    if a is not None:
        return v_spline, np.asarray(a, dtype=float), f"acceleration columns; velocities from a {SPLINE_METHOD}"
    return v_spline, a_spline, SPLINE_METHOD


class JointReference:
    """The reference trajectory between samples: piecewise quintic through (q, v, a).

    Args:
        t: sample times [s], strictly increasing, (N,) with N >= 1.
        q, v, a: positions, velocities and accelerations at the samples, (N, n) each.
    """

    def __init__(self, t, q, v, a):
        self.t, self.q = _check_samples(t, q)
        self.v = np.asarray(v, dtype=float)
        self.a = np.asarray(a, dtype=float)
        if self.v.shape != self.q.shape or self.a.shape != self.q.shape:
            raise DimensionError(f"q, v and a must have the same shape, got {self.q.shape}, {self.v.shape}, "
                                 f"{self.a.shape}")
        if len(self.t) >= 2:
            self._position = BPoly.from_derivatives(self.t, np.stack([self.q, self.v, self.a], axis=1),
                                                    extrapolate=False)
            self._velocity = self._position.derivative(1)
            self._acceleration = self._position.derivative(2)

    @property
    def start(self) -> float:
        """First sample time [s]."""
        return float(self.t[0])

    @property
    def end(self) -> float:
        """Last sample time [s]."""
        return float(self.t[-1])

    def __call__(self, times) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """q, v, a at ``times`` (within [start, end]), each (M, n).

        Raises:
            InvalidValueError: a time outside the sampled interval.
        """
        times = np.asarray(times, dtype=float).reshape(-1)
        span = max(1.0, abs(self.start), abs(self.end)) * 1e-12
        if np.any(times < self.start - span) or np.any(times > self.end + span):
            raise InvalidValueError(f"reference times must lie in [{self.start!r}, {self.end!r}]")
        if len(self.t) == 1:
            shape = (len(times), self.q.shape[1])
            return np.broadcast_to(self.q[0], shape).copy(), np.zeros(shape), np.zeros(shape)
        times = np.clip(times, self.start, self.end)
        return self._position(times), self._velocity(times), self._acceleration(times)
