"""Command-line tools: one module per command, each with get_argument_parser() and main(argv).

The machinery the commands share is public here, for the repository's scripts too:
:class:`ArgumentParser` (usage errors as one line, exit code 2), :func:`report_errors` (library
errors as one line and an exit code, no traceback), :class:`Progress` (a status line on a
terminal, nothing when piped), the argparse number types and :func:`figure_png` (a matplotlib
figure as PNG bytes, for :func:`psm_model.io.write_bytes_atomically`).
"""

from psm_model._files import figure_png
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
    "figure_png",
    "finite_float",
    "non_negative_float",
    "positive_float",
    "report_errors",
]
