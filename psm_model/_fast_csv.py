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

import numpy as np

#: Bytes whose presence sends a file to the line-by-line parser.
_SLOW_MARKS = (b"#", b"\r", b"\n\n", b'"', b"'")
#: ... and in the rows (a header's names have them): ``float()`` reads ``1_0``, the line parser refuses it.
_SLOW_IN_ROWS = (b"_",)
_BOM = b"\xef\xbb\xbf"


def plain_header(payload: bytes, max_columns: int) -> tuple[list[str], int] | None:
    """The header's names and the offset of its newline, if the file is plain; else None."""
    if payload.startswith(_BOM):
        payload = payload[len(_BOM):]
    end = payload.find(b"\n")
    if end <= 0 or not payload.isascii() or any(mark in payload for mark in _SLOW_MARKS):
        return None
    header_text = payload[:end].decode("ascii")
    if header_text.count(",") >= max_columns or not header_text.strip():
        return None
    return [name.strip() for name in header_text.split(",")], end


def plain_rows(payload: bytes, end: int, width: int, max_rows: int) -> np.ndarray | None:
    """The rows after the header (ending at ``end``) as an (N, width) array of finite numbers, or
    None when the line-by-line parser must decide (a cell that is no number, NaN, a short row...)."""
    if payload.startswith(_BOM):
        payload = payload[len(_BOM):]
    if any(payload.find(mark, end + 1) >= 0 for mark in _SLOW_IN_ROWS):
        return None
    rows = payload.count(b"\n", end + 1) + (0 if payload.endswith(b"\n") else 1)
    if rows == 0 or rows > max_rows:
        return None
    try:
        # BytesIO shares the bytes (a memoryview slice would be copied: the file's size once more)
        values = np.loadtxt(io.BytesIO(payload), delimiter=",", dtype=float, ndmin=2, comments=None, encoding="ascii",
                            skiprows=1)
    except ValueError:
        return None
    if values.shape != (rows, width) or not np.isfinite(values).all():
        return None
    return values
