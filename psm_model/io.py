"""CSV trajectories in and out, with errors that name the file and line.

Formats (header row first, one sample per row, SI units, comma-separated):

- **targets** (``psm-ik`` input): ``t,x,y,z`` tool-tip position in rcm_link [s, m], optionally
  ``qx,qy,qz,qw`` the tip orientation quaternion (scalar last).
- **joints** (``psm-ik`` output, ``psm-id`` / ``psm-view`` input): ``t`` then
  ``yaw,pitch,insertion,roll,wrist_pitch,wrist_yaw`` and optionally ``jaw`` [rad, m], and
  optionally ``<joint>_vel`` / ``<joint>_acc`` rate columns; ``<joint>_effort`` columns (a
  measured joint log, docs/identification.md) are accepted and ignored.
- **efforts** (``psm-id`` output): ``t`` then the joint columns, [N m] (insertion [N]).

Inputs are bounded: at most :data:`MAX_ROWS` data rows, :data:`MAX_COLUMNS` columns and
:data:`psm_model._files.MAX_INPUT_BYTES` bytes, read as a stream (a regular file, a pipe, or
``-`` for stdin; never a device such as ``/dev/zero``).

Written files use ``%.17g`` (round-trips every double) and are written to a temporary file in
the target folder and renamed, so a failed run never leaves a partial file.
"""

from __future__ import annotations

import io
import logging
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from psm_model import _fast_csv, _files
from psm_model._files import open_input, shorten
from psm_model._files import write_bytes_atomically, write_text_atomically  # noqa: F401 (re-exported)
from psm_model.constants import ARM_JOINTS, PSM_JOINTS
from psm_model.errors import InputFileError

logger = logging.getLogger(__name__)

# The joint columns of the joints and efforts formats are PSM_JOINTS in order, jaw optional.
TARGET_POSITION = ("x", "y", "z")
TARGET_QUATERNION = ("qx", "qy", "qz", "qw")
#: The most data rows read from a CSV file.
MAX_ROWS = 10_000_000
#: The most columns in a CSV file's header.
MAX_COLUMNS = 1_000
#: Rows parsed per block of memory.
_CHUNK_ROWS = 4096
#: A cell longer than this many characters is not a number (the longest double needs 24).
_MAX_CELL = 400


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


def separator_hint(path, line_no: int, header: list[str]) -> None:
    """A one-column header holding ``;``, a tab or ``|`` is a file with another separator: say so."""
    if len(header) == 1:
        for separator, name in ((";", "semicolons"), ("\t", "tabs"), ("|", "bars")):
            if separator in header[0]:
                raise InputFileError(path, line_no, f"the columns are separated by {name}; psm-model reads "
                                     f"comma-separated files (convert it, e.g. tr '{separator}' ',' < in > out.csv)"
                                     if separator != "\t" else f"the columns are separated by {name}; psm-model "
                                     "reads comma-separated files (convert it, e.g. tr '\\t' ',' < in > out.csv)")


def _header_problems(path, line_no: int, header: list[str], required, optional, allow_extra: bool) -> None:
    """Check the header in linear time (sets, one pass); raise InputFileError on a problem."""
    separator_hint(path, line_no, header)
    if any(not name for name in header):
        raise InputFileError(path, line_no, "empty column name in the header")
    seen: set[str] = set()
    for name in header:
        if name in seen:
            raise InputFileError(path, line_no, f"duplicate column {shorten(name)}")
        seen.add(name)
    missing = [name for name in required if name not in seen]
    if missing:
        try:
            float(header[0])
            hint = " (the first row must be a header)"
        except ValueError:
            hint = ""
        shown = repr(header)
        if len(shown) > 120:
            shown = f"{shown[:100]}... ({len(header):,} columns)"
        raise InputFileError(path, line_no, f"missing column {missing[0]!r}; required: {','.join(required)}; "
                             f"read header {shown}{hint}")
    if not allow_extra:
        known = set(required) | set(optional)
        unknown = [name for name in header if name not in known]
        if unknown:
            more = f" (and {len(unknown) - 3:,} more)" if len(unknown) > 3 else ""
            raise InputFileError(path, line_no, f"unknown column {', '.join(shorten(u, 40) for u in unknown[:3])}{more}; "
                                 f"valid: {','.join(list(required) + list(optional))}")


def _lines(stream, path):
    """(1-based line number, text) of a binary stream, decoded as UTF-8 one line at a time.

    A first-line byte-order mark is dropped; line breaks are those of ``str.splitlines``.

    Raises:
        InputFileError: a byte sequence that is not UTF-8, naming its line and column.
    """
    line_no = 0
    for index, raw in enumerate(stream):
        if index == 0 and raw.startswith(b"\xef\xbb\xbf"):
            raw = raw[3:]
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise InputFileError(path, line_no + 1 + raw[:exc.start].count(b"\r"),
                                 f"not UTF-8 text (byte 0x{raw[exc.start]:02x})",
                                 exc.start - max(raw.rfind(b"\r", 0, exc.start), -1)) from None
        for part in text.splitlines() or [""]:
            line_no += 1
            yield line_no, part


