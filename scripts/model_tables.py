#!/usr/bin/env python
"""Print the RBE501 report's S and M tables (sections 3.1.2 and 3.1.3), regenerated from the URDF.

Usage: ``python scripts/model_tables.py [--model full|simplified] [--tool 400006|420006] [--check]``.

Prints markdown (pasted into docs/model.md). The tables are computed by
:func:`psm_model.validation.screw_tables.tables` (see there for what they hold). ``--check``
prints nothing on success: it exits 1 when docs/model.md does not hold the tables of the
chosen variant, verbatim.
"""

from __future__ import annotations

import sys
from pathlib import Path

from psm_model import MODELS, TOOLS
from psm_model.cli import ArgumentParser, report_errors
from psm_model.validation.screw_tables import tables

PROGRAM = "model_tables.py"
DOCUMENT = Path(__file__).resolve().parents[1] / "docs" / "model.md"


def get_argument_parser() -> ArgumentParser:
    parser = ArgumentParser(prog=PROGRAM, description=__doc__.splitlines()[0])
    parser.add_argument("--model", choices=MODELS, default="full")
    parser.add_argument("--tool", choices=TOOLS, default="400006")
    parser.add_argument("--check", action="store_true", help="exit 1 when docs/model.md does not hold the tables")
    return parser


@report_errors(PROGRAM)
def main(argv=None) -> int:
    args = get_argument_parser().parse_args(argv)
    text = tables(args.model, args.tool)
    if args.check:
        if text.strip() not in DOCUMENT.read_text(encoding="utf-8"):
            print(f"{PROGRAM}: {DOCUMENT} does not hold the tables of {args.model}/{args.tool}; paste "
                  f"`python scripts/model_tables.py` output into it", file=sys.stderr)
            return 1
        return 0
    sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
