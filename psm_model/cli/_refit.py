"""``psm-identify refit BASE REC.csv -o NEW.yaml``: a set's actuation terms refitted on a short
recording, its rigid bodies kept (:mod:`psm_model.identification.refit`).

``--first SECONDS`` fits on the recording's first seconds (after the 200-sample cut) and
reports the rest, never fitted on, in both metrics; without it the whole recording is fitted.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from psm_model._files import OutputSet, display_path
from psm_model.cli._common import (
    Progress,
    add_verbosity,
    check_outputs,
    finite_float,
    positive_float,
    readable_params,
)
from psm_model.constants import DEFAULT_GRAVITY
from psm_model.description.render import MODELS, TOOLS

PROGRAM = "psm-identify"


def add_refit_parser(commands) -> None:
    """The ``refit`` sub-command's arguments."""
    refit = commands.add_parser("refit", help="refit a set's actuation terms on a short recording",
                                description="Refit the actuation terms (friction, Dahl, offsets, springs, rotor "
                                            "inertia, counterbalance) of a parameter set on a recording, keeping "
                                            "its rigid bodies, and write the result as a new set (YAML).")
    refit.add_argument("base", metavar="BASE", help="the set to start from: a shipped name or a YAML file")
    refit.add_argument("log", type=Path, metavar="REC.csv", help="the recording (t, joints, _effort; _vel for wang2019)")
    refit.add_argument("-o", "--output", type=Path, required=True, metavar="NEW.yaml",
                       help="the parameter set to write (atomically)")
    refit.add_argument("--first", type=positive_float, default=None, metavar="SECONDS",
                       help="fit on the first SECONDS of the recording only and report the rest in both metrics")
    refit.add_argument("--validate", type=Path, action="append", default=[], metavar="LOG.csv",
                       help="a log not fitted on, to report the metric on (repeatable)")
    refit.add_argument("--name", metavar="NAME", help="the new set's name (default: the output file's stem)")
    refit.add_argument("--model", choices=MODELS, default=None,
                       help="the variant (default: the one the base set was identified for, else full)")
    refit.add_argument("--tool", choices=TOOLS, default="400006", help="the instrument (default: 400006)")
    refit.add_argument("--gravity", nargs=3, type=finite_float, default=list(DEFAULT_GRAVITY),
                       metavar=("GX", "GY", "GZ"), help="gravity in rcm_link [m/s^2] (default: 0 0 -9.81)")
    add_verbosity(refit)


def _fraction(log, seconds: float) -> float:
    from psm_model.errors import InputFileError
    from psm_model.identification.metric import DROP_SAMPLES

    duration = (len(log) - 2 * DROP_SAMPLES) / log.sample_rate
    if seconds >= duration:
        raise InputFileError(log.path, None, f"--first {seconds:g} s leaves nothing to test: the recording has "
                                             f"{duration:g} s after the cut")
    return seconds / duration


def run_refit(args: argparse.Namespace) -> int:
    """Run ``psm-identify refit``; returns the exit code."""
    from psm_model.description.parameter_files import load_parameter_set
    from psm_model.identification import read_log
    from psm_model.identification.export import parameter_set_text
    from psm_model.identification.metric import preprocess
    from psm_model.identification.refit import refit, refit_document
    from psm_model.identification.split import held_out_tables, time_split

    base_file = Path(args.base) if Path(args.base).is_file() else None
    check_outputs([("-o", args.output)], [("the log", args.log), ("the base set", base_file)]
                  + [(f"the log {p}", p) for p in args.validate])
    log = read_log(args.log)
    validation = [read_log(p) for p in args.validate]
    fraction = None if args.first is None else _fraction(log, args.first)
    with readable_params(args.base) as params:
        base = load_parameter_set(params)
        progress = Progress(PROGRAM)
        try:
            training = preprocess(log) if fraction is None else time_split(log, fraction)[0]
            result = refit(base, [training], model=args.model, tool=args.tool, gravity=args.gravity,
                           progress=lambda text: progress.update(text, force=True))
            progress.update("evaluating", force=True)
            tables = [] if fraction is None else held_out_tables(result, [log], fraction)
            tables += held_out_tables(result, validation, None)
        finally:
            progress.close()
        name = args.name or args.output.stem
        text = parameter_set_text(refit_document(result, name, tables), args.output)
    for table in result.train:
        print(f"train {table.format()}")
    for table in tables:
        print(f"validation {table.format()}")
    with OutputSet() as outputs:
        outputs.add(args.output, text.encode("utf-8"), "-o")
        outputs.commit()
    print(f"{PROGRAM}: actuation of {base.name} refitted ({result.model} model, rigid bodies kept); "
          f"wrote {display_path(args.output)}")
    return 0