def read_table(path: str | os.PathLike, required, optional=(), allow_extra=False,
               max_rows: int | None = None, max_bytes: int | None = None) -> Table:
    """Read a numeric CSV with a header row: a regular file whole (a plain numeric one parsed by
    numpy, :mod:`psm_model._fast_csv`), a pipe streamed line by line.

    Args:
        path: a regular file, a pipe or FIFO, or ``-`` for stdin (see :func:`psm_model._files.open_input`).
        required: columns that must be present.
        optional: columns that may be present.
        allow_extra: accept columns that are neither (else an error names them).
        max_rows: the most data rows read (None: :data:`MAX_ROWS`).
        max_bytes: the most bytes read (None: :data:`psm_model._files.MAX_INPUT_BYTES`).

    Raises:
        InputFileError: missing, unreadable or oversized file (or not a file: a device, a
            directory), not UTF-8, empty, too many rows or columns, missing/unknown/duplicate
            column, short or long row, non-numeric, NaN or infinite cell; names file and line
            (and column for a bad cell). Quoted cells and headers are cut to a few dozen
            characters.
    """
    max_rows = MAX_ROWS if max_rows is None else max_rows
    stream, label = open_input(path, "a CSV file", _files.MAX_INPUT_BYTES if max_bytes is None else max_bytes)
    with stream:
        try:
            if os.fspath(path) == "-" or not os.path.isfile(path):  # a pipe: line by line as it streams
                return _parse_table(stream, label, Path(path), required, optional, allow_extra, max_rows)
            payload = stream.read()
            table = _fast_table(payload, label, Path(path), required, optional, allow_extra, max_rows)
            if table is not None:
                return table
            logger.debug("%s: read line by line", label)
            return _parse_table(io.BytesIO(payload), label, Path(path), required, optional, allow_extra, max_rows)
        except InputFileError:
            raise
        except OSError as exc:
            raise InputFileError(label, None, f"cannot read: {exc.strerror}") from None


def _fast_table(payload: bytes, label: str, path: Path, required, optional, allow_extra: bool,
                max_rows: int) -> Table | None:
    """The table by numpy's C parser when the file is plain (:mod:`psm_model._fast_csv`), else None."""
    found = _fast_csv.plain_header(payload, MAX_COLUMNS)
    if found is None:
        return None
    header, end = found
    _header_problems(label, 1, header, required, optional, allow_extra)
    values = _fast_csv.plain_rows(payload, end, len(header), max_rows)
    if values is None:
        return None
    columns = {name: np.ascontiguousarray(values[:, i]) for i, name in enumerate(header)}
    return Table(path=path, header=header, columns=columns, lines=np.arange(2, len(values) + 2))


def _parse_table(stream, label: str, path: Path, required, optional, allow_extra: bool, max_rows: int) -> Table:
    lines = (item for item in _lines(stream, label) if item[1].strip() and not item[1].lstrip().startswith("#"))
    first = next(lines, None)
    if first is None:
        raise InputFileError(label, None, "empty file: expected a header row and at least one data row")
    header_line, header_text = first
    if header_text.count(",") >= MAX_COLUMNS:
        raise InputFileError(label, header_line, f"{header_text.count(',') + 1:,} columns in the header, more than "
                             f"{MAX_COLUMNS:,}")
    header = [name.strip() for name in header_text.split(",")]
    _header_problems(label, header_line, header, required, optional, allow_extra)
    width = len(header)
    chunks: list[np.ndarray] = []
    chunk = np.empty((_CHUNK_ROWS, width))
    filled = 0
    line_numbers: list[int] = []
    for line_no, line in lines:
        if len(line_numbers) >= max_rows:
            raise InputFileError(label, line_no, f"more than {max_rows:,} data rows, the limit for a CSV file")
        count = line.count(",") + 1  # before splitting: a row of a million commas stays cheap
        if count != width:
            kind = "short" if count < width else "long"
            raise InputFileError(label, line_no, f"{kind} row: {count:,} values, the header has {width}")
        cells = line.split(",")
        offset = 0
        row = chunk[filled]
        for c, cell in enumerate(cells):
            column = offset + 1 + (len(cell) - len(cell.lstrip()))
            offset += len(cell) + 1
            stripped = cell.strip()
            try:
                if "_" in stripped or len(stripped) > _MAX_CELL:  # float() accepts 1_0
                    raise ValueError(stripped)
                number = float(stripped)
            except ValueError:
                raise InputFileError(label, line_no, f"column {shorten(header[c], 40)}: not a number: "
                                     f"{shorten(stripped, 40)}", column) from None
            if not math.isfinite(number):
                raise InputFileError(label, line_no, f"column {shorten(header[c], 40)}: not finite: "
                                     f"{shorten(stripped, 40)}", column)
            row[c] = number
        line_numbers.append(line_no)
        filled += 1
        if filled == _CHUNK_ROWS:
            chunks.append(chunk)
            chunk = np.empty((_CHUNK_ROWS, width))
            filled = 0
    if not line_numbers:
        raise InputFileError(label, header_line, "no data rows after the header")
    chunks.append(chunk[:filled])
    values = np.concatenate(chunks) if len(chunks) > 1 else chunks[0]
    columns = {name: values[:, i].copy() for i, name in enumerate(header)}
    return Table(path=path, header=header, columns=columns, lines=np.array(line_numbers))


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
    found: dict[str, np.ndarray | None] = {}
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
