"""``psm-identify``: identify a real PSM's dynamics from joint logs, and check a parameter set.

- ``psm-identify fit LOG.csv [LOG.csv ...] -o SET.yaml``: fit the rigid-body and actuation
  parameters (physically consistent by default) and write them as a parameter set; the metric
  table of every training (and ``--validate``) log goes to stdout.
- ``psm-identify check SET LOG.csv``: the metric of a parameter set on a log.
- ``psm-identify excite -o EXCITATION.csv``: design an excitation trajectory to record
  (:mod:`psm_model.cli.identify_excite`).

Logs: ``t``, the seven joints and ``<joint>_effort`` columns (docs/identification.md). Input
errors give one line on stderr, exit 2, and write nothing.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from psm_model._files import OutputSet, display_path, figure_png
from psm_model.cli._mounting import gravity_options
from psm_model.cli.identify_export import add_export_parser, run_export
from psm_model.cli.identify_excite import add_excite_parser, run_excite
from psm_model.cli._common import (output_path,
    ArgumentParser,
    Progress,
    add_verbosity,
    check_outputs,
    configure_logging,
    finite_float,
    positive_float,
    readable_params,
    report_errors,
)
from psm_model.cli._refit import add_refit_parser, run_refit
from psm_model.constants import DEFAULT_GRAVITY, DEFAULT_TOOL
from psm_model.description.render import MODELS, TOOLS
from psm_model.cli._recording_options import add_recording_options, load_logs, recording_options

PROGRAM = "psm-identify"


def _name(text: str) -> str:
    if not text or len(text) > 100 or not text.isprintable() or any(c.isspace() or c in "/\\:'\"" for c in text):
        raise argparse.ArgumentTypeError(f"a set name must be a single word of at most 100 characters without "
                                         f"slashes or quotes: {text[:60]!r}")
    return text


def _source(text: str) -> str:
    """argparse type of ``--source``: one printable line of at most 500 characters, checked before the fit."""
    if not text.isprintable() or len(text) > 500:
        raise argparse.ArgumentTypeError("must be one printable line of at most 500 characters "
                                         f"(got {len(text):,} characters)")
    return text


def _fraction(text: str) -> float:
    value = finite_float(text)
    if not 0.0 < value < 1.0:
        raise argparse.ArgumentTypeError(f"must lie strictly between 0 and 1: {text!r}")
    return value


def _add_fit_parser(commands) -> None:
    """The ``fit`` sub-command's options: the training logs, the output set, the fit's method and
    its reports."""
    fit = commands.add_parser("fit", help="fit a parameter set to one or more logs",
                              description="Fit the rigid-body and actuation parameters to joint logs (t, the seven "
                                          "joints, <joint>_effort) and write them as a parameter set (YAML).")
    fit.add_argument("logs", type=Path, nargs="+", metavar="LOG.csv|REC",
                     help="training logs (or recordings: ROS bags, dVRK CSV exports, see psm-log)")
    fit.add_argument("-o", "--output", type=output_path, required=True, metavar="SET.yaml",
                     help="the parameter set to write (atomically)")
    fit.add_argument("--validate", type=Path, action="append", default=[], metavar="LOG.csv",
                     help="a log not fitted on, to report the metric on (repeatable)")
    fit.add_argument("--split", type=_fraction, default=None, metavar="F",
                     help="fit on the first fraction F of every log's processed samples only and report the rest, "
                          "never fitted on, in both metrics (4hz and wang2019) as validation")
    fit.add_argument("--model", choices=MODELS, default="simplified",
                     help="the variant whose dynamics are fitted; simplified (default): link 2 as one body turning "
                          "about the RCM; full: link 2 split over the parallelogram bars with fixed fractions")
    fit.add_argument("--tool", choices=TOOLS, default=DEFAULT_TOOL, help=f"the instrument (default: {DEFAULT_TOOL})")
    method = fit.add_mutually_exclusive_group()
    method.add_argument("--consistent", dest="consistent", action="store_true", default=True,
                        help="physically consistent fit: a semidefinite program (default)")
    method.add_argument("--unconstrained", dest="consistent", action="store_false",
                        help="weighted least squares only (the set is written only if it is physical)")
    fit.add_argument("--source", type=_source, metavar="TEXT",
                     help="where the logs come from (the arm, who recorded them), stored in the set's source field")
    fit.add_argument("--name", type=_name, metavar="NAME", help="the set's name (default: the output file's stem)")
    fit.add_argument("--ridge", type=positive_float, default=None, metavar="LAMBDA",
                     help="weight of the pull toward the prior for what the logs cannot see (default: 1e-6)")
    fit.add_argument("--smoothing", choices=("auto", "default"), default="auto",
                     help="the Coulomb terms' tanh smoothing per joint: auto (default) chooses it by validation "
                          "on a time split of the training logs; default uses psm_model.actuation's values")
    gravity_options(fit).add_argument("--gravity", nargs=3, type=finite_float, default=list(DEFAULT_GRAVITY),
                     metavar=("GX", "GY", "GZ"), help="gravity in rcm_link [m/s^2] (default: 0 0 -9.81)")
    fit.add_argument("--report", type=output_path, metavar="R.json", help="write the fit's details here (JSON)")
    fit.add_argument("--plot", type=output_path, metavar="P.png",
                     help="predicted vs measured efforts per joint on the first --validate log (else the first log)")
    add_recording_options(fit)
    add_verbosity(fit)


def _add_check_parser(commands) -> None:
    """The ``check`` sub-command's options: the set, the log, the variant and the metric's pipeline."""
    check = commands.add_parser("check", help="the metric of a parameter set on a log",
                                description="Predict a log's efforts with a parameter set (rigid bodies plus its "
                                            "actuation section) and print the metric.")
    check.add_argument("params", metavar="SET", help="a shipped set's name or a YAML file")
    check.add_argument("log", type=Path, metavar="LOG.csv|REC", help="the log (or a recording, see psm-log)")
    check.add_argument("--model", choices=MODELS, default=None,
                       help="the variant (default: the one the set was identified for, else full)")
    check.add_argument("--tool", choices=TOOLS, default=DEFAULT_TOOL, help=f"the instrument (default: {DEFAULT_TOOL})")
    gravity_options(check).add_argument("--gravity", nargs=3, type=finite_float, default=list(DEFAULT_GRAVITY),
                       metavar=("GX", "GY", "GZ"), help="gravity in rcm_link [m/s^2] (default: 0 0 -9.81)")
    check.add_argument("--metric", choices=("4hz", "wang2019"), default="4hz",
                       help="the signal pipeline (docs/identification.md): 4hz (default): 4 Hz zero-phase low-pass, "
                            "rates from q; wang2019: Wang et al.'s (17 Hz, the recorded velocity, 5-point difference)")
    check.add_argument("--plot", type=output_path, metavar="P.png", help="predicted vs measured efforts per joint")
    check.add_argument("--preprocessed", type=output_path, metavar="JOINTS.csv",
                       help="also write the log after the metric's preprocessing as a joints CSV (t, joints, "
                            "_vel, _acc), the input of psm-id")
    add_recording_options(check)
    add_verbosity(check)


def get_argument_parser() -> argparse.ArgumentParser:
    """The argument parser of ``psm-identify`` (sub-commands ``fit`` and ``check``)."""
    parser = ArgumentParser(
        prog=PROGRAM,
        description="Identify the dynamics (inertial parameters, friction, rotor inertia, springs, offsets) of a "
                    "real PSM from joint logs, and check a parameter set against a log with the metric of "
                    "docs/identification.md.",
        epilog="example: psm-identify fit log1.csv -o my_arm.yaml --validate log2.csv && "
               "psm-identify check my_arm.yaml log2.csv --plot check.png",
    )
    commands = parser.add_subparsers(dest="command", required=True, metavar="{fit,check,refit,export,excite}",
                                     parser_class=ArgumentParser)
    _add_fit_parser(commands)
    _add_check_parser(commands)
    add_refit_parser(commands)
    add_export_parser(commands)
    add_excite_parser(commands)
    return parser


def plot_prediction(processed, predicted: np.ndarray, coupling, title: str) -> bytes:
    """Measured (filtered) and predicted efforts per metric row, as PNG bytes."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from psm_model.identification.metric import METRIC_ROWS, to_metric_space

    measured = to_metric_space(processed.effort, coupling)
    model = to_metric_space(predicted, coupling)
    rows = len(METRIC_ROWS)
    figure = Figure(figsize=(9, 1.5 * rows + 0.8))
    FigureCanvasAgg(figure)
    figure.subplots_adjust(left=0.12, right=0.98, bottom=0.06, top=0.95, hspace=0.3)
    first = None
    for k, row in enumerate(METRIC_ROWS):
        axes = figure.add_subplot(rows, 1, k + 1, sharex=first)
        first = first or axes
        axes.plot(processed.t, measured[:, k], lw=1.0, color="k", label="measured (filtered)")
        axes.plot(processed.t, model[:, k], lw=1.0, color="tab:red", label="predicted")
        unit = "N" if row == "insertion" else "N m"
        axes.set_ylabel(f"{row.replace('_', ' ')}\n[{unit}]", fontsize="small")
        axes.grid(alpha=0.3)
        if k == 0:
            axes.set_title(title, fontsize="medium")
            axes.legend(fontsize="small", loc="upper right")
    figure.axes[-1].set_xlabel("t [s]")
    return figure_png(figure, dpi=90)


