"""The wrench commands' recording: joint samples with measured efforts.

:meth:`Recording.from_log` makes one from an identification
:class:`~psm_model.identification.logs.JointLog`, however it was read: rates from the log's
velocities when it has them, else backward differences of the positions (causal,
:func:`causal_rates`). :func:`read_recording` reads a psm-model joints CSV with ``t``, the seven
joints and ``<joint>_effort`` columns (optionally ``<joint>_vel``) as
:func:`psm_model.identification.logs.read_log` reads the identification logs (uniform sampling,
finite values, one error line naming the file); ``psm-wrench`` reads every other recording
(ROS bags, dVRK CSV exports) through :mod:`psm_model.recordings` and makes it one with
:meth:`Recording.from_log` too.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from psm_model.identification.logs import JointLog, read_log

#: The fewest samples a recording may have for the wrench commands.
MINIMUM_SAMPLES = 2


@dataclass
class Recording:
    """Joint samples with measured efforts.

    Attributes:
        t: times [s] (N,); q: positions [rad; m] (N, 7); v: rates (N, 7); effort: measured
        efforts [N m; N] (N, 7), joints in ``PSM_JOINTS`` order; path: the file or None.
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    effort: np.ndarray
    path: Path | None = None

    @property
    def sample_rate(self) -> float:
        """Samples per second [Hz] (median interval)."""
        return 1.0 / float(np.median(np.diff(self.t)))

    def __len__(self) -> int:
        return len(self.t)

    @classmethod
    def from_log(cls, log: JointLog) -> Recording:
        """The samples of ``log`` (times [s], positions [rad; m], efforts [N m; N]); its rates
        where it has them, else :func:`causal_rates`."""
        v = log.velocity if log.velocity is not None else causal_rates(log.t, log.q)
        return cls(np.asarray(log.t, dtype=float), np.asarray(log.q, dtype=float), np.asarray(v, dtype=float),
                   np.asarray(log.effort, dtype=float), log.path)

    def as_log(self) -> JointLog:
        """The recording as an identification :class:`JointLog`."""
        return JointLog(t=self.t, q=self.q, effort=self.effort, velocity=self.v, path=self.path)


def causal_rates(t: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Backward differences of q (the first sample gets the first forward difference)."""
    v = np.zeros_like(q)
    if len(t) > 1:
        v[1:] = np.diff(q, axis=0) / np.diff(t)[:, None]
        v[0] = v[1]
    return v


def read_recording(path: str | os.PathLike, minimum: int = MINIMUM_SAMPLES) -> Recording:
    """Read a recording (see the module docstring).

    Raises:
        InputFileError: one line naming the file: no ``_effort`` columns, a bad cell, too few
            samples, non-uniform sampling.
    """
    return Recording.from_log(read_log(path, minimum=minimum))
