"""The URDF cache: optional, bounded, and never a reason for a command to fail.

The folder is ``$PSM_MODEL_CACHE`` if set, else ``$XDG_CACHE_HOME/psm-model`` or
``~/.cache/psm-model``. A folder that cannot be used (a read-only HOME, an XDG_CACHE_HOME that
is a file, ``/dev/null``, an immutable folder, ``~nosuchuser``, a full disk) is skipped with
one warning per process, and the URDF is written to a private folder of this process instead
(removed at exit; one left behind by a killed process is removed by a later run after a day).

Entries are read only when they are regular files of at most :data:`MAX_ENTRY_BYTES` (a
symbolic link to /dev/zero, a FIFO or a folder in the cache is no entry: the folder is removed,
anything else left alone and rendered anew), owned by this user and writable by no one else; a
folder that others may write (without the sticky bit) or that is another user's is not used.
An entry's content hash (:mod:`psm_model.description.render`) catches accidents (truncation, an
edit); the cache is the user's own, so an entry the user rewrites and renames to its new hash is
read as the user's choice, as any file of theirs would be.
"""

from __future__ import annotations

import atexit
import logging
import os
import shutil
import stat
import tempfile
import time
from pathlib import Path

from psm_model._files import write_text_atomically

logger = logging.getLogger(__name__)

#: The largest cache entry read [bytes] (a rendered PSM URDF is about 60 kB).
MAX_ENTRY_BYTES = 16 * 1024 * 1024
#: The private folders of processes are named so; one older than this is a killed process's [s].
PRIVATE_PREFIX = "psm-model-cache-"
STALE_AFTER = 24 * 3600.0
#: Temporary folders of one render and of one copied parameter pipe: seconds-long, so stale after
#: an hour (left only by a killed process).
RENDER_PREFIX = "psm-model-render-"
PARAMS_PREFIX = "psm-model-params-"
SHORT_LIVED_PREFIXES = (RENDER_PREFIX, PARAMS_PREFIX)
SHORT_STALE_AFTER = 3600.0

_state: dict[str, object] = {"warned": False, "private": None}
_swept: set[str] = set()  # the temporary folders whose short-lived leftovers this process removed


def configured_folder() -> Path | None:
    """The folder the environment names, or None when it names none usable (``~nosuchuser``)."""
    if os.environ.get("PSM_MODEL_CACHE"):
        folder = Path(os.path.expanduser(os.environ["PSM_MODEL_CACHE"]))
    else:
        base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        folder = Path(os.path.expanduser(base)) / "psm-model"
    return folder if folder.is_absolute() else None


def _usable(folder: Path) -> bool:
    try:
        folder.mkdir(parents=True, exist_ok=True)
        info = os.stat(folder)
    except (OSError, ValueError):
        return False
    others_write = info.st_mode & (stat.S_IWGRP | stat.S_IWOTH) and not info.st_mode & stat.S_ISVTX
    return (stat.S_ISDIR(info.st_mode) and os.access(folder, os.W_OK | os.X_OK) and info.st_uid == os.getuid()
            and not others_write)


def _warn_once(why: str) -> None:
    if not _state["warned"]:
        _state["warned"] = True
        logger.warning("the URDF cache is not used (%s); rendering into a private temporary folder", why)


def private_folder() -> Path:
    """This process's own folder (created on first use, removed at exit)."""
    folder = _state["private"]
    if folder is None:
        remove_stale_folders(tempfile.gettempdir(), PRIVATE_PREFIX, STALE_AFTER)
        folder = Path(tempfile.mkdtemp(prefix=PRIVATE_PREFIX))
        atexit.register(shutil.rmtree, folder, True)
        _state["private"] = folder
    return Path(str(folder))


def remove_short_lived_leftovers(root: str) -> None:
    """Remove what killed renders and pipe copies left in ``root`` (once per process and folder)."""
    if root not in _swept:
        _swept.add(root)
        remove_stale_folders(root, SHORT_LIVED_PREFIXES, SHORT_STALE_AFTER)


def remove_stale_folders(root: str | os.PathLike, prefix: str | tuple[str, ...], age: float) -> None:
    """Remove this user's folders ``root/prefix*`` (any of the prefixes) not modified for ``age``
    seconds (a killed process's; never a folder of another user, never a symlink)."""
    now = time.time()
    try:
        candidates = [p for p in Path(root).iterdir() if p.name.startswith(prefix)]
    except OSError:
        return
    for candidate in candidates:
        try:
            info = os.lstat(candidate)
            if stat.S_ISDIR(info.st_mode) and info.st_uid == os.getuid() and now - info.st_mtime > age:
                shutil.rmtree(candidate, ignore_errors=True)
        except OSError:
            continue


def cache_folder() -> Path:
    """The folder to read and write entries in: the configured one if usable, else the private one."""
    folder = configured_folder()
    if folder is None:
        _warn_once("its path is not absolute; is the home folder or user known?")
        return private_folder()
    if not _usable(folder):
        _warn_once(f"{folder} is not a folder this user owns and alone may write")
        return private_folder()
    return folder


def read_entry(path: Path) -> str | None:
    """The text of a cache entry if it is a regular UTF-8 file of at most MAX_ENTRY_BYTES, else None."""
    try:
        info = os.lstat(path)
    except OSError:
        return None
    if stat.S_ISDIR(info.st_mode):  # a folder where an entry belongs: ours to remove
        shutil.rmtree(path, ignore_errors=True)
        return None
    if info.st_uid != os.getuid() or info.st_mode & (stat.S_IWGRP | stat.S_IWOTH):
        logger.warning("URDF cache entry %s is not this user's own file, or others may write it; not read", path)
        return None
    if not stat.S_ISREG(info.st_mode) or info.st_size > MAX_ENTRY_BYTES:
        logger.warning("URDF cache entry %s is not a regular file of at most %d bytes; not read", path,
                       MAX_ENTRY_BYTES)
        return None
    try:
        descriptor = os.open(path, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0))
        with os.fdopen(descriptor, "rb") as handle:
            payload = handle.read(MAX_ENTRY_BYTES + 1)
        return payload.decode("utf-8") if len(payload) <= MAX_ENTRY_BYTES else None
    except (OSError, UnicodeDecodeError) as exc:
        logger.warning("URDF cache entry %s is unreadable (%s); rendering it anew", path, exc)
        return None


def store_entry(folder: Path, name: str, text: str) -> Path:
    """Write an entry atomically; where the folder refuses it (full, immutable), the private folder."""
    try:
        return write_text_atomically(folder / name, text)
    except OSError as exc:
        if folder == _state["private"]:
            raise
        _warn_once(f"writing {folder / name} failed: {exc.strerror or exc}")
        return write_text_atomically(private_folder() / name, text)