def _fit(args) -> int:
    from psm_model.identification import identify, parameter_set_document
    from psm_model.identification.estimate import DEFAULT_RIDGE, IdentificationError
    from psm_model.identification.export import parameter_set_text, physical_links
    from psm_model.identification.metric import preprocess
    from psm_model.identification.split import held_out_tables, time_split

    check_outputs([("-o", args.output), ("--report", args.report), ("--plot", args.plot)],
                  [(f"the log {p}", p) for p in list(args.logs) + list(args.validate)])
    options = recording_options(args)  # bad input: one error line, before any progress
    logs = [segment for p in args.logs for segment in load_logs(p, options)]
    validation = [segment for p in args.validate for segment in load_logs(p, options)]
    progress = Progress(PROGRAM)
    try:
        ridge = DEFAULT_RIDGE if args.ridge is None else args.ridge
        training = logs if args.split is None else [time_split(log, args.split)[0] for log in logs]
        fit = identify(training, model=args.model, tool=args.tool, consistent=args.consistent, ridge=ridge,
                       gravity=args.gravity, smoothing="auto" if args.smoothing == "auto" else None,
                       progress=lambda text: progress.update(text, force=True))
        progress.update("evaluating", force=True)
        tables = [] if args.split is None else held_out_tables(fit, logs, args.split)
        tables += held_out_tables(fit, validation, None)
    finally:
        progress.close()
    for table in fit.train:
        print(f"train {table.format()}")
    for table in tables:
        print(f"validation {table.format()}")
    name = args.name or args.output.stem
    status = f"{fit.estimate.method} fit ({fit.estimate.status}), {fit.base.rank} base parameters"
    if not args.consistent:
        try:
            physical_links(fit.theta)
        except IdentificationError as exc:
            print(f"{PROGRAM}: {status}; {exc}; nothing written", file=sys.stderr)
            return 1
    document = parameter_set_document(fit, name, tables)
    if args.source:
        document["source"] = f"{document['source']}; logs: {args.source}"
    text = parameter_set_text(document, args.output)
    with OutputSet() as outputs:  # every output staged first, then all committed together, or none
        outputs.add(args.output, text.encode("utf-8"), "-o")
        if args.report is not None:
            report = {"set": str(args.output), "document": document, "settings": fit.settings,
                      "base_parameters": fit.base.describe(),
                      "labels": list(fit.regressor.labels), "theta": [float(x) for x in fit.theta],
                      "weights": [float(x) for x in fit.estimate.weights],
                      "sigma": [float(x) for x in fit.estimate.sigma]}
            outputs.add(args.report, (json.dumps(report, indent=2, allow_nan=False) + "\n").encode("utf-8"),
                        "--report")
        if args.plot is not None:
            data = preprocess(validation[0] if validation else logs[0])
            outputs.add(args.plot, plot_prediction(data, fit.predict(data), fit.actuation.coupling,
                                                   f"{name} on {data.name} "
                                                   f"({'validation' if validation else 'training'})"), "--plot")
        outputs.commit()
    written = [display_path(p) for p in (args.output, args.report, args.plot) if p is not None]
    print(f"{PROGRAM}: {status}; wrote {', '.join(written)}")
    return 0


