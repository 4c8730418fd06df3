"""Base parameters: the combinations of the parameters that the efforts determine.

Many inertial parameters never change the joint efforts (a link's inertia about an axis it
cannot turn about) or only in fixed combinations. The regressor's column space is spanned by
r of its columns; with the pivoted QR factorisation ``W P = Q R`` of regressor samples ``W``
(columns scaled to unit norm first) the first r pivoted columns are independent and

    beta = theta_1 + K theta_2,    K = R_11^-1 R_12  (in unscaled units)

are the base parameters, with ``Y theta = Y_1 beta`` for every state (theta_1 the pivoted
independent, theta_2 the dependent parameters). r is fixed by ``|R_ii| > tol |R_00|``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

#: Relative threshold on the diagonal of R that decides the rank.
RANK_TOLERANCE = 1e-9


@dataclass
class BaseParameters:
    """The base-parameter map.

    Attributes:
        independent: column indices of theta_1 (length r).
        dependent: column indices of theta_2.
        K: (r, n - r) matrix of beta = theta_1 + K theta_2.
        n: the number of parameters.
        labels: labels of all n columns.
    """

    independent: np.ndarray
    dependent: np.ndarray
    K: np.ndarray
    n: int
    labels: tuple[str, ...] = ()

    @property
    def rank(self) -> int:
        """The number r of base parameters."""
        return len(self.independent)

    @property
    def matrix(self) -> np.ndarray:
        """B (r x n) with beta = B theta."""
        B = np.zeros((self.rank, self.n))
        B[:, self.independent] = np.eye(self.rank)
        B[:, self.dependent] = self.K
        return B

    def of(self, theta) -> np.ndarray:
        """beta of a full parameter vector (n,)."""
        return self.matrix @ np.asarray(theta, dtype=float)

    def columns(self, Y: np.ndarray) -> np.ndarray:
        """The base regressor Y_1 (the independent columns of Y, last axis)."""
        return Y[..., self.independent]

    def describe(self) -> list[str]:
        """Each base parameter as ``label + k * label ...`` (largest terms first)."""
        out = []
        for i, column in enumerate(self.independent):
            text = self.labels[column] if self.labels else f"theta[{column}]"
            terms = [(abs(self.K[i, j]), self.K[i, j], d) for j, d in enumerate(self.dependent) if abs(self.K[i, j]) > 1e-12]
            for _, value, d in sorted(terms, reverse=True)[:4]:
                name = self.labels[d] if self.labels else f"theta[{d}]"
                text += f" {'+' if value >= 0 else '-'} {abs(value):.4g} {name}"
            out.append(text)
        return out


def base_parameters(W: np.ndarray, tolerance: float = RANK_TOLERANCE, labels=()) -> BaseParameters:
    """Base parameters from stacked regressor rows W (m x n), by pivoted QR.

    Args:
        W: regressor rows, e.g. ``Y.reshape(-1, n)`` over many generic states.
        tolerance: relative rank threshold on |R_ii|.
    """
    W = np.asarray(W, dtype=float)
    n = W.shape[1]
    norms = np.linalg.norm(W, axis=0)
    scale = np.where(norms > 0, norms, 1.0)
    R, perm = scipy.linalg.qr(W / scale, mode="r", pivoting=True)
    R = R[: min(W.shape), :]
    diagonal = np.abs(np.diag(R))
    rank = int(np.sum(diagonal > tolerance * diagonal[0])) if diagonal.size and diagonal[0] > 0 else 0
    independent, dependent = perm[:rank], perm[rank:]
    K_scaled = scipy.linalg.solve_triangular(R[:rank, :rank], R[:rank, rank:])
    K = K_scaled * scale[dependent][None, :] / scale[independent][:, None]
    order = np.argsort(independent)
    return BaseParameters(independent=independent[order], dependent=dependent, K=K[order], n=n, labels=tuple(labels))
