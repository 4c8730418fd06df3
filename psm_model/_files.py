"""File-system mechanics of the input and output policy: bounded reads, safe all-or-nothing writes.

Outputs. A path is written according to what is there now:

- nothing (a new file) or a regular file: the bytes go to a temporary file in the same folder,
  which is renamed over the path once complete, so a reader or a failed run never sees a
  partial file. The new file keeps the permissions of the file it replaces (else those of an
  ordinarily created file). A regular file without any write permission bit is refused, even
  when running as root (who could otherwise write anything).
- a symbolic link: followed; the file it points to is replaced, never the link. A link to a
  missing file and a link loop are refused.
- a character device (``/dev/null``, a terminal) or a FIFO: written to as a stream, never
  replaced. A FIFO nobody reads from within :data:`FIFO_WAIT_S` is refused rather than
  waited on for ever.
- anything else (a directory, a socket, a block device): refused.

:class:`OutputSet` stages several outputs and commits them together, or none: every regular
file is written to its temporary file first; only when all of them are written are the
streams written (stdout first, through :func:`write_stdout`, whose failure names stdout) and
the temporary files renamed. An exception (including the
KeyboardInterrupt the commands raise on SIGINT, SIGTERM and SIGHUP) removes every temporary
file.

Inputs. :func:`open_input` accepts a regular file, a FIFO or pipe (``<(cmd)``), or ``-`` for
stdin, and refuses other files (``/dev/zero``, a directory, a socket); every read is bounded by
a byte count, so no input can make a command read without end, and a named FIFO nobody opens for
writing within :data:`FIFO_WAIT_S` is refused rather than waited for.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import io
import os
import stat
import sys
import tempfile
import time
from pathlib import Path

from psm_model.errors import InputFileError

#: Largest input file read by the commands (CSV trajectories) [bytes]: a 1-hour 1 kHz recording
#: of every column fits; ``--max-bytes`` raises it.
MAX_INPUT_BYTES = 2 * 1024 ** 3
#: How long a FIFO output waits for a reader, and a FIFO input for a writer, before it is refused [s].
FIFO_WAIT_S = 5.0
#: Temporary files of outputs not yet committed (removed on any exception).
_LIVE_TEMPORARIES: set[str] = set()


def display_path(path: object) -> str:
    """``path`` as text safe for a one-line message: control characters (newlines, escape
    codes) and undecodable bytes are shown as ``\\n``, ``\\x1b``, ``\\udc..`` escapes."""
    return escape_text(os.fspath(path) if isinstance(path, os.PathLike) else str(path))


def escape_text(text: str) -> str:
    """``text`` with every control character, line separator and lone surrogate escaped."""
    out = []
    for char in text:
        code = ord(char)
        if code < 0x20 or 0x7F <= code < 0xA0 or code in (0x2028, 0x2029) or 0xD800 <= code < 0xE000:
            out.append(char.encode("unicode_escape", "backslashreplace").decode("ascii")
                       if code < 0xD800 else f"\\u{code:04x}")
        else:
            out.append(char)
    return "".join(out)


def shorten(text: str, limit: int = 60) -> str:
    """``repr(text)`` for a message, cut to about ``limit`` characters with the full length named."""
    if len(text) <= limit:
        return escape_text(repr(text))
    return escape_text(repr(text[:limit])) + f"... ({len(text):,} characters)"


def _refuse(path, option: str | None, reason: str, code: int = errno.EINVAL) -> OSError:
    """An OSError naming ``path`` (as given) and why it cannot be written (the CLI prints
    ``<path>: cannot write <option>: <reason>``)."""
    what = f"cannot write {option}: " if option else "cannot write: "
    cls = {errno.ENOENT: FileNotFoundError, errno.EISDIR: IsADirectoryError, errno.ENOTDIR: NotADirectoryError,
           errno.EACCES: PermissionError}.get(code, OSError)
    return cls(code, what + reason, os.fspath(path))


def _name_limit(folder: str) -> int:
    try:
        return int(os.pathconf(folder, "PC_NAME_MAX"))
    except (OSError, ValueError):  # pragma: no cover - exotic file systems
        return 255


def _lstat_output(path, text: str, option: str | None) -> os.stat_result | None:
    """``os.lstat`` of the output path ``text``, or None when nothing is there.

    Raises:
        OSError: (see :func:`_refuse`) a link loop, a name or path too long, a part of the
            path that is not a folder, or another failure of ``lstat``.
    """
    try:
        return os.lstat(text)
    except FileNotFoundError:
        return None
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise _refuse(path, option, "a symbolic link loop", errno.ELOOP) from None
        if exc.errno == errno.ENAMETOOLONG:
            encoded = os.fsencode(os.path.basename(text))
            parent = os.path.dirname(text) or "."
            limit = _name_limit(parent) if os.path.isdir(parent) else 255
            reason = (f"the file name is {len(encoded)} bytes long, more than the {limit} the file system allows"
                      if len(encoded) > limit else "the path is too long for the file system")
            raise _refuse(path, option, reason, errno.ENAMETOOLONG) from None
        if exc.errno == errno.ENOTDIR:
            raise _refuse(path, option, "a part of the path is not a folder", errno.ENOTDIR) from None
        raise _refuse(path, option, exc.strerror or str(exc)) from None


def _follow_link(path, text: str, option: str | None,
                 link: os.stat_result | None) -> tuple[os.stat_result | None, str]:
    """``(info, target)``: the status of what ``text`` names and the path to write; through a
    symbolic link (``link`` its ``lstat``), the linked file's status and its real path.

    Raises:
        OSError: (see :func:`_refuse`) a link loop or a link to a missing file.
    """
    if link is None or not stat.S_ISLNK(link.st_mode):
        return link, text
    try:
        info = os.stat(text)
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise _refuse(path, option, "a symbolic link loop", errno.ELOOP) from None
        raise _refuse(path, option, "a symbolic link to a missing file", errno.ENOENT) from None
    return info, os.path.realpath(text)


def _is_stream(path, option: str | None, info: os.stat_result, target: str) -> bool:
    """Whether the existing output ``target`` (status ``info``) is a character device or FIFO
    (written in place); False for a writable regular file.

    Raises:
        OSError: (see :func:`_refuse`) a directory, socket, block device or read-only file.
    """
    mode = info.st_mode
    if stat.S_ISDIR(mode):
        raise _refuse(path, option, "is a directory", errno.EISDIR)
    if stat.S_ISCHR(mode) or stat.S_ISFIFO(mode):
        return True
    if not stat.S_ISREG(mode):
        kind = "a socket" if stat.S_ISSOCK(mode) else "a block device" if stat.S_ISBLK(mode) else "not a file"
        raise _refuse(path, option, f"{kind}, not a regular file (only files, FIFOs and character devices "
                                    "are written)")
    if not (stat.S_IMODE(mode) & 0o222) or not os.access(target, os.W_OK):
        raise _refuse(path, option, "the file is read-only (no write permission); remove it or make it "
                                    "writable first", errno.EACCES)
    return False


def _check_new_file(path, option: str | None, target: str) -> None:
    """Check that the file ``target`` can be created or replaced through a rename: its folder
    exists, is a folder and is writable, and its name fits the file system (in bytes).

    Raises:
        OSError: (see :func:`_refuse`) a missing, non-folder or unwritable folder, or a name
            too long.
    """
    folder = os.path.dirname(target) or "."
    name = os.path.basename(target)
    if not os.path.exists(folder):
        raise _refuse(path, option, f"no such folder {display_path(folder)!r}", errno.ENOENT)
    if not os.path.isdir(folder):
        raise _refuse(path, option, f"{display_path(folder)!r} is not a folder", errno.ENOTDIR)
    if not os.access(folder, os.W_OK | os.X_OK):
        raise _refuse(path, option, f"folder {display_path(folder)!r} is not writable", errno.EACCES)
    limit = _name_limit(folder)
    if len(os.fsencode(name)) > limit:
        raise _refuse(path, option, f"the file name is {len(os.fsencode(name))} bytes long, more than the "
                                    f"{limit} the file system allows", errno.ENAMETOOLONG)


def output_target(path: str | os.PathLike, option: str | None = None) -> tuple[str, str]:
    """Classify an output path under the policy of the module docstring.

    Args:
        path: the path given.
        option: the option that named it (``"-o"``), for messages.

    Returns:
        ``(kind, target)``: kind ``"file"`` (a new or regular file, replaced through a rename
        of ``target``, the symbolic links resolved) or ``"stream"`` (a character device or FIFO,
        written in place).

    Raises:
        OSError: (``filename`` the path given, ``strerror`` ``"cannot write <option>: <why>"``)
            a directory, socket, block device, read-only file, dangling link, link loop,
            missing or unwritable folder, or a name longer than the file system allows.
    """
    text = os.fsdecode(path)
    if text.endswith(("/", os.sep)) or (os.path.basename(text) in (".", "..") and text not in (".", "..")):
        # "-o out/" names a folder: never a file called "out", nor the file "afile" of "afile/"
        raise _refuse(path, option, "the name ends with a slash: a folder, not a file name (give a file in it)",
                      errno.EISDIR)
    info, target = _follow_link(path, text, option, _lstat_output(path, text, option))
    if info is not None and _is_stream(path, option, info, target):
        return "stream", target
    _check_new_file(path, option, target)
    return "file", target


def _temporary_prefix(name: str) -> str:
    """A temporary file name prefix short enough for any file name the file system accepts."""
    if len(os.fsencode(name)) > 100:
        name = name[:20] + "~"
    return f".{name}."


def _open_stream(target: str, option: str | None) -> int:
    """Open a character device or FIFO for writing, without creating or truncating it, waiting
    at most :data:`FIFO_WAIT_S` for a FIFO's reader."""
    deadline = time.monotonic() + FIFO_WAIT_S
    while True:
        try:
            handle = os.open(target, os.O_WRONLY | os.O_NOCTTY | os.O_NONBLOCK)
            break
        except OSError as exc:
            if exc.errno != errno.ENXIO:
                raise
            if time.monotonic() >= deadline:
                raise _refuse(target, option, "a FIFO that nobody reads from", errno.ENXIO) from None
            time.sleep(0.02)
    flags = fcntl.fcntl(handle, fcntl.F_GETFL)
    fcntl.fcntl(handle, fcntl.F_SETFL, flags & ~os.O_NONBLOCK)
    return handle


