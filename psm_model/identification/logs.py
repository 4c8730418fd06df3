"""Joint logs of a real arm: reading and checking them.

A log is a CSV with a header row: ``t`` [s], the seven joint positions
(``yaw, pitch, insertion, roll, wrist_pitch, wrist_yaw, jaw``, [rad], insertion [m]) and the
seven measured efforts ``<joint>_effort`` ([N m], insertion [N]), all in dVRK joint space as
the dVRK's ``measured_js`` gives them; ``<joint>_vel`` columns may be present (they are read
but the metric differentiates the filtered positions instead) and other columns are ignored.
The samples must be uniformly spaced (the filters assume one sampling rate).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from psm_model.constants import PSM_JOINTS
from psm_model.errors import InputFileError
from psm_model.io import check_increasing_time, read_table
from psm_model.recordings.bounds import check_joint_values

#: Fewest samples a log must have: the metric drops 200 at each end and filters the rest.
MINIMUM_SAMPLES = 600
#: Largest relative deviation of a sample interval from the median interval.
SAMPLING_TOLERANCE = 0.05

EFFORT_COLUMNS = tuple(f"{j}_effort" for j in PSM_JOINTS)
VELOCITY_COLUMNS = tuple(f"{j}_vel" for j in PSM_JOINTS)


@dataclass
class JointLog:
    """A measured joint log.

    Attributes:
        t: sample times [s], (N,), strictly increasing and uniform.
        q: joint positions [rad; m], (N, 7) in :data:`PSM_JOINTS` order.
        effort: measured efforts [N m; N], (N, 7).
        velocity: the logged velocities (N, 7), or None.
        path: the file (None when built in memory).
    """

    t: np.ndarray
    q: np.ndarray
    effort: np.ndarray
    velocity: np.ndarray | None = None
    path: Path | None = None

    @property
    def sample_rate(self) -> float:
        """Samples per second [Hz] (from the median interval)."""
        return 1.0 / float(np.median(np.diff(self.t)))

    @property
    def name(self) -> str:
        """The file name, or ``<memory>``."""
        return self.path.name if self.path is not None else "<memory>"

    def __len__(self) -> int:
        return len(self.t)




def check_log(log: JointLog, minimum: int = MINIMUM_SAMPLES, lines=None) -> JointLog:
    """Check shapes, finiteness and bounds, length and uniform sampling of a log.

    Args:
        lines: the file's line of each sample (a CSV's), named in the error; None: the
            sample's 0-based index is.

    Raises:
        InputFileError: naming the log (and the first bad sample's line, or its index).
    """
    where = log.path if log.path is not None else "<memory>"
    t = np.asarray(log.t, dtype=float)
    if t.ndim != 1 or np.shape(log.q) != (len(t), len(PSM_JOINTS)) or np.shape(log.effort) != (len(t), len(PSM_JOINTS)):
        raise InputFileError(where, None, f"t must be (N,), q and effort (N, {len(PSM_JOINTS)}); got "
                             f"{t.shape}, {np.shape(log.q)}, {np.shape(log.effort)}")
    bad = np.flatnonzero(~np.isfinite(t))  # (a CSV's non-numbers are refused when it is read)
    if bad.size:
        raise InputFileError(where, None, f"t is not finite at sample {int(bad[0])}")
    # finite and within recordings.bounds (no PSM joint makes a kN m: a unit or a column mix-up)
    check_joint_values(where, {"position": log.q, "velocity": log.velocity, "effort": log.effort}, PSM_JOINTS,
                       lines, "line" if lines is not None else "sample")
    if len(t) < minimum:
        raise InputFileError(where, None, f"too short: {len(t)} samples, the metric needs at least {minimum} "
                             f"(it drops 200 at each end)")
    dt = np.diff(t)
    bad = np.flatnonzero(dt <= 0)
    if bad.size:
        raise InputFileError(where, None, f"t must increase strictly: {t[bad[0] + 1]!r} follows {t[bad[0]]!r}")
    median = float(np.median(dt))
    off = np.flatnonzero(np.abs(dt - median) > SAMPLING_TOLERANCE * median)
    if off.size:
        k = int(off[0])
        raise InputFileError(where, None, f"samples must be uniformly spaced: interval {dt[k]!r} s after t = {t[k]!r} "
                             f"differs from the median {median!r} s by more than {SAMPLING_TOLERANCE:.0%}")
    return log


def read_log(path: str | os.PathLike, minimum: int = MINIMUM_SAMPLES) -> JointLog:
    """Read and check a joint log (see the module docstring).

    Raises:
        InputFileError: a missing column (e.g. no ``_effort`` columns), a non-number, NaN or
            infinite cell, a non-increasing or non-uniform ``t``, too few samples; one line
            naming the file (and line/column where there is one).
    """
    table = read_table(path, ("t",) + PSM_JOINTS + EFFORT_COLUMNS, VELOCITY_COLUMNS, allow_extra=True)
    check_increasing_time(table)
    has_velocity = all(c in table.columns for c in VELOCITY_COLUMNS)
    dt = np.diff(table.columns["t"])
    median = float(np.median(dt)) if dt.size else 0.0
    off = np.flatnonzero(np.abs(dt - median) > SAMPLING_TOLERANCE * median)
    if off.size:
        k = int(off[0]) + 1
        raise InputFileError(table.path, int(table.lines[k]), f"samples must be uniformly spaced: interval "
                             f"{float(dt[k - 1])!r} s differs from the median {median!r} s by more than "
                             f"{SAMPLING_TOLERANCE:.0%}")
    log = JointLog(t=table.columns["t"], q=table.stack(PSM_JOINTS), effort=table.stack(EFFORT_COLUMNS),
                   velocity=table.stack(VELOCITY_COLUMNS) if has_velocity else None, path=table.path)
    return check_log(log, minimum, table.lines)
