"""Excitation design: periodic Fourier joint trajectories that condition the fit's regressor well.

Each joint ``j`` follows a finite Fourier series of base angular frequency ``w = 2 pi f``
(Swevers et al. 1997; Wang et al.'s dVRK tool)::

    q_j(t) = q0_j + sum_l ( a_jl / (w l) sin(w l t) - b_jl / (w l) cos(w l t) ),   l = 1 .. L
    v_j(t) = sum_l ( a_jl cos(w l t) + b_jl sin(w l t) )                 (mean velocity zero)
    a_j(t) = sum_l ( -a_jl w l sin(w l t) + b_jl w l cos(w l t) )

(q [rad; m for insertion], v [rad/s; m/s], a [rad/s^2; m/s^2], joints in ``PSM_JOINTS`` order).
The series is periodic with period ``1 / f``; the two linear conditions ``sum_l a_jl = 0`` and
``sum_l l b_jl = 0`` make v and a zero at t = 0, hence at every whole period: the trajectory
starts and stops at rest, at the pose ``q(0)`` (the *rest pose*), with position, velocity and
acceleration continuous there.

The coefficients minimise ``log cond(W) + log cond(W_c)`` (:class:`Objective`), W the stacked
base regressor of ``psm-identify fit`` (:func:`fit_regressor`: the rigid bodies and every
actuation column, joint-space rows, base columns found as the fit finds them) over one period,
each column scaled to unit norm (so the figure does not depend on the parameters' units), and
W_c its block of rigid-body and joint Coulomb and viscous columns (the classical figure),
subject to (:func:`excitation_bounds`):

- positions inside the model's joint limits shrunk by :data:`LIMIT_MARGIN` of each range at
  both ends, insertion at least ``min_insertion`` (the cannula: the instrument's wrist must be
  out of it), the jaw at least 0 (below it the jaws press on each other);
- |v| and |a| within :data:`VELOCITY_BOUNDS` and :data:`ACCELERATION_BOUNDS`.

The bounds are linear in the coefficients; the optimiser (SLSQP) sees them on a grid of
:func:`constraint_samples` per period (48 per harmonic), tightened by :data:`GRID_SAFETY`.
Between grid points a trigonometric polynomial p of degree L exceeds its grid maximum by at
most ``(h/2)^2 / 2 max|p''| <= (pi L / S)^2 / 2 max|p|`` (Bernstein's inequality, h the grid
step, S the samples per period), 0.2 % of max|p| here, less than the tightening; the result
is checked again on a grid 8 times denser and, if it overshoots there, its oscillation scaled
about ``q0`` until it does not (:func:`enforce_bounds`). The optimiser starts from the best of
:data:`START_CANDIDATES` random trajectories and returns its best iterate. Deterministic for a
seed (the random starts).
"""

from __future__ import annotations

import contextlib
import logging
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.optimize

from psm_model.constants import PSM_JOINTS
from psm_model.errors import InvalidValueError

logger = logging.getLogger(__name__)