def _file_mode(path: str) -> int:
    """The permission bits for (re)writing ``path``: the existing file's, else 0o666 less the umask."""
    try:
        return stat.S_IMODE(os.stat(path).st_mode)
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


def _discard(temporary: str) -> None:
    _LIVE_TEMPORARIES.discard(temporary)
    try:
        os.unlink(temporary)
    except FileNotFoundError:
        pass


def write_stdout(text: str) -> None:
    """Write ``text`` (data) to stdout and flush it; a failed write raises ``OSError`` naming stdout."""
    try:
        sys.stdout.write(text)
    except BrokenPipeError:
        raise
    except OSError as exc:
        raise OSError(exc.errno, f"cannot write to stdout: {exc.strerror}") from None
    flush_stdout()


def flush_stdout() -> None:
    """Flush stdout now, so that a failed write is reported (``OSError``) instead of lost at exit."""
    stream = sys.stdout
    if stream is None or getattr(stream, "closed", False):
        return
    try:
        stream.flush()
    except OSError as exc:
        with contextlib.suppress(OSError, ValueError):  # nothing more goes to it at exit
            os.dup2(os.open(os.devnull, os.O_WRONLY), stream.fileno())
        if isinstance(exc, BrokenPipeError):
            raise
        raise OSError(exc.errno, f"cannot write to stdout: {exc.strerror}") from None


