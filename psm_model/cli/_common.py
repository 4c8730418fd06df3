"""What every command shares: model options, error reporting and exit codes.

Exit codes: 0 success; 2 bad input or options (one line on stderr, no traceback, no output
file); 3 unreachable targets (psm-ik).
"""

from __future__ import annotations

import argparse
import functools
import logging
import sys

from psm_model.description.params import available_parameter_sets
from psm_model.description.render import MODELS, TOOLS
from psm_model.errors import PsmModelError, UnreachableError

EXIT_OK = 0
EXIT_BAD_INPUT = 2
EXIT_UNREACHABLE = 3


class ArgumentParser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line on stderr (exit code 2), no usage block."""

    def error(self, message: str):
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def add_model_options(parser: argparse.ArgumentParser, params: bool = True) -> None:
    """Add --model, --tool and (optionally) --params to a parser."""
    group = parser.add_argument_group("model")
    group.add_argument("--model", choices=MODELS, default="full",
                       help="full: parallelogram as mimic joints; simplified: the report's serial chain (default: full)")
    group.add_argument("--tool", choices=TOOLS, default="400006",
                       help="instrument: 400006 Large Needle Driver, 420006 LND Si (default: 400006)")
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
    """Decorate ``main(argv)``: turn psm-model errors into one line on stderr and an exit code."""

    def decorate(function):
        @functools.wraps(function)
        def wrapper(argv=None) -> int:
            try:
                return function(argv)
            except UnreachableError as exc:
                print(f"{program}: error: {exc}", file=sys.stderr)
                return EXIT_UNREACHABLE
            except PsmModelError as exc:
                print(f"{program}: error: {exc}", file=sys.stderr)
                return EXIT_BAD_INPUT
            except OSError as exc:
                target = f": {exc.filename}" if exc.filename else ""
                print(f"{program}: error: {exc.strerror or exc}{target}", file=sys.stderr)
                return EXIT_BAD_INPUT
            except KeyboardInterrupt:
                print(f"{program}: interrupted", file=sys.stderr)
                return 130

        return wrapper

    return decorate
