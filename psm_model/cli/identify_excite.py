"""``psm-identify excite``: design an excitation trajectory for ``psm-identify fit``.

Writes the trajectory (``t``, the seven joints, ``<joint>_vel``, ``<joint>_acc``, SI, at
``--rate``) for the controller's ``servo_jp``; ``--report`` adds the condition number and rank
of its base regressor (and of each ``--compare`` log's, e.g. Wang et al.'s excitation) with the
limit margins; ``--plot`` draws it. The design itself is
:func:`psm_model.identification.excite.design_excitation`.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from psm_model._files import OutputSet, display_path, figure_png
from psm_model.cli._common import (output_path,
    Progress,
    add_verbosity,
    bounded_int,
    check_outputs,
    tool_part,
)
from psm_model.cli._types import bounded_float, span
from psm_model.constants import PSM_JOINTS
from psm_model.description.render import ARMS, MODELS

PROGRAM = "psm-identify"
#: What the report's condition number is.
CONDITION_DEFINITION = ("largest over smallest singular value of the stacked base regressor of psm-identify fit "
                        "(rigid bodies and every actuation column, joint-space rows, the fit's base columns) "
                        "with each column scaled to unit norm; raw_condition_number: without the scaling (SI)")


def add_excite_parser(commands) -> argparse.ArgumentParser:
    """Register the ``excite`` sub-command on ``psm-identify``'s sub-parsers."""
    from psm_model.identification.excite import (BASE_FREQUENCY_RANGE, DEFAULT_ITERATIONS, DEFAULT_MIN_INSERTION,
                                                 DURATION_RANGE, MAX_SAMPLES, MIN_INSERTION_RANGE, RATE_RANGE)

    excite = commands.add_parser("excite", help="design an excitation trajectory to record for fit",
                                 description="Design a periodic Fourier-series joint trajectory (zero mean velocity, "
                                             "at rest at its start and end) whose base regressor, as psm-identify "
                                             "fit builds it, is well conditioned, inside the joint limits with a "
                                             "margin, the dVRK's velocity and acceleration bounds and the minimum "
                                             "insertion (docs/identification.md).")
    excite.add_argument("-o", "--output", type=output_path, required=True, metavar="EXCITATION.csv",
                        help="the trajectory to write: t, the joints, _vel, _acc (SI)")
    excite.add_argument("--model", choices=MODELS, default="simplified",
                        help="the variant psm-identify fit will fit (default: simplified)")
    excite.add_argument("--arm", choices=ARMS, default="classic", help="classic (default) or si: the limits")
    excite.add_argument("--tool", type=tool_part, default="400006", metavar="PART",
                        help="the instrument (its limits and wrist coupling; default: 400006)")
    excite.add_argument("--duration", type=bounded_float(*DURATION_RANGE, " s"), default=20.0, metavar="S",
                        help=f"length [s], {span(DURATION_RANGE, 's')}, a whole number of periods, at most "
                             f"{MAX_SAMPLES:,} samples with --rate (default: 20)")
    excite.add_argument("--harmonics", type=bounded_int(1, 12), default=5, metavar="N",
                        help="harmonics per joint (default: 5)")
    excite.add_argument("--base-frequency", type=bounded_float(*BASE_FREQUENCY_RANGE, " Hz"), default=0.1,
                        metavar="HZ", help=f"the series' base frequency [Hz], {span(BASE_FREQUENCY_RANGE, 'Hz')}; "
                                           "the period is its inverse (default: 0.1)")
    excite.add_argument("--rate", type=bounded_float(*RATE_RANGE, " Hz"), default=200.0, metavar="HZ",
                        help=f"sample rate of the CSV [Hz], {span(RATE_RANGE, 'Hz')} (default: 200)")
    excite.add_argument("--min-insertion", type=bounded_float(*MIN_INSERTION_RANGE, " m"),
                        default=DEFAULT_MIN_INSERTION, metavar="M",
                        help=f"least insertion [m], past the cannula, {span(MIN_INSERTION_RANGE, 'm')} "
                             f"(default: {DEFAULT_MIN_INSERTION:g})")
    excite.add_argument("--seed", type=bounded_int(0, 2**32 - 1), default=0, metavar="N",
                        help="the optimiser's random start (default: 0)")
    excite.add_argument("--iterations", type=bounded_int(1, 1000), default=DEFAULT_ITERATIONS, metavar="N",
                        help=f"optimiser iterations at most (default: {DEFAULT_ITERATIONS})")
    excite.add_argument("--compare", type=Path, action="append", default=[], metavar="LOG.csv",
                        help="a recorded log (psm-identify fit's format) whose conditioning and margins to report "
                             "beside the design's, e.g. Wang et al.'s excitation (repeatable)")
    excite.add_argument("--report", type=output_path, metavar="R.json", help="conditioning, margins, bounds, settings (JSON)")
    excite.add_argument("--plot", type=output_path, metavar="P.png", help="positions and rates against their bounds")
    add_verbosity(excite)
    return excite