class OutputSet:
    """Outputs written all together or not at all (see the module docstring).

    Use as a context manager: ``add`` each output, then ``commit``; leaving the block without
    committing (an error, an interrupt) removes every temporary file and leaves every output
    as it was.

    Example::

        with OutputSet() as outputs:
            outputs.add("a.csv", csv_bytes, "-o")
            outputs.add("a.png", png_bytes, "--plot")
            outputs.commit()
    """

    def __init__(self):
        self._files: list[tuple[str, str, str]] = []  # (path given, target, temporary)
        self._streams: list[tuple[str, str | None, bytes, str | None]] = []
        self.committed = False

    def __enter__(self) -> "OutputSet":
        return self

    def __exit__(self, *exc_info) -> None:
        if not self.committed:
            self.discard()

    def add(self, path: str | os.PathLike, payload: bytes, option: str | None = None) -> None:
        """Stage ``payload`` for ``path``: a file is written to its temporary file now.

        Raises:
            OSError: the path is refused by the policy (see :func:`output_target`), or the
                write fails (``filename`` is ``path``, never the temporary file).
        """
        if not isinstance(payload, (bytes, bytearray, memoryview)):
            raise TypeError(f"payload must be bytes, got {type(payload).__name__}")
        kind, target = output_target(path, option)
        if kind == "stream":
            self._streams.append((os.fspath(path), target, bytes(payload), option))
            return
        folder = os.path.dirname(target) or "."
        mode = _file_mode(target)
        temporary = None
        try:
            handle, temporary = tempfile.mkstemp(dir=folder, prefix=_temporary_prefix(os.path.basename(target)),
                                                 suffix=".tmp")
            _LIVE_TEMPORARIES.add(temporary)
            os.fchmod(handle, mode)
            with os.fdopen(handle, "wb") as stream:
                stream.write(payload)
        except OSError as exc:
            if temporary is not None:
                _discard(temporary)
            raise type(exc)(exc.errno, exc.strerror or str(exc), os.fspath(path)) from None
        except BaseException:
            if temporary is not None:
                _discard(temporary)
            raise
        self._files.append((os.fspath(path), target, temporary))

    def add_stdout(self, text: str) -> None:
        """Stage ``text`` for stdout (written first at commit, before any file is renamed)."""
        self._streams.append(("<stdout>", None, text.encode("utf-8"), None))

    def commit(self) -> None:
        """Write the streams (stdout first), then rename every temporary file over its target."""
        try:
            for given, target, payload, option in self._streams:
                if target is None:
                    write_stdout(payload.decode("utf-8"))
                    continue
                try:
                    handle = _open_stream(target, option)
                    with os.fdopen(handle, "wb") as stream:
                        stream.write(payload)
                except OSError as exc:
                    raise type(exc)(exc.errno, exc.strerror or str(exc), given) from None
            for given, _, _ in self._files:  # a target that became a folder (or worse) meanwhile
                output_target(given)
            self._rename_all()
        finally:
            self.discard()
        self.committed = True

    def _rename_all(self) -> None:
        """Rename every temporary file over its target, or none: on a failure (an immutable or
        append-only target, a full folder) the targets already replaced get their old content
        back, from a hard link made before the rename."""
        done: list[tuple[str, str | None]] = []  # (target, its backup or None when it was new)
        try:
            for given, target, temporary in self._files:
                backup = _backup(target)
                try:
                    os.replace(temporary, target)
                except OSError as exc:
                    if backup is not None:
                        _discard(backup)
                    raise type(exc)(exc.errno, exc.strerror or str(exc), given) from None
                _LIVE_TEMPORARIES.discard(temporary)
                done.append((target, backup))
        except BaseException:
            for target, backup in reversed(done):
                with contextlib.suppress(OSError):
                    if backup is None:
                        os.unlink(target)
                    else:
                        os.replace(backup, target)
                        _LIVE_TEMPORARIES.discard(backup)
            raise
        for _, backup in done:
            if backup is not None:
                _discard(backup)

    def discard(self) -> None:
        """Remove every temporary file not yet renamed."""
        for _, _, temporary in self._files:
            if temporary in _LIVE_TEMPORARIES:
                _discard(temporary)
        self._files.clear()
        self._streams.clear()


