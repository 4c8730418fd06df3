"""The dVRK's per-topic CSV exports: ``data_collection`` files and ``rostopic echo -p`` output.

A file holds one or more topics, each a section that starts with a ``# Topic: NAME`` comment
(a file without one is one section named after the file) followed by a header row and data
rows. Header columns (``field.`` prefixes of ``rostopic echo -p`` accepted):

- the time: ``timestamp`` (nanoseconds), ``header.stamp`` / ``field.header.stamp``
  (nanoseconds; preferred where non-zero) or ``%time`` (nanoseconds, receive time); the unit is
  still checked from the steps (:mod:`psm_model.recordings.timebase`);
- ``position.0``, ``position.1`` ... (also ``field.position0``), likewise ``velocity.K`` and
  ``effort.K``;
- optionally ``name.K`` (``field.nameK``): the joint names, mapped by
  :mod:`psm_model.recordings.names`. Without them, a jaw topic's one position is the jaw and
  an arm topic's positions are yaw, pitch, insertion, roll, wrist_pitch, wrist_yaw (, jaw).
"""

from __future__ import annotations

import io
import os
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from psm_model import _files
from psm_model.constants import PSM_JOINTS
from psm_model.errors import InputFileError
from psm_model.recordings.names import canonical_joints

_TOPIC = re.compile(r"^#\s*topic\s*:\s*(?P<name>\S.*?)\s*$", re.IGNORECASE)
_FIELD = re.compile(r"^(?:field\.)?(?P<kind>position|velocity|effort|name)\.?(?P<index>[0-9]+)$")
TIME_COLUMNS = ("header.stamp", "field.header.stamp", "timestamp", "%time")
#: Every recognised time column is nanoseconds unless its steps say otherwise.
TIME_UNIT = "ns"


@dataclass
class CsvTopic:
    """One topic's section of a dVRK CSV.

    Attributes:
        name: the topic (from ``# Topic:``, else the file's stem).
        stamps: the raw time column (N,) in its file unit: int64 when its cells are integers.
        names: the joint names (from ``name.K`` columns), or None.
        fields: ``kind -> (N, k)`` for position, velocity, effort.
        lines: the file line of each row, (N,).
        time_column: the column the stamps came from.
    """

    name: str
    stamps: np.ndarray
    names: list[str] | None
    fields: dict[str, np.ndarray]
    lines: np.ndarray
    time_column: str

    @property
    def joints(self) -> list[str | None]:
        """The mapped joint of each position column (see the module docstring)."""
        width = self.fields["position"].shape[1]
        if self.names is not None:
            return canonical_joints(self.names)
        if width == 1 and "jaw" in self.name.lower():
            return ["jaw"]
        return list(PSM_JOINTS[:width])


def looks_like_dvrk_csv(head: str) -> bool:
    """Whether the first kilobytes of a file are a dVRK CSV export (a topic line or its columns)."""
    for line in head.splitlines():
        stripped = line.strip()
        if not stripped:
            continue
        if _TOPIC.match(stripped):
            return True
        if stripped.startswith("#"):
            continue
        header = [c.strip() for c in stripped.split(",")]
        return any(_FIELD.match(c) for c in header) and any(c in TIME_COLUMNS for c in header)
    return False


def read_dvrk_csv(path: str | os.PathLike, max_bytes: int | None = None) -> list[CsvTopic]:
    """Every topic section of a dVRK CSV export.

    Raises:
        InputFileError: unreadable or oversized file, not UTF-8, a section without a time or
            position column, a short or long row, a non-number (naming the line).
    """
    limit = _files.MAX_INPUT_BYTES if max_bytes is None else max_bytes
    payload, label = _files.read_input_bytes(path, "a CSV file", limit)
    try:
        text = payload.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputFileError(label, payload[:exc.start].count(b"\n") + 1, "not UTF-8 text") from None
    sections: list[tuple[str, list[tuple[int, str]]]] = []
    current: tuple[str, list[tuple[int, str]]] = (Path(path).stem, [])
    for number, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        match = _TOPIC.match(stripped)
        if match:
            if current[1]:
                sections.append(current)
            current = (match.group("name"), [])
        elif stripped and not stripped.startswith("#"):
            current[1].append((number, stripped))
    if current[1]:
        sections.append(current)
    if not sections:
        raise InputFileError(label, None, "empty file: no header row and no data")
    return [_section(label, name, rows) for name, rows in sections]


