"""What every command shares: model options, error reporting, exit codes, output checks, progress.

Exit codes: 0 success; 2 bad input or options (one line on stderr, no traceback, no output
file); 3 unreachable targets (psm-ik).
"""

from __future__ import annotations

import argparse
import functools
import math
import logging
import os
import sys
import time
from pathlib import Path

import numpy as np

from psm_model.description.params import available_parameter_sets
from psm_model.description.render import ARMS, MODELS, TOOLS
from psm_model.errors import InputFileError, PsmModelError, UnreachableError

EXIT_OK = 0
EXIT_BAD_INPUT = 2
EXIT_UNREACHABLE = 3
#: Joint positions this far [rad, m] outside the joint limits still count as inside them.
LIMIT_TOLERANCE = 1e-9


class ArgumentParser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line on stderr (exit code 2), no usage block."""

    def error(self, message: str):
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def finite_float(text: str) -> float:
    """argparse type: a finite number."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"not finite: {text!r}")
    return value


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


def tool_part(text: str) -> str:
    """argparse type: a catalogued instrument part (the error lists the valid ones)."""
    if text not in TOOLS:
        raise argparse.ArgumentTypeError(f"unknown tool {text!r}; valid choices: {', '.join(TOOLS)}")
    return text


def add_model_options(parser: argparse.ArgumentParser, params: bool = True) -> None:
    """Add --model, --tool, --arm and (optionally) --params to a parser."""
    group = parser.add_argument_group("model")
    group.add_argument("--model", choices=MODELS, default="full",
                       help="full: parallelogram as mimic joints; simplified: the report's serial chain (default: full)")
    group.add_argument("--tool", type=tool_part, default="400006", metavar="PART",
                       help="instrument part number, any of the dVRK catalogue (psm-urdf --list-tools; "
                            "default: 400006, Large Needle Driver)")
    group.add_argument("--arm", choices=ARMS, default="classic",
                       help="classic: the Classic PSM; si: the PSM Si (its insertion offset and limits) "
                            "(default: classic)")
    if params:
        try:
            names = ", ".join(available_parameter_sets())
        except PsmModelError:  # pragma: no cover - broken install
            names = "rbe501"
        group.add_argument("--params", default="rbe501", metavar="NAME|PATH",
                           help=f"inertial parameter set: a shipped name ({names}) or a YAML file (default: rbe501)")


def add_verbosity(parser: argparse.ArgumentParser) -> None:
    """Add -v/--verbose (repeatable) for library log messages on stderr."""
    parser.add_argument("-v", "--verbose", action="count", default=0,
                        help="log library messages to stderr (-v info, -vv debug)")


def configure_logging(verbose: int) -> None:
    """Send library log messages to stderr at the chosen level (warnings always)."""
    level = logging.WARNING if verbose <= 0 else logging.INFO if verbose == 1 else logging.DEBUG
    logging.basicConfig(level=level, format="%(name)s: %(levelname)s: %(message)s", stream=sys.stderr)


def report_errors(program: str):
    """Decorate ``main(argv)``: turn errors into one line on stderr and an exit code.

    The command runs under ``np.errstate(all="ignore")``: numpy's floating-point warnings
    (overflow on absurd inputs) are not printed; commands check their results for finiteness
    instead.
    """

    def decorate(function):
        @functools.wraps(function)
        def wrapper(argv=None) -> int:
            try:
                with np.errstate(all="ignore"):
                    return function(argv)
            except UnreachableError as exc:
                print(f"{program}: error: {exc}", file=sys.stderr)
                return EXIT_UNREACHABLE
            except PsmModelError as exc:
                print(f"{program}: error: {exc}", file=sys.stderr)
                return EXIT_BAD_INPUT
            except OSError as exc:
                where = f"{exc.filename}: " if exc.filename else ""
                print(f"{program}: error: {where}{exc.strerror or exc}", file=sys.stderr)
                return EXIT_BAD_INPUT
            except MemoryError:
                print(f"{program}: error: out of memory (try a smaller input, fewer samples or frames)",
                      file=sys.stderr)
                return EXIT_BAD_INPUT
            except KeyboardInterrupt:
                print(f"{program}: interrupted", file=sys.stderr)
                return 130

        return wrapper

    return decorate