def _backup(target: str) -> str | None:
    """A hard link to an existing regular ``target`` beside it (None: no file there, or no links)."""
    try:
        if not stat.S_ISREG(os.lstat(target).st_mode):
            return None
    except OSError:
        return None
    folder = os.path.dirname(target) or "."
    for attempt in range(5):
        backup = os.path.join(folder, f"{_temporary_prefix(os.path.basename(target))}{os.getpid()}-{attempt}.old")
        try:
            os.link(target, backup)
        except FileExistsError:
            continue
        except OSError:  # a file system without hard links: the rename goes ahead unprotected
            return None
        _LIVE_TEMPORARIES.add(backup)
        return backup
    return None


def write_bytes_atomically(path: str | os.PathLike, payload: bytes, option: str | None = None) -> Path:
    """Write ``payload`` to ``path`` under the output policy (a file atomically, a stream in place).

    Raises:
        OSError: whose ``filename`` is ``path`` (never the temporary file): the path is
            refused (a directory, a read-only file, a link loop, ...; see :func:`output_target`)
            or the write fails.
    """
    with OutputSet() as outputs:
        outputs.add(path, payload, option)
        outputs.commit()
    return Path(path)


def write_text_atomically(path: str | os.PathLike, text: str, option: str | None = None) -> Path:
    """Text twin of :func:`write_bytes_atomically` (UTF-8)."""
    if not isinstance(text, str):
        raise TypeError(f"text must be a str, got {type(text).__name__}")
    return write_bytes_atomically(path, text.encode("utf-8"), option)


