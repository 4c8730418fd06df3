"""``psm-wrench``: sensorless tip wrench, contact and payload from a recording's joint efforts.

- ``psm-wrench estimate REC [-o wrench.csv] [--bands bands.yaml] [--plot PNG]``: the causal
  wrench at a frame, one row per input sample: ``t, fx, fy, fz, tx, ty, tz`` (N, N m; rcm_link
  axes), ``grip`` (N m), ``sigma_min``, ``observable`` and ``contact`` (1/0; 0 without
  ``--bands``); a summary line (rms per axis, peak);
- ``psm-wrench calibrate REC -o bands.yaml``: contact bands from a free-space recording;
- ``psm-wrench payload REC --link LINK --at X Y Z [--json FILE]``: a point mass's mass.

REC: a joints CSV with ``t``, the seven joints and ``<joint>_effort`` columns (docs/wrench.md),
or any recording ``psm-log`` reads (a ROS bag, a dVRK CSV export), with its options.
Input errors give one line on stderr, exit 2, and write nothing.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from psm_model._files import OutputSet, display_path, figure_png
from psm_model.cli._common import (output_path, ArgumentParser, add_model_options, add_verbosity, check_outputs,
                                   configure_logging, report_errors)
from psm_model.cli._mounting import gravity_options
from psm_model.cli._params import model_default_from_set, variant_from_args
from psm_model.cli._recording_options import add_recording_options, recording_options
from psm_model.cli._types import bounded_float, span
from psm_model.constants import DEFAULT_GRAVITY, MAX_GRAVITY
from psm_model.wrench.bounds import CUTOFF_RANGE, GAIN_RANGE, POINT_LIMIT

PROGRAM = "psm-wrench"
COLUMNS = ("t", "fx", "fy", "fz", "tx", "ty", "tz", "grip", "sigma_min", "observable", "contact")


def _common(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("recording", type=Path, metavar="REC", help="recording: a joints CSV (t, the joints, "
                        "<joint>_effort columns), a ROS bag or a dVRK CSV export")
    add_model_options(parser)
    add_recording_options(parser)
    model_default_from_set(parser)
    gravity_options(parser).add_argument("--gravity", nargs=3, type=bounded_float(-MAX_GRAVITY, MAX_GRAVITY, " m/s^2"),
                        default=list(DEFAULT_GRAVITY), metavar=("GX", "GY", "GZ"),
                        help=f"gravity in rcm_link [m/s^2], each {span((-MAX_GRAVITY, MAX_GRAVITY))} "
                             "(default: 0 0 -9.81)")
    add_verbosity(parser)


def get_argument_parser() -> argparse.ArgumentParser:
    """The argument parser of ``psm-wrench`` (sub-commands estimate, calibrate, payload)."""
    from psm_model.wrench.contact import DEFAULT_DETECT
    from psm_model.wrench.mapping import DEFAULT_FRAME, WRENCH_AXES
    from psm_model.wrench.observer import DEFAULT_GAIN
    from psm_model.wrench.residual import DEFAULT_CUTOFF_HZ

    parser = ArgumentParser(prog=PROGRAM, description="Sensorless wrench at the instrument, contact detection and "
                            "payload mass from joint efforts and a parameter set (rigid bodies plus actuation).",
                            epilog="example: psm-wrench calibrate free.csv -o bands.yaml && "
                                   "psm-wrench estimate run.csv --bands bands.yaml -o wrench.csv")
    commands = parser.add_subparsers(dest="command", required=True, metavar="{estimate,calibrate,payload}",
                                     parser_class=ArgumentParser)
    for name, text in (("estimate", "the causal wrench along a recording"),
                       ("calibrate", "contact bands from a free-space recording")):
        sub = commands.add_parser(name, help=text, description=text)
        _common(sub)
        sub.add_argument("--frame", default=DEFAULT_FRAME, help=f"where the wrench acts (default: {DEFAULT_FRAME})")
        sub.add_argument("--method", choices=("observer", "residual"), default="observer",
                         help="observer: generalized momentum (default); residual: direct, causal low-pass")
        sub.add_argument("--gain", type=bounded_float(*GAIN_RANGE, " 1/s"), default=DEFAULT_GAIN, metavar="K",
                         help=f"observer bandwidth [1/s], {span(GAIN_RANGE, '1/s')} and below pi x the "
                              f"recording's rate (default: {DEFAULT_GAIN:g})")
        sub.add_argument("--cutoff", type=bounded_float(*CUTOFF_RANGE, " Hz"), default=DEFAULT_CUTOFF_HZ,
                         metavar="HZ", help=f"residual low-pass cut-off [Hz], {span(CUTOFF_RANGE, 'Hz')} and below "
                                            f"half the recording's rate (default: {DEFAULT_CUTOFF_HZ:g})")
        if name == "estimate":
            sub.add_argument("-o", "--output", type=output_path, metavar="FILE", help="the wrench CSV (default: stdout)")
            sub.add_argument("--bands", type=Path, metavar="BANDS.yaml", help="contact bands (psm-wrench calibrate)")
            sub.add_argument("--plot", type=output_path, metavar="PNG", help="plot the forces and contact over time")
        else:
            sub.add_argument("-o", "--output", type=output_path, required=True, metavar="BANDS.yaml", help="the bands (YAML)")
            sub.add_argument("--detect", nargs="+", choices=WRENCH_AXES, default=list(DEFAULT_DETECT), metavar="AXIS",
                             help=f"the axes contact is judged on, of {', '.join(WRENCH_AXES)} "
                                  f"(default: {' '.join(DEFAULT_DETECT)})")
            sub.add_argument("--no-correction", action="store_true",
                             help="fit no free-space correction of the residual (gravity and friction error)")
    pay = commands.add_parser("payload", help="the mass of a point load on a link",
                              description="The mass of a point load on LINK at X Y Z (rcm_link, arm at q = 0, [m]).")
    _common(pay)
    pay.add_argument("--link", required=True, help="the link carrying the load (e.g. pitch_link)")
    pay.add_argument("--at", nargs=3, type=bounded_float(-POINT_LIMIT, POINT_LIMIT, " m"), required=True,
                     metavar=("X", "Y", "Z"), help="the load's point in rcm_link with the arm at q = 0 [m], each "
                                                   f"coordinate {span((-POINT_LIMIT, POINT_LIMIT), 'm')}")
    pay.add_argument("--json", type=output_path, metavar="FILE", help="write mass_kg, uncertainty_kg and the fit (JSON)")
    return parser


def _load(args):
    """The model of the options' variant (the set read once, its variant chosen as psm-id does)
    and the set's actuation model (None when it has none)."""
    from psm_model.backends import load_model

    variant = variant_from_args(args)
    return load_model(variant), variant.resolved_parameter_set().actuation


