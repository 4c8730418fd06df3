"""Atomic file writes: a temporary file in the target folder, then a rename.

A reader (or a failed run) never sees a partial file. The new file gets the permissions of
the file it replaces, or those of an ordinarily created file (``tempfile.mkstemp`` alone would
leave it readable by its owner only).
"""

from __future__ import annotations

import errno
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

    The folder must exist (it is not created). The file gets the permissions of the file it
    replaces, or those of a newly created file (``tempfile.mkstemp`` alone would leave it
    readable by its owner only).

    Raises:
        OSError: whose ``filename`` is ``path`` (never the temporary file): ``path`` is a
            directory, its folder is missing or not a folder, or the write fails.
    """
    path = Path(path)
    folder = path.parent
    if path.is_dir():
        raise IsADirectoryError(errno.EISDIR, "is a directory", str(path))
    if not folder.is_dir():
        reason = "not a folder" if folder.exists() else "no such folder"
        raise FileNotFoundError(errno.ENOENT if reason == "no such folder" else errno.ENOTDIR,
                                f"{reason} {str(folder)!r}", str(path))
    mode = _file_mode(path)
    temporary = None
    try:
        handle, temporary = tempfile.mkstemp(dir=folder, prefix=f".{path.name}.", suffix=".tmp")
        os.fchmod(handle, mode)
        with os.fdopen(handle, "wb") as stream:
            stream.write(payload)
        os.replace(temporary, path)
    except OSError as exc:
        if temporary is not None and os.path.exists(temporary):
            os.unlink(temporary)
        raise type(exc)(exc.errno, exc.strerror or str(exc), str(path)) from None
    except BaseException:
        if temporary is not None and os.path.exists(temporary):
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
