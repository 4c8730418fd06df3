"""CSV trajectories in and out, with errors that name the file and line.

Formats (header row first, one sample per row, SI units, comma-separated):

- **targets** (``psm-ik`` input): ``t,x,y,z`` tool-tip position in rcm_link [s, m], optionally
  ``qx,qy,qz,qw`` the tip orientation quaternion (scalar last).
- **joints** (``psm-ik`` output, ``psm-id`` / ``psm-view`` input): ``t`` then
  ``yaw,pitch,insertion,roll,wrist_pitch,wrist_yaw`` and optionally ``jaw`` [rad, m], and
  optionally ``<joint>_vel`` / ``<joint>_acc`` rate columns; ``<joint>_effort`` columns (a
  measured joint log, docs/identification.md) are accepted and ignored.
- **efforts** (``psm-id`` output): ``t`` then the joint columns, [N m] (insertion [N]).

Written files use ``%.17g`` (round-trips every double) and are written to a temporary file in
the target folder and renamed, so a failed run never leaves a partial file.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from psm_model._files import write_bytes_atomically, write_text_atomically  # noqa: F401 (re-exported)
from psm_model.constants import ARM_JOINTS, PSM_JOINTS
from psm_model.errors import InputFileError

# The joint columns of the joints and efforts formats are PSM_JOINTS in order, jaw optional.
TARGET_POSITION = ("x", "y", "z")
TARGET_QUATERNION = ("qx", "qy", "qz", "qw")


@dataclass
class Table:
    """A parsed numeric CSV: column name -> values, plus the source's line numbers.

    Attributes:
        path: the file.
        header: column names in file order.
        columns: name -> float array of length N.
        lines: the 1-based file line of each row, length N.
    """

    path: Path
    header: list[str]
    columns: dict[str, np.ndarray]
    lines: np.ndarray = field(repr=False)

    def __len__(self) -> int:
        return len(self.lines)

    def stack(self, names) -> np.ndarray:
        """Columns ``names`` as an (N, len(names)) array."""
        return np.column_stack([self.columns[n] for n in names]) if names else np.zeros((len(self), 0))


def read_table(path: str | os.PathLike, required, optional=(), allow_extra=False) -> Table:
    """Read a numeric CSV with a header row.

    Args:
        path: the file.
        required: columns that must be present.
        optional: columns that may be present.
        allow_extra: accept columns that are neither (else an error names them).

    Raises:
        InputFileError: missing or unreadable file, empty file, missing/unknown/duplicate
            column, short or long row, non-numeric, NaN or infinite cell; names file and line
            (and column for a bad cell).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")  # a leading byte-order mark is dropped
    except FileNotFoundError:
        raise InputFileError(path, None, "no such file") from None
    except IsADirectoryError:
        raise InputFileError(path, None, "is a directory, not a CSV file") from None
    except UnicodeDecodeError:
        raise InputFileError(path, None, "not a text file") from None
    except OSError as exc:
        raise InputFileError(path, None, f"cannot read: {exc.strerror}") from None
    raw_lines = text.splitlines()
    numbered = [(i + 1, line) for i, line in enumerate(raw_lines) if line.strip() and not line.lstrip().startswith("#")]
    if not numbered:
        raise InputFileError(path, None, "empty file: expected a header row and at least one data row")
    header_line, header_text = numbered[0]
    header = [name.strip() for name in header_text.split(",")]
    if any(not name for name in header):
        raise InputFileError(path, header_line, "empty column name in the header")
    duplicates = sorted({n for n in header if header.count(n) > 1})
    if duplicates:
        raise InputFileError(path, header_line, f"duplicate column {duplicates[0]!r}")
    missing = [name for name in required if name not in header]
    if missing:
        try:
            float(header[0])
            hint = " (the first row must be a header)"
        except ValueError:
            hint = ""
        raise InputFileError(path, header_line, f"missing column {missing[0]!r}; required: {','.join(required)}; "
                             f"read header {header!r}{hint}")
    if not allow_extra:
        known = set(required) | set(optional)
        unknown = [name for name in header if name not in known]
        if unknown:
            raise InputFileError(path, header_line, f"unknown column {', '.join(map(repr, unknown))}; "
                                 f"valid: {','.join(list(required) + list(optional))}")
    rows = numbered[1:]
    if not rows:
        raise InputFileError(path, header_line, "no data rows after the header")
    width = len(header)
    values = np.empty((len(rows), width))
    for r, (line_no, line) in enumerate(rows):
        cells = line.split(",")
        if len(cells) != width:
            kind = "short" if len(cells) < width else "long"
            raise InputFileError(path, line_no, f"{kind} row: {len(cells)} values, the header has {width}")
        offset = 0
        for c, cell in enumerate(cells):
            column = offset + 1 + (len(cell) - len(cell.lstrip()))
            offset += len(cell) + 1
            stripped = cell.strip()
            try:
                if "_" in stripped:  # float() accepts 1_0
                    raise ValueError(stripped)
                number = float(stripped)
            except ValueError:
                raise InputFileError(path, line_no, f"column {header[c]!r}: not a number: {stripped!r}", column) from None
            if not math.isfinite(number):
                raise InputFileError(path, line_no, f"column {header[c]!r}: not finite: {stripped!r}", column)
            values[r, c] = number
    columns = {name: values[:, i].copy() for i, name in enumerate(header)}
    return Table(path=path, header=header, columns=columns, lines=np.array([n for n, _ in rows]))