def figure_png(figure, dpi: float = 100) -> bytes:
    """A matplotlib figure rendered to PNG bytes (write them with :func:`write_bytes_atomically`)."""
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=dpi)
    return buffer.getvalue()


class _BoundedReader(io.RawIOBase):
    """A binary stream that refuses to deliver more than ``limit`` bytes."""

    def __init__(self, raw, limit: int, label: str, what: str):
        self._raw = raw
        self._left = limit
        self._limit = limit
        self._label = label
        self._what = what

    def readable(self) -> bool:
        return True

    def readinto(self, buffer) -> int:
        if self._left < 0:
            return 0
        view = memoryview(buffer)
        count = self._raw.readinto(view[: min(len(view), self._left + 1)])
        if not count:
            return 0
        self._left -= count
        if self._left < 0:
            raise InputFileError(self._label, None, f"larger than {self._limit:,} bytes, the limit for {self._what}")
        return count

    def close(self) -> None:
        try:
            if self._raw is not getattr(sys.stdin, "buffer", None):
                self._raw.close()
        finally:
            super().close()


def check_input_file(path: str | os.PathLike, what: str = "an input file", limit: int | None = None,
                     streams: bool = True) -> str:
    """Refuse an input that the policy does not accept, without reading it (for readers that
    take a path, such as URDF parsers).

    Args:
        path: the input.
        what: what the input is, for messages.
        limit: the largest regular file accepted [bytes] (None: :data:`MAX_INPUT_BYTES`).
        streams: accept a FIFO or pipe too (False: a regular file only).

    Returns:
        The path as named in messages.

    Raises:
        InputFileError: as :func:`open_input`, and a pipe when ``streams`` is False.
    """
    limit = MAX_INPUT_BYTES if limit is None else limit
    text = os.fsdecode(path)
    label = display_path(text)
    try:
        info = os.stat(text)
    except FileNotFoundError:
        raise InputFileError(label, None, "no such file") from None
    except OSError as exc:
        reason = "a symbolic link loop" if exc.errno == errno.ELOOP else f"cannot read: {exc.strerror}"
        raise InputFileError(label, None, reason) from None
    mode = info.st_mode
    if stat.S_ISDIR(mode):
        raise InputFileError(label, None, f"is a directory, not {what}")
    if not (stat.S_ISREG(mode) or (streams and stat.S_ISFIFO(mode))):
        kind = "a character device" if stat.S_ISCHR(mode) else "a block device" if stat.S_ISBLK(mode) \
            else "a socket" if stat.S_ISSOCK(mode) else "a pipe" if stat.S_ISFIFO(mode) else "not a regular file"
        wanted = "a file, a pipe or - for stdin" if streams else "a regular file"
        raise InputFileError(label, None, f"{kind}, not {what}: give {wanted}")
    if stat.S_ISREG(mode) and info.st_size > limit:
        raise InputFileError(label, None, f"{info.st_size:,} bytes, larger than {limit:,}, the limit for {what}")
    return label


