"""The fast path of :func:`psm_model.io.read_table`: numpy's C parser for a plain numeric CSV.

A recording's CSV is large (a 10-minute 1 kHz log: 600,000 rows, 170 MB) and plain: ASCII, a
header and rows of numbers, no comments or blank lines. Such a file (a regular file; a pipe
is parsed line by line as it streams) is parsed by
``numpy.loadtxt`` (C); its result is checked (row count, finiteness). Anything else -- a
comment, a blank line, a carriage return, an underscore, non-ASCII text, a row of the wrong
width, a cell that is no number, NaN -- goes to the line-by-line parser of :mod:`psm_model.io`,
which accepts or refuses it exactly as before and names the line and column. The two parsers
read every number the same way (both give the correctly rounded double).
"""

from __future__ import annotations

import io
import logging
from pathlib import Path

import numpy as np

logger = logging.getLogger(__name__)

#: Bytes whose presence sends a file to the line-by-line parser.
_SLOW_MARKS = (b"#", b"\r", b"\n\n", b'"', b"'")
#: ... and in the rows (a header's names have them): ``float()`` reads ``1_0``, the line parser refuses it.
_SLOW_IN_ROWS = (b"_",)
_BOM = b"\xef\xbb\xbf"


def _fast(payload: bytes, label: str, path: Path, required, optional, allow_extra: bool, max_rows: int):
    """The table parsed by numpy, or None when the line-by-line parser must decide."""
    from psm_model.io import MAX_COLUMNS, Table, _header_problems

    if payload.startswith(_BOM):
        payload = payload[len(_BOM):]
    end = payload.find(b"\n")
    if end <= 0 or not payload.isascii() or any(mark in payload for mark in _SLOW_MARKS):
        return None
    header_text = payload[:end].decode("ascii")
    if header_text.count(",") >= MAX_COLUMNS or not header_text.strip():
        return None
    header = [name.strip() for name in header_text.split(",")]
    _header_problems(label, 1, header, required, optional, allow_extra)
    if any(payload.find(mark, end + 1) >= 0 for mark in _SLOW_IN_ROWS):
        return None
    body = memoryview(payload)[end + 1:]
    rows = payload.count(b"\n", end + 1) + (0 if payload.endswith(b"\n") else 1)
    if rows == 0 or rows > max_rows:
        return None
    try:
        values = np.loadtxt(io.BytesIO(body), delimiter=",", dtype=float, ndmin=2, comments=None, encoding="ascii")
    except ValueError:
        return None
    if values.shape != (rows, len(header)) or not np.isfinite(values).all():
        return None
    columns = {name: np.ascontiguousarray(values[:, i]) for i, name in enumerate(header)}
    return Table(path=path, header=header, columns=columns, lines=np.arange(2, rows + 2))


def parse_table(stream, label: str, path: Path, required, optional, allow_extra: bool, max_rows: int,
                regular: bool = True):
    """A :class:`psm_model.io.Table` from a bounded binary stream (see the module docstring).

    Args:
        regular: the stream is a regular file, read whole; a pipe (False) is parsed line by
            line as it comes, so an endless one costs no memory before its byte limit.
    """
    from psm_model.io import _parse_table

    if not regular:
        return _parse_table(stream, label, path, required, optional, allow_extra, max_rows)
    payload = stream.read()
    table = _fast(payload, label, path, required, optional, allow_extra, max_rows)
    if table is not None:
        return table
    logger.debug("%s: read line by line", label)
    return _parse_table(io.BytesIO(payload), label, path, required, optional, allow_extra, max_rows)
