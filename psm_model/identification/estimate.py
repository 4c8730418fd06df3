"""Estimators: weighted least squares and the physically consistent semidefinite program.

Both fit ``b ~ A theta`` where each sample contributes the seven metric rows (the arm joints
in joint space, the wrist motors through ``A_c^T``: :func:`psm_model.identification.metric.metric_matrix`)
of the regressor ``A`` and the filtered measured efforts ``b``. The rows of metric row ``j``
are weighted by ``1 / sigma_j``, with ``sigma_j`` the rms residual of that row, re-estimated
from the residuals of the previous fit (plain least squares would fit yaw, pitch and insertion
and leave roll and the wrist, whose efforts are 10-100x smaller, far off).

Parameters the data cannot see are pulled toward a prior ``theta_0`` by a small ridge term
``lam * n_rows * ||(theta - theta_0) / s||^2`` with physical scales ``s`` (a link's prior mass,
its mass times a length scale, times the length squared; the joint's rms effort for the
actuation terms):

- :func:`weighted_least_squares` fits the base parameters exactly (no ridge on them) and takes
  the full vector nearest the prior among those with the fitted base parameters;
- :func:`consistent_fit` solves the semidefinite program: minimise the weighted residual plus
  the ridge, with every link's 4 x 4 pseudo-inertia positive semidefinite (at least ``eps``),
  its mass within bounds, and Coulomb, viscous and armature coefficients non-negative
  (cvxpy with the Clarabel interior-point solver, variables scaled by ``s``); then, among the
  solutions whose residual is within a relative ``slack`` (1e-4) of that optimum, it takes the
  one nearest the prior, so that what the data cannot see (e.g. the masses of the yaw and
  pitch links, whose frames turn about the fixed RCM) sits at the prior rather than at a
  bound. A solution the solver does not call optimal is refused.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from psm_model.actuation import NON_NEGATIVE_TERMS
from psm_model.description.params import PARAMETER_LINKS
from psm_model.errors import PsmModelError
from psm_model.identification.base import BaseParameters

logger = logging.getLogger(__name__)

#: Default ridge weight toward the prior (relative to the weighted residual per row).
DEFAULT_RIDGE = 1e-6
#: Relative residual slack of the final, nearest-the-prior solve of the consistent fit.
DEFAULT_SLACK = 1e-4
#: Weight re-estimation rounds.
DEFAULT_ITERATIONS = 4


class IdentificationError(PsmModelError):
    """The fit failed (a solver that did not reach an accurate optimum, a rank-deficient problem)."""


@dataclass
class Bounds:
    """Physical bounds of the consistent fit.

    Attributes:
        mass: link -> (lowest, highest) mass [kg].
        non_negative: indices of theta that must be >= 0 (friction, armature).
        scales: link -> (mass scale M [kg], length scale L [m]).
        eps: smallest eigenvalue of each link's scaled pseudo-inertia D J D,
            D = diag(1/L, 1/L, 1/L, 1) / sqrt(M) (dimensionless).
        ellipsoids: link -> (centre, semi-axes) [m, link frame] of an ellipsoid that holds the
            link's mass (Wensing, Kim and Slotine 2017: ``tr(Q J) >= 0``, linear in J), or None.
    """

    mass: dict[str, tuple[float, float]]
    non_negative: np.ndarray
    scales: dict[str, tuple[float, float]]
    eps: float = 1e-6
    ellipsoids: dict[str, tuple[tuple[float, float, float], tuple[float, float, float]]] | None = None


@dataclass
class Estimate:
    """A fitted parameter vector.

    Attributes:
        theta: all parameters (70 inertial, then actuation), (n,).
        weights: per-metric-row weights 1/sigma used in the last round, (7,).
        sigma: per-metric-row rms residual of the final fit [N m; N], (7,).
        method: ``"wls"`` or ``"consistent"``.
        status: the solver's status (``"optimal"``) or ``"lstsq"``.
        beta: base parameters of theta (when a base map was given).
    """

    theta: np.ndarray
    weights: np.ndarray
    sigma: np.ndarray
    method: str
    status: str
    beta: np.ndarray | None = None


@dataclass
class Compressed:
    """The fit data reduced per metric row by QR: ``||b_j - A_j theta||^2 = ||z_j - R_j theta||^2 + rest_j``.

    Built once from the stacked rows (A (N, 7, n), b (N, 7)); every weighted fit then works on
    the small (7 n x n) system, exactly.

    Attributes:
        R: (7, n, n); z: (7, n); rest: (7,) squared residual outside the column space; count: N;
        b_rms: rms of b per row (7,).
    """

    R: np.ndarray
    z: np.ndarray
    rest: np.ndarray
    count: int
    b_rms: np.ndarray

    @classmethod
    def of(cls, A: np.ndarray, b: np.ndarray) -> Compressed:
        """The compressed rows of A (N, 7, n) and b (N, 7) (one QR per metric row).

        Raises:
            IdentificationError: fewer samples than parameters.
        """
        return cls.of_triangles(row_triangles(A, b), A.shape[0], np.sqrt(np.mean(b**2, axis=0)))

    @classmethod
    def of_triangles(cls, T: np.ndarray, count: int, b_rms: np.ndarray) -> Compressed:
        """The compressed rows of :func:`row_triangles` ``T`` (7, n + 1, n + 1) of ``count`` samples.

        Raises:
            IdentificationError: fewer samples than parameters.
        """
        n = T.shape[-1] - 1
        if count < n:
            raise IdentificationError(f"{count} samples cannot fit {n} parameters")
        return cls(R=T[:, :n, :n].copy(), z=T[:, :n, n].copy(), rest=T[:, n, n] ** 2, count=count, b_rms=b_rms)

    def sigma(self, theta: np.ndarray, columns=None) -> np.ndarray:
        """rms residual per metric row (7,) of theta (over ``columns`` of the parameters if given)."""
        R = self.R if columns is None else self.R[:, :, columns]
        squared = np.sum((self.z - R @ theta) ** 2, axis=1) + self.rest
        return np.sqrt(squared / self.count)

    def weighted(self, weights: np.ndarray, columns=None) -> tuple[np.ndarray, np.ndarray]:
        """The stacked weighted system (7 n x n', 7 n)."""
        R = self.R if columns is None else self.R[:, :, columns]
        return (R * weights[:, None, None]).reshape(-1, R.shape[-1]), (self.z * weights[:, None]).reshape(-1)


def row_triangles(A: np.ndarray, b: np.ndarray, above: np.ndarray | None = None) -> np.ndarray:
    """Per metric row j the triangle R ((n + 1) x (n + 1)) of the QR of ``[A_j | b_j]`` (A (m, 7, n),
    b (m, 7)), stacked under ``above[j]`` when given (an update: ``R^T R`` is then
    ``above_j^T above_j + [A_j | b_j]^T [A_j | b_j]``). R holds R_j, Q_j^T b_j and the residual
    norm, without forming Q; rows past the samples' count are zero."""
    rows, n = A.shape[1], A.shape[-1]
    out = np.zeros((rows, n + 1, n + 1))
    for j in range(rows):
        stacked = np.column_stack([A[:, j, :], b[:, j]])
        if above is not None:
            stacked = np.vstack([above[j], stacked])
        triangle = scipy.linalg.qr(stacked, mode="r", overwrite_a=True, check_finite=False)[0][:n + 1]
        out[j, :len(triangle)] = triangle
    return out


def _safe_weights(sigma: np.ndarray, b_rms: np.ndarray) -> np.ndarray:
    floor = 1e-9 * b_rms + 1e-300
    return 1.0 / np.maximum(sigma, floor)


def weighted_least_squares(data: Compressed, base: BaseParameters, prior: np.ndarray,
                           scale: np.ndarray, iterations: int = DEFAULT_ITERATIONS,
                           weights: np.ndarray | None = None) -> Estimate:
    """Iteratively re-weighted least squares on the base parameters (see the module docstring).

    Args:
        data: the compressed metric-space rows (:class:`Compressed`).
        base: the base-parameter map of the regressor.
        prior: theta_0, (n,); scale: s, (n,) positive.
        iterations: weight re-estimation rounds (>= 1).
        weights: initial weights (default 1 / rms of b per row).
    Raises:
        IdentificationError: the data do not determine every base parameter.
    """
    weights = _safe_weights(data.b_rms, data.b_rms) if weights is None else np.asarray(weights, float)
    columns = base.independent
    for _ in range(max(1, int(iterations))):
        Aw, bw = data.weighted(weights, columns)
        norms = np.linalg.norm(Aw, axis=0)
        norms = np.where(norms > 0, norms, 1.0)
        beta_scaled, _, rank, singular = np.linalg.lstsq(Aw / norms, bw, rcond=None)
        if rank < base.rank or singular[-1] < 1e-10 * singular[0]:
            raise IdentificationError(f"the logs determine only {rank} of the {base.rank} base parameters "
                                      f"(condition {singular[0] / max(singular[-1], 1e-300):.3g}): use a richer "
                                      "excitation or more logs")
        beta = beta_scaled / norms
        sigma = data.sigma(beta, columns)
        last, weights = weights, _safe_weights(sigma, data.b_rms)
    # the full vector nearest the prior (in scaled units) with these base parameters
    B = base.matrix
    correction = np.linalg.lstsq(B * scale[None, :], beta - B @ prior, rcond=None)[0]
    theta = prior + scale * correction
    logger.info("weighted least squares: sigma %s", np.array2string(sigma, precision=4))
    return Estimate(theta=theta, weights=last, sigma=sigma, method="wls", status="lstsq", beta=beta)


def _pseudo_inertia_basis() -> list[np.ndarray]:
    """E_k with J(theta10) = sum_k theta10[k] E_k."""
    from psm_model.identification.regressor import pseudo_inertia

    basis = []
    for k in range(10):
        e = np.zeros(10)
        e[k] = 1.0
        basis.append(pseudo_inertia(e))
    return basis


def _physical_constraints(theta, bounds: Bounds) -> list:
    """The consistent fit's constraints on the parameters ``theta`` (a cvxpy expression, SI units):
    each link's pseudo-inertia positive definite (by ``bounds.eps``, scaled to O(1)), its mass
    inside its ellipsoid where one is given and between its bounds [kg]; the non-negative
    coefficients at or above zero."""
    basis = _pseudo_inertia_basis()
    constraints = []
    for index, link in enumerate(PARAMETER_LINKS):
        block = theta[10 * index:10 * index + 10]
        # the congruence D J D (D = diag(1/L, 1/L, 1/L, 1) / sqrt(M)) keeps J's cone and makes it O(1)
        mass_scale, length = bounds.scales[link]
        D = np.diag([1.0 / length] * 3 + [1.0]) / np.sqrt(mass_scale)
        J = block[0] * (D @ basis[0] @ D)
        for k in range(1, 10):
            J = J + block[k] * (D @ basis[k] @ D)
        constraints.append((J + J.T) / 2 - bounds.eps * np.eye(4) >> 0)
        if bounds.ellipsoids and link in bounds.ellipsoids:
            centre, semi = (np.asarray(x, dtype=float) for x in bounds.ellipsoids[link])
            P = np.diag(1.0 / semi**2)
            Q = np.block([[-P, (P @ centre)[:, None]], [(P @ centre)[None, :], np.array([[1.0 - centre @ P @ centre]])]])
            # the mass lies in the ellipsoid: integral of 1 - (x - c)^T P (x - c) dm = tr(Q J) >= 0
            constraints.append(sum(block[k] * float(np.trace(Q @ basis[k])) for k in range(10)) / mass_scale >= 0)
        low, high = bounds.mass[link]
        constraints += [block[0] >= low, block[0] <= high]
    if len(bounds.non_negative):
        constraints.append(theta[np.asarray(bounds.non_negative)] >= 0)
    return constraints


def _solve_program(phi, problem, bounds: Bounds) -> tuple[np.ndarray, str]:
    """Solve ``problem`` (Clarabel) for the scaled parameters ``phi``; returns their values, the
    non-negative ones clipped at zero (by at most the solver's tolerance), and the solver's status.

    Raises:
        IdentificationError: the solver failed, ended other than optimal, or left a non-negative
            coefficient clearly below zero.
    """
    import cvxpy as cp

    try:
        problem.solve(solver=cp.CLARABEL)
    except cp.error.SolverError as exc:
        raise IdentificationError(f"the semidefinite program failed: {exc}") from None
    status = str(problem.status)
    if status != cp.OPTIMAL or phi.value is None:
        raise IdentificationError(f"the semidefinite program ended '{status}' (not optimal): refusing its solution")
    value = np.array(phi.value)
    if len(bounds.non_negative):
        # interior-point solutions meet bounds to the solver's tolerance: clip what is below
        # zero by less than that, refuse anything else
        index = np.asarray(bounds.non_negative)
        worst = np.min(value[index])
        if worst < -1e-6:
            raise IdentificationError(f"the semidefinite program returned a coefficient {worst:.3g} (scaled) "
                                      "below its zero bound: refusing its solution")
        value[index] = np.maximum(value[index], 0.0)
    return value, status


def _triangular_system(data: Compressed, weights: np.ndarray, scale: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``R`` (n, n) and ``z`` (n,) with ``|R phi - z|`` the weighted residual norm of the scaled
    parameters ``phi`` (``theta = scale * phi``): the triangle of the QR of ``[A_w s, b_w]``."""
    n = data.R.shape[-1]
    Aw, bw = data.weighted(weights)
    augmented = scipy.linalg.qr(np.column_stack([Aw * scale[None, :], bw]), mode="r")[0]
    return augmented[:n, :n], augmented[:n, n]


def consistent_fit(data: Compressed, prior: np.ndarray, scale: np.ndarray, bounds: Bounds,
                   weights: np.ndarray, ridge: float = DEFAULT_RIDGE, iterations: int = 2,
                   base: BaseParameters | None = None, slack: float = DEFAULT_SLACK) -> Estimate:
    """The physically consistent fit (semidefinite program, see the module docstring).

    Args:
        data: as for :func:`weighted_least_squares`.
        prior, scale: theta_0 and s, (n,).
        bounds: masses, non-negative coefficients, pseudo-inertia margins.
        weights: initial per-row weights (e.g. those of the weighted least squares).
        ridge: lam.
        iterations: solve, re-estimate the weights from the residuals, solve again ...
        slack: the final solve takes, among the solutions whose weighted residual norm is
            within ``1 + slack`` of the best, the one nearest the prior (scaled units).
    Raises:
        IdentificationError: the solver did not report an optimal solution.
    """
    import cvxpy as cp

    n = data.R.shape[-1]
    phi = cp.Variable(n)
    constraints = _physical_constraints(cp.multiply(scale, phi), bounds)
    phi0 = prior / scale
    weights = np.asarray(weights, dtype=float)
    rows = data.count * len(weights)

    def solve(objective, extra=()):
        return _solve_program(phi, cp.Problem(cp.Minimize(objective), constraints + list(extra)), bounds)

    for round_ in range(max(1, int(iterations))):
        R, z = _triangular_system(data, weights, scale)
        # the norm (a second-order cone), not its square: the same minimiser, better conditioned
        fit_norm = cp.norm((R @ phi - z) / np.sqrt(rows), 2)
        best, status = solve(cp.norm(cp.hstack([(R @ phi - z) / np.sqrt(rows), np.sqrt(ridge) * (phi - phi0)]), 2))
        sigma = data.sigma(scale * best)
        logger.info("consistent fit round %d: %s, sigma %s", round_ + 1, status, np.array2string(sigma, precision=4))
        last, weights = weights, _safe_weights(sigma, data.b_rms)
    # what the data cannot see: among the solutions that fit (almost) as well, the one nearest
    # the prior, so unobservable parameters sit at the prior rather than wherever the solver left them
    limit = float(np.linalg.norm(R @ best - z) / np.sqrt(rows)) * (1.0 + slack)
    nearest, status = solve(cp.norm(phi - phi0, 2), [fit_norm <= limit])
    value = scale * nearest
    sigma = data.sigma(value)
    logger.info("consistent fit, nearest the prior: %s, sigma %s", status, np.array2string(sigma, precision=4))
    beta = base.of(value) if base is not None else None
    return Estimate(theta=value, weights=last, sigma=sigma, method="consistent", status=status, beta=beta)


def non_negative_indices(labels) -> np.ndarray:
    """Indices of the actuation labels whose term must be >= 0."""
    return np.array([i for i, label in enumerate(labels) if label.rsplit(".", 1)[-1] in NON_NEGATIVE_TERMS
                     and label.startswith(("joint.", "motor."))], dtype=int)
