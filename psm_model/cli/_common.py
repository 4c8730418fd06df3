"""What every command shares: model options, error reporting, exit codes, the input and output
policy, progress.

Exit codes: 0 success; 2 bad input or options (one line on stderr, no traceback, no output
file); 3 unreachable targets (psm-ik); 130 interrupted (SIGINT), 128 + N stopped by signal N
(SIGTERM 143, SIGHUP 129), with every temporary file removed.

The policy (mechanics in :mod:`psm_model._files`, documented in docs/cli.md):

- inputs: a regular file, a pipe or FIFO, or ``-`` for stdin; nothing else (``/dev/zero``,
  a directory); at most :data:`MAX_INPUT_BYTES`; CSVs at most :data:`MAX_ROWS` data rows and
  :data:`MAX_COLUMNS` columns (:mod:`psm_model.io`), parameter sets at most
  :data:`MAX_PARAMS_BYTES` (:mod:`psm_model.description.params`).
- outputs: checked before any work (:func:`check_outputs`), then written all together or not at
  all (:class:`OutputSet`): a regular file through a temporary file and a rename, a symbolic
  link's target (never the link), a character device or FIFO as a stream (never replaced);
  read-only files, link loops, directories and names the file system cannot hold refused.
- messages: one line; file names and quoted input are escaped (no raw newline or escape code)
  and long cells or headers cut.
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import io
import math
import logging
import os
import re
import sys
import time
from pathlib import Path

import numpy as np

from psm_model._files import (_LIVE_TEMPORARIES, MAX_INPUT_BYTES, OutputSet, check_input_file,  # noqa: F401
                              display_path, escape_text, output_target, shorten)
from psm_model.description.params import MAX_PARAMS_BYTES, available_parameter_sets  # noqa: F401
from psm_model.description.render import ARMS, MODELS, TOOLS
from psm_model.cli._signals import CLOSED_AT_START, stop_message, stop_on_signals
from psm_model.constants import DEFAULT_ARM, DEFAULT_MODEL, DEFAULT_PARAMETER_SET, DEFAULT_TOOL
from psm_model.errors import InputFileError, PsmModelError, UnreachableError
from psm_model.io import MAX_COLUMNS, MAX_ROWS  # noqa: F401

EXIT_OK = 0
EXIT_BAD_INPUT = 2
EXIT_UNREACHABLE = 3
#: Joint positions this far [rad, m] outside the joint limits still count as inside them.
LIMIT_TOLERANCE = 1e-9


#: The most threads a command starts (also at most 4 per CPU).
MAX_THREADS = 64
#: The name of the command running now (for log messages), set by :func:`report_errors`.
_PROGRAM = ["psm-model"]


#: A run of more than 80 non-space characters in a usage error (a pasted file, a runaway value).
_LONG_WORD = re.compile(r"\S{81,}")


class ArgumentParser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line on stderr (exit code 2), no usage block.

    A negative number (``-9.81``, ``-1e-3``, ``-.5``) is read as a value, never as an option.
    """

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        # argparse's own test ('^-\\d+$|^-\\d*\\.\\d+$') misses exponents such as -9.81e0.
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message: str):
        # a value of 100,000 characters is not echoed whole: any long word is cut, its length named
        message = _LONG_WORD.sub(lambda m: f"{m.group()[:60]}... ({len(m.group()):,} characters)", message)
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {escape_text(message)} (see {self.prog} --help)\n")

    def _print_message(self, message, file=None):
        """argparse's, but a failed write of ``--help`` to stdout (a full disk) is an error, not lost."""
        if not message:
            return
        file = file or sys.stderr
        try:
            file.write(message)
            file.flush()
        except (AttributeError, OSError) as exc:
            if file is not sys.stdout:
                return  # stderr itself cannot be written: nowhere to say so
            raise OSError(getattr(exc, "errno", None), f"cannot write to stdout: {getattr(exc, 'strerror', exc)}") \
                from None


class _NegativeNumber:
    """Matches what ``float()`` reads as a negative number (argparse calls ``.match``), so that
    ``-9.81e0`` or ``-inf`` reaches the option's type (which says what is wrong with it)."""

    @staticmethod
    def match(text: str):
        if not text.startswith("-") or text.startswith("--") or len(text) > 400:
            return None
        try:
            float(text)
        except ValueError:
            return None
        return True


