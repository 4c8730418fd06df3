"""The mimic coupling ``q_full = G q + b`` applied by indexing, without matrix products.

:class:`psm_model.mimic.MimicMap` applies the coupling as matrix products. On batches those
are (N, nq) x (nq, nb) products, large enough for OpenBLAS to start its worker threads; the
workers keep spinning for a while afterwards and compete with anything else that runs on
threads (Pinocchio's ``rneaInParallel`` on a 2-core machine stalls for milliseconds). A mimic
model's G has at most one non-zero entry per row (each full-tree joint follows one actuated
joint, with multiplier 1 for the actuated joint itself), so

    q_full[:, r] = q[:, source[r]] * multiplier[r] + offset[r]

is one gather and two elementwise operations, and ``tau = G^T tau_full`` is, for each
actuated joint j, the sum of the full-tree columns that follow it, each times its multiplier.
A G with several entries in a row (not produced by URDF mimics, but allowed) is applied
column by column. Nothing here calls BLAS.
"""

from __future__ import annotations

import numpy as np


class IndexCoupling:
    """``q_full = G q + b``, ``v_full = G v`` and ``tau = G^T tau_full`` on batches, without BLAS.

    Args:
        matrix: G, (nb, nq).
        offset: b, (nb,).

    Attributes:
        source: (nb,) for each full-tree joint, the actuated joint it follows (0 for a row of
            zeros; then its multiplier is 0).
        multiplier: (nb,) the entry of G in that column.
        offset: (nb,) b.
        followers: for each actuated joint j, the full-tree rows with ``G[r, j] != 0`` and
            those entries.
    """

    def __init__(self, matrix: np.ndarray, offset: np.ndarray):
        G = np.array(matrix, dtype=float)
        self.nb, self.nq = G.shape
        self.offset = np.array(offset, dtype=float).reshape(self.nb)
        nonzero = G != 0.0
        self.one_source_per_row = bool(np.all(nonzero.sum(axis=1) <= 1))
        self.source = np.argmax(nonzero, axis=1)
        self.multiplier = G[np.arange(self.nb), self.source]
        self.followers = tuple((np.flatnonzero(nonzero[:, j]), G[nonzero[:, j], j]) for j in range(self.nq))
        self._reduction = tuple(tuple(zip(rows.tolist(), entries.tolist())) for rows, entries in self.followers)

    def full_rate(self, v: np.ndarray) -> np.ndarray:
        """``G v`` for v of shape (N, nq): (N, nb)."""
        if self.one_source_per_row:
            return v[:, self.source] * self.multiplier
        out = np.zeros((len(v), self.nb))
        for j, (rows, entries) in enumerate(self.followers):
            out[:, rows] += v[:, j:j + 1] * entries
        return out

    def full_configuration(self, q: np.ndarray) -> np.ndarray:
        """``G q + b`` for q of shape (N, nq): (N, nb)."""
        out = self.full_rate(q)
        out += self.offset
        return out

    def reduce_effort(self, tau_full: np.ndarray) -> np.ndarray:
        """``G^T tau_full`` for tau_full of shape (N, nb): (N, nq)."""
        out = np.empty((len(tau_full), self.nq))
        columns = tau_full.T  # one full-tree joint per row
        for j, terms in enumerate(self._reduction):
            column = out[:, j]
            if not terms:
                column[:] = 0.0
                continue
            (row, entry), rest = terms[0], terms[1:]
            np.multiply(columns[row], entry, out=column)
            for row, entry in rest:
                if entry == 1.0:
                    column += columns[row]
                elif entry == -1.0:
                    column -= columns[row]
                else:
                    column += columns[row] * entry
        return out
