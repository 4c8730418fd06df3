"""``psm-identify export SET --saw-gc -o FILE.json``: a parameter set as the dVRK controller's
gravity file, and the arm-configuration lines to paste (registered by :mod:`psm_model.cli.identify`).

The logic is :func:`psm_model.identification.saw_export.export_gravity_file`; this module only
parses, loads and writes (atomically, nothing on error).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from psm_model._files import OutputSet, display_path
from psm_model.cli._common import output_path, add_verbosity, check_outputs, finite_float
from psm_model.cli._params import variant_from_args
from psm_model.description.render import ARMS, MODELS, TOOLS


def add_export_parser(commands) -> argparse.ArgumentParser:
    """Add the ``export`` sub-command to ``psm-identify``'s sub-parsers."""
    export = commands.add_parser(
        "export", help="write a parameter set as the dVRK controller's gravity file",
        description="Write a parameter set as the dVRK controller's gravity-compensation file (kinematic_gc: 7 "
                    "modified-DH rows with masses and centres of mass) whose yaw, pitch and insertion efforts, "
                    "computed as the controller computes them, equal psm-model's gravity torques at any "
                    "mounting pitch; print the arm-configuration lines to paste.")
    export.add_argument("params", metavar="SET", help="a shipped set's name, a YAML set or a gravity file (.json)")
    export.add_argument("--saw-gc", action="store_true", required=True,
                        help="the controller's gravity file format (sawIntuitiveResearchKit share/kinematic)")
    export.add_argument("-o", "--output", type=output_path, required=True, metavar="FILE.json", help="the file to write")
    export.add_argument("--arm", choices=ARMS, default="classic", help="the arm (default: classic)")
    export.add_argument("--model", choices=MODELS, default=None,
                        help="the variant whose gravity is exported (default: the one the set was identified "
                             "for, else full)")
    export.add_argument("--tool", choices=TOOLS, default="400006", help="the instrument (default: 400006)")
    export.add_argument("--mounting-pitch", type=finite_float, default=0.0, metavar="RAD",
                        help="the arm's mounting pitch for the printed configuration line [rad] (default: 0; "
                             "the file holds at every pitch)")
    add_verbosity(export)
    return export


def run_export(args, program: str) -> int:
    """Run ``psm-identify export``; returns the exit code."""
    from psm_model.backends import load_model
    from psm_model.identification.saw_export import export_gravity_file

    params_file = Path(args.params) if Path(args.params).is_file() else None
    check_outputs([("-o", args.output)], [("the parameter set", params_file)])
    variant = variant_from_args(args)  # the set read once; --model defaults to the set's variant
    parameter_set = variant.resolved_parameter_set()
    psm = load_model(variant)
    description = f"the parameter set {parameter_set.name!r} ({variant.model} model, {args.arm} arm, tool {args.tool})"
    result = export_gravity_file(psm, parameter_set, args.output.name, args.mounting_pitch, description)
    with OutputSet() as outputs:
        outputs.add(args.output, result.text.encode("utf-8"), "-o")
        outputs.add_stdout(result.configuration + "\n")  # the lines to paste: stdout fails, no file
        outputs.commit()
    print(f"{program}: wrote {display_path(args.output)}: the controller's yaw, pitch, insertion gravity efforts "
          f"equal psm-model's to {result.residual:.1e} N m (instrument joints at 0; moved: "
          f"{result.instrument_residual:.1e} N m)", file=sys.stderr)
    return 0
