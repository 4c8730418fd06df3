"""Stop signals as exceptions: SIGTERM and SIGHUP stop a command like SIGINT (Ctrl-C) does.

Imports nothing but the standard library, so that a command's launcher installs the handlers
before the heavy imports (numpy, Pinocchio) begin: a signal in a command's first second is
then a clean stop with its exit code (128 + N) and one line, not a bare death by the signal.
"""

from __future__ import annotations

import contextlib
import io
import os
import signal
import sys

#: The signals a command turns into a clean stop (temporary files removed), besides SIGINT.
STOP_SIGNALS = tuple(getattr(signal, name) for name in ("SIGTERM", "SIGHUP") if hasattr(signal, name))


class Terminated(KeyboardInterrupt):
    """Raised by the handler of SIGTERM or SIGHUP, so that a command stops like on Ctrl-C.

    Attributes:
        signum: the signal's number.
    """

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


def _stop(signum, frame):
    raise Terminated(signum)


@contextlib.contextmanager
def stop_on_signals():
    """Turn SIGTERM and SIGHUP into :class:`Terminated` inside the block (main thread only).

    A signal that is ignored on entry (``nohup``) stays ignored; the previous handlers are put
    back on exit.
    """
    previous = {}
    try:
        for signum in STOP_SIGNALS:
            if signal.getsignal(signum) is signal.SIG_IGN:
                continue
            previous[signum] = signal.signal(signum, _stop)
    except ValueError:  # not the main thread
        pass
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)


def stop_message(exc: KeyboardInterrupt) -> tuple[str, int]:
    """The line (without the program's name) and the exit code for a stop by ``exc``."""
    if isinstance(exc, Terminated):
        return f"stopped by {signal.Signals(exc.signum).name}", 128 + exc.signum
    return "interrupted", 130


#: The standard descriptors (0, 1, 2) that were closed when the command started (``cmd >&-``).
CLOSED_AT_START: set[int] = set()


def guard_standard_streams() -> None:
    """Put /dev/null on each closed standard descriptor, and remember which were closed.

    A command started with a descriptor closed (``psm-id j.csv 2>&- > tau.csv``) would otherwise
    give that number to the next file it opens (its output), and Python points a missing
    ``sys.stderr`` at nothing, so that ``print(..., file=sys.stderr)`` writes to stdout: messages
    end up inside the data. With /dev/null in place, messages to a closed stderr are dropped, and a
    closed stdout is refused before any work (:data:`CLOSED_AT_START`, read by the launcher,
    :func:`psm_model.cli._launch.launch`, for every command).
    """
    for fd in (0, 1, 2):
        try:
            os.fstat(fd)
        except OSError:
            CLOSED_AT_START.add(fd)
            null = os.open(os.devnull, os.O_RDWR)
            if null != fd:
                os.dup2(null, fd)
                os.close(null)
    if 2 in CLOSED_AT_START or sys.stderr is None:
        sys.stderr = io.TextIOWrapper(open(2, "wb", buffering=0, closefd=False), write_through=True,
                                      errors="backslashreplace")
    if 1 in CLOSED_AT_START or sys.stdout is None:
        sys.stdout = io.TextIOWrapper(open(1, "wb", closefd=False), errors="strict")