def _estimator(args, model, actuation, rate, bands=None, correction=None):
    from psm_model.wrench.estimator import WrenchEstimator

    return WrenchEstimator(model, actuation, method=args.method, frame=args.frame, gain=args.gain, cutoff=args.cutoff,
                           sample_rate=rate, bands=bands, correction=correction)


def _read_bands(path: Path, frame: str, method: str):
    import yaml

    from psm_model._files import read_input_bytes
    from psm_model.errors import InputFileError, InvalidValueError
    from psm_model.wrench.contact import ContactBands
    from psm_model.wrench.correction import FreeSpaceCorrection

    payload, label = read_input_bytes(path, "a bands file", 256 * 1024)
    try:
        data = yaml.safe_load(payload.decode("utf-8"))
        bands = ContactBands.from_dict(data, "bands")
        for key, value in (("frame", frame), ("method", method)):
            if data.get(key, value) != value:
                raise InvalidValueError(f"the bands were learned with {key} {data[key]!r}, this estimate uses {value!r}")
        correction = data.get("correction")
        return bands, None if correction is None else FreeSpaceCorrection.from_dict(correction, "correction")
    except (yaml.YAMLError, UnicodeDecodeError, InvalidValueError) as exc:
        raise InputFileError(label, None, str(exc).splitlines()[0]) from None


def _plot(series, title: str) -> bytes:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=(9, 5))
    FigureCanvasAgg(figure)
    axes = figure.add_subplot(2, 1, 1)
    for k, name in enumerate(("fx", "fy", "fz")):
        axes.plot(series.t, series.wrench[:, k], lw=1.0, label=name)
    axes.set_ylabel("force [N]")
    axes.legend(fontsize="small")
    axes.set_title(title, fontsize="medium")
    lower = figure.add_subplot(2, 1, 2, sharex=axes)
    lower.plot(series.t, series.sigma_min, lw=1.0, color="k", label="sigma_min")
    if series.contact is not None:
        lower.fill_between(series.t, 0, series.contact * float(np.max(series.sigma_min)), alpha=0.3, label="contact")
    lower.legend(fontsize="small")
    lower.set_xlabel("t [s]")
    return figure_png(figure, dpi=90)


