"""Inverse dynamics along a joint trajectory: the efforts that make the PSM follow it.

For each sample, tau = M(q) a + C(q, v) v + g(q) (RNEA), with gravity a vector in rcm_link.
Two interchangeable backends evaluate a whole batch at once (no per-sample Python loop):

- ``pinocchio``: :meth:`psm_model.model.PsmModel.rnea_batch`, ``pin.rneaInParallel`` on the
  mimic model (two threads by default);
- ``poe``: the hand-written batched recursive Newton-Euler of :mod:`psm_model.poe`, built from
  the same rendered URDF; it agrees with ``pinocchio`` to 1e-8 relative (tested).

Efforts are in N m for revolute joints and N for insertion, in the joint order of
:data:`psm_model.model.PSM_JOINTS`. Velocities and accelerations come from the trajectory's
rate columns when present, else from :func:`psm_model.derivatives.complete_rates`.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from psm_model._arrays import as_batch, as_vector, root_mean_square
from psm_model.derivatives import complete_rates
from psm_model.errors import DimensionError, InvalidChoiceError
from psm_model.model import PSM_JOINTS, PsmModel

logger = logging.getLogger(__name__)

#: Available inverse-dynamics backends.
BACKENDS = ("pinocchio", "poe")


class PinocchioBackend:
    """Batched RNEA with ``pin.rneaInParallel`` on a :class:`PsmModel`.

    Args:
        psm: the model (its gravity is used and can be changed through :attr:`gravity`).
        threads: worker threads of ``rneaInParallel``.
    """

    name = "pinocchio"

    def __init__(self, psm: PsmModel, threads: int = 2):
        if int(threads) < 1:
            raise InvalidChoiceError("thread count", threads, ["an integer >= 1"])
        self.psm = psm
        self.threads = int(threads)

    @property
    def gravity(self) -> np.ndarray:
        """Gravity in rcm_link, [m/s^2], (3,)."""
        return self.psm.gravity

    @gravity.setter
    def gravity(self, value) -> None:
        self.psm.gravity = value

    def rnea(self, q, v, a) -> np.ndarray:
        """Efforts for batches q, v, a of shape (N, 7); returns (N, 7)."""
        return self.psm.rnea_batch(q, v, a, threads=self.threads)


class PoeBackend:
    """The hand-written batched Newton-Euler (:class:`psm_model.poe.PoeModel`) on the same URDF.

    Args:
        psm: the Pinocchio model whose URDF file, prefix and gravity the PoE model takes.
    """

    name = "poe"

    def __init__(self, psm: PsmModel):
        from psm_model.poe import PoeModel

        if psm.urdf_path is None:
            raise InvalidChoiceError("backend", "poe", ["pinocchio (poe needs the model's URDF file)"])
        self.model = PoeModel.from_urdf(psm.urdf_path, gravity=psm.gravity, prefix=psm.prefix)
        names = tuple(self.model.mimic_map.joint_names)
        if names != tuple(psm.joint_names):
            raise InvalidChoiceError("backend", "poe", [f"pinocchio (poe joint order {names} differs)"])

    @property
    def gravity(self) -> np.ndarray:
        """Gravity in rcm_link, [m/s^2], (3,)."""
        return self.model.gravity

    @gravity.setter
    def gravity(self, value) -> None:
        self.model.gravity = value

    def rnea(self, q, v, a) -> np.ndarray:
        """Efforts for batches q, v, a of shape (N, 7); returns (N, 7)."""
        return self.model.rnea(q, v, a)


def make_backend(name: str, psm: PsmModel, threads: int = 2):
    """An object with ``.rnea(Q, V, A) -> (N, 7)`` and a settable ``.gravity``.

    Args:
        name: ``"pinocchio"`` or ``"poe"``.
        psm: the Pinocchio model of the variant (``poe`` is built from the same variant and
            gravity).
        threads: threads of the ``pinocchio`` backend.
    Raises:
        InvalidChoiceError: an unknown backend name.
    """
    if name == "pinocchio":
        return PinocchioBackend(psm, threads)
    if name == "poe":
        return PoeBackend(psm)
    raise InvalidChoiceError("backend", name, BACKENDS)


@dataclass
class EffortProfile:
    """Joint efforts along a trajectory.

    Attributes:
        t: sample times [s], (N,).
        effort: joint efforts [N m; N for insertion], (N, 7).
        q: joint positions [rad; m], (N, 7).
        velocity: joint velocities used, (N, 7).
        acceleration: joint accelerations used, (N, 7).
        gravity_only: whether the efforts are gravity compensation only (v = a = 0).
        rates: where the velocities and accelerations came from.
        backend: the backend name.
    """

    t: np.ndarray
    effort: np.ndarray
    q: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    gravity_only: bool
    rates: str
    backend: str

    @property
    def peak(self) -> np.ndarray:
        """max |effort| per joint, (7,)."""
        return np.max(np.abs(self.effort), axis=0)

    @property
    def rms(self) -> np.ndarray:
        """Root mean square effort per joint, (7,)."""
        return root_mean_square(self.effort, axis=0)

    def summary(self, joints=PSM_JOINTS) -> str:
        """One line: the sample count, then peak and RMS effort per joint."""
        index = [PSM_JOINTS.index(j) for j in joints]
        parts = [f"{j} {self.peak[i]:.4g}/{self.rms[i]:.4g}" for j, i in zip(joints, index)]
        kind = "gravity efforts" if self.gravity_only else "efforts"
        count = f"{len(self.t)} sample{'s' if len(self.t) != 1 else ''}"
        return f"{count}; {kind} peak/RMS [N m, N for insertion]: " + ", ".join(parts)


def inverse_dynamics(backend, q, v, a) -> np.ndarray:
    """Efforts tau = rnea(q, v, a) for batches (N, 7), through ``backend.rnea``.

    Raises:
        DimensionError: shapes or non-finite values.
    """
    qb, _ = as_batch(q, 7, "q")
    vb, _ = as_batch(v, 7, "v")
    ab, _ = as_batch(a, 7, "a")
    if not (len(qb) == len(vb) == len(ab)):
        raise DimensionError(f"q, v and a must hold the same number of samples, got {len(qb)}, {len(vb)}, {len(ab)}")
    return np.asarray(backend.rnea(qb, vb, ab), dtype=float)


def gravity_efforts(backend, q) -> np.ndarray:
    """Gravity-compensation efforts g(q) = rnea(q, 0, 0) for a batch (N, 7)."""
    qb, _ = as_batch(q, 7, "q")
    zeros = np.zeros_like(qb)
    return np.asarray(backend.rnea(qb, zeros, zeros), dtype=float)


def effort_profile(backend, t, q, velocity=None, acceleration=None, gravity_only: bool = False) -> EffortProfile:
    """Efforts along a sampled trajectory.

    Args:
        backend: from :func:`make_backend`.
        t: sample times [s], strictly increasing, (N,).
        q: joint positions, (N, 7).
        velocity: (N, 7) used exactly, or None to derive it.
        acceleration: (N, 7) used exactly, or None to derive it.
        gravity_only: return g(q) instead (the rates are still derived, for the record).
    Returns:
        The :class:`EffortProfile`.
    """
    t = as_vector(t, len(np.asarray(t)), "t")
    qb, _ = as_batch(q, 7, "q")
    v, a, rates = complete_rates(t, qb, velocity, acceleration)
    if gravity_only:
        effort = gravity_efforts(backend, qb)
    else:
        effort = inverse_dynamics(backend, qb, v, a)
    name = getattr(backend, "name", type(backend).__name__)
    logger.info("inverse dynamics (%s): %d samples, rates from %s", name, len(t), rates)
    return EffortProfile(t=t, effort=effort, q=qb, velocity=v, acceleration=a, gravity_only=gravity_only,
                         rates=rates, backend=name)
