"""Command-line tools: one module per command, each with get_argument_parser() and main(argv).

The machinery the commands share is public here, for the repository's scripts too:
:class:`ArgumentParser` (usage errors as one line, exit code 2), :func:`report_errors` (library
errors as one line and an exit code, no traceback), :class:`Progress` (a status line on a
terminal, stage lines when piped), the argparse number types and :func:`figure_png` (a
matplotlib figure as PNG bytes, for :func:`psm_model.io.write_bytes_atomically`).

The names are imported when first used, so that the console scripts' launcher
(:mod:`psm_model.cli._launch`) runs before numpy loads.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

_EXPORTS = {
    "figure_png": "psm_model._files",
    "EXIT_BAD_INPUT": "psm_model.cli._common",
    "ArgumentParser": "psm_model.cli._common",
    "Progress": "psm_model.cli._common",
    "finite_float": "psm_model.cli._common",
    "non_negative_float": "psm_model.cli._common",
    "positive_float": "psm_model.cli._common",
    "report_errors": "psm_model.cli._common",
}

if TYPE_CHECKING:
    from psm_model._files import figure_png
    from psm_model.cli._common import (EXIT_BAD_INPUT, ArgumentParser, Progress, finite_float, non_negative_float,
                                       positive_float, report_errors)


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'psm_model.cli' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *_EXPORTS])


__all__ = [
    "ArgumentParser",
    "EXIT_BAD_INPUT",
    "Progress",
    "figure_png",
    "finite_float",
    "non_negative_float",
    "positive_float",
    "report_errors",
]