def check_increasing_time(table: Table, name: str = "t") -> None:
    """Require column ``t`` to increase strictly.

    Raises:
        InputFileError: naming the first line where t does not increase.
    """
    t = table.columns[name]
    bad = np.flatnonzero(np.diff(t) <= 0)
    if bad.size:
        k = int(bad[0]) + 1
        raise InputFileError(table.path, int(table.lines[k]),
                             f"t must increase strictly: {float(t[k])!r} follows {float(t[k - 1])!r}")


@dataclass
class JointTrajectory:
    """A joint-space trajectory read from a joints CSV.

    Attributes:
        t: sample times [s], (N,).
        q: joint positions, (N, 7) in :data:`psm_model.constants.PSM_JOINTS` order (jaw 0 when absent).
        velocity: (N, 7) when every joint's ``_vel`` column is present, else None.
        acceleration: (N, 7) when every ``_acc`` column is present, else None.
        has_jaw: whether the file had a jaw column.
        path: the file.
        lines: the 1-based file line of each sample, (N,), or None (not read from a file).
    """

    t: np.ndarray
    q: np.ndarray
    velocity: np.ndarray | None
    acceleration: np.ndarray | None
    has_jaw: bool
    path: Path
    lines: np.ndarray | None = None


def read_joint_trajectory(path: str | os.PathLike) -> JointTrajectory:
    """Read a joints CSV (see the module docstring); rate columns must be all or none.

    Raises:
        InputFileError: any malformed input, or t not strictly increasing.
    """
    rates = [f"{j}_{kind}" for kind in ("vel", "acc") for j in PSM_JOINTS]
    efforts = [f"{j}_effort" for j in PSM_JOINTS]  # a measured joint log's efforts: read past, unused
    table = read_table(path, ("t",) + ARM_JOINTS, ("jaw",) + tuple(rates) + tuple(efforts))
    check_increasing_time(table)
    has_jaw = "jaw" in table.columns
    count = len(table)
    q = np.column_stack([table.columns[j] if j in table.columns else np.zeros(count) for j in PSM_JOINTS])
    found = {}
    for kind in ("vel", "acc"):
        names = [f"{j}_{kind}" for j in PSM_JOINTS]
        present = [n for n in names if n in table.columns]
        required = names if has_jaw else names[:-1]
        if not present:
            found[kind] = None
            continue
        absent = [n for n in required if n not in table.columns]
        if absent:
            raise InputFileError(table.path, int(table.lines[0]) - 1 if table.lines[0] > 1 else 1,
                                 f"rate columns must be given for every joint: missing {absent[0]!r}")
        found[kind] = np.column_stack([table.columns[n] if n in table.columns else np.zeros(count) for n in names])
    return JointTrajectory(t=table.columns["t"], q=q, velocity=found["vel"], acceleration=found["acc"],
                           has_jaw=has_jaw, path=table.path, lines=table.lines)


@dataclass
class TargetPath:
    """Tool-tip targets read from a targets CSV.

    Attributes:
        t: times [s], (N,).
        position: tip positions in rcm_link [m], (N, 3).
        quaternion: (N, 4) as (qx, qy, qz, qw), unit-normalised, or None (position-only).
        path: the file.
        lines: the 1-based file line of each sample, (N,).
    """

    t: np.ndarray
    position: np.ndarray
    quaternion: np.ndarray | None
    path: Path
    lines: np.ndarray | None = None


def read_targets(path: str | os.PathLike) -> TargetPath:
    """Read a targets CSV; the quaternion columns must be all present or all absent.

    Raises:
        InputFileError: malformed input, t not increasing, or a zero quaternion.
    """
    table = read_table(path, ("t",) + TARGET_POSITION, TARGET_QUATERNION)
    check_increasing_time(table)
    present = [n for n in TARGET_QUATERNION if n in table.columns]
    quaternion = None
    if present:
        if len(present) != 4:
            absent = [n for n in TARGET_QUATERNION if n not in table.columns]
            raise InputFileError(table.path, 1, f"orientation needs all of qx,qy,qz,qw: missing {absent[0]!r}")
        quaternion = table.stack(TARGET_QUATERNION)
        # Scale by the largest |component| first: the norm of (1e200, ...) would overflow.
        scale = np.abs(quaternion).max(axis=1)
        zero = np.flatnonzero(scale == 0)
        if zero.size:
            raise InputFileError(table.path, int(table.lines[zero[0]]), "zero quaternion")
        quaternion = quaternion / scale[:, None]
        norms = np.linalg.norm(quaternion, axis=1)  # in [1, 2]
        bad = np.flatnonzero(~np.isfinite(norms) | (norms < 1e-9 / scale))  # |q| < 1e-9, without overflow
        if bad.size:
            raise InputFileError(table.path, int(table.lines[bad[0]]),
                                 f"zero quaternion (norm {float(scale[bad[0]] * norms[bad[0]]):g})")
        quaternion = quaternion / norms[:, None]
    return TargetPath(t=table.columns["t"], position=table.stack(TARGET_POSITION), quaternion=quaternion,
                      path=table.path, lines=table.lines)


def format_rows(header, data: np.ndarray) -> str:
    """CSV text: the header, then each row with ``%.17g``."""
    lines = [",".join(header)]
    lines.extend(",".join("%.17g" % value for value in row) for row in np.asarray(data, dtype=float))
    return "\n".join(lines) + "\n"


def write_csv(path: str | os.PathLike, header, data: np.ndarray) -> Path:
    """Write a numeric CSV atomically with ``%.17g``."""
    return write_text_atomically(path, format_rows(header, data))