#: Velocity bounds [rad/s; m/s for insertion]: the dVRK's own joint-trajectory maxima for a PSM
#: (sawIntuitiveResearchKit, ``mtsIntuitiveResearchKitPSM.cpp``: 180 deg/s for yaw and pitch,
#: 0.2 m/s for insertion, 3 x 360 deg/s for roll, the wrist and the jaw). The URDF's
#: ``velocity="0.4"`` is a placeholder and is not used.
VELOCITY_BOUNDS: tuple[float, ...] = (math.pi, math.pi, 0.2) + (6.0 * math.pi,) * 4
#: Acceleration bounds [rad/s^2; m/s^2]: the same source's joint-trajectory maxima
#: (180 deg/s^2 for yaw and pitch, 0.2 m/s^2 for insertion, 2 x 360 deg/s^2 for the rest).
ACCELERATION_BOUNDS: tuple[float, ...] = (math.pi, math.pi, 0.2) + (4.0 * math.pi,) * 4
#: Position margin: this fraction of each joint's range is kept free at both ends.
LIMIT_MARGIN = 0.1
#: Default minimum insertion [m]: sawIntuitiveResearchKit's 45 mm past the RCM before Cartesian
#: control, plus 5 mm.
DEFAULT_MIN_INSERTION = 0.05
#: The ranges of the design's options: duration [s], sample rate [Hz], base frequency [Hz] and
#: minimum insertion [m] (the insertion stage's travel is under 0.3 m).
DURATION_RANGE = (0.1, 3600.0)
RATE_RANGE = (1.0, 10_000.0)
BASE_FREQUENCY_RANGE = (1e-3, 10.0)
MIN_INSERTION_RANGE = (0.0, 0.3)
#: The most samples (``duration x rate + 1``) written: their conditioning holds the stacked base
#: regressor, about 15 kB a sample (1.5 GB here); far below the CSV row limit (psm_model.io.MAX_ROWS).
MAX_SAMPLES = 100_000
#: Constraint grid of the optimiser: samples per period per harmonic (and at least 240).
CONSTRAINT_SAMPLES = 48
#: The optimiser's bounds are tightened by this fraction of each window (the grid's overshoot).
GRID_SAFETY = 0.01
#: Samples per period on which the condition number is optimised.
OBJECTIVE_SAMPLES = 60
#: Random start points drawn; the optimiser starts from the best.
START_CANDIDATES = 32
#: Default SLSQP iteration limit.
DEFAULT_ITERATIONS = 30
#: The optimiser's batches: a separator sample this long [s] before each trajectory ...
SEPARATOR_GAP = 10.0
#: ... with its first rates times this (see :class:`Objective`).
SEPARATOR_SCALE = 1e12
#: Relative singular-value threshold of the numerical rank.
RANK_TOLERANCE = 1e-9


