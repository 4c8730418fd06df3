"""The fit's data in chunks: the chunked compression and predictions equal the whole-log ones.

The reference is the unchunked path: ``Regressor.matrix`` over the whole trajectory (its Dahl
columns integrated in one piece) and ``Compressed.of`` (one QR per metric row).
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers import assert_close

from psm_model.actuation import ActuationModel
from psm_model.identification.chunked import chunks, compress, predictions
from psm_model.identification.estimate import Compressed, IdentificationError
from psm_model.identification.metric import ProcessedLog, metric_matrix
from psm_model.identification.regressor import Regressor


def _trajectory(psm, rng, count: int) -> ProcessedLog:
    """A smooth seeded trajectory at 200 Hz (sums of sines, rates analytic) with random efforts."""
    t = 0.005 * np.arange(count)
    amplitude = rng.uniform(0.2, 0.6, size=(3, psm.nq))
    frequency = rng.uniform(0.2, 1.5, size=(3, psm.nq))
    phase = rng.uniform(0, 2 * np.pi, size=(3, psm.nq))
    angle = 2 * np.pi * frequency[None] * t[:, None, None] + phase[None]
    w = 2 * np.pi * frequency[None]
    q = (amplitude * np.sin(angle)).sum(axis=1)
    q[:, 2] = 0.1 + 0.05 * q[:, 2]  # insertion [m] inside its range
    v = (amplitude * w * np.cos(angle)).sum(axis=1)
    a = -(amplitude * w**2 * np.sin(angle)).sum(axis=1)
    v[:, 2] *= 0.05
    a[:, 2] *= 0.05
    effort = rng.normal(size=(count, psm.nq)) * np.array([1.0, 1.0, 5.0, 0.05, 0.05, 0.05, 0.05])
    return ProcessedLog(t, q, v, a, effort, "synthetic")


def _regressor(psm, factor: float = 1.0) -> Regressor:
    actuation = ActuationModel.zero(psm.joint_names)
    actuation.smoothing.update({j: factor * e for j, e in actuation.smoothing.items()})
    return Regressor(psm, ActuationModel(joint_names=actuation.joint_names, smoothing=actuation.smoothing))


def _whole(regressor: Regressor, logs, P) -> Compressed:
    A = np.concatenate([np.einsum("ij,njk->nik", P, regressor.matrix(p.q, p.velocity, p.acceleration, p.t))
                        for p in logs])
    return Compressed.of(A, np.concatenate([p.effort @ P.T for p in logs]))


def _assert_same_system(chunked: Compressed, whole: Compressed, rng, what: str) -> None:
    """Same normal equations, residual norms and right-hand side: row signs of R are free."""
    scale = np.abs(whole.R).max()
    assert chunked.R.shape == whole.R.shape and chunked.count == whole.count
    assert_close(np.einsum("jki,jkl->jil", chunked.R, chunked.R), np.einsum("jki,jkl->jil", whole.R, whole.R),
                 atol=1e-9 * scale**2, what=f"{what}: R^T R")
    assert_close(np.einsum("jki,jk->ji", chunked.R, chunked.z), np.einsum("jki,jk->ji", whole.R, whole.z),
                 atol=1e-9 * scale * np.abs(whole.z).max(), what=f"{what}: R^T z")
    assert_close(chunked.b_rms, whole.b_rms, rtol=1e-12, what=f"{what}: rms of b")
    for _ in range(3):
        theta = rng.normal(size=whole.R.shape[-1])
        assert_close(chunked.sigma(theta), whole.sigma(theta), rtol=1e-9, what=f"{what}: residual of a theta")


@pytest.mark.parametrize("size", [37, 256])
def test_chunked_compression_equals_one_qr(psm_loader, rng, size):
    psm = psm_loader("simplified", "400006")
    regressor = _regressor(psm)
    logs = [_trajectory(psm, rng, 300), _trajectory(psm, rng, 170)]
    P = metric_matrix(regressor.actuation.coupling, psm.joint_names)
    (chunked,) = compress([regressor], logs, P, size=size)
    _assert_same_system(chunked, _whole(regressor, logs, P), rng, f"chunks of {size}")
    # what the solvers see is (7, n, n) whatever the number of samples
    (longer,) = compress([regressor], logs + logs, P, size=size)
    assert longer.R.shape == chunked.R.shape == (7, regressor.n_parameters, regressor.n_parameters)
    assert longer.count == 2 * chunked.count


def test_regressors_taken_together_equal_each_alone(psm_loader, rng):
    psm = psm_loader("simplified", "400006")
    regressors = [_regressor(psm, factor) for factor in (1.0, 4.0)]
    logs = [_trajectory(psm, rng, 250)]
    P = metric_matrix(regressors[0].actuation.coupling, psm.joint_names)
    together = compress(regressors, logs, P, size=64)
    for regressor, data in zip(regressors, together):
        _assert_same_system(data, _whole(regressor, logs, P), rng, "shared rigid columns")
    # the two smoothings give different systems (the test would see a mix-up)
    assert np.abs(together[0].rest - together[1].rest).max() > 1e-6 * together[0].rest.max()


def test_chunked_predictions_equal_the_whole_regressor(psm_loader, rng):
    psm = psm_loader("simplified", "400006")
    regressors = [_regressor(psm, factor) for factor in (1.0, 8.0)]
    log = _trajectory(psm, rng, 333)
    thetas = [rng.normal(size=r.n_parameters) for r in regressors]
    got = predictions(list(zip(regressors, thetas)), log, size=50)
    for regressor, theta, predicted in zip(regressors, thetas, got):
        # the whole trajectory at once: the Dahl state integrated in one piece
        expected = regressor.matrix(log.q, log.velocity, log.acceleration, log.t) @ theta
        assert_close(predicted, expected, atol=1e-10 * np.abs(expected).max(), what="chunked prediction")


def test_dahl_states_given_equal_the_ones_integrated(psm_loader, rng):
    psm = psm_loader("simplified", "400006")
    actuation = ActuationModel.zero(psm.joint_names)
    log = _trajectory(psm, rng, 120)
    states = actuation.dahl_states(log.velocity, log.t)
    assert states[0] is not None and states[0].shape == (120, 7) and states[1].shape == (120, 3)
    whole = actuation.regressor(log.q, log.velocity, log.acceleration, None, t=log.t)
    part = slice(40, 90)
    piece = actuation.regressor(log.q[part], log.velocity[part], log.acceleration[part], None,
                                dahl=(states[0][part], states[1][part]))
    assert_close(piece, whole[part], atol=1e-15, what="Dahl columns from the given states")
    # without states or times the Dahl columns are zero, and they are not zero here
    dahl = [k for k, label in enumerate(actuation.labels) if label.endswith(".dahl")]
    assert np.abs(whole[part][:, :, dahl]).max() > 0.1


def test_too_few_samples_and_bad_chunks_are_refused(psm_loader, rng):
    psm = psm_loader("simplified", "400006")
    regressor = _regressor(psm)
    P = metric_matrix(regressor.actuation.coupling, psm.joint_names)
    with pytest.raises(IdentificationError, match="20 samples cannot fit"):
        compress([regressor], [_trajectory(psm, rng, 20)], P)
    with pytest.raises(ValueError, match="at least one sample"):
        list(chunks(10, 0))
    assert [(s.start, s.stop) for s in chunks(10, 4)] == [(0, 4), (4, 8), (8, 10)]