_NEGATIVE_NUMBER = _NegativeNumber()


def finite_float(text: str) -> float:
    """argparse type: a finite number."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {shorten(text)}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"not finite: {shorten(text)}")
    return value


def bounded_float(low: float, high: float, unit: str = "", low_inclusive: bool = True):
    """argparse type: a finite number in ``[low, high]`` (``(low, high]`` with ``low_inclusive=False``)."""

    def parse(text: str) -> float:
        value = finite_float(text)
        below = value < low if low_inclusive else value <= low
        if below or value > high:
            left = "[" if low_inclusive else "("
            raise argparse.ArgumentTypeError(f"must lie in {left}{low:g}, {high:g}]{unit}: {shorten(text)}")
        return value

    parse.__name__ = "number"
    return parse


def bounded_int(low: int, high: int):
    """argparse type: an integer in ``[low, high]`` (digits only, at most 20 of them)."""

    def parse(text: str) -> int:
        stripped = text.strip()
        digits = stripped[1:] if stripped[:1] in "+-" else stripped
        if not digits.isdigit() or not digits.isascii() or len(digits) > 20:
            raise argparse.ArgumentTypeError(f"not an integer: {shorten(text)}")
        value = int(stripped)
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"must be an integer from {low:,} to {high:,}: {shorten(text)}")
        return value

    parse.__name__ = "integer"
    return parse


def max_threads() -> int:
    """The most threads a command may start: 4 per CPU, at most :data:`MAX_THREADS`."""
    return max(1, min(MAX_THREADS, 4 * (os.cpu_count() or 1)))


def non_negative_float(text: str) -> float:
    """argparse type: a finite number >= 0."""
    value = finite_float(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must not be negative: {text!r}")
    return value


def positive_float(text: str) -> float:
    """argparse type: a finite number > 0."""
    value = finite_float(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be positive: {text!r}")
    return value


def output_path(text: str) -> Path:
    """argparse type of an output file: a path, but never one that names a folder (``out/``).

    ``Path("out/")`` drops the slash, so the name would be written as a file ``out`` (or replace
    the file ``afile`` of ``afile/``): refused here, while the slash is still there.
    """
    if text.endswith(("/", os.sep)) or os.path.basename(text) in (".", ".."):
        raise argparse.ArgumentTypeError(f"{shorten(text, 80)} names a folder, not a file (give a file name in it)")
    return Path(text)


def tool_part(text: str) -> str:
    """argparse type: a catalogued instrument part (the error lists the valid ones)."""
    if text not in TOOLS:
        import difflib

        close = difflib.get_close_matches(text, TOOLS, n=3, cutoff=0.6)
        hint = f"did you mean {' or '.join(close)}? " if close else ""
        raise argparse.ArgumentTypeError(f"unknown tool {shorten(text, 40)}; {hint}valid choices (psm-urdf --list-tools): "
                                         f"{', '.join(TOOLS)}")
    return text


def add_model_options(parser: argparse.ArgumentParser, params: bool = True) -> None:
    """Add --model, --tool, --arm and (optionally) --params to a parser."""
    group = parser.add_argument_group("model")
    group.add_argument("--model", choices=MODELS, default=DEFAULT_MODEL,
                       help="full: parallelogram as mimic joints; simplified: the report's serial chain (default: full)")
    group.add_argument("--tool", type=tool_part, default=DEFAULT_TOOL, metavar="PART",
                       help="instrument part number, any of the dVRK catalogue (psm-urdf --list-tools; "
                            "default: 400006, Large Needle Driver)")
    group.add_argument("--arm", choices=ARMS, default=DEFAULT_ARM,
                       help="classic: the Classic PSM; si: the PSM Si (its insertion offset and limits) "
                            "(default: classic)")
    if params:
        try:
            names = ", ".join(available_parameter_sets())
        except PsmModelError:  # pragma: no cover - broken install
            names = DEFAULT_PARAMETER_SET
        group.add_argument("--params", default=DEFAULT_PARAMETER_SET, metavar="NAME|PATH",
                           help=f"inertial parameter set: a shipped name ({names}) or a YAML file (default: "
                                f"{DEFAULT_PARAMETER_SET}, the identified arm; rbe501: the report's)")


def add_verbosity(parser: argparse.ArgumentParser) -> None:
    """Add -v/--verbose (repeatable) for library log messages on stderr."""
    parser.add_argument("-v", "--verbose", action="count", default=0,
                        help="log library messages to stderr (-v info, -vv debug)")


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


def check_stdout(what: str) -> None:
    """Refuse, before any work, to write ``what`` to a closed stdout (``cmd >&-``).

    Raises:
        InputFileError: naming what would have gone there and how to write it to a file.
    """
    stream = sys.stdout
    try:
        usable = (1 not in CLOSED_AT_START and stream is not None and not stream.closed
                  and os.fstat(stream.fileno()) is not None)
    except io.UnsupportedOperation:  # a stdout without a descriptor (captured in tests): usable
        usable = True
    except (OSError, ValueError, AttributeError):
        usable = False
    if not usable:
        raise InputFileError("<stdout>", None, f"stdout is closed: nowhere to write {what}; give -o FILE")


def write_stdout(text: str) -> None:
    """Write ``text`` (data) to stdout and flush it; a failed write raises ``OSError`` naming stdout."""
    try:
        sys.stdout.write(text)
    except BrokenPipeError:
        raise
    except OSError as exc:
        raise OSError(exc.errno, f"cannot write to stdout: {exc.strerror}") from None
    _flush_stdout()


def _flush_stdout() -> None:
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


def report_errors(program: str):
    """Decorate ``main(argv)``: turn errors into one line on stderr and an exit code.

    The command runs under ``np.errstate(all="ignore")``: numpy's floating-point warnings
    (overflow on absurd inputs) are not printed; commands check their results for finiteness
    instead.
    """

    def say(text: str) -> None:
        print(f"{program}: {escape_text(text)}", file=sys.stderr)

    def decorate(function):
        @functools.wraps(function)
        def wrapper(argv=None) -> int:
            outer = _PROGRAM[0]
            _PROGRAM[0] = program
            try:
                with stop_on_signals(), np.errstate(all="ignore"):
                    try:
                        code = function(argv)
                    except SystemExit as exit_:  # --help, --version, usage errors: their output too
                        _flush_stdout()
                        raise exit_ from None
                    _flush_stdout()  # a write to stdout that fails (a full disk) is an error, not exit 0
                    return code
            except UnreachableError as exc:
                say(f"error: {exc}")
                return EXIT_UNREACHABLE
            except PsmModelError as exc:
                say(f"error: {exc}")
                return EXIT_BAD_INPUT
            except BrokenPipeError as exc:
                if exc.filename:  # an output FIFO whose reader went away: an error like any other
                    say(f"error: {display_path(exc.filename)}: the reader went away ({exc.strerror})")
                    return EXIT_BAD_INPUT
                # The reader of stdout went away (``| head``): stop quietly, as a killed pipe would.
                with contextlib.suppress(OSError, ValueError, AttributeError):
                    os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
                return 128 + 13
            except OSError as exc:
                where = f"{display_path(exc.filename)}: " if exc.filename else ""
                say(f"error: {where}{exc.strerror or exc}")
                return EXIT_BAD_INPUT
            except OverflowError:  # a number past any float, met where no check came first
                say("error: a number in the input is too large to compute with")
                return EXIT_BAD_INPUT
            except RecursionError:
                say("error: input nested too deeply")
                return EXIT_BAD_INPUT
            except MemoryError:
                say("error: out of memory (try a smaller input, fewer samples or frames)")
                return EXIT_BAD_INPUT
            except KeyboardInterrupt as exc:  # Ctrl-C, or SIGTERM / SIGHUP as Terminated
                text, code = stop_message(exc)
                say(text)
                return code
            finally:
                _PROGRAM[0] = outer
                for temporary in list(_LIVE_TEMPORARIES):  # left by an interrupted write
                    _LIVE_TEMPORARIES.discard(temporary)
                    with contextlib.suppress(OSError):
                        os.unlink(temporary)

        return wrapper

    return decorate


def check_outputs(outputs, inputs=()) -> None:
    """Refuse outputs that cannot be written, before any work is done.

    Each output must be a file name (not ``-``: no file output here goes to stdout) that the
    output policy accepts (:func:`psm_model._files.output_target`: a new or writable regular
    file in an existing, writable folder, or a symbolic link to one, or a character device or
    FIFO; a name the file system can hold), and must differ from the other outputs and from
    the inputs (compared as resolved paths).

    Args:
        outputs: ``(option, path)`` pairs, e.g. ``("-o", Path("a.csv"))``; a None path is skipped.
        inputs: ``(what, path)`` pairs of the files read; a None path (or ``-``) is skipped.

    Raises:
        OSError: naming the output path and the reason (see :func:`psm_model._files.output_target`).
        InputFileError: ``-`` given, or an output that is an input or another output.
    """
    seen: dict[str, str] = {}
    for what, path in inputs:
        if path is not None and os.fspath(path) != "-":
            seen.setdefault(os.path.realpath(path), what)
    for option, path in outputs:
        if path is None:
            continue
        if os.fspath(path) == "-":
            hint = "leave -o out to write to stdout" if option == "-o" else "this output cannot go to stdout"
            raise InputFileError("-", None, f"{option} needs a file name; {hint}")
        kind, target = output_target(path, option)
        if kind == "stream":  # a device or FIFO may take several outputs
            continue
        resolved = os.path.realpath(target)
        if resolved in seen:
            raise InputFileError(display_path(path), None, f"{option} names the same file as {seen[resolved]}")
        seen[resolved] = option


@contextlib.contextmanager
def readable_params(value):
    """The ``--params`` value as something the model loaders may read more than once.

    A shipped name or a regular file is returned as is. A pipe or FIFO (``--params <(cmd)``)
    can be read only once: it is read here (bounded, validated, errors naming it as given) and
    a private temporary copy of its bytes is yielded, removed afterwards.
    """
    text = os.fspath(value) if isinstance(value, (str, os.PathLike)) else value
    if text == "-":  # standard input, read once like any pipe
        text = "/dev/stdin"
    if not isinstance(text, str) or os.path.isfile(text) or not os.path.lexists(text):
        yield text if text == "/dev/stdin" else value
        return
    import tempfile

    from psm_model.description import params as parameter_sets

    payload, label = parameter_sets.read_input_bytes(text, "a parameter set", parameter_sets.MAX_PARAMS_BYTES)
    parameter_sets.parse_parameter_set(payload, text, label)
    with tempfile.TemporaryDirectory(prefix="psm-model-params-") as folder:
        copy = os.path.join(folder, "params.yaml")
        with open(copy, "wb") as handle:
            handle.write(payload)
        yield copy


def limits_warning(psm, q: np.ndarray, t: np.ndarray, lines, path, consequence: str) -> str | None:
    """A one-line warning when joint positions leave the joint limits, else None.

    Args:
        psm: the model (its ``lower_limits`` / ``upper_limits``).
        q: joint positions, (N, nq) [rad, m].
        t: sample times [s], (N,).
        lines: the 1-based input line of each sample, (N,), or None.
        path: the input file, named in the warning.
        consequence: what the command does anyway, e.g. ``"shown as given"``.
    """
    q = np.asarray(q, dtype=float)
    lower = np.asarray(psm.lower_limits) - LIMIT_TOLERANCE
    upper = np.asarray(psm.upper_limits) + LIMIT_TOLERANCE
    outside = ~((q >= lower) & (q <= upper))  # NaN counts as outside
    rows = np.flatnonzero(outside.any(axis=1))
    if not rows.size:
        return None
    k = int(rows[0])
    joint = int(np.flatnonzero(outside[k])[0])
    where = f"{path}:{int(lines[k])}" if lines is not None else f"{path}"
    return (f"{where}: {rows.size} of {len(q)} samples are outside the joint limits, the first at "
            f"t = {float(t[k]):g} s ({psm.joint_names[joint]} = {q[k, joint]:g}, limits "
            f"{psm.lower_limits[joint]:g} .. {psm.upper_limits[joint]:g}); {consequence}")


def first_non_finite(values: np.ndarray, t: np.ndarray, lines, path, what: str, names,
                     reason: str = "the input's joints or rates are too large") -> None:
    """Raise InputFileError naming the first input line and column where ``values`` is not finite.

    Args:
        values: (N, n) results computed from the input's samples.
        t: sample times [s], (N,).
        lines: the 1-based input line of each sample, or None.
        path: the input file.
        what: what the values are, e.g. ``"effort"``.
        names: the n column names.
        reason: the likely cause, named in the message.
    """
    bad = ~np.isfinite(np.asarray(values, dtype=float))
    if not bad.any():
        return
    k, j = (int(i) for i in np.argwhere(bad)[0])
    line = int(lines[k]) if lines is not None else None
    raise InputFileError(path, line, f"the {what} of {names[j]} at t = {float(t[k]):g} s is not finite ({reason})")


class Progress:
    """Progress on stderr: one ``\\r``-updated status line on a terminal, stage lines when piped.

    On a terminal every update replaces the status line. Piped (a log file, CI, ``2>&1 | tee``),
    each new stage gets one line of its own, a stage being the text before its first digit
    (``"simulating: 10%"`` and ``"simulating: 90%"`` are one stage), and a long stage one more
    line every ``piped_interval`` seconds, each marked ``<program>: progress: ...`` (as warnings
    are marked ``warning:``), so a reader or a script can tell them from messages; nothing is
    ever erased there. Piped, the updates of the
    first ``piped_delay`` seconds are not written: a quick run, or one that stops early on an
    error, leaves its one line alone.

    Args:
        program: prefix of every message (``"psm-ik"`` gives ``"psm-ik: ..."``), or None.
        enabled: False disables it (e.g. for short runs).
        stream: where to write (default ``sys.stderr``).
        min_interval: update the terminal line at most this often [s] (``force`` overrides).
        piped_interval: when piped, repeat a stage's line at most this often [s].
        piped_delay: when piped, write nothing for this long after the start [s].
    """

    def __init__(self, program: str | None = None, enabled: bool = True, stream=None, min_interval: float = 0.0,
                 piped_interval: float = 10.0, piped_delay: float = 1.0):
        self.stream = sys.stderr if stream is None else stream
        isatty = getattr(self.stream, "isatty", None)
        self.enabled = bool(enabled) and self.stream is not None
        self.terminal = self.enabled and callable(isatty) and bool(isatty())
        self.prefix = f"{program}: " if program else ""
        self.min_interval = min_interval
        self.piped_interval = piped_interval
        self._last_time = -float("inf")
        self._last_text: str | None = None
        self._last_stage: str | None = None
        self.piped_delay = piped_delay
        self._start = time.monotonic()

    def _write(self, text: str) -> None:
        try:
            self.stream.write(text)
            self.stream.flush()
        except (OSError, ValueError):  # stderr closed or full: progress is not worth failing for
            self.enabled = False

    def update(self, text: str, force: bool = False) -> None:
        """Show ``text`` on the status line (terminal) or as a stage line (piped)."""
        if not self.enabled or text == self._last_text:
            return
        now = time.monotonic()
        if not self.terminal:
            if now - self._start < self.piped_delay:  # a quick run (or an early error) stays quiet
                return
            stage = re.split(r"[0-9]", text, maxsplit=1)[0].rstrip()
            if stage == self._last_stage and now - self._last_time < self.piped_interval:
                return
            self._last_time, self._last_text, self._last_stage = now, text, stage
            self._write(f"{self.prefix}progress: {text}\n")
            return
        if not force and now - self._last_time < self.min_interval:
            return
        self._last_time, self._last_text = now, text
        self._write(f"\r{self.prefix}{text}\033[K")

    def line(self, text: str) -> None:
        """Write ``text`` as a line of its own (ending the status line first)."""
        if not self.enabled or (not self.terminal and time.monotonic() - self._start < self.piped_delay):
            return
        self.keep()
        self._last_stage = None
        self._write(f"{self.prefix}{text}\n" if self.terminal else f"{self.prefix}progress: {text}\n")

    def keep(self) -> None:
        """End the status line, leaving its text on the terminal."""
        if self.terminal and self._last_text is not None:
            self._write("\n")
            self._last_text = None

    def close(self) -> None:
        """Erase the status line (a terminal's; piped lines stay)."""
        if self.terminal and self._last_text is not None:
            self._write("\r\033[K")
            self._last_text = None