@dataclass(frozen=True)
class FourierTrajectory:
    """A periodic Fourier-series joint trajectory (see the module docstring).

    Attributes:
        base_frequency: f [Hz].
        offset: q0, (n,) [rad; m].
        a, b: (n, L) coefficients [rad/s; m/s].
    """

    base_frequency: float
    offset: np.ndarray
    a: np.ndarray
    b: np.ndarray

    @property
    def harmonics(self) -> int:
        """L."""
        return int(self.a.shape[1])

    @property
    def period(self) -> float:
        """1 / f [s]."""
        return 1.0 / self.base_frequency

    def evaluate(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """q, v, a at times t (N,) [s], each (N, n)."""
        phase, w = _phases(np.asarray(t, dtype=float), self.base_frequency, self.harmonics)
        sin, cos = np.sin(phase), np.cos(phase)
        q = self.offset + (sin / w) @ self.a.T - (cos / w) @ self.b.T
        v = cos @ self.a.T + sin @ self.b.T
        acc = -(sin * w) @ self.a.T + (cos * w) @ self.b.T
        return q, v, acc

    def vector(self) -> np.ndarray:
        """The coefficients as one vector: per joint (q0, a_1..a_L, b_1..b_L)."""
        return np.column_stack([self.offset, self.a, self.b]).reshape(-1)

    @classmethod
    def from_vector(cls, x, base_frequency: float, joints: int = len(PSM_JOINTS)) -> FourierTrajectory:
        """The inverse of :meth:`vector`."""
        rows = np.asarray(x, dtype=float).reshape(joints, -1)
        harmonics = (rows.shape[1] - 1) // 2
        return cls(float(base_frequency), rows[:, 0].copy(), rows[:, 1:1 + harmonics].copy(),
                   rows[:, 1 + harmonics:].copy())


def _phases(t: np.ndarray, base_frequency: float, harmonics: int) -> tuple[np.ndarray, np.ndarray]:
    """(N, L) phases w l t and the (L,) angular frequencies w l [rad/s]."""
    w = 2.0 * np.pi * base_frequency * np.arange(1, harmonics + 1)
    return t[:, None] * w[None, :], w


def basis(t, base_frequency: float, harmonics: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The linear maps from one joint's (q0, a, b) to q, v, a at times t: three (N, 2L + 1)."""
    phase, w = _phases(np.asarray(t, dtype=float), base_frequency, harmonics)
    sin, cos = np.sin(phase), np.cos(phase)
    n = len(phase)
    position = np.column_stack([np.ones(n), sin / w, -cos / w])
    velocity = np.column_stack([np.zeros(n), cos, sin])
    acceleration = np.column_stack([np.zeros(n), -sin * w, cos * w])
    return position, velocity, acceleration


@dataclass(frozen=True)
class ExcitationBounds:
    """What the excitation must respect (see the module docstring).

    Attributes:
        lower, upper: the position window [rad; m], (7,) (limits, margin, cannula, jaw).
        velocity, acceleration: symmetric bounds, (7,).
        limits: the model's joint limits (lower, upper), for the margins in the report.
    """

    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    limits: tuple[np.ndarray, np.ndarray]

    def describe(self) -> dict:
        """The bounds and their sources, JSON-ready."""
        return {"joints": list(PSM_JOINTS),
                "position_window": [[float(lo), float(hi)] for lo, hi in zip(self.lower, self.upper)],
                "joint_limits": [[float(lo), float(hi)] for lo, hi in zip(*self.limits)],
                "velocity": [float(x) for x in self.velocity],
                "acceleration": [float(x) for x in self.acceleration],
                "sources": {"joint_limits": "the model's URDF (sawIntuitiveResearchKit's limits for the arm and tool)",
                            "margin": f"{LIMIT_MARGIN:g} of each range at both ends",
                            "velocity_acceleration": "sawIntuitiveResearchKit mtsIntuitiveResearchKitPSM.cpp "
                                                     "joint-trajectory maxima"}}


def excitation_bounds(psm, min_insertion: float = DEFAULT_MIN_INSERTION) -> ExcitationBounds:
    """The bounds for a model's joint limits and a minimum insertion [m].

    Raises:
        InvalidValueError: a minimum insertion that leaves no room below the insertion window's top.
    """
    low = np.asarray(psm.lower_limits, dtype=float)
    high = np.asarray(psm.upper_limits, dtype=float)
    margin = LIMIT_MARGIN * (high - low)
    lower, upper = low + margin, high - margin
    jaw = PSM_JOINTS.index("jaw")
    lower[jaw] = max(0.0, low[jaw]) + margin[jaw]
    insertion = PSM_JOINTS.index("insertion")
    if not math.isfinite(min_insertion) or min_insertion < 0:
        raise InvalidValueError(f"the minimum insertion must be a non-negative length [m], got {min_insertion!r}")
    lower[insertion] = max(lower[insertion], float(min_insertion))
    if lower[insertion] >= upper[insertion] - 0.01:
        raise InvalidValueError(f"a minimum insertion of {min_insertion:g} m leaves no room: the insertion must stay "
                                f"below {upper[insertion]:g} m ({LIMIT_MARGIN:g} of its range from the limit "
                                f"{high[insertion]:g} m), with at least 0.01 m of travel")
    return ExcitationBounds(lower, upper, np.array(VELOCITY_BOUNDS), np.array(ACCELERATION_BOUNDS), (low, high))


def fit_regressor(model: str = "simplified", tool: str = "400006", arm: str = "classic", gravity=None):
    """The regressor and base-parameter map that ``psm-identify fit`` builds (default smoothing).

    Returns:
        (:class:`~psm_model.identification.regressor.Regressor`,
        :class:`~psm_model.identification.base.BaseParameters`).
    """
    from psm_model.backends import load_model
    from psm_model.actuation import ActuationModel, wrist_coupling
    from psm_model.identification.base import base_parameters
    from psm_model.identification.fit import BASE_SAMPLES
    from psm_model.identification.regressor import Regressor

    kwargs = {} if gravity is None else {"gravity": gravity}
    psm = load_model(model, tool=tool, arm=arm, **kwargs)
    actuation = ActuationModel(joint_names=tuple(psm.joint_names), coupling=wrist_coupling(tool), tool=str(tool))
    regressor = Regressor(psm, actuation)
    rng = np.random.default_rng(0)  # the same generic states as the fit
    W = regressor.matrix(psm.random_configuration(rng, BASE_SAMPLES), rng.normal(size=(BASE_SAMPLES, psm.nv)),
                         rng.normal(size=(BASE_SAMPLES, psm.nv)), 0.005 * np.arange(BASE_SAMPLES))
    return regressor, base_parameters(W.reshape(-1, regressor.n_parameters), labels=regressor.labels)


@dataclass(frozen=True)
class Conditioning:
    """How well a trajectory determines the base parameters.

    Attributes:
        condition: largest over smallest singular value of the base regressor with unit-norm
            columns (inf when rank-deficient).
        raw_condition: the same without the column scaling (SI units).
        rank: numerical rank (relative threshold :data:`RANK_TOLERANCE`) of the scaled regressor.
        columns: the number of base parameters.
        samples: the number of samples.
        classical: the scaled condition number of the block of the rigid-body and joint-side
            Coulomb and viscous base columns (:func:`classical_block`).
    """

    condition: float
    raw_condition: float
    rank: int
    columns: int
    samples: int
    classical: float = math.nan

    def describe(self) -> dict:
        """JSON-ready (a rank-deficient condition as None)."""
        finite = math.isfinite(self.condition)
        return {"condition_number": float(self.condition) if finite else None,
                "raw_condition_number": float(self.raw_condition) if math.isfinite(self.raw_condition) else None,
                "rank": int(self.rank), "base_parameters": int(self.columns), "samples": int(self.samples),
                "rigid_coulomb_viscous_condition_number": float(self.classical) if math.isfinite(self.classical)
                else None}


def classical_block(regressor, base) -> np.ndarray:
    """Positions among ``base.independent`` of the rigid-body and the joint-side Coulomb and
    viscous columns (the regressor of the usual friction model, Wang et al.'s)."""
    labels = [regressor.labels[k] for k in base.independent]
    keep = [i for i, label in enumerate(labels) if not label.startswith(("joint.", "motor."))
            or (label.startswith("joint.") and label.endswith((".coulomb", ".viscous")))]
    return np.asarray(keep, dtype=int)


def _scaled_condition(W: np.ndarray) -> np.ndarray:
    """Largest over smallest singular value of W (..., rows, columns) with unit-norm columns."""
    norms = np.linalg.norm(W, axis=-2, keepdims=True)
    s = np.linalg.svd(W / np.where(norms > 0, norms, 1.0), compute_uv=False)
    return s[..., 0] / np.maximum(s[..., -1], 1e-300)


def conditioning(regressor, base, q, v, a, t) -> Conditioning:
    """The conditioning of ``base``'s columns of ``regressor`` along samples (N, 7) at times t (N,)."""
    W = base.columns(regressor.matrix(q, v, a, t)).reshape(-1, base.rank)
    norms = np.linalg.norm(W, axis=0)
    with single_blas_thread():
        raw = np.linalg.svd(W, compute_uv=False)
        scaled = np.linalg.svd(W / np.where(norms > 0, norms, 1.0), compute_uv=False)
        classical = float(_scaled_condition(W[:, classical_block(regressor, base)]))
    rank = int(np.sum(scaled > RANK_TOLERANCE * scaled[0]))
    condition = float(scaled[0] / scaled[-1]) if rank == base.rank else math.inf
    raw_condition = float(raw[0] / raw[-1]) if raw[-1] > 0 else math.inf
    return Conditioning(condition, raw_condition, rank, base.rank, len(np.atleast_2d(q)), classical)


def margins(bounds: ExcitationBounds, q, v, a) -> dict:
    """Per joint: the least distance to each joint limit [rad; m] and the peak |v|, |a| and their
    fractions of the bounds, over samples (N, 7); JSON-ready."""
    low, high = bounds.limits
    q, v, a = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, v, a))
    peak_v, peak_a = np.max(np.abs(v), axis=0), np.max(np.abs(a), axis=0)
    out = {}
    for j, name in enumerate(PSM_JOINTS):
        out[name] = {"range": [float(q[:, j].min()), float(q[:, j].max())],
                     "to_lower_limit": float(q[:, j].min() - low[j]), "to_upper_limit": float(high[j] - q[:, j].max()),
                     "peak_velocity": float(peak_v[j]), "velocity_fraction": float(peak_v[j] / bounds.velocity[j]),
                     "peak_acceleration": float(peak_a[j]),
                     "acceleration_fraction": float(peak_a[j] / bounds.acceleration[j])}
    return out


