"""Atomic file writes: a temporary file in the target folder, then a rename.

A reader (or a failed run) never sees a partial file. The new file gets the permissions of
the file it replaces, or those of an ordinarily created file (``tempfile.mkstemp`` alone would
leave it readable by its owner only).
"""

from __future__ import annotations

import os
import stat
import tempfile
from pathlib import Path


def _file_mode(path: Path) -> int:
    """The permission bits for (re)writing ``path``: the existing file's, else 0o666 less the umask."""
    try:
        return stat.S_IMODE(os.stat(path).st_mode)
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


def write_bytes_atomically(path: str | os.PathLike, payload: bytes) -> Path:
    """Write ``payload`` to ``path`` through a temporary file in the same folder and a rename.

    Missing parent folders are created. The file gets the permissions of the file it replaces,
    or those of a newly created file (``tempfile.mkstemp`` alone would leave it readable by its
    owner only).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    mode = _file_mode(path)
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.fchmod(handle, mode)
        with os.fdopen(handle, "wb") as stream:
            stream.write(payload)
        os.replace(temporary, path)
    except BaseException:
        if os.path.exists(temporary):
            os.unlink(temporary)
        raise
    return path


def write_text_atomically(path: str | os.PathLike, text: str) -> Path:
    """Text twin of :func:`write_bytes_atomically` (UTF-8)."""
    if not isinstance(text, str):
        raise TypeError(f"text must be a str, got {type(text).__name__}")
    return write_bytes_atomically(path, text.encode("utf-8"))


def figure_png(figure, dpi: float = 100) -> bytes:
    """A matplotlib figure rendered to PNG bytes (write them with :func:`write_bytes_atomically`)."""
    import io

    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=dpi)
    return buffer.getvalue()