class _Prefixed(io.RawIOBase):
    """A raw stream that first delivers ``prefix`` (bytes read while probing it), then ``raw``'s."""

    def __init__(self, prefix: bytes, raw):
        self._prefix = prefix
        self._raw = raw

    def readable(self) -> bool:
        return True

    def readinto(self, buffer) -> int:
        if self._prefix:
            count = min(len(buffer), len(self._prefix))
            buffer[:count] = self._prefix[:count]
            self._prefix = self._prefix[count:]
            return count
        return self._raw.readinto(buffer)

    def close(self) -> None:
        try:
            self._raw.close()
        finally:
            super().close()


def _open_named_fifo(text: str, label: str):
    """A named FIFO opened for reading, refused when nobody opens it for writing within
    :data:`FIFO_WAIT_S` (a plain open would wait for ever). A pipe (``<(cmd)``, stdin) always
    has its writer, so only a FIFO in the file system is probed."""
    handle = os.open(text, os.O_RDONLY | os.O_NONBLOCK)
    deadline = time.monotonic() + FIFO_WAIT_S
    while True:
        try:
            prefix = os.read(handle, 65536)
        except BlockingIOError:  # a writer, nothing written yet
            prefix = b""
            break
        except OSError as exc:
            os.close(handle)
            raise InputFileError(label, None, f"cannot read: {exc.strerror}") from None
        if prefix:
            break
        if time.monotonic() > deadline:  # no writer yet (or one that wrote nothing and left)
            os.close(handle)
            raise InputFileError(label, None, f"a FIFO nobody writes to (waited {FIFO_WAIT_S:g} s)")
        time.sleep(0.02)
    flags = fcntl.fcntl(handle, fcntl.F_GETFL)
    fcntl.fcntl(handle, fcntl.F_SETFL, flags & ~os.O_NONBLOCK)
    return _Prefixed(prefix, open(handle, "rb", buffering=0))


def _is_named_fifo(text: str) -> bool:
    try:
        return stat.S_ISFIFO(os.stat(text).st_mode) and stat.S_ISFIFO(os.lstat(os.path.realpath(text)).st_mode)
    except OSError:
        return False


def open_input(path: str | os.PathLike, what: str = "an input file", limit: int | None = None):
    """Open an input for reading under the input policy, as a buffered binary stream.

    Args:
        path: a regular file, a FIFO or pipe, or ``-`` for stdin.
        what: what the input is, for messages (``"a joints CSV"``).
        limit: the most bytes read, more is refused (None: :data:`MAX_INPUT_BYTES`).

    Returns:
        ``(stream, label)``: a binary stream (close it) and the path as shown in messages.

    Raises:
        InputFileError: missing, not a file (a directory, a device such as ``/dev/zero``, a
            socket), a symbolic link loop, unreadable, or larger than ``limit`` (also raised
            while reading a stream that grows past it).
    """
    limit = MAX_INPUT_BYTES if limit is None else limit
    text = os.fsdecode(path)
    if text == "-":
        label = "<stdin>"
        stdin = getattr(sys.stdin, "buffer", None)
        if stdin is None:
            raise InputFileError(label, None, "stdin is closed")
        raw = stdin
    else:
        label = check_input_file(text, what, limit)
        try:
            raw = _open_named_fifo(text, label) if _is_named_fifo(text) else open(text, "rb", buffering=0)
        except OSError as exc:
            raise InputFileError(label, None, f"cannot read: {exc.strerror}") from None
    return io.BufferedReader(_BoundedReader(raw, limit, label, what)), label


def read_input_bytes(path: str | os.PathLike, what: str = "an input file", limit: int | None = None
                     ) -> tuple[bytes, str]:
    """The whole content of an input (see :func:`open_input`) and its label for messages."""
    stream, label = open_input(path, what, limit)
    with stream:
        try:
            return stream.read(), label
        except InputFileError:
            raise
        except OSError as exc:
            raise InputFileError(label, None, f"cannot read: {exc.strerror}") from None
