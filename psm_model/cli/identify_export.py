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
from psm_model.cli._common import output_path, add_verbosity, check_outputs, finite_float, readable_params
from psm_model.cli._outputs import write_stdout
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
    from psm_model.description.parameter_files import load_parameter_set
    from psm_model.identification.saw_export import export_gravity_file

    params_file = Path(args.params) if Path(args.params).is_file() else None
    check_outputs([("-o", args.output)], [("the parameter set", params_file)])
    with readable_params(args.params) as params:
        first = load_parameter_set(params, model=args.model or "full", tool=args.tool, arm=args.arm)
        model = args.model or first.identified_for or "full"
        parameter_set = load_parameter_set(params, model=model, tool=args.tool, arm=args.arm)
        psm = load_model(model, tool=args.tool, params=params, arm=args.arm)
    description = f"the parameter set {parameter_set.name!r} ({model} model, {args.arm} arm, tool {args.tool})"
    result = export_gravity_file(psm, parameter_set, args.output.name, args.mounting_pitch, description)
    with OutputSet() as outputs:
        outputs.add(args.output, result.text.encode("utf-8"), "-o")
        write_stdout(result.configuration + "\n")  # the lines to paste; a stdout that fails commits nothing
        outputs.commit()
    print(f"{program}: wrote {display_path(args.output)}: the controller's yaw, pitch, insertion gravity efforts "
          f"equal psm-model's to {result.residual:.1e} N m (instrument joints at 0; moved: "
          f"{result.instrument_residual:.1e} N m)", file=sys.stderr)
    return 0