def violation(bounds: ExcitationBounds, q, v, a) -> float:
    """The worst excess over the bounds along samples, relative to each bound's scale (0 inside)."""
    window = bounds.upper - bounds.lower
    worst = np.max(np.concatenate([
        ((q - bounds.upper) / window).ravel(), ((bounds.lower - q) / window).ravel(),
        (np.abs(v) / bounds.velocity - 1.0).ravel(), (np.abs(a) / bounds.acceleration - 1.0).ravel()]))
    return max(0.0, float(worst))


def enforce_bounds(trajectory: FourierTrajectory, bounds: ExcitationBounds, samples: int) -> FourierTrajectory:
    """The trajectory with its oscillation about q0 scaled down (per joint) until it respects the
    bounds on ``samples`` points per period; q0 is clipped into the window first."""
    t = np.arange(samples) * trajectory.period / samples
    offset = np.clip(trajectory.offset, bounds.lower, bounds.upper)
    shape = FourierTrajectory(trajectory.base_frequency, np.zeros_like(offset), trajectory.a, trajectory.b)
    q, v, acc = shape.evaluate(t)
    scale = np.ones(len(offset))
    with np.errstate(divide="ignore", invalid="ignore"):
        for limit in ((bounds.upper - offset) / np.max(q, axis=0), (offset - bounds.lower) / np.max(-q, axis=0),
                      bounds.velocity / np.max(np.abs(v), axis=0), bounds.acceleration / np.max(np.abs(acc), axis=0)):
            scale = np.minimum(scale, np.where(np.isfinite(limit) & (limit >= 0), limit, 1.0))
    scale = np.minimum(scale, 1.0) * np.where(scale < 1.0, 1.0 - 1e-9, 1.0)
    return FourierTrajectory(trajectory.base_frequency, offset, trajectory.a * scale[:, None],
                             trajectory.b * scale[:, None])


