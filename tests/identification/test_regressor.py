"""The regressor of the mimic tree: Y theta equals RNEA + actuation; base parameters."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import assert_close

from psm_model.actuation import ActuationModel
from psm_model.description.parameter_files import load_parameter_set
from psm_model.identification.base import base_parameters
from psm_model.identification.regressor import (
    Regressor,
    physical_parameters,
    pseudo_inertia,
    shift_matrix,
    standard_parameters,
)


def _random_actuation(rng, joints) -> ActuationModel:
    model = ActuationModel.zero(joints)
    values = rng.uniform(0.01, 0.5, size=len(model.labels))
    return model.with_vector(values)


def _states(psm, rng, count):
    return psm.random_configuration(rng, count), rng.normal(size=(count, psm.nv)), rng.normal(size=(count, psm.nv))


@pytest.mark.parametrize("variant", ["full", "simplified"])
def test_regressor_times_parameters_is_rnea_plus_actuation(variant, psm_loader, rng):
    psm = psm_loader(variant, "400006")
    actuation = _random_actuation(rng, psm.joint_names)
    regressor = Regressor(psm, actuation)
    theta = regressor.parameters(load_parameter_set("rbe501"), actuation)
    q, v, a = _states(psm, rng, 20)
    t = 0.01 * np.arange(20)
    expected = np.array([psm.rnea(q[k], v[k], a[k]) for k in range(len(q))]) + actuation.model_effort(psm, q, v, a, t)
    assert_close(regressor.matrix(q, v, a, t) @ theta, expected, atol=1e-10,
                 what=f"Y theta vs rnea + actuation ({variant})")
    # unbatched input gives an unbatched matrix
    assert_close(regressor.matrix(q[0], v[0], a[0], t[:1]) @ theta, expected[0], atol=1e-10, what="single sample")


def test_regressor_follows_the_gravity_vector(psm_loader, rng):
    from psm_model import load_model

    psm = load_model("full", params="rbe501", gravity=(1.0, -2.0, -9.0))
    regressor = Regressor(psm)
    theta = regressor.parameters(load_parameter_set("rbe501"))
    q, v, a = _states(psm, rng, 5)
    expected = np.array([psm.rnea(q[k], v[k], a[k]) for k in range(5)])
    assert_close(regressor.matrix(q, v, a) @ theta, expected, atol=1e-10, what="tilted gravity")


def test_physical_and_standard_parameters_round_trip(rng):
    mass = 0.7
    com = rng.normal(size=3) * 0.1
    root = rng.normal(size=(3, 3)) * 0.05
    second_moment = root @ root.T + 1e-4 * np.eye(3)  # of a real mass distribution about its com
    inertia = mass * (np.trace(second_moment) * np.eye(3) - second_moment)
    m, c, i = physical_parameters(standard_parameters(mass, com, inertia))
    assert_close(m, mass, atol=1e-15, what="mass")
    assert_close(c, com, atol=1e-15, what="com")
    assert_close(i, inertia, atol=1e-15, what="inertia about the com")
    # a real body has a positive definite pseudo-inertia; a point mass off the com breaks it
    assert np.linalg.eigvalsh(pseudo_inertia(standard_parameters(mass, com, inertia)))[0] > 0
    bad = standard_parameters(mass, com, np.diag([1e-4, 1e-4, 1e-2]))  # triangle inequality violated
    assert np.linalg.eigvalsh(pseudo_inertia(bad))[0] < 0


def test_shift_matrix_moves_the_centre_of_mass(rng):
    com = rng.normal(size=3) * 0.1
    inertia = np.diag([2e-3, 3e-3, 4e-3])
    d = rng.normal(size=3) * 0.2
    moved = shift_matrix(d) @ standard_parameters(1.3, com, inertia)
    assert_close(moved, standard_parameters(1.3, com + d, inertia), atol=1e-15, what="shifted body")


@pytest.mark.parametrize("variant", ["full", "simplified"])
def test_base_parameters_reproduce_the_efforts(variant, psm_loader, rng):
    psm = psm_loader(variant, "400006")
    actuation = _random_actuation(rng, psm.joint_names)
    regressor = Regressor(psm, actuation)
    W = regressor.matrix(*_states(psm, rng, 300), 0.01 * np.arange(300)).reshape(-1, regressor.n_parameters)
    base = base_parameters(W, labels=regressor.labels)
    assert 0 < base.rank < regressor.n_parameters
    norms = np.linalg.norm(W, axis=0)
    assert np.linalg.matrix_rank(W / np.where(norms > 0, norms, 1.0)) == base.rank
    theta = regressor.parameters(load_parameter_set("rbe501"), actuation)
    theta = theta + rng.normal(size=theta.shape) * 0.01  # any parameters, physical or not
    Y = regressor.matrix(*_states(psm, rng, 30), 0.01 * np.arange(30))  # fresh states
    assert_close(base.columns(Y) @ base.of(theta), Y @ theta, atol=1e-10, what="Y_1 beta vs Y theta")
    assert len(base.describe()) == base.rank
