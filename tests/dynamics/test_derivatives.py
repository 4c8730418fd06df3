"""Rates from sampled positions (quintic spline) and the piecewise-quintic reference.

References are analytic: polynomials the quintic spline must reproduce exactly, and sinusoids
whose derivatives are known in closed form. The error bounds stated in docs/dynamics.md are
the ones asserted here.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers import assert_close

from psm_model.derivatives import JointReference, complete_rates, spline_rates, velocity_rates
from psm_model.errors import DimensionError, InvalidValueError

# A smooth joint trajectory within the PSM limits: q = c + A sin(w t + phi), per joint.
AMPLITUDE = np.array([0.5, 0.4, 0.05, 1.0, 0.8, 0.8, 0.5])
OMEGA = np.array([1.3, 2.1, 0.7, 3.0, 2.5, 1.9, 1.1])  # [rad/s]
PHASE = np.array([0.3, -0.2, 1.0, 0.0, 0.7, -1.1, 0.4])
CENTRE = np.array([0.0, 0.0, 0.12, 0.0, 0.0, 0.0, 0.5])


def sinusoid(t):
    """Positions, velocities and accelerations of the analytic trajectory, (N, 7) each."""
    phase = OMEGA * np.asarray(t)[:, None] + PHASE
    return (CENTRE + AMPLITUDE * np.sin(phase), AMPLITUDE * OMEGA * np.cos(phase),
            -AMPLITUDE * OMEGA ** 2 * np.sin(phase))


def test_quintic_polynomials_are_reproduced_exactly(rng):
    # The not-a-knot quintic spline interpolates any polynomial of degree <= 5 exactly.
    t = np.sort(rng.uniform(0.0, 2.0, 40))
    coefficients = rng.normal(size=(6, 3))  # q_j(t) = sum_k c_kj t^k
    powers = np.arange(6)
    q = (t[:, None] ** powers) @ coefficients
    v = (powers[1:] * t[:, None] ** (powers[1:] - 1)) @ coefficients[1:]
    a = (powers[2:] * (powers[2:] - 1) * t[:, None] ** (powers[2:] - 2)) @ coefficients[2:]
    v_spline, a_spline = spline_rates(t, q)
    assert_close(v_spline, v, atol=1e-8, rtol=1e-8, what="velocity of a quintic")
    assert_close(a_spline, a, atol=1e-7, rtol=1e-7, what="acceleration of a quintic")


@pytest.mark.parametrize("dt, v_bound, a_bound", [(0.01, 1e-8, 5e-6), (0.005, 3e-10, 3e-7)])
def test_sinusoid_rates_within_stated_error(dt, v_bound, a_bound):
    # docs/dynamics.md: at 100 Hz, |v error| <= 1e-8 rad/s and |a error| <= 5e-6 rad/s^2 (at the
    # ends; interior errors are ~100 times smaller) for joint frequencies up to 3 rad/s.
    t = np.arange(0.0, 2.0 + dt / 2, dt)
    q, v, a = sinusoid(t)
    v_spline, a_spline = spline_rates(t, q)
    assert_close(v_spline, v, atol=v_bound, what=f"spline velocity at dt={dt}")
    assert_close(a_spline, a, atol=a_bound, what=f"spline acceleration at dt={dt}")
    interior = slice(5, -5)
    assert_close(a_spline[interior], a[interior], atol=a_bound / 50, what="interior acceleration")


def test_acceleration_error_converges_at_fourth_order():
    errors = []
    for dt in (0.02, 0.01, 0.005):
        t = np.arange(0.0, 2.0 + dt / 2, dt)
        q, _, a = sinusoid(t)
        errors.append(np.abs(spline_rates(t, q)[1] - a).max())
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert np.all(ratios > 2 ** 3.5), f"halving dt should divide the error by ~16, got ratios {ratios}"


def test_non_uniform_samples(rng):
    t = np.cumsum(rng.uniform(0.005, 0.015, 200))
    q, v, a = sinusoid(t)
    v_spline, a_spline = spline_rates(t, q)
    assert_close(v_spline, v, atol=1e-7, what="velocity on a non-uniform grid")
    assert_close(a_spline, a, atol=2e-5, what="acceleration on a non-uniform grid")


def test_few_samples():
    q1 = np.array([[0.1, 0.2, 0.1, 0.0, 0.0, 0.0, 0.0]])
    v, a = spline_rates([0.0], q1)
    assert_close(v, 0.0, what="one sample: at rest")
    assert_close(a, 0.0, what="one sample: at rest")
    # Two samples: the straight line between them.
    t = np.array([1.0, 1.5])
    q = np.array([[0.0] * 7, [0.1, -0.2, 0.05, 0.3, 0.0, 0.1, -0.1]])
    v, a = spline_rates(t, q)
    assert_close(v, np.broadcast_to((q[1] - q[0]) / 0.5, (2, 7)), atol=1e-14, what="two samples: slope")
    assert_close(a, 0.0, atol=1e-14, what="two samples: no acceleration")
    # Four samples of a cubic: a cubic interpolant reproduces it.
    t = np.array([0.0, 0.3, 0.5, 1.0])
    q = np.column_stack([t ** 3 - t, 2 * t ** 2])
    v, a = spline_rates(t, q)
    assert_close(v, np.column_stack([3 * t ** 2 - 1, 4 * t]), atol=1e-12, what="cubic velocity")
    assert_close(a, np.column_stack([6 * t, 4 + 0 * t]), atol=1e-11, what="cubic acceleration")


def test_given_rates_are_used_exactly(rng):
    t = np.linspace(0.0, 1.0, 30)
    q, v, a = sinusoid(t)
    v_given = v + rng.normal(scale=1e-3, size=v.shape)  # deliberately not the spline's
    a_given = a + rng.normal(scale=1e-3, size=a.shape)
    v_out, a_out, how = complete_rates(t, q, v_given, a_given)
    assert np.array_equal(v_out, v_given) and np.array_equal(a_out, a_given), how
    # Velocities only: accelerations from the spline through them.
    v_out, a_out, how = complete_rates(t, q, v, None)
    assert np.array_equal(v_out, v)
    assert_close(a_out, velocity_rates(t, v), atol=0, what="accelerations from given velocities")
    assert_close(a_out, a, atol=2e-4, what="accelerations from velocities vs analytic")
    # Accelerations only: velocities from the position spline.
    v_out, a_out, how = complete_rates(t, q, None, a_given)
    assert np.array_equal(a_out, a_given)
    assert_close(v_out, spline_rates(t, q)[0], atol=0, what="velocities from the position spline")


def test_bad_samples_refused():
    with pytest.raises(InvalidValueError, match="increase strictly"):
        spline_rates([0.0, 0.1, 0.1], np.zeros((3, 7)))
    with pytest.raises(InvalidValueError, match="finite"):
        spline_rates([0.0, 0.1, 0.2], np.array([[0.0], [np.nan], [0.0]]))
    with pytest.raises(DimensionError, match="shape"):
        spline_rates([0.0, 0.1], np.zeros((3, 7)))


def test_reference_matches_samples_and_spline():
    dt = 0.01
    t = np.arange(0.0, 1.0 + dt / 2, dt)
    q, _, _ = sinusoid(t)
    v, a = spline_rates(t, q)
    reference = JointReference(t, q, v, a)
    q_r, v_r, a_r = reference(t)
    assert_close(q_r, q, atol=1e-15, what="reference positions at the samples")
    assert_close(v_r, v, atol=1e-12, what="reference velocities at the samples")
    assert_close(a_r, a, atol=1e-9, what="reference accelerations at the samples")
    # Between samples it is the spline itself (each interval's quintic is fixed by q, v, a at
    # both ends), so the analytic error stays that of the spline.
    from scipy.interpolate import make_interp_spline

    spline = make_interp_spline(t, q, k=5, axis=0)
    between = t[:-1] + 0.37 * dt
    q_r, v_r, a_r = reference(between)
    assert_close(q_r, spline(between), atol=1e-14, what="reference vs spline positions")
    assert_close(v_r, spline(between, 1), atol=1e-11, what="reference vs spline velocities")
    assert_close(a_r, spline(between, 2), atol=1e-8, what="reference vs spline accelerations")
    q_true, v_true, a_true = sinusoid(between)
    assert_close(q_r, q_true, atol=1e-10, what="reference vs analytic positions")
    assert_close(a_r, a_true, atol=5e-6, what="reference vs analytic accelerations")


def test_reference_with_given_rates_is_the_quintic_hermite():
    # With exact q, v, a at the samples, the interval quintic of a smooth function has an error
    # of order h^6 |q^(6)| / 6! in position.
    dt = 0.05
    t = np.arange(0.0, 1.0 + dt / 2, dt)
    reference = JointReference(t, *sinusoid(t))
    between = np.linspace(0.0, 1.0, 333)
    q_r, v_r, a_r = reference(between)
    q, v, a = sinusoid(between)
    assert_close(q_r, q, atol=1e-9, what="Hermite positions")
    assert_close(v_r, v, atol=1e-7, what="Hermite velocities")
    assert_close(a_r, a, atol=1e-5, what="Hermite accelerations")


def test_reference_outside_the_samples_refused():
    t = np.array([0.0, 0.1, 0.2])
    reference = JointReference(t, np.zeros((3, 7)), np.zeros((3, 7)), np.zeros((3, 7)))
    with pytest.raises(InvalidValueError, match="must lie in"):
        reference([0.25])
    single = JointReference([0.5], np.ones((1, 7)), np.zeros((1, 7)), np.zeros((1, 7)))
    q, v, a = single([0.5])
    assert_close(q, np.ones((1, 7)), what="single-sample reference")
    assert_close(v, 0.0, what="single-sample reference velocity")