def plot_excitation(t, q, v, bounds, title: str) -> bytes:
    """Positions (with the window and the limits) and rates (with their bounds) per joint, PNG bytes."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    rows = len(PSM_JOINTS)
    figure = Figure(figsize=(10, 1.4 * rows + 0.8))
    FigureCanvasAgg(figure)
    figure.subplots_adjust(left=0.1, right=0.98, bottom=0.06, top=0.95, hspace=0.35, wspace=0.25)
    low, high = bounds.limits
    for k, joint in enumerate(PSM_JOINTS):
        unit = "m" if joint == "insertion" else "rad"
        left = figure.add_subplot(rows, 2, 2 * k + 1)
        left.plot(t, q[:, k], lw=1.0, color="k")
        for value, style in ((bounds.lower[k], "--"), (bounds.upper[k], "--"), (low[k], "-"), (high[k], "-")):
            left.axhline(value, color="tab:red", lw=0.8, ls=style)
        left.set_ylabel(f"{joint.replace('_', ' ')}\n[{unit}]", fontsize="small")
        right = figure.add_subplot(rows, 2, 2 * k + 2, sharex=left)
        right.plot(t, v[:, k], lw=1.0, color="tab:blue")
        for value in (-bounds.velocity[k], bounds.velocity[k]):
            right.axhline(value, color="tab:red", lw=0.8, ls="--")
        right.set_ylabel(f"[{unit}/s]", fontsize="small")
        for axes in (left, right):
            axes.grid(alpha=0.3)
        if k == 0:
            left.set_title(f"{title}: positions (window dashed, limits solid)", fontsize="medium")
            right.set_title("rates (bounds dashed)", fontsize="medium")
    for axes in figure.axes[-2:]:
        axes.set_xlabel("t [s]")
    return figure_png(figure, dpi=90)


def _compared(regressor, base, bounds, path: Path, log) -> dict:
    """The conditioning and margins of a recorded log after the metric's preprocessing."""
    from psm_model.identification.excite import conditioning, margins
    from psm_model.identification.metric import preprocess

    p = preprocess(log)
    figures = conditioning(regressor, base, p.q, p.velocity, p.acceleration, p.t).describe()
    return {"log": display_path(path), **figures, "margins": margins(bounds, p.q, p.velocity, p.acceleration)}


def _report(args, excitation, periods: int, designed, compared: list, t, q, v, a) -> dict:
    """The --report document."""
    from psm_model.identification.excite import margins

    trajectory = excitation.trajectory
    return {"trajectory": {"csv": display_path(args.output), "duration": float(args.duration),
                           "rate": float(args.rate), "samples": len(t), "periods": periods,
                           "rest_pose": [float(x) for x in q[0]], "offset": trajectory.offset.tolist(),
                           "a": trajectory.a.tolist(), "b": trajectory.b.tolist()},
            "condition_number_definition": CONDITION_DEFINITION,
            "designed": {**designed.describe(), "margins": margins(excitation.bounds, q, v, a)},
            "compared": compared, "bounds": excitation.bounds.describe(), "settings": excitation.settings,
            "optimiser": {"start": excitation.start.describe(), "end": excitation.conditioning.describe(),
                          "objective_history": excitation.history}}


def run_excite(args) -> int:
    """Run ``psm-identify excite`` (arguments from :func:`add_excite_parser`); returns the exit code."""
    from psm_model.backends import load_model
    from psm_model.errors import PsmModelError
    from psm_model.identification import read_log
    from psm_model.identification.excite import (check_design_options, conditioning, design_excitation,
                                                 excitation_bounds, sample, violation)
    from psm_model.io import format_rows

    check_outputs([("-o", args.output), ("--report", args.report), ("--plot", args.plot)],
                  [(f"the log {p}", p) for p in args.compare])
    periods = check_design_options(args.duration, args.harmonics, args.base_frequency, args.rate)
    excitation_bounds(load_model(args.model, tool=args.tool, arm=args.arm), args.min_insertion)  # fail early
    logs = [read_log(p) for p in args.compare]
    progress = Progress(PROGRAM)
    try:
        excitation = design_excitation(model=args.model, tool=args.tool, arm=args.arm, harmonics=args.harmonics,
                                       base_frequency=args.base_frequency, min_insertion=args.min_insertion,
                                       seed=args.seed, iterations=args.iterations,
                                       progress=lambda text: progress.update(text))
        t, q, v, a = sample(excitation.trajectory, args.duration, args.rate)
        worst = violation(excitation.bounds, q, v, a)
        if worst > 0:  # enforce_bounds makes this impossible; refuse rather than write it
            raise PsmModelError(f"the designed trajectory leaves its bounds by {worst:.3g} (relative): not written")
        progress.update("conditioning of the trajectory and the compared logs", force=True)
        regressor, base = excitation.regressor, excitation.base
        designed = conditioning(regressor, base, q, v, a, t)
        compared = [_compared(regressor, base, excitation.bounds, p, log) for p, log in zip(args.compare, logs)]
    finally:
        progress.close()
    header = ["t", *PSM_JOINTS] + [f"{j}_vel" for j in PSM_JOINTS] + [f"{j}_acc" for j in PSM_JOINTS]
    with OutputSet() as outputs:
        outputs.add(args.output, format_rows(header, np.column_stack([t, q, v, a])).encode("utf-8"), "-o")
        if args.report is not None:
            report = _report(args, excitation, periods, designed, compared, t, q, v, a)
            outputs.add(args.report, (json.dumps(report, indent=2, allow_nan=False) + "\n").encode("utf-8"),
                        "--report")
        if args.plot is not None:
            outputs.add(args.plot, plot_excitation(t, q, v, excitation.bounds, f"excitation (seed {args.seed})"),
                        "--plot")
        outputs.commit()
    for row in compared:
        figure = "inf (rank-deficient)" if row["condition_number"] is None else f"{row['condition_number']:.4g}"
        print(f"{row['log']}: condition number {figure}, rank {row['rank']}/{row['base_parameters']}")
    written = [display_path(p) for p in (args.output, args.report, args.plot) if p is not None]
    print(f"{PROGRAM}: excitation: condition number {designed.condition:.4g}, rank {designed.rank}/{designed.columns} "
          f"base parameters, {len(t)} samples; wrote {', '.join(written)}")
    return 0
