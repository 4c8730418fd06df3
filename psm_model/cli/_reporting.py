"""How a command reports: errors as one line on stderr and an exit code, warnings, library log
messages.

Exit codes: 0 success; 2 bad input or options (one line on stderr, no traceback, no output
file); 3 unreachable targets (psm-ik); 130 interrupted (SIGINT), 128 + N stopped by signal N
(SIGTERM 143, SIGHUP 129), with every temporary file removed.
"""

from __future__ import annotations

import contextlib
import functools
import logging
import os
import sys
from typing import cast

import numpy as np

from psm_model._files import _LIVE_TEMPORARIES, display_path, escape_text, flush_stdout
from psm_model.cli._signals import stop_message, stop_on_signals
from psm_model.errors import PsmModelError, UnreachableError

EXIT_OK = 0
EXIT_BAD_INPUT = 2
EXIT_UNREACHABLE = 3

#: The name of the command running now (for log messages), set by :func:`report_errors`.
_PROGRAM = ["psm-model"]

#: What :func:`report_errors` turns into a message and an exit code (the rest propagates).
_REPORTED = (PsmModelError, OSError, OverflowError, RecursionError, MemoryError, KeyboardInterrupt)


class _CommandFormatter(logging.Formatter):
    """``<command>: warning: <message>`` (the logger's name added at debug level), escaped to one line."""

    def format(self, record: logging.LogRecord) -> str:
        text = super().format(record)
        origin = f" ({record.name})" if logging.getLogger().level <= logging.DEBUG else ""
        return f"{_PROGRAM[0]}: {record.levelname.lower()}: {escape_text(text)}{origin}"


def configure_logging(verbose: int) -> None:
    """Send library log messages to stderr at the chosen level (warnings always), each line
    starting with the command's name."""
    level = logging.WARNING if verbose <= 0 else logging.INFO if verbose == 1 else logging.DEBUG
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(_CommandFormatter("%(message)s"))
    logging.basicConfig(level=level, handlers=[handler])


def warn(text: str) -> None:
    """Print one warning line on stderr: ``<command>: warning: <text>`` (escaped)."""
    print(f"{_PROGRAM[0]}: warning: {escape_text(text)}", file=sys.stderr)


def _say(program: str, text: str) -> None:
    """Print one message line on stderr: ``<program>: <text>`` (escaped)."""
    print(f"{program}: {escape_text(text)}", file=sys.stderr)


def _run(function, argv) -> int:
    """Run ``function(argv)`` under the stop signals and ``np.errstate(all="ignore")``, flushing stdout
    after it (also after a ``SystemExit``: --help, --version, usage errors), so that a failed write
    to stdout (a full disk) is an error, not exit 0."""
    with stop_on_signals(), np.errstate(all="ignore"):
        try:
            code = function(argv)
        except SystemExit as exit_:  # --help, --version, usage errors: their output too
            flush_stdout()
            raise exit_ from None
        flush_stdout()  # a write to stdout that fails (a full disk) is an error, not exit 0
        return code


def _broken_pipe_code(program: str, exc: BrokenPipeError) -> int:
    """The exit code of a reader that went away: an output FIFO's is an error (2, said); stdout's
    (``| head``) a quiet stop, as a killed pipe would be (128 + SIGPIPE)."""
    if exc.filename:  # an output FIFO whose reader went away: an error like any other
        _say(program, f"error: {display_path(exc.filename)}: the reader went away ({exc.strerror})")
        return EXIT_BAD_INPUT
    # The reader of stdout went away (``| head``): stop quietly, as a killed pipe would.
    with contextlib.suppress(OSError, ValueError, AttributeError):
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    return 128 + 13


def _exit_code(program: str, exc: BaseException) -> int:
    """Say what went wrong in one line on stderr (but for a closed stdout pipe) and return the exit
    code of ``exc``, one of :data:`_REPORTED`."""
    if isinstance(exc, UnreachableError):
        _say(program, f"error: {exc}")
        return EXIT_UNREACHABLE
    if isinstance(exc, PsmModelError):
        _say(program, f"error: {exc}")
        return EXIT_BAD_INPUT
    if isinstance(exc, BrokenPipeError):
        return _broken_pipe_code(program, exc)
    if isinstance(exc, OSError):
        where = f"{display_path(exc.filename)}: " if exc.filename else ""
        _say(program, f"error: {where}{exc.strerror or exc}")
        return EXIT_BAD_INPUT
    if isinstance(exc, OverflowError):  # a number past any float, met where no check came first
        _say(program, "error: a number in the input is too large to compute with")
        return EXIT_BAD_INPUT
    if isinstance(exc, RecursionError):
        _say(program, "error: input nested too deeply")
        return EXIT_BAD_INPUT
    if isinstance(exc, MemoryError):
        _say(program, "error: out of memory (try a smaller input, fewer samples or frames)")
        return EXIT_BAD_INPUT
    # Ctrl-C, or SIGTERM / SIGHUP as Terminated (a KeyboardInterrupt)
    text, code = stop_message(cast(KeyboardInterrupt, exc))
    _say(program, text)
    return code


def _remove_live_temporaries() -> None:
    """Remove the temporary files an interrupted write left behind."""
    for temporary in list(_LIVE_TEMPORARIES):  # left by an interrupted write
        _LIVE_TEMPORARIES.discard(temporary)
        with contextlib.suppress(OSError):
            os.unlink(temporary)


def report_errors(program: str):
    """Decorate ``main(argv)``: turn errors into one line on stderr and an exit code.

    The command runs under ``np.errstate(all="ignore")``: numpy's floating-point warnings
    (overflow on absurd inputs) are not printed; commands check their results for finiteness
    instead.
    """

    def decorate(function):
        @functools.wraps(function)
        def wrapper(argv=None) -> int:
            outer = _PROGRAM[0]
            _PROGRAM[0] = program
            try:
                return _run(function, argv)
            except _REPORTED as exc:
                return _exit_code(program, exc)
            finally:
                _PROGRAM[0] = outer
                _remove_live_temporaries()

        return wrapper

    return decorate