@dataclass
class Excitation:
    """A designed excitation.

    Attributes:
        trajectory: the Fourier series.
        bounds: what it respects.
        conditioning: its base regressor's conditioning over one period at the objective samples.
        start: the same for the start point of the optimiser.
        settings: the design's inputs; history: the objective (:class:`Objective`) at the start and
            after each iteration.
        regressor, base: the fit regressor and base map it was designed for.
    """

    trajectory: FourierTrajectory
    bounds: ExcitationBounds
    conditioning: Conditioning
    start: Conditioning
    settings: dict = field(default_factory=dict)
    history: list[float] = field(default_factory=list)
    regressor: Any = None
    base: Any = None


def coefficient_scales(bounds: ExcitationBounds, base_frequency: float, harmonics: int) -> np.ndarray:
    """Per coefficient, the size of a move across the window (the optimiser's variables are x / scale)."""
    window = bounds.upper - bounds.lower
    per_joint = np.concatenate([[1.0], np.full(2 * harmonics, 2.0 * np.pi * base_frequency)])
    return (window[:, None] * per_joint[None, :]).reshape(-1)


def constraint_samples(harmonics: int) -> int:
    """Samples per period of the optimiser's constraint grid."""
    return max(240, CONSTRAINT_SAMPLES * int(harmonics))