def _check(args) -> int:
    from psm_model.identification import check_parameter_set

    params_file = Path(args.params) if Path(args.params).is_file() else None
    check_outputs([("--plot", args.plot), ("--preprocessed", args.preprocessed)],
                  [("the log", args.log), ("the parameter set", params_file)])
    (log,) = load_logs(args.log, recording_options(args), single="psm-identify check")
    with readable_params(args.params) as params:  # a pipe is read once, into a private copy
        result = check_parameter_set(params, log, model=args.model, tool=args.tool, gravity=args.gravity,
                                     metric=args.metric)
    identified = result.parameter_set.identified_for
    if identified not in (None, result.model):
        print(f"{PROGRAM}: warning: {result.parameter_set.name!r} was identified for the {identified} variant; "
              f"with --model {result.model} its efforts are not the identified arm's", file=sys.stderr)
    print(result.table.format())
    print(f"{PROGRAM}: {result.parameter_set.name} ({result.model} model"
          f"{', with actuation' if result.parameter_set.actuation is not None else ', rigid bodies only'})")
    with OutputSet() as outputs:
        if args.preprocessed is not None:
            outputs.add(args.preprocessed, result.processed.joints_csv().encode("utf-8"), "--preprocessed")
        if args.plot is not None:
            coupling = result.parameter_set.actuation.coupling if result.parameter_set.actuation is not None else None
            outputs.add(args.plot, plot_prediction(result.processed, result.predicted, coupling,
                                                   f"{result.parameter_set.name} on {result.processed.name}"),
                        "--plot")
        outputs.commit()
    written = [display_path(p) for p in (args.preprocessed, args.plot) if p is not None]
    if written:
        print(f"{PROGRAM}: wrote {', '.join(written)}")
    return 0


@report_errors(PROGRAM)
def main(argv=None) -> int:
    """Run ``psm-identify``; returns the exit code."""
    args = get_argument_parser().parse_args(argv)
    configure_logging(args.verbose)
    if args.command == "refit":
        return run_refit(args)
    if args.command == "export":
        return run_export(args, PROGRAM)
    if args.command == "excite":
        return run_excite(args)
    return _fit(args) if args.command == "fit" else _check(args)
