"""Command-line tools: one module per command, each with get_argument_parser() and main(argv).

The machinery the commands share is public here, for the repository's scripts too:
:class:`ArgumentParser` (usage errors as one line, exit code 2), :func:`report_errors` (library
errors as one line and an exit code, no traceback), :class:`Progress` (a status line on a
terminal, nothing when piped) and the argparse number types.
"""

from psm_model.cli._common import (
    EXIT_BAD_INPUT,
    ArgumentParser,
    Progress,
    finite_float,
    non_negative_float,
    positive_float,
    report_errors,
)

__all__ = [
    "EXIT_BAD_INPUT",
    "ArgumentParser",
    "Progress",
    "finite_float",
    "non_negative_float",
    "positive_float",
    "report_errors",
]