def _section(label: str, topic: str, rows: list[tuple[int, str]]) -> CsvTopic:
    header_line, header_text = rows[0]
    header = [c.strip() for c in header_text.split(",")]
    time_candidates = [c for c in TIME_COLUMNS if c in header]
    if not time_candidates:
        raise InputFileError(label, header_line, f"topic {topic}: no time column (one of {', '.join(TIME_COLUMNS)})")
    fields: dict[str, dict[int, int]] = {}
    for column, name in enumerate(header):
        match = _FIELD.match(name)
        if match:
            fields.setdefault(match.group("kind"), {})[int(match.group("index"))] = column
    if "position" not in fields:
        raise InputFileError(label, header_line, f"topic {topic}: no position.0 .. columns")
    data = rows[1:]
    if not data:
        raise InputFileError(label, header_line, f"topic {topic}: no data rows after the header")
    numeric = [header.index(c) for c in time_candidates]
    numeric += [fields[k][i] for k in ("position", "velocity", "effort") if k in fields for i in sorted(fields[k])]
    values = _numbers(label, header, data, numeric)
    lines = np.array([n for n, _ in data])
    by_column = {c: values[:, k] for k, c in enumerate(numeric)}
    used = time_candidates[0]
    if used in ("header.stamp", "field.header.stamp") and np.any(by_column[header.index(used)] == 0) \
            and len(time_candidates) > 1:
        used = time_candidates[1]
    stamps = _integers(data, header.index(used))
    if stamps is None:
        stamps = by_column[header.index(used)]
    arrays: dict[str, np.ndarray] = {k: np.column_stack([by_column[fields[k][i]] for i in sorted(fields[k])])
              for k in ("position", "velocity", "effort") if k in fields}
    names = None
    if "name" in fields:
        first = data[0][1].split(",")
        names = [first[fields["name"][i]].strip().strip('"') for i in sorted(fields["name"])]
    return CsvTopic(name=topic, stamps=stamps, names=names, fields=arrays, lines=lines, time_column=used)


def _integers(data: list[tuple[int, str]], column: int) -> np.ndarray | None:
    """The column as int64 when every cell is an integer (nanosecond stamps keep every digit,
    which a double of 1.7e18 does not), else None."""
    try:
        return np.loadtxt(io.StringIO("\n".join(text for _, text in data)), delimiter=",", usecols=[column],
                          dtype=np.int64, comments=None, ndmin=1)
    except (ValueError, OverflowError):
        return None


def _numbers(label: str, header: list[str], data: list[tuple[int, str]], columns: list[int]) -> np.ndarray:
    """The numeric ``columns`` of the data rows, (N, len(columns)); errors name the line."""
    width = len(header)
    body = "\n".join(text for _, text in data)
    try:
        values = np.loadtxt(io.StringIO(body), delimiter=",", usecols=columns, ndmin=2, dtype=float,
                            comments=None)
        if values.shape[0] == len(data) and np.isfinite(values).all():
            return values
    except ValueError:
        pass
    for number, text in data:  # the slow path, only to name the bad line
        cells = text.split(",")
        if len(cells) != width:
            kind = "short" if len(cells) < width else "long"
            raise InputFileError(label, number, f"{kind} row: {len(cells):,} values, the header has {width}")
        for column in columns:
            cell = cells[column].strip()
            try:
                number_value = float(cell)
            except ValueError:
                raise InputFileError(label, number, f"column {header[column]!r}: not a number: "
                                     f"{_files.shorten(cell, 40)}") from None
            if not np.isfinite(number_value):
                raise InputFileError(label, number, f"column {header[column]!r}: not finite: {_files.shorten(cell, 40)}")
    raise InputFileError(label, None, "unreadable numbers")  # pragma: no cover - loadtxt and float disagree
