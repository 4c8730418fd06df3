"""The physical bound every joint log is held to, whoever reads it.

No PSM joint reaches a position of :data:`MAX_POSITION` (400 rad, or m for insertion), a velocity of
:data:`MAX_VELOCITY` (rad/s; m/s) or an effort of :data:`MAX_EFFORT` (N m; N): the arm's joints
stay within a few rad and 0.3 m, move at a few rad/s and its motors give a few N m and tens of
N. A value beyond these, or not finite (NaN, inf), is a corrupt sample or a unit or column
mix-up, never data: :func:`check_joint_values` refuses it in one line naming the file, the
sample (a CSV's line, a bag's message index) and the joint. Every reader of joint logs calls it:
the recordings' containers (:mod:`~psm_model.recordings.bags`, the CSV readers) and the
identification's :func:`psm_model.identification.logs.read_log`. The bound is deliberately
wide: unit mistakes within it (degrees, millimetres) are found by
:mod:`psm_model.recordings.units`.
"""

from __future__ import annotations

import numpy as np

from psm_model.errors import InputFileError
from psm_model.recordings.units import MAX_ACCELERATION as UNITS_MAX_ACCELERATION
from psm_model.recordings.units import MAX_IN_UNITS, MAX_RATE

#: The largest |position| of a joint log [rad; insertion m]: no joint of a PSM reaches it even in
#: degrees or millimetres (:data:`psm_model.recordings.units.MAX_IN_UNITS`); below it, such unit
#: mistakes are refused with their fix by :mod:`psm_model.recordings.units`.
MAX_POSITION = MAX_IN_UNITS
#: The largest |velocity| [rad/s; m/s]: the rates' own bound (:data:`psm_model.recordings.units.MAX_RATE`).
MAX_VELOCITY = MAX_RATE
#: The largest |effort| [N m; insertion N]: the PSM's motors give a few N m and tens of N.
MAX_EFFORT = 1e4
#: The largest |acceleration| a log may give [rad/s^2; m/s^2] (psm-model's CSV only; the rates' own bound).
MAX_ACCELERATION = UNITS_MAX_ACCELERATION
#: The bound of each quantity a log may hold.
BOUNDS = {"position": MAX_POSITION, "velocity": MAX_VELOCITY, "effort": MAX_EFFORT, "acceleration": MAX_ACCELERATION}
UNITS = {"position": "rad or m", "velocity": "rad/s or m/s", "effort": "N m or N", "acceleration": "rad/s^2 or m/s^2"}


def first_out_of_bounds(values, bound: float) -> tuple[int, int] | None:
    """``(row, column)`` of the first entry of (N, k) ``values`` that is not finite or beyond
    ``bound`` in magnitude, or None."""
    values = np.asarray(values, dtype=float)
    if values.ndim == 1:
        values = values[:, None]
    with np.errstate(invalid="ignore"):
        bad = ~(np.abs(values) <= bound)  # NaN compares False: caught too
    if not bad.any():
        return None
    row = int(np.flatnonzero(bad.any(axis=1))[0])
    return row, int(np.flatnonzero(bad[row])[0])


def check_joint_values(where, channels, joints, rows=None, row_kind: str = "line", context: str = "") -> None:
    """Refuse the first sample that is not finite or beyond its bound (see the module docstring).

    Args:
        where: the file, for the message.
        channels: ``quantity -> (N, k)`` array (``"position"``, ``"velocity"``, ``"effort"``; None
            entries skipped); column j is joint ``joints[j]``.
        joints: the name of each column (None: a column not read, skipped).
        rows: the label of each sample (a CSV's 1-based lines, or None: the 0-based index).
        row_kind: ``"line"`` (the line goes into the error's ``file:line`` prefix), or a word
            such as ``"message"`` or ``"sample"`` written before the index.
        context: what was read, e.g. a topic, put before the message.

    Raises:
        InputFileError: ``<file>[:line]: [context: ]<kind> K: the <quantity> of <joint> is <value>, ...``.
    """
    joints = list(joints)
    for quantity, values in channels.items():
        if values is None:
            continue
        values = np.asarray(values, dtype=float)
        if values.ndim == 1:
            values = values[:, None]
        used = [j for j in range(min(values.shape[1], len(joints))) if joints[j] is not None]
        if not used:
            continue
        found = first_out_of_bounds(values[:, used], BOUNDS[quantity])
        if found is None:
            continue
        k, column = found[0], used[found[1]]
        label = int(rows[k]) if rows is not None else k
        value = float(values[k, column])
        shown = f"{value:.4g}" if np.isfinite(value) else str(value)
        prefix = f"{context}: " if context else ""
        sample = "" if row_kind == "line" and rows is not None else f"{row_kind} {label}: "
        reason = "not finite" if not np.isfinite(value) else f"beyond {BOUNDS[quantity]:g} {UNITS[quantity]}"
        raise InputFileError(where, label if row_kind == "line" and rows is not None else None,
                             f"{prefix}{sample}the {quantity} of {joints[column]} is {shown}, {reason}: a corrupt sample "
                             "or a unit mix-up")
