"""Batched inverse dynamics against the mimic-free tree reduced by G (tests/reduced_reference.py).

The reference loads the same URDF with every joint independent and builds G and b from the
URDF's ``<mimic>`` tags: tau = G^T rnea_full(G q + b, G v, G a).
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers import assert_close
from reduced_reference import ReducedReference

from psm_model import load_model
from psm_model.derivatives import spline_rates
from psm_model.errors import DimensionError, InvalidChoiceError, InvalidValueError
from psm_model.inverse_dynamics import effort_profile, gravity_efforts, inverse_dynamics

MODELS = ("full", "simplified")


def random_states(psm, rng, count):
    q = psm.random_configuration(rng, count)
    v = rng.uniform(-1.0, 1.0, (count, 7))
    a = rng.uniform(-5.0, 5.0, (count, 7))
    return q, v, a


def reference_efforts(reference, q, v, a):
    return np.array([reference.rnea(qk, vk, ak) for qk, vk, ak in zip(q, v, a)])


@pytest.mark.parametrize("model", MODELS)
def test_pinocchio_backend_equals_reduced_full_tree(model, psm_loader, rng):
    psm = psm_loader(model, "400006")
    reference = ReducedReference(psm.urdf_path, psm.joint_names)
    q, v, a = random_states(psm, rng, 64)
    tau = inverse_dynamics(psm, q, v, a)
    assert_close(tau, reference_efforts(reference, q, v, a), atol=1e-10, rtol=1e-10, what=f"{model} efforts")


@pytest.mark.parametrize("threads", [1, 2])
def test_thread_count_does_not_change_efforts(full_psm, rng, threads):
    q, v, a = random_states(full_psm, rng, 33)
    threaded = load_model("full", params="rbe501")
    threaded.threads = threads
    tau = inverse_dynamics(threaded, q, v, a)
    reference = ReducedReference(full_psm.urdf_path, full_psm.joint_names)
    assert_close(tau, reference_efforts(reference, q, v, a), atol=1e-10, rtol=1e-10, what=f"{threads} threads")


@pytest.mark.parametrize("model", MODELS)
def test_gravity_efforts_are_rnea_at_rest(model, psm_loader, rng):
    psm = psm_loader(model, "400006")
    reference = ReducedReference(psm.urdf_path, psm.joint_names)
    q = psm.random_configuration(rng, 40)
    zero = np.zeros(7)
    expected = np.array([reference.rnea(qk, zero, zero) for qk in q])
    assert_close(gravity_efforts(psm, q), expected, atol=1e-10, rtol=1e-10,
                 what=f"{model} gravity efforts")


def test_gravity_vector_is_honoured(rng):
    psm = load_model("full", params="rbe501")  # its own instance: the gravity is changed below
    backend = psm
    q = psm.random_configuration(rng, 20)
    down = gravity_efforts(backend, q)
    assert np.abs(down).max() > 0.1, "the PSM must need gravity compensation"
    backend.gravity = (0.0, 0.0, 9.81)
    assert_close(gravity_efforts(backend, q), -down, atol=1e-12, rtol=1e-12, what="reversed gravity")
    backend.gravity = (0.0, 0.0, 0.0)
    assert_close(gravity_efforts(backend, q), 0.0, atol=1e-15, what="no gravity")
    sideways = (3.0, -2.0, 1.0)
    backend.gravity = sideways
    reference = ReducedReference(psm.urdf_path, psm.joint_names, gravity=sideways)
    zero = np.zeros(7)
    assert_close(gravity_efforts(backend, q), [reference.rnea(qk, zero, zero) for qk in q], atol=1e-12,
                 rtol=1e-10, what="arbitrary gravity")


def test_effort_profile_with_and_without_rate_columns(full_psm, rng):
    reference = ReducedReference(full_psm.urdf_path, full_psm.joint_names)
    backend = full_psm
    t = np.linspace(0.0, 1.0, 51)
    q = 0.3 * np.sin(np.outer(t, rng.uniform(1.0, 3.0, 7))) + [0, 0, 0.1, 0, 0, 0, 0.3]
    v_given = rng.normal(size=q.shape)
    a_given = rng.normal(size=q.shape)
    profile = effort_profile(backend, t, q, v_given, a_given)
    assert_close(profile.effort, reference_efforts(reference, q, v_given, a_given), atol=1e-10, rtol=1e-10,
                 what="efforts with rate columns")
    profile = effort_profile(backend, t, q)
    v, a = spline_rates(t, q)
    assert_close(profile.effort, reference_efforts(reference, q, v, a), atol=1e-10, rtol=1e-10,
                 what="efforts with spline rates")
    assert_close(profile.peak, np.abs(profile.effort).max(axis=0), atol=0, what="peak")
    assert_close(profile.rms, np.sqrt((profile.effort ** 2).mean(axis=0)), atol=0, rtol=1e-15,
                 what="rms (relative: the computation is scaled against overflow)")
    line = profile.summary()
    assert "51 samples" in line and "\n" not in line and "insertion" in line
    gravity = effort_profile(backend, t, q, gravity_only=True)
    zero = np.zeros(7)
    assert_close(gravity.effort, [reference.rnea(qk, zero, zero) for qk in q], atol=1e-10, rtol=1e-10,
                 what="gravity-only profile")


def test_bad_backend_and_shapes(full_psm):
    assert load_model("full", backend="poe", params="rbe501").backend == "poe"
    with pytest.raises(InvalidChoiceError, match="backend"):
        load_model("full", backend="matlab", params="rbe501")
    backend = full_psm
    with pytest.raises(DimensionError):
        inverse_dynamics(backend, np.zeros((3, 7)), np.zeros((3, 7)), np.zeros((2, 7)))
    with pytest.raises(InvalidValueError):
        inverse_dynamics(backend, np.full((1, 7), np.nan), np.zeros((1, 7)), np.zeros((1, 7)))


@pytest.mark.parametrize("model", MODELS)
def test_poe_backend_agrees_with_pinocchio(model, psm_loader, rng):
    psm = psm_loader(model, "400006")
    q, v, a = random_states(psm, rng, 50)
    tau_pin = inverse_dynamics(psm, q, v, a)
    poe = load_model(model, backend="poe", params="rbe501")
    tau_poe = inverse_dynamics(poe, q, v, a)
    scale = np.abs(tau_pin).max()
    assert_close(tau_poe, tau_pin, atol=1e-8 * scale, rtol=1e-8, what=f"{model}: poe vs pinocchio")
    assert_close(gravity_efforts(poe, q), gravity_efforts(psm, q),
                 atol=1e-8 * scale, rtol=1e-8, what=f"{model}: poe vs pinocchio gravity")
