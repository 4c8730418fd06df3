"""psm-model's own CSV (``t``, the joints, ``_vel`` / ``_acc`` / ``_effort``) under any naming.

The columns may be named the way ROS writes them (``PSM1_outer_yaw``, ``PSM1_outer_yaw_effort``,
see :mod:`psm_model.recordings.names`); the time column is ``t`` (seconds, but a column whose
steps are plainly not seconds is detected, see :mod:`psm_model.recordings.timebase`), or
``timestamp`` / ``%time`` (unit detected). Other columns are ignored.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np

from psm_model.constants import ARM_JOINTS, PSM_JOINTS
from psm_model.errors import InputFileError
from psm_model.io import check_increasing_time, read_table
from psm_model.recordings.bounds import check_joint_values
from psm_model.recordings.joint_log import RecordedJoints
from psm_model.recordings.names import canonical_joint
from psm_model.recordings.timebase import TIME_UNITS, detect_time_unit

#: Accepted names of the time column, in order of preference.
TIME_COLUMNS = ("t", "timestamp", "%time")
_KIND = re.compile(r"^(?P<base>.*?)(?:_(?P<kind>vel|velocity|acc|acceleration|effort))?$", re.IGNORECASE)
_KINDS = {None: "position", "vel": "velocity", "velocity": "velocity", "acc": "acceleration",
          "acceleration": "acceleration", "effort": "effort"}


def column_map(header) -> dict[tuple[str, str], str]:
    """``(kind, joint) -> column`` for every header name that is a joint quantity.

    Raises:
        ValueError: two columns for one joint's quantity.
    """
    found: dict[tuple[str, str], str] = {}
    for name in header:
        match = _KIND.match(name)
        kind = _KINDS[match.group("kind").lower() if match and match.group("kind") else None]
        joint = canonical_joint(match.group("base") if match else name)
        if joint is None:
            continue
        if (kind, joint) in found:
            raise ValueError(f"columns {found[(kind, joint)]!r} and {name!r} are both the {kind} of {joint!r}")
        found[(kind, joint)] = name
    return found


def is_canonical(header) -> bool:
    """Whether a header is psm-model's own naming (``t`` and the joints spelt as PSM_JOINTS)."""
    return "t" in header and all(j in header for j in ARM_JOINTS)


def read_own_csv(path: str | os.PathLike, time_unit: str | None = None, max_rows: int | None = None,
                 max_bytes: int | None = None) -> RecordedJoints:
    """Read a CSV of joint columns under any accepted naming (see the module docstring).

    Raises:
        InputFileError: no time column, a missing arm joint (naming the header), a rate kind
            given for some joints only, t not increasing, an ambiguous time unit, or any
            malformed cell (file, line and column).
    """
    table = read_table(path, (), allow_extra=True, max_rows=max_rows, max_bytes=max_bytes)
    time_column = next((c for c in TIME_COLUMNS if c in table.columns), None)
    if time_column is None:
        raise InputFileError(table.path, 1, f"no time column: expected one of {', '.join(TIME_COLUMNS)}; read header "
                             f"{_shown(table.header)}")
    try:
        columns = column_map([h for h in table.header if h != time_column])
    except ValueError as exc:
        raise InputFileError(table.path, 1, str(exc)) from None
    missing = [j for j in ARM_JOINTS if ("position", j) not in columns]
    if missing:
        raise InputFileError(table.path, 1, f"missing column {missing[0]!r} (accepted spellings: docs/identification.md, "
                             f"e.g. {missing[0]}, PSM1_outer_{missing[0]}); read header {_shown(table.header)}")
    check_increasing_time(table, time_column)
    has_jaw = ("position", "jaw") in columns
    count = len(table)
    quantities: dict[str, np.ndarray | None] = {}
    for kind in ("position", "velocity", "effort", "acceleration"):
        needed = PSM_JOINTS if has_jaw else ARM_JOINTS
        present = [j for j in needed if (kind, j) in columns]
        if kind != "position" and not present:
            quantities[kind] = None
            continue
        if len(present) != len(needed):
            absent = next(j for j in needed if (kind, j) not in columns)
            raise InputFileError(table.path, 1, f"{kind} columns must be given for every joint: none for {absent!r}")
        quantities[kind] = np.column_stack([table.columns[columns[(kind, j)]] if (kind, j) in columns
                                            else np.zeros(count) for j in PSM_JOINTS])
    check_joint_values(table.path, quantities, PSM_JOINTS, table.lines)
    unit, note = detect_time_unit(table.columns[time_column], table.path, time_column, time_unit,
                                  seconds_declared=time_column == "t")
    raw = table.columns[time_column]
    # a converted clock starts at 0: epoch nanoseconds scaled as they are would keep 0.2 us steps
    t = raw if unit == "s" else (raw - raw[0]) * TIME_UNITS[unit]
    position = quantities["position"]
    assert position is not None
    return RecordedJoints(t=t, q=position, velocity=quantities["velocity"], effort=quantities["effort"],
                          acceleration=quantities["acceleration"], has_jaw=has_jaw, path=Path(table.path), kind="csv",
                          source="CSV", lines=table.lines, notes=[note] if note else [])


def _shown(header) -> str:
    text = repr(list(header))
    return text if len(text) <= 120 else f"{text[:100]}... ({len(header):,} columns)"
