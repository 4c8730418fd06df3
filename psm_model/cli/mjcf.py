"""``psm-mjcf``: write the PSM as an MJCF (MuJoCo's XML), the parallelogram as joint equalities.

The file is written directly from the rendered URDF (every number round-trip), needs no mujoco
to write, and loads with ``mujoco.MjModel.from_xml_path``; with ``--meshes DIR`` its visuals are
the dVRK's own meshes, embedded inline. See docs/mujoco.md.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from psm_model._files import write_text_atomically
from psm_model.cli._mounting import gravity_options
from psm_model.cli._scene import add_scene_option, check_scene, write_scene
from psm_model.cli._meshes_option import meshes_value
from psm_model.cli._common import (output_path, write_stdout,
    ArgumentParser,
    add_model_options,
    add_verbosity,
    check_outputs,
    check_stdout,
    configure_logging,
    display_path,
    report_errors,
)
from psm_model.cli._types import bounded_float, span
from psm_model.cli._params import model_default_from_set, say_parameter_set, variant_from_args
from psm_model.constants import DEFAULT_GRAVITY, MAX_GRAVITY
from psm_model.description.meshes import PACKAGE_OPTION, locate_meshes
from psm_model.mjcf import DEFAULT_TIMESTEP, mjcf_text

PROGRAM = "psm-mjcf"
#: The shortest and longest --timestep [s]: below, a second of simulation is a million steps;
#: above, the 1 kHz controller's loop and the arm's fastest modes are not resolved.
TIMESTEP_RANGE = (1e-6, 0.1)


def get_argument_parser() -> argparse.ArgumentParser:
    """The argument parser of ``psm-mjcf``."""
    parser = ArgumentParser(
        prog=PROGRAM,
        description="Write the da Vinci PSM as an MJCF for MuJoCo: inertials copied exactly, the pitch "
                    "parallelogram as joint equalities, one motor per actuated joint, visuals that collide "
                    "with nothing, a home keyframe. Writes to stdout unless -o is given.",
        epilog="example: psm-mjcf -o psm.xml && python -m mujoco.viewer --mjcf psm.xml",
    )
    add_model_options(parser)
    model_default_from_set(parser)
    parser.add_argument("--prefix", default="", metavar="P",
                        help="prefix for every body, joint and site name, e.g. PSM1_ (default: none)")
    gravity_options(parser).add_argument("--gravity", nargs=3, type=bounded_float(-MAX_GRAVITY, MAX_GRAVITY, " m/s^2"),
                        default=list(DEFAULT_GRAVITY), metavar=("GX", "GY", "GZ"),
                        help=f"gravity in rcm_link [m/s^2], each {span((-MAX_GRAVITY, MAX_GRAVITY))} and its norm "
                             "at most that (default: 0 0 -9.81)")
    parser.add_argument("--timestep", type=bounded_float(*TIMESTEP_RANGE, " s"), default=DEFAULT_TIMESTEP,
                        metavar="S", help=f"simulation step written into <option> [s], {span(TIMESTEP_RANGE, 's')}; "
                                          "the parallelogram constraints' time constant is twice it "
                                          f"(default: {DEFAULT_TIMESTEP:g})")
    parser.add_argument("--meshes", nargs="?", const="", default=None, type=meshes_value, metavar="DIR",
                        help="visuals from the dVRK's own meshes (dvrk_model's meshes folder), converted and embedded "
                             "in the MJCF (one self-contained file); alone, the folder is $DVRK_MODEL_MESHES or a "
                             "dvrk_model package on ROS_PACKAGE_PATH / AMENT_PREFIX_PATH (default: primitive shapes)")
    parser.add_argument("-o", "--output", type=output_path, metavar="FILE",
                        help="write the MJCF here (atomically) instead of stdout")
    add_scene_option(parser)
    add_verbosity(parser)
    return parser


@report_errors(PROGRAM)
def main(argv=None) -> int:
    """Run ``psm-mjcf``; returns the exit code."""
    parser = get_argument_parser()
    args = parser.parse_args(argv)
    configure_logging(args.verbose)
    if args.meshes == PACKAGE_OPTION:
        parser.error("--meshes package: package:// URIs mean nothing to MuJoCo, which resolves no ROS packages "
                     "(psm-mjcf embeds the meshes): give the meshes folder, --meshes DIR")
    check_scene(parser, args)
    params_file = Path(args.params) if Path(args.params).is_file() else None
    check_outputs([("-o", args.output)], [("the --params file", params_file)])
    if args.output is None and args.scene is None:
        check_stdout("the MJCF")
    meshes = None if args.meshes is None else locate_meshes(args.meshes or None, need_folder=True)
    variant = variant_from_args(args)  # the set read once (a --params pipe too), its variant chosen
    text = mjcf_text(variant, meshes=meshes, timestep=args.timestep)
    if args.scene is not None:
        return write_scene(args, text, meshes, PROGRAM)
    if args.output is None:
        write_stdout(text)
        say_parameter_set(PROGRAM, variant.resolved_parameter_set(), variant.model)
    else:
        write_text_atomically(args.output, text, "-o")
        say_parameter_set(PROGRAM, variant.resolved_parameter_set(), variant.model)
        arm = f", arm={args.arm}" if args.arm != "classic" else ""
        where = f", meshes={display_path(meshes.folder)}" if meshes is not None and meshes.folder is not None else ""
        print(f"{PROGRAM}: wrote {display_path(args.output)} (model={args.model}, tool={args.tool}, "
              f"params={display_path(args.params)}{arm}{where})", file=sys.stderr)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