def linear_constraints(bounds: ExcitationBounds, base_frequency: float, harmonics: int,
                       samples: int | None = None, safety: float = GRID_SAFETY):
    """The bounds on a grid of ``samples`` per period (default :func:`constraint_samples`) and the
    rest conditions, linear in the coefficients.

    Returns:
        (G, h, E): ``G x <= h`` (the bounds, tightened by ``safety``) and ``E x = 0`` (v and a
        zero at t = 0), x as :meth:`FourierTrajectory.vector`.
    """
    n, width = len(PSM_JOINTS), 2 * harmonics + 1
    samples = constraint_samples(harmonics) if samples is None else int(samples)
    t = np.arange(samples) / (samples * base_frequency)
    maps = basis(t, base_frequency, harmonics)
    window = bounds.upper - bounds.lower
    G = np.zeros((n * 6 * samples, n * width))
    h = np.zeros(n * 6 * samples)
    E = np.zeros((2 * n, n * width))
    order = np.arange(1, harmonics + 1)
    for j in range(n):
        rows, columns = slice(j * 6 * samples, (j + 1) * 6 * samples), slice(j * width, (j + 1) * width)
        G[rows, columns] = np.vstack([maps[0], -maps[0], maps[1], -maps[1], maps[2], -maps[2]])
        shrink = 1.0 - safety
        h[rows] = np.concatenate([np.full(samples, bounds.upper[j] - safety * window[j]),
                                  np.full(samples, -bounds.lower[j] - safety * window[j]),
                                  np.full(2 * samples, shrink * bounds.velocity[j]),
                                  np.full(2 * samples, shrink * bounds.acceleration[j])])
        E[2 * j, j * width + 1:j * width + 1 + harmonics] = 1.0  # v(0) = sum a_l
        E[2 * j + 1, j * width + 1 + harmonics:(j + 1) * width] = order  # a(0) / w = sum l b_l
    return G, h, E


def at_rest(trajectory: FourierTrajectory) -> FourierTrajectory:
    """The nearest coefficients (least squares, per joint) with v(0) = a(0) = 0 exactly."""
    order = np.arange(1, trajectory.harmonics + 1, dtype=float)
    a = trajectory.a - trajectory.a.mean(axis=1, keepdims=True)
    b = trajectory.b - np.outer(trajectory.b @ order / (order @ order), order)
    return FourierTrajectory(trajectory.base_frequency, trajectory.offset.copy(), a, b)


def start_point(bounds: ExcitationBounds, base_frequency: float, harmonics: int, rng) -> FourierTrajectory:
    """A random trajectory at rest at t = 0, centred in the window and scaled inside the bounds."""
    order = np.arange(1, harmonics + 1, dtype=float)
    n = len(PSM_JOINTS)
    window = bounds.upper - bounds.lower
    w = 2.0 * np.pi * base_frequency
    a = rng.normal(size=(n, harmonics)) * window[:, None] * w
    b = rng.normal(size=(n, harmonics)) * window[:, None] * w
    shape = at_rest(FourierTrajectory(base_frequency, (bounds.lower + bounds.upper) / 2, a / order, b / order))
    inner = ExcitationBounds(bounds.lower + 2 * GRID_SAFETY * window, bounds.upper - 2 * GRID_SAFETY * window,
                             (1 - 2 * GRID_SAFETY) * bounds.velocity, (1 - 2 * GRID_SAFETY) * bounds.acceleration,
                             bounds.limits)
    return enforce_bounds(shape, inner, 8 * constraint_samples(harmonics))


