"""``psm-urdf``: write the PSM URDF for a model variant, tool and parameter set."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from psm_model.cli._meshes_option import meshes_value
from psm_model.cli._common import (output_path, write_stdout, ArgumentParser, add_model_options, add_verbosity,
                                   check_outputs, check_stdout, configure_logging, display_path, report_errors)
from psm_model.cli._params import model_default_from_set, say_parameter_set, variant_from_args
from psm_model.description.instruments import available_instruments, get_instrument
from psm_model.description.meshes import apply_meshes, locate_meshes
from psm_model._files import write_text_atomically
from psm_model.description.render import render_urdf

PROGRAM = "psm-urdf"


def get_argument_parser() -> argparse.ArgumentParser:
    """The argument parser of ``psm-urdf``."""
    parser = ArgumentParser(
        prog=PROGRAM,
        description="Render the da Vinci PSM xacro to a URDF (loads in Pinocchio with mimic=True, "
                    "yourdfpy, ROS tools). Writes to stdout unless -o is given.",
        epilog="examples: psm-urdf --model simplified --tool 420006 -o psm.urdf; psm-urdf --arm si --tool 420093; "
               "psm-urdf --list-tools",
    )
    add_model_options(parser)
    model_default_from_set(parser)
    parser.add_argument("--list-tools", action="store_true",
                        help="print the catalogued instruments (part, generation, wrist, name, tool file) and exit")
    parser.add_argument("--prefix", default="", metavar="P",
                        help="prefix for every link and joint name, e.g. PSM1_ (default: none)")
    parser.add_argument("--meshes", nargs="?", const="", default=None, type=meshes_value, metavar="DIR|package",
                        help="visuals from the dVRK's own meshes (dvrk_model's meshes folder): DIR writes file:// URIs "
                             "of that folder, 'package' writes package://dvrk_model/meshes/... URIs (for ROS tools); "
                             "alone, the folder is $DVRK_MODEL_MESHES or a dvrk_model package on ROS_PACKAGE_PATH / "
                             "AMENT_PREFIX_PATH (default: primitive shapes)")
    parser.add_argument("-o", "--output", type=output_path, metavar="FILE",
                        help="write the URDF here (atomically) instead of stdout")
    add_verbosity(parser)
    return parser


def _tool_list() -> str:
    """One line per catalogued instrument: part, generation, wrist, name, source file."""
    lines = []
    for part in available_instruments():
        instrument = get_instrument(part)
        wrist = "snake" if instrument.snake_like else "standard"
        lines.append(f"{part:<14} {instrument.generation:<8} {wrist:<9} {instrument.name} "
                     f"({instrument.source.rsplit('/', 1)[-1]})")
    return "\n".join(lines) + "\n"


@report_errors(PROGRAM)
def main(argv=None) -> int:
    """Run ``psm-urdf``; returns the exit code."""
    args = get_argument_parser().parse_args(argv)
    configure_logging(args.verbose)
    if args.list_tools:
        write_stdout(_tool_list())
        return 0
    params_file = Path(args.params) if Path(args.params).is_file() else None
    check_outputs([("-o", args.output)], [("the --params file", params_file)])
    if args.output is None:
        check_stdout("the URDF")
    meshes = None if args.meshes is None else locate_meshes(args.meshes or None)
    variant = variant_from_args(args)  # the set read once (a --params pipe too), its variant chosen
    text = render_urdf(variant)
    if meshes is not None:
        meshed = apply_meshes(text, meshes, prefix=args.prefix, document="the rendered URDF", tool=args.tool,
                              arm=args.arm)
        text = meshed.text
    if args.output is None:
        write_stdout(text)
        say_parameter_set(PROGRAM, variant.resolved_parameter_set(), variant.model)
    else:
        write_text_atomically(args.output, text, "-o")
        say_parameter_set(PROGRAM, variant.resolved_parameter_set(), variant.model)
        arm = f", arm={args.arm}" if args.arm != "classic" else ""
        print(f"{PROGRAM}: wrote {display_path(args.output)} (model={args.model}, tool={args.tool}, "
              f"params={display_path(args.params)}{arm})", file=sys.stderr)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