def check_outputs(outputs, inputs=()) -> None:
    """Refuse output files that cannot be written, before any work is done.

    Each output must be a file name (not ``-``: no file output here goes to stdout) in an
    existing, writable folder, must not be a directory, and must differ from the other outputs
    and from the inputs (compared as resolved paths).

    Args:
        outputs: ``(option, path)`` pairs, e.g. ``("-o", Path("a.csv"))``; a None path is skipped.
        inputs: ``(what, path)`` pairs of the files read; a None path is skipped.

    Raises:
        InputFileError: naming the output path and the reason.
    """
    seen: dict[Path, str] = {}
    for what, path in inputs:
        if path is not None:
            seen.setdefault(Path(path).resolve(), what)
    for option, path in outputs:
        if path is None:
            continue
        path = Path(path)
        if str(path) == "-":
            hint = "leave -o out to write to stdout" if option == "-o" else "this output cannot go to stdout"
            raise InputFileError(path, None, f"{option} needs a file name; {hint}")
        if path.is_dir():
            raise InputFileError(path, None, f"cannot write {option}: is a directory")
        folder = path.parent
        if not folder.exists():
            raise InputFileError(path, None, f"cannot write {option}: no such folder {str(folder)!r}")
        if not folder.is_dir():
            raise InputFileError(path, None, f"cannot write {option}: {str(folder)!r} is not a folder")
        if not os.access(folder, os.W_OK | os.X_OK):
            raise InputFileError(path, None, f"cannot write {option}: folder {str(folder)!r} is not writable")
        resolved = path.resolve()
        if resolved in seen:
            raise InputFileError(path, None, f"{option} names the same file as {seen[resolved]}")
        seen[resolved] = option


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
    """One ``\\r``-updated status line on stderr when it is a terminal; nothing when piped.

    Args:
        program: prefix of every message (``"psm-ik"`` gives ``"psm-ik: ..."``), or None.
        enabled: False disables it even on a terminal (e.g. for short runs).
        stream: where to write (default ``sys.stderr``); only a terminal gets output.
        min_interval: update the line at most this often [s] (``force`` overrides).
    """

    def __init__(self, program: str | None = None, enabled: bool = True, stream=None, min_interval: float = 0.0):
        self.stream = sys.stderr if stream is None else stream
        isatty = getattr(self.stream, "isatty", None)
        self.enabled = bool(enabled) and callable(isatty) and bool(isatty())
        self.prefix = f"{program}: " if program else ""
        self.min_interval = min_interval
        self._last_time = -float("inf")
        self._last_text = None

    def update(self, text: str, force: bool = False) -> None:
        """Show ``text`` on the status line, replacing what was there."""
        if not self.enabled or text == self._last_text:
            return
        now = time.monotonic()
        if not force and now - self._last_time < self.min_interval:
            return
        self._last_time, self._last_text = now, text
        self.stream.write(f"\r{self.prefix}{text}\033[K")
        self.stream.flush()

    def line(self, text: str) -> None:
        """Write ``text`` as a line of its own (ending the status line first)."""
        if not self.enabled:
            return
        self.keep()
        self.stream.write(f"{self.prefix}{text}\n")
        self.stream.flush()

    def keep(self) -> None:
        """End the status line, leaving its text on the terminal."""
        if self.enabled and self._last_text is not None:
            self.stream.write("\n")
            self.stream.flush()
            self._last_text = None

    def close(self) -> None:
        """Erase the status line."""
        if self.enabled and self._last_text is not None:
            self.stream.write("\r\033[K")
            self.stream.flush()
            self._last_text = None
