"""The fit's data taken in chunks of samples: memory bounded by the chunk, not the log.

A log of N samples has a regressor of N x 7 x n numbers (n = 70 inertial + 55 actuation
terms: 7 kB a sample, 25 GB for an hour at 1 kHz). Nothing here holds it whole:

- :func:`compress` reduces the metric-space least-squares rows ``b ~ A theta`` of logs to their
  :class:`~psm_model.identification.estimate.Compressed` form by an updated QR: per metric row
  j the triangle ``T_j`` ((n + 1) x (n + 1)) of ``[A_j | b_j]`` is kept, and each chunk's rows
  are stacked under it and factored again, ``T_j <- R(qr([T_j; A_j,chunk | b_j,chunk]))``.
  ``T_j^T T_j = [A_j | b_j]^T [A_j | b_j]`` after every chunk, so the result is the single
  QR's up to rounding and the signs of its rows (which no fit sees: they use ``|z - R theta|``);
- :func:`predictions` gives the efforts of fitted parameters along a log, chunk by chunk.

Both take several regressors of one model at once (e.g. one per Coulomb smoothing tried):
their rigid-body columns, the costly part, are computed once per chunk and shared. The Dahl
friction states, which depend on the whole history, are integrated over each log first
(N x 10 numbers, once for regressors of the same Dahl shapes) and sliced per chunk.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Iterator, Sequence

import numpy as np

from psm_model.actuation import axis_gravity
from psm_model.errors import InvalidValueError
from psm_model.identification.estimate import Compressed, row_triangles
from psm_model.identification.metric import ProcessedLog
from psm_model.identification.regressor import Regressor

logger = logging.getLogger(__name__)

#: Samples per chunk: a chunk's regressor is CHUNK_SAMPLES x 7 x n floats (about 14 MB).
CHUNK_SAMPLES = 2048
#: Seconds between two progress lines of :func:`compress`.
PROGRESS_INTERVAL = 0.5


def chunks(count: int, size: int = CHUNK_SAMPLES) -> Iterator[slice]:
    """Consecutive slices of at most ``size`` samples covering ``range(count)``."""
    if size < 1:
        raise InvalidValueError(f"a chunk must hold at least one sample, got {size!r}")
    for start in range(0, count, size):
        yield slice(start, min(start + size, count))


class RowAccumulator:
    """The triangles of ``[A_j | b_j]`` per metric row, updated chunk by chunk (module docstring).

    Args:
        rows: metric rows (7); n: parameters.
    """

    def __init__(self, rows: int, n: int):
        self.n = n
        self.triangle = np.zeros((rows, n + 1, n + 1))
        self.count = 0
        self.b_squares = np.zeros(rows)

    def add(self, A: np.ndarray, b: np.ndarray) -> None:
        """Take the rows of one chunk: ``A`` (m, rows, n), ``b`` (m, rows)."""
        self.triangle = row_triangles(A, b, above=self.triangle)
        self.count += len(A)
        self.b_squares += np.sum(b**2, axis=0)

    def compressed(self) -> Compressed:
        """The :class:`Compressed` data of every row taken.

        Raises:
            IdentificationError: fewer samples than parameters.
        """
        b_rms = np.sqrt(self.b_squares / max(self.count, 1))
        return Compressed.of_triangles(self.triangle, self.count, b_rms)


def _check_one_model(regressors: Sequence[Regressor]) -> None:
    if not regressors:
        raise InvalidValueError("no regressor given")
    if any(r.psm is not regressors[0].psm for r in regressors):
        raise InvalidValueError("the regressors taken together must share one model (their rigid columns are shared)")


def _pieces(regressors: Sequence[Regressor], log: ProcessedLog, size: int):
    """Per chunk of ``log``: its slice and the whole regressor (m, 7, n) of each regressor,
    joint space, with the Dahl columns from the states of the whole log."""
    shared: dict = {}  # the Dahl states depend on the shapes and the coupling only (not the smoothing)
    states = []
    for r in regressors:
        key = (tuple(sorted(r.actuation.dahl_shape.items())), r.actuation.coupling.tobytes())
        if key not in shared:
            shared[key] = r.actuation.dahl_states(log.velocity, log.t)
        states.append(shared[key])
    needs_along = any(r.uses_axis_gravity for r in regressors)
    for index in chunks(len(log), size):
        q, v, a = log.q[index], log.velocity[index], log.acceleration[index]
        rigid = regressors[0].rigid(q, v, a)
        along = axis_gravity(regressors[0].psm, q) if needs_along else None
        matrices = []
        for r, (z, z_motor) in zip(regressors, states):
            dahl = (None if z is None else z[index], None if z_motor is None else z_motor[index])
            matrices.append(r.matrix(q, v, a, rigid=rigid, dahl=dahl, along=along))
        yield index, matrices


def compress(regressors: Sequence[Regressor], logs: Sequence[ProcessedLog], P: np.ndarray,
             size: int = CHUNK_SAMPLES, progress=None) -> list[Compressed]:
    """The logs' metric-space rows ``(P Y, P tau)`` compressed, one :class:`Compressed` per regressor.

    Args:
        regressors: regressors of one model (e.g. differing in the actuation's smoothing).
        logs: the processed logs (efforts [N m; N] in joint space).
        P: the metric matrix (7 x 7, :func:`~psm_model.identification.metric.metric_matrix`).
        size: samples per chunk.
        progress: a callable taking a one-line status, or None.
    Raises:
        IdentificationError: fewer samples than parameters.
    """
    _check_one_model(regressors)
    say = progress or (lambda text: None)
    accumulators = [RowAccumulator(P.shape[0], r.n_parameters) for r in regressors]
    total, done, shown = sum(len(log) for log in logs), 0, time.monotonic()
    for log in logs:
        b = log.effort @ P.T
        for index, matrices in _pieces(regressors, log, size):
            for accumulator, Y in zip(accumulators, matrices):
                accumulator.add(np.einsum("ij,njk->nik", P, Y), b[index])
            done += index.stop - index.start
            if time.monotonic() - shown > PROGRESS_INTERVAL:
                shown = time.monotonic()
                say(f"regressor: {done:,}/{total:,} samples")
    logger.info("compressed %d samples for %d regressors in chunks of %d", total, len(regressors), size)
    return [accumulator.compressed() for accumulator in accumulators]


def predictions(fits: Sequence[tuple[Regressor, np.ndarray]], log: ProcessedLog,
                size: int = CHUNK_SAMPLES) -> list[np.ndarray]:
    """Joint efforts (N, 7) [N m; N] of each (regressor, theta) along ``log``, computed in chunks."""
    regressors = [r for r, _ in fits]
    _check_one_model(regressors)
    out = [np.empty((len(log), len(r.joint_names))) for r in regressors]
    for index, matrices in _pieces(regressors, log, size):
        for target, Y, (_, theta) in zip(out, matrices, fits):
            target[index] = Y @ np.asarray(theta, dtype=float)
    return out