class Objective:
    """The design's objective along one period, and its gradient, as functions of the scaled
    coefficients z = x / scale: ``log cond(W) + log cond(W_c)``, W the unit-column base
    regressor and W_c its block of rigid-body and joint Coulomb and viscous columns
    (:func:`classical_block`). The whole regressor's figure is limited by actuation columns
    that are nearly collinear along any trajectory (wrist_pitch's joint-side and motor-side
    Coulomb and Dahl columns: the first wrist motor turns with wrist_pitch alone), so optimising
    it alone leaves the rigid-body and friction block where it happens to be.

    The gradient is forward differences, every perturbed trajectory in one batched regressor
    call. The Dahl columns depend on the history of the rates; so that each trajectory of the
    batch starts from the Dahl state it would have alone (``sign`` of its first rates), it is
    preceded by a *separator* sample :data:`SEPARATOR_GAP` seconds earlier whose rates are its
    first rates times :data:`SEPARATOR_SCALE` (the state relaxes there to exactly that sign);
    the separators' rows are dropped.
    """

    def __init__(self, regressor, base, t: np.ndarray, base_frequency: float, scale: np.ndarray, step: float = 1e-6):
        self.regressor, self.t, self.base_frequency, self.scale, self.step = regressor, t, base_frequency, scale, step
        self.columns = np.asarray(base.independent, dtype=int)
        self.block = classical_block(regressor, base)

    def log_conditions(self, Z: np.ndarray) -> np.ndarray:
        """log cond for each row of Z (K, n)."""
        count, block = len(Z), len(self.t) + 1
        q = np.empty((count, block, len(PSM_JOINTS)))
        v, a = np.empty_like(q), np.empty_like(q)
        for k, z in enumerate(Z):
            q[k, 1:], v[k, 1:], a[k, 1:] = FourierTrajectory.from_vector(z * self.scale,
                                                                         self.base_frequency).evaluate(self.t)
            q[k, 0], v[k, 0], a[k, 0] = q[k, 1], SEPARATOR_SCALE * v[k, 1], a[k, 1]
        span = float(self.t[-1]) + 2 * SEPARATOR_GAP
        times = np.concatenate([[-SEPARATOR_GAP], self.t])[None, :] + span * np.arange(count)[:, None]
        Y = self.regressor.matrix(q.reshape(-1, q.shape[-1]), v.reshape(-1, q.shape[-1]), a.reshape(-1, q.shape[-1]),
                                  times.reshape(-1))[..., self.columns]
        W = Y.reshape(count, block, Y.shape[1], len(self.columns))[:, 1:].reshape(count, -1, len(self.columns))
        with single_blas_thread():
            return np.log(_scaled_condition(W)) + np.log(_scaled_condition(W[..., self.block]))

    def value(self, z) -> float:
        """log cond at z."""
        return float(self.log_conditions(np.asarray(z, dtype=float)[None, :])[0])

    def gradient(self, z) -> np.ndarray:
        """Forward differences of :meth:`value`, all in one batch."""
        z = np.asarray(z, dtype=float)
        values = self.log_conditions(np.vstack([z, z + self.step * np.eye(len(z))]))
        return (values[1:] - values[0]) / self.step


def check_design_options(duration: float, harmonics: int, base_frequency: float, rate: float) -> int:
    """The number of periods in ``duration``; one-line errors for options that cannot work.

    Raises:
        InvalidValueError: a value outside its range (:data:`DURATION_RANGE`, ...), more than
            :data:`MAX_SAMPLES` samples, a duration that is not a whole number (>= 1) of periods,
            a highest harmonic at or above half the rate, fewer than one harmonic.
    """
    for name, value, (low, high), unit in (("duration", duration, DURATION_RANGE, "s"),
                                           ("base frequency", base_frequency, BASE_FREQUENCY_RANGE, "Hz"),
                                           ("rate", rate, RATE_RANGE, "Hz")):
        if not (math.isfinite(value) and low <= value <= high):
            raise InvalidValueError(f"the {name} must lie in [{low:g}, {high:g}] {unit}, got {value!r}")
    samples = int(round(duration * rate)) + 1
    if samples > MAX_SAMPLES:
        raise InvalidValueError(f"a duration of {duration:g} s at a rate of {rate:g} Hz is {samples:,} samples, more than the "
                                f"{MAX_SAMPLES:,} allowed: shorten the duration or lower the rate")
    if harmonics < 1:
        raise InvalidValueError(f"at least one harmonic is needed, got {harmonics!r}")
    periods = duration * base_frequency
    if round(periods) < 1 or abs(periods - round(periods)) > 1e-6 * max(1.0, periods):
        raise InvalidValueError(f"the duration {duration:g} s must be a whole number of periods of the base frequency "
                                f"{base_frequency:g} Hz ({1 / base_frequency:g} s)")
    if harmonics * base_frequency >= rate / 2:
        raise InvalidValueError(f"the highest harmonic {harmonics * base_frequency:g} Hz must lie below half the rate "
                                f"{rate:g} Hz")
    return int(round(periods))


def design_excitation(model: str = "simplified", tool: str = "400006", arm: str = "classic", harmonics: int = 5,
                      base_frequency: float = 0.1, min_insertion: float = DEFAULT_MIN_INSERTION, seed: int = 0,
                      iterations: int = DEFAULT_ITERATIONS, gravity=None, progress=None) -> Excitation:
    """Design an excitation (see the module docstring).

    Args:
        model, tool, arm: the variant whose fit regressor is conditioned (as ``psm-identify fit``).
        harmonics: L; base_frequency: f [Hz] (the period is 1 / f).
        min_insertion: the least insertion [m] (the cannula).
        seed: the optimiser's random start.
        iterations: SLSQP's iteration limit.
        progress: a callable taking a one-line status, or None.
    """
    with single_blas_thread():
        return _design(model, tool, arm, harmonics, base_frequency, min_insertion, seed, iterations, gravity,
                       progress or (lambda text: None))


