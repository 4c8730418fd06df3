#!/usr/bin/env python
"""Measure the project's cross-checks again and print them as markdown (docs/validation.md).

Usage::

    python scripts/validation_report.py [--samples N] [--seed S] [--only PATTERN]
    python scripts/validation_report.py --write docs/validation.md
    python scripts/validation_report.py --check

The checks are the rows of :mod:`psm_model.validation` (each a quantity, its independent
reference, its tolerance and a measure); this script only runs them and formats them.
``--samples N`` (default 200) sets the random states per dynamics comparison (the IK uses
10 N poses per variant); the simulations do not depend on N. ``--only`` runs the checks whose
id matches a shell pattern (``"mimic.*"``). ``--write FILE`` also replaces the report block of
FILE (between its marker lines), atomically. ``--check`` measures nothing: it checks that
docs/validation.md lists exactly the registered checks (every column but the measured figure)
and exits 1 naming the first difference.

Output: the tables on stdout, then whether every figure is within its bound; progress on
stderr on a terminal only. Exit codes: 0 every figure within its bound (or, with ``--check``,
the page in step), 1 otherwise, 2 for a bad option.
"""

from __future__ import annotations

import logging
import platform
import sys
import time
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from psm_model import validation
from psm_model.cli import ArgumentParser, Progress, report_errors
from psm_model.io import write_text_atomically

PROGRAM = "validation_report.py"
DOCUMENT = Path(__file__).resolve().parents[1] / "docs" / "validation.md"
#: The optional references beside the repository that holds this script (an installed
#: psm_model's own folder says nothing about where the checkout is).
REFERENCE = Path(__file__).resolve().parents[2] / "shared" / "reference"


def get_argument_parser() -> ArgumentParser:
    parser = ArgumentParser(prog=PROGRAM, description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=200, metavar="N",
                        help="random states per dynamics comparison (IK: 10 N poses per variant; default 200)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the random states (default 0)")
    parser.add_argument("--only", default="*", metavar="PATTERN",
                        help="run only the checks whose id matches this shell pattern (default: all)")
    parser.add_argument("--reference", type=Path, metavar="DIR",
                        help=f"folder of the optional references (default: {REFERENCE}, ../shared/reference beside the "
                             "repository holding this script; absent: the rows that need it are skipped)")
    parser.add_argument("--write", type=Path, metavar="FILE", help="also write the report into FILE's report block")
    parser.add_argument("--check", nargs="?", const=DOCUMENT, type=Path, metavar="FILE",
                        help="measure nothing; check that FILE (default docs/validation.md) lists the checks")
    return parser


@report_errors(PROGRAM)
def main(argv=None) -> int:
    parser = get_argument_parser()
    args = parser.parse_args(argv)
    if args.samples < 1:
        parser.error(f"--samples must be >= 1, got {args.samples}")
    selected = validation.checks(args.only)
    if not selected:
        parser.error(f"--only {args.only!r} matches no check id (ids look like 'mimic.rnea')")
    if args.write is not None and args.only != "*":
        parser.error("--write needs every check (drop --only)")
    if args.check is not None:
        return check_document(args.check)
    if args.write is not None:
        document = args.write.read_text(encoding="utf-8")  # fails early: before any measuring
        try:
            validation.report.document_block(document)
        except ValueError as exc:
            parser.error(f"--write {args.write}: {exc}")
    logging.basicConfig(level=logging.WARNING, format="%(name)s: %(levelname)s: %(message)s")
    reference = args.reference if args.reference is not None else REFERENCE  # beside this checkout, not the install
    context = validation.Context(args.samples, args.seed, reference)
    progress = Progress(PROGRAM)
    started = time.perf_counter()
    results = []
    for k, item in enumerate(selected):
        progress.update(f"{k + 1}/{len(selected)} {item.id}")
        results.append(item.run(context))
    progress.close()
    skipped = [result for result in results if result.skipped]
    if skipped:  # said, not silent: the page would otherwise lose rows unnoticed
        print(f"{PROGRAM}: {len(skipped)} checks skipped ({skipped[0].skipped}; give --reference DIR)", file=sys.stderr)
    command = f"python scripts/validation_report.py --samples {args.samples} --seed {args.seed}" + (
        f" --only '{args.only}'" if args.only != "*" else "")
    header = (f"Command: `{command}`, {datetime.now(timezone.utc):%Y-%m-%d %H:%M} UTC, {platform.machine()} "
              f"{platform.system()}, Python {platform.python_version()}, pin {_version('pin')}, "
              f"numpy {np.__version__}; {len(results)} checks in {time.perf_counter() - started:.0f} s.")
    report = validation.markdown_report(results, header)
    sys.stdout.write(report)
    if args.write is not None:
        write_text_atomically(args.write, validation.update_document(document, report))
        print(f"{PROGRAM}: wrote the report into {args.write}", file=sys.stderr)
    return 0 if all(result.ok for result in results) else 1


def check_document(path: Path) -> int:
    """Exit 0 when the page lists exactly the registered checks, 1 naming the first difference."""
    problems = validation.document_problems(path.read_text(encoding="utf-8"), validation.checks())
    if problems:
        print(f"{PROGRAM}: {path} is out of step with psm_model.validation: {problems[0]}"
              f" (regenerate it: python scripts/validation_report.py --write {path})", file=sys.stderr)
        return 1
    print(f"{path} lists the {len(validation.checks())} checks of psm_model.validation")
    return 0


def _version(distribution: str) -> str:
    from importlib import metadata

    try:
        return metadata.version(distribution)
    except metadata.PackageNotFoundError:
        return "?"


if __name__ == "__main__":
    sys.exit(main())
