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

Each concern has its module, and every name is importable from here too: the argument types in
:mod:`psm_model.cli._types`, the output and stream policy in :mod:`psm_model.cli._outputs`,
progress in :mod:`psm_model.cli._progress`, error reporting (exit codes, warnings, logging) in
:mod:`psm_model.cli._reporting`; the parser, the model options and the input checks here.
"""

from __future__ import annotations

import argparse
import os
import re
import sys

import numpy as np

from psm_model._files import (_LIVE_TEMPORARIES, MAX_INPUT_BYTES, OutputSet, check_input_file,  # noqa: F401
                              display_path, escape_text, output_target, shorten, write_stdout)
from psm_model.description.params import MAX_PARAMS_BYTES, available_parameter_sets  # noqa: F401
from psm_model.description.render import ARMS, MODELS, TOOLS  # noqa: F401
from psm_model.cli._outputs import check_outputs, check_stdout, readable_params  # noqa: F401
from psm_model.cli._progress import Progress  # noqa: F401
from psm_model.cli._reporting import (_PROGRAM, EXIT_BAD_INPUT, EXIT_OK, EXIT_UNREACHABLE,  # noqa: F401
                                      _CommandFormatter, configure_logging, report_errors, warn)
from psm_model.cli._types import (bounded_float, bounded_int, finite_float, non_negative_float,  # noqa: F401
                                  output_path, positive_float, tool_part)
from psm_model.constants import DEFAULT_ARM, DEFAULT_MODEL, DEFAULT_PARAMETER_SET, DEFAULT_TOOL
from psm_model.errors import InputFileError, PsmModelError
from psm_model.io import MAX_COLUMNS, MAX_ROWS  # noqa: F401

#: Joint positions this far [rad, m] outside the joint limits still count as inside them.
LIMIT_TOLERANCE = 1e-9


#: The most threads a command starts (also at most 4 per CPU).
MAX_THREADS = 64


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


def max_threads() -> int:
    """The most threads a command may start: 4 per CPU, at most :data:`MAX_THREADS`."""
    return max(1, min(MAX_THREADS, 4 * (os.cpu_count() or 1)))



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