def single_blas_thread():
    """A context that keeps BLAS and LAPACK to one thread (threadpoolctl): the design's many small
    SVDs run tens of times slower with several threads on a busy machine."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - a dependency; without it the design is only slower
        return contextlib.nullcontext()
    return threadpool_limits(limits=1)


def _design(model, tool, arm, harmonics, base_frequency, min_insertion, seed, iterations, gravity, say) -> Excitation:
    regressor, base = fit_regressor(model, tool, arm, gravity)
    bounds = excitation_bounds(regressor.psm, min_insertion)
    scale = coefficient_scales(bounds, base_frequency, harmonics)
    G, h, E = linear_constraints(bounds, base_frequency, harmonics)
    t = (np.arange(OBJECTIVE_SAMPLES) + 0.5) / (OBJECTIVE_SAMPLES * base_frequency)
    objective = Objective(regressor, base, t, base_frequency, scale)
    value = objective.value
    rng = np.random.default_rng(seed)
    starts = [start_point(bounds, base_frequency, harmonics, rng) for _ in range(START_CANDIDATES)]
    values = objective.log_conditions(np.array([s.vector() / scale for s in starts]))
    start = starts[int(np.argmin(values))]  # the best of the random starts, all in one batch
    z0 = start.vector() / scale
    history = [value(z0)]
    best = [history[0], z0]
    Gz, Ez = G * scale[None, :], E * scale[None, :]

    def step(z):
        history.append(value(z))
        if history[-1] < best[0]:  # SLSQP's iterates need not improve monotonically: keep the best
            best[:] = [history[-1], np.array(z, dtype=float)]
        say(f"optimising the conditioning: iteration {len(history) - 1}/{iterations}, objective {history[-1]:.4f}")

    say(f"optimising the conditioning: start, objective {history[0]:.4f}")
    result = scipy.optimize.minimize(
        value, z0, jac=objective.gradient, method="SLSQP", callback=step, options={"maxiter": int(iterations),
                                                                                  "ftol": 1e-6},
        constraints=[{"type": "ineq", "fun": lambda z: h - Gz @ z, "jac": lambda z: -Gz},
                     {"type": "eq", "fun": lambda z: Ez @ z, "jac": lambda z: Ez}])
    logger.info("SLSQP: %s after %d iterations, log cond %.4g -> best %.4g", result.message, result.nit, history[0],
                best[0])
    designed = enforce_bounds(at_rest(FourierTrajectory.from_vector(best[1] * scale, base_frequency)), bounds,
                              8 * constraint_samples(harmonics))
    if value(designed.vector() / scale) > history[0]:  # never worse than where it started
        designed = start
    q, v, a = designed.evaluate(t)
    q0, v0, a0 = start.evaluate(t)
    settings = {"model": model, "tool": str(tool), "arm": arm, "harmonics": int(harmonics),
                "base_frequency": float(base_frequency), "min_insertion": float(min_insertion), "seed": int(seed),
                "iterations": int(iterations), "objective_samples_per_period": OBJECTIVE_SAMPLES,
                "constraint_samples_per_period": constraint_samples(harmonics), "optimizer": str(result.message)}
    return Excitation(designed, bounds, conditioning(regressor, base, q, v, a, t),
                      conditioning(regressor, base, q0, v0, a0, t), settings, [float(x) for x in history],
                      regressor, base)


def sample(trajectory: FourierTrajectory, duration: float, rate: float):
    """t (N,) [s] from 0 to ``duration`` inclusive at ``rate`` [Hz], and q, v, a (N, 7) there."""
    count = int(round(duration * rate))
    t = np.arange(count + 1) / rate
    return (t, *trajectory.evaluate(t))
