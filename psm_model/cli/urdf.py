"""``psm-urdf``: write the PSM URDF for a model variant, tool and parameter set."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from psm_model.cli._common import (ArgumentParser, add_model_options, add_verbosity, check_outputs,
                                   check_stdout, configure_logging, display_path, report_errors)
from psm_model.description.render import render_urdf, write_atomically

PROGRAM = "psm-urdf"


def get_argument_parser() -> argparse.ArgumentParser:
    """The argument parser of ``psm-urdf``."""
    parser = ArgumentParser(
        prog=PROGRAM,
        description="Render the da Vinci PSM xacro to a URDF (loads in Pinocchio with mimic=True, "
                    "yourdfpy, ROS tools). Writes to stdout unless -o is given.",
        epilog="example: psm-urdf --model simplified --tool 420006 -o psm.urdf",
    )
    add_model_options(parser)
    parser.add_argument("--prefix", default="", metavar="P",
                        help="prefix for every link and joint name, e.g. PSM1_ (default: none)")
    parser.add_argument("-o", "--output", type=Path, metavar="FILE",
                        help="write the URDF here (atomically) instead of stdout")
    add_verbosity(parser)
    return parser


@report_errors(PROGRAM)
def main(argv=None) -> int:
    """Run ``psm-urdf``; returns the exit code."""
    args = get_argument_parser().parse_args(argv)
    configure_logging(args.verbose)
    params_file = Path(args.params) if Path(args.params).is_file() else None
    check_outputs([("-o", args.output)], [("the --params file", params_file)])
    if args.output is None:
        check_stdout("the URDF")
    text = render_urdf(model=args.model, tool=args.tool, prefix=args.prefix, params=args.params)
    if args.output is None:
        sys.stdout.write(text)
    else:
        write_atomically(args.output, text, "-o")
        print(f"{PROGRAM}: wrote {display_path(args.output)} (model={args.model}, tool={args.tool}, "
              f"params={display_path(args.params)})", file=sys.stderr)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