def _estimate(args) -> int:
    from psm_model.errors import InputFileError, InvalidValueError
    from psm_model.io import format_rows
    from psm_model.wrench.mapping import DEFAULT_THRESHOLD
    from psm_model.cli._wrench_input import read_wrench_recording

    check_outputs([("-o", args.output), ("--plot", args.plot)], [("the recording", args.recording),
                                                               ("the bands", args.bands)])
    recording = read_wrench_recording(args.recording, recording_options(args))
    bands, correction = _read_bands(args.bands, args.frame, args.method) if args.bands is not None else (None, None)
    model, actuation = _load(args)
    if correction is not None:
        unknown = [link for link in correction.links if link not in model.link_names]
        if unknown:
            raise InputFileError(display_path(args.bands), None, f"correction: the model has no link {unknown[0]!r}")
    try:
        series = _estimator(args, model, actuation, recording.sample_rate, bands, correction).run(
            recording.t, recording.q, recording.v, recording.effort)
    except InvalidValueError as exc:  # a non-finite estimate: named with its recording
        raise InputFileError(display_path(args.recording), None, str(exc)) from None
    contact = np.zeros(len(series.t)) if series.contact is None else series.contact.astype(float)
    table = np.column_stack([series.t, series.wrench, series.grip, series.sigma_min, series.observable, contact])
    text = format_rows(COLUMNS, table)
    force = series.wrench[series.observable, :3]
    rms = np.sqrt(np.mean(force ** 2, axis=0)) if len(force) else np.zeros(3)
    peak = float(np.max(np.linalg.norm(force, axis=1))) if len(force) else 0.0
    summary = (f"{PROGRAM}: {len(series.t)} samples, force rms fx {rms[0]:.3f} fy {rms[1]:.3f} fz {rms[2]:.3f} N, "
               f"peak {peak:.3f} N, {int(np.sum(~series.observable))} not observable, "
               f"{int(np.sum(contact))} in contact ({args.method}, {args.frame})")
    with OutputSet() as outputs:
        if args.output is not None:
            outputs.add(args.output, text.encode("utf-8"), "-o")
        else:
            outputs.add_stdout(text)
        if args.plot is not None:
            outputs.add(args.plot, _plot(series, f"{recording.path.name if recording.path else ''}"), "--plot")
        outputs.commit()
    print(summary, file=sys.stdout if args.output is not None else sys.stderr)
    hidden = np.flatnonzero(~series.observable)
    if hidden.size:
        print(f"{PROGRAM}: warning: {hidden.size} of {len(series.t)} samples not observable (a singular pose: "
              f"sigma_min {float(series.sigma_min[hidden[0]]):.3g} < {DEFAULT_THRESHOLD:g} from t = "
              f"{float(series.t[hidden[0]]):g} s, e.g. the tool at the RCM); their unseen directions are 0, "
              f"observable = 0", file=sys.stderr)
    return 0


def _calibrate(args) -> int:
    import yaml

    from psm_model._files import write_text_atomically
    from psm_model.wrench.estimator import calibrate
    from psm_model.cli._wrench_input import read_wrench_recording

    check_outputs([("-o", args.output)], [("the recording", args.recording)])
    recording = read_wrench_recording(args.recording, recording_options(args))
    model, actuation = _load(args)
    estimator = _estimator(args, model, actuation, recording.sample_rate)
    bands, correction = calibrate(estimator, recording.t, recording.q, recording.v, recording.effort,
                                  correct=not args.no_correction, detect=tuple(args.detect))
    document = {"frame": args.frame, "method": args.method, "params": str(args.params), **bands.to_dict()}
    if correction is not None:
        document["correction"] = correction.to_dict()
    write_text_atomically(args.output, yaml.safe_dump(document, sort_keys=False), "-o")
    print(f"{PROGRAM}: bands {np.round(bands.band, 4).tolist()} (N; N m) from {len(recording.t)} samples"
          f"{'' if correction is None else ', with the free-space correction'}; wrote {display_path(args.output)}")
    return 0


def _payload(args) -> int:
    from psm_model.identification.metric import preprocess
    from psm_model.wrench.payload import estimate_payload, fit_free_location
    from psm_model.cli._wrench_input import read_wrench_recording

    check_outputs([("--json", args.json)], [("the recording", args.recording)])
    recording = read_wrench_recording(args.recording, recording_options(args), minimum=600)
    model, actuation = _load(args)
    model.forward_kinematics(np.zeros(model.nq), frame=args.link)  # an unknown link: one line
    data = preprocess(recording.as_log())
    predicted = np.asarray(model.rnea(data.q, data.velocity, data.acceleration), dtype=float)
    if actuation is not None:
        predicted = predicted + actuation.model_effort(model, data.q, data.velocity, data.acceleration, data.t)
    residual = data.effort - predicted
    estimate = estimate_payload(model, data.q, residual, args.link, args.at, data.velocity, data.t)
    free = fit_free_location(model, data.q, residual, args.link)
    print(f"{PROGRAM}: {estimate.mass_kg * 1000:.1f} g +- {estimate.uncertainty_kg * 1000:.1f} g on {args.link} at "
          f"{list(args.at)} m (quarters {[round(m * 1000, 1) for m in estimate.quarters_kg]} g)")
    print(f"{PROGRAM}: free-location fit: {free.message}")
    if args.json is not None:
        report = {"mass_kg": estimate.mass_kg, "uncertainty_kg": estimate.uncertainty_kg,
                  "quarters_kg": estimate.quarters_kg, "link": args.link, "at_m": list(args.at),
                  "point_in_link_m": estimate.point_link, "residual_rms_before_after": list(estimate.residual_rms),
                  "free_location": {"first_moment_kg_m": free.first_moment, "mass_kg": free.mass_kg,
                                    "separable": free.separable, "message": free.message}}
        with OutputSet() as outputs:
            outputs.add(args.json, (json.dumps(report, indent=2, allow_nan=False) + "\n").encode("utf-8"), "--json")
            outputs.commit()
    return 0


@report_errors(PROGRAM)
def main(argv=None) -> int:
    """Run ``psm-wrench``; returns the exit code."""
    args = get_argument_parser().parse_args(argv)
    configure_logging(args.verbose)
    return {"estimate": _estimate, "calibrate": _calibrate, "payload": _payload}[args.command](args)
