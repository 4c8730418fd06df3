"""The console scripts' entry points: stop signals handled first, then the command imported.

``psm-id = "psm_model.cli._launch:psm_id"`` and so on. Importing a command pulls in numpy,
scipy and Pinocchio (a second or more); the handlers of :mod:`psm_model.cli._signals` are
installed before that, so SIGTERM, SIGHUP or Ctrl-C during the imports stops the command with
its exit code and one line. Nothing here imports more than the standard library.
"""

from __future__ import annotations

import importlib
import os
import sys

from psm_model.cli._signals import CLOSED_AT_START, guard_standard_streams, stop_message, stop_on_signals


def launch(program: str, module: str, argv: list[str] | None = None) -> int:
    """Import ``module`` and run its ``main(argv)`` with the stop signals handled throughout.

    Args:
        program: the command's name, for the stop line (``"psm-id"``).
        module: the module that holds ``main`` (``"psm_model.cli.id"``).
        argv: the arguments (default ``sys.argv[1:]``).
    Returns:
        ``main``'s exit code; 130 on SIGINT and 128 + N on signal N before ``main`` took over;
        2 when started with stdout closed (every command writes its results or data there).
    """
    guard_standard_streams()
    if 1 in CLOSED_AT_START:  # refused before any work: what the command prints would be lost
        print(f"{program}: error: <stdout>: stdout is closed: {program} writes its results there; give -o FILE "
              "where it takes one, or redirect it (> FILE, > /dev/null)", file=sys.stderr)
        return 2
    try:
        with stop_on_signals():
            main = importlib.import_module(module).main
            return int(main(argv))
    except KeyboardInterrupt as exc:  # before main's own handling began, or after it ended
        text, code = stop_message(exc)
        try:
            print(f"{program}: {text}", file=sys.stderr)
        except (OSError, ValueError):
            pass
        return code


def psm_urdf() -> int:
    return launch("psm-urdf", "psm_model.cli.urdf")


def psm_mjcf() -> int:
    return launch("psm-mjcf", "psm_model.cli.mjcf")


def psm_ik() -> int:
    return launch("psm-ik", "psm_model.cli.ik")


def psm_id() -> int:
    return launch("psm-id", "psm_model.cli.id")


def psm_view() -> int:
    return launch("psm-view", "psm_model.cli.view")


def psm_identify() -> int:
    # the fits' matrices are small (about 125 columns): one BLAS thread, as more only spin and
    # multiply the CPU time; a value the user set is kept
    for name in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(name, "1")
    return launch("psm-identify", "psm_model.cli.identify")


def psm_wrench() -> int:
    return launch("psm-wrench", "psm_model.cli.wrench")


def psm_log() -> int:
    return launch("psm-log", "psm_model.cli.log")
