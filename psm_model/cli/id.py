"""``psm-id``: joint efforts along a joint trajectory, optionally checked by forward simulation.

Reads a joints CSV (``psm-ik`` output: ``t``, the joint columns, ``jaw`` optional, optional
``<joint>_vel`` / ``<joint>_acc``), computes the inverse dynamics of every sample in one batch
and writes ``t,yaw,pitch,insertion,roll,wrist_pitch,wrist_yaw[,jaw]`` efforts (N m; N for
insertion; ``jaw`` when the input has it) with ``%.17g``, atomically, to ``-o FILE`` or else to
stdout. Messages (the effort summary, the simulation summary) go to stdout when the CSV goes
to a file, and to stderr when it goes to stdout. See docs/dynamics.md.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from psm_model._files import display_path, figure_png
from psm_model.cli._mounting import gravity_options
from psm_model.cli._common import (output_path, ArgumentParser, OutputSet, Progress, add_model_options, add_verbosity,
                                   bounded_int, check_outputs, check_stdout, configure_logging, finite_float,
                                   first_non_finite, limits_warning, max_threads, non_negative_float,
                                   positive_float, report_errors, warn)
from psm_model.constants import ARM_JOINTS, DEFAULT_GRAVITY, PSM_JOINTS
from psm_model.derivatives import JointReference, complete_rates
from psm_model.errors import InputFileError, InvalidValueError
from psm_model.inverse_dynamics import effort_profile
from psm_model.io import format_rows
from psm_model.cli._recording_options import add_recording_options, load_trajectory, recording_options
from psm_model.backends.registry import mujoco_available
from psm_model.backends import BACKENDS, load_model
from psm_model.simulation import (COMPUTED_TORQUE_LAW, DEFAULT_KD, DEFAULT_KP, DEFAULT_MAX_STEP, ENGINES, MAX_STEPS,
                                simulate_tracking, step_count, step_grid)
from psm_model.cli._params import model_default_from_set, say_parameter_set, variant_from_args

PROGRAM = "psm-id"



def get_argument_parser() -> argparse.ArgumentParser:
    """The argument parser of ``psm-id``."""
    parser = ArgumentParser(
        prog=PROGRAM,
        description="Inverse dynamics of the da Vinci PSM along a joint trajectory: the joint efforts "
                    "(N m; N for insertion) that make it follow the trajectory. Velocities and accelerations "
                    "come from <joint>_vel / <joint>_acc columns when present, else from a quintic spline "
                    "through the positions. Writes the efforts CSV to stdout unless -o is given.",
        epilog="example: psm-ik crown -o j.csv && psm-id j.csv -o tau.csv --simulate r.json --plot tau.png",
    )
    parser.add_argument("joints", type=Path, metavar="JOINTS.csv|REC",
                        help="joint trajectory: t,yaw,pitch,insertion,roll,wrist_pitch,wrist_yaw[,jaw] "
                             "[rad, m] and optional <joint>_vel, <joint>_acc columns; or a recording (ROS bag, "
                             "dVRK CSV export, see psm-log)")
    parser.add_argument("-o", "--output", type=output_path, metavar="FILE",
                        help="write the efforts CSV here (atomically) instead of stdout")
    parser.add_argument("--backend", choices=BACKENDS, default="pinocchio",
                        help="pinocchio: pin.rneaInParallel on the mimic model; poe: the hand-written batched "
                             "Newton-Euler (default: pinocchio)")
    add_model_options(parser)
    model_default_from_set(parser)
    gravity_options(parser).add_argument("--gravity", nargs=3, type=finite_float, default=list(DEFAULT_GRAVITY),
                        metavar=("GX", "GY", "GZ"), help="gravity in rcm_link [m/s^2] (default: 0 0 -9.81)")
    parser.add_argument("--gravity-only", action="store_true",
                        help="write the gravity-compensation efforts g(q) = rnea(q, 0, 0) instead")
    parser.add_argument("--rigid-only", action="store_true",
                        help="leave out the parameter set's actuation efforts (friction, rotor inertia, springs, "
                             "offsets), if it has any")
    parser.add_argument("--threads", type=bounded_int(1, max_threads()), default=min(2, max_threads()), metavar="N",
                        help=f"threads of the pinocchio backend, 1 to {max_threads()} (4 per CPU, at most 64; "
                             "default: 2)")
    parser.add_argument("--plot", type=output_path, metavar="PNG",
                        help="plot the efforts per joint over time (and, with --simulate, the tracking errors)")
    sim = parser.add_argument_group("forward simulation")
    sim.add_argument("--simulate", type=output_path, metavar="REPORT.json",
                     help="integrate the forward dynamics under the feedforward efforts alone and under computed "
                          "torque, and write the joint and tool-tip tracking errors here (JSON)")
    sim.add_argument("--simulated-joints", type=output_path, metavar="CSV",
                     help="with --simulate: also write the open-loop (feedforward) run's joints at every step "
                          "as a joints CSV, which psm-view replays")
    sim.add_argument("--engine", choices=ENGINES, default="mujoco" if mujoco_available() else "model",
                     help="the plant: mujoco steps the MJCF (joint limits active, efforts held over each step); "
                          "model integrates the model's own forward dynamics (RK4, no limits) "
                          "(default: mujoco when installed, else model)")
    sim.add_argument("--kp", nargs="+", type=non_negative_float, default=[DEFAULT_KP], metavar="KP",
                     help=f"computed-torque position gain [1/s^2], one value or 7 (default: {DEFAULT_KP:g})")
    sim.add_argument("--kd", nargs="+", type=non_negative_float, default=[DEFAULT_KD], metavar="KD",
                     help=f"computed-torque velocity gain [1/s], one value or 7 (default: {DEFAULT_KD:g})")
    sim.add_argument("--step", type=positive_float, default=DEFAULT_MAX_STEP, metavar="S",
                     help="largest integration step [s] (MuJoCo's or Runge-Kutta 4's); each sample interval is "
                          "split into equal steps "
                          f"(default: {DEFAULT_MAX_STEP:g})")
    add_recording_options(parser)
    add_verbosity(parser)
    return parser


def _report(args, trajectory, profile, results, joints) -> dict:
    first = next(iter(results.values()))
    times, _ = step_grid(trajectory.t, first.max_step)  # the step used (an actuated plant may need less)
    return {
        "input": str(trajectory.path),
        "samples": int(len(trajectory.t)),
        "duration_s": float(trajectory.t[-1] - trajectory.t[0]),
        "model": args.model,
        "tool": args.tool,
        "arm": args.arm,
        "params": str(args.params),
        "actuation_efforts": bool(getattr(args, "actuation_included", False)),
        "backend": args.backend,
        "gravity_m_per_s2": [float(g) for g in args.gravity],
        "rates": profile.rates,
        "engine": args.engine,
        "integrator": {"method": ("mujoco mj_step (implicitfast), efforts held over each step" if args.engine == "mujoco"
                                  else "runge-kutta 4, fixed steps"), "max_step_s": first.max_step,
                       "steps": int(len(times) - 1),
                       "errors_measured_at": "every step point, against the piecewise-quintic reference"},
        "joints": list(joints),
        "units": {"joint_error": "rad (insertion: m)", "tip_position_error": "m", "tip_orientation_error": "rad"},
        "feedforward": results["feedforward"].metrics(joints),
        "computed_torque": results["computed_torque"].metrics(joints),
    }


def _envelope(t: np.ndarray, values: np.ndarray, points: int = 1500) -> tuple[np.ndarray, np.ndarray]:
    """At most ``points`` (time, max |value|) pairs: the per-bin maximum keeps every peak visible."""
    values = np.abs(values)
    if len(t) <= points:
        return t, values
    edges = np.linspace(0, len(t), points + 1).astype(int)
    return t[edges[:-1]], np.maximum.reduceat(values, edges[:-1])


def _plot_png(profile, joints, results=None) -> bytes:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    rows = len(joints) + (1 if results else 0)
    columns = 2 if results else 1
    figure = Figure(figsize=(7 * columns, 1.6 * rows + 0.8))
    figure.subplots_adjust(left=1.25 / (7 * columns), right=0.99, bottom=0.6 / (1.6 * rows + 0.8),
                           top=1 - 0.35 / (1.6 * rows + 0.8), wspace=0.24, hspace=0.35)
    FigureCanvasAgg(figure)
    grid = figure.add_gridspec(rows, columns)
    units = {j: ("N" if j == "insertion" else "N m") for j in joints}
    first = None
    for r, joint in enumerate(joints):
        k = PSM_JOINTS.index(joint)
        axes = figure.add_subplot(grid[r, 0], sharex=first)
        first = first or axes
        axes.plot(profile.t, profile.effort[:, k], lw=1.2)
        axes.set_ylabel(f"{joint}\n[{units[joint]}]")
        axes.grid(alpha=0.3)
        if r == 0:
            axes.set_title("gravity-compensation efforts" if profile.gravity_only else "joint efforts")
        if results:
            error_axes = figure.add_subplot(grid[r, 1], sharex=first)
            for name, result in results.items():
                times, error = _envelope(result.t, result.joint_error[:, k])
                error_axes.semilogy(times, np.maximum(error, 1e-18), lw=1, label=name.replace("_", " "))
            error_axes.set_ylabel("|error|\n[m]" if joint == "insertion" else "|error|\n[rad]")
            error_axes.grid(alpha=0.3)
            if r == 0:
                error_axes.set_title("joint tracking error")
                error_axes.legend(fontsize="small")
    if results:
        tip_axes = figure.add_subplot(grid[rows - 1, :], sharex=first)
        for name, result in results.items():
            times, error = _envelope(result.t, result.tip_position_error)
            tip_axes.semilogy(times, np.maximum(error, 1e-18), lw=1, label=name.replace("_", " "))
        tip_axes.axhline(1e-6, color="grey", ls="--", lw=0.8, label="1e-6 m")
        tip_axes.set_ylabel("tip error\n[m]")
        tip_axes.set_xlabel("t [s]")
        tip_axes.legend(fontsize="small")
        tip_axes.grid(alpha=0.3)
    else:
        figure.axes[-1].set_xlabel("t [s]")
    return figure_png(figure, dpi=100)


def _check_options(parser: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    """Refuse option combinations that cannot run (a usage error, exit 2), before any work."""
    for name in ("kp", "kd"):
        if len(getattr(args, name)) not in (1, 7):
            parser.error(f"--{name} takes one value or 7 (one per joint), got {len(getattr(args, name))}")
    if args.gravity_only and args.simulate is not None:
        parser.error("--simulate checks the full inverse dynamics; it cannot be combined with --gravity-only")
    if args.simulated_joints is not None and args.simulate is None:
        parser.error("--simulated-joints needs --simulate")
    if args.simulate is not None and args.engine == "mujoco" and not mujoco_available():
        parser.error("--engine mujoco needs the mujoco package: pip install 'psm-model[mujoco]' (or use --engine model)")


def _check_destinations(args: argparse.Namespace) -> None:
    """Refuse outputs that cannot be written (or that name an input), and a closed stdout the CSV would
    go to, before any work."""
    params_file = Path(args.params) if Path(args.params).is_file() else None
    check_outputs([("-o", args.output), ("--simulate", args.simulate), ("--plot", args.plot),
                   ("--simulated-joints", args.simulated_joints)],
                  [("the joints file", args.joints), ("the --params file", params_file)])
    if args.output is None:
        check_stdout("the efforts CSV")


def _load_models(args: argparse.Namespace):
    """The parameter set, its actuation model (None with --rigid-only or when it has none), the
    Pinocchio model (the simulation's plant) and the model of --backend (the efforts').

    Sets ``args.model`` (the variant chosen for the set) and ``args.actuation_included``.
    """
    variant = variant_from_args(args)  # the set read once (a --params pipe too), its variant chosen
    parameter_set = variant.resolved_parameter_set()
    actuation = None if args.rigid_only else parameter_set.actuation
    args.actuation_included = actuation is not None
    psm = load_model(variant)  # the parameter file is not read again
    psm.threads = args.threads
    model = psm if args.backend == "pinocchio" else load_model(variant, backend=args.backend)
    return parameter_set, actuation, psm, model


def _compute_efforts(model, trajectory, args: argparse.Namespace, actuation):
    """The effort profile of every sample (N m; N for insertion), an overflow blamed on its input line."""
    try:
        return effort_profile(model, trajectory.t, trajectory.q, trajectory.velocity, trajectory.acceleration,
                              gravity_only=args.gravity_only, actuation=actuation)
    except InvalidValueError as error:
        if error.index is None or len(error.index) != 2:
            raise
        k, j = error.index  # the sample and joint whose effort overflowed
        raise InputFileError(trajectory.path, int(trajectory.lines[k]) if trajectory.lines is not None else None,
                             f"the effort of {model.joint_names[j]} at t = {float(trajectory.t[k]):g} s is not "
                             "finite (the input's joints or rates are too large)") from None


def _check_efforts(psm, trajectory, profile, joints, columns) -> None:
    """Refuse non-finite efforts of the written joints; warn when the positions leave the joint limits."""
    first_non_finite(profile.effort[:, columns], trajectory.t, trajectory.lines, trajectory.path, "effort", joints)
    warning = limits_warning(psm, trajectory.q, trajectory.t, trajectory.lines, trajectory.path,
                             "efforts computed as given")
    if warning is not None:
        warn(warning)


def _simulate(psm, model, trajectory, profile, args: argparse.Namespace, actuation) -> dict:
    """The feedforward and computed-torque runs along the trajectory (``--simulate``), with progress
    on stderr."""
    reference = JointReference(trajectory.t, trajectory.q, profile.velocity, profile.acceleration)
    progress = Progress(PROGRAM)
    last = [None]

    def show(controller, fraction):
        if last[0] not in (None, controller):
            progress.keep()
        last[0] = controller
        progress.update(f"simulating {controller.replace('_', ' ')}: {int(100 * fraction):3d}%")

    try:
        # the plant is the Pinocchio model (fast single-sample dynamics) or MuJoCo on its
        # MJCF (--engine mujoco); the feedforward efforts come from the chosen backend
        return simulate_tracking(psm, reference, max_step=args.step, controller_model=model,
                                 kp=np.array(args.kp) if len(args.kp) == 7 else args.kp[0],
                                 kd=np.array(args.kd) if len(args.kd) == 7 else args.kd[0],
                                 progress=show, engine=args.engine,
                                 actuation=actuation, controller_actuation=actuation)
    finally:
        progress.keep()


def _write_outputs(args: argparse.Namespace, trajectory, profile, results, joints, columns) -> None:
    """Write the efforts CSV (to -o or stdout), the report, the simulated joints and the plot: all
    together, or none."""
    text = format_rows(("t",) + joints, np.column_stack([profile.t, profile.effort[:, columns]]))
    with OutputSet() as outputs:  # every output written first, then all committed together, or none
        if args.output is None:
            outputs.add_stdout(text)
        else:
            outputs.add(args.output, text.encode("utf-8"), "-o")
        if results is not None:
            report = _report(args, trajectory, profile, results, joints)
            outputs.add(args.simulate, (json.dumps(report, indent=2, allow_nan=False) + "\n").encode("utf-8"),
                        "--simulate")
        if results is not None and args.simulated_joints is not None:
            run = results["feedforward"]
            outputs.add(args.simulated_joints, format_rows(("t",) + joints, np.column_stack(
                [run.t, run.q[:, columns]])).encode("utf-8"), "--simulated-joints")
        if args.plot is not None:
            outputs.add(args.plot, _plot_png(profile, joints, results), "--plot")
        outputs.commit()


def _say_summary(args: argparse.Namespace, parameter_set, profile, results, joints) -> None:
    """The parameter set used, the effort and simulation summaries and the files written: on stdout
    when the CSV went to a file, on stderr when it went to stdout."""
    messages = sys.stderr if args.output is None else sys.stdout
    say_parameter_set(PROGRAM, parameter_set, args.model)
    print(f"{PROGRAM}: {display_path(args.joints)}: {profile.summary(joints)}", file=messages)
    if results is not None:
        for result in results.values():
            print(f"{PROGRAM}: {result.summary(joints)}", file=messages)
        print(f"{PROGRAM}: computed torque: {COMPUTED_TORQUE_LAW}; report: {display_path(args.simulate)}",
              file=messages)
    written = [display_path(p) for p in (args.output, args.simulate, args.simulated_joints, args.plot)
               if p is not None]
    if written:
        print(f"{PROGRAM}: wrote {', '.join(written)}", file=messages)


@report_errors(PROGRAM)
def main(argv=None) -> int:
    """Run ``psm-id``; returns the exit code."""
    parser = get_argument_parser()
    args = parser.parse_args(argv)
    _check_options(parser, args)
    configure_logging(args.verbose)
    _check_destinations(args)

    trajectory = load_trajectory(args.joints, recording_options(args))
    if args.simulate is not None:
        _check_step_count(trajectory.t, args.step)
    parameter_set, actuation, psm, model = _load_models(args)
    _check_rates(trajectory)
    profile = _compute_efforts(model, trajectory, args, actuation)
    joints = PSM_JOINTS if trajectory.has_jaw else ARM_JOINTS
    columns = [PSM_JOINTS.index(j) for j in joints]
    _check_efforts(psm, trajectory, profile, joints, columns)

    results = _simulate(psm, model, trajectory, profile, args, actuation) if args.simulate is not None else None
    _write_outputs(args, trajectory, profile, results, joints, columns)
    _say_summary(args, parameter_set, profile, results, joints)
    return 0


def _check_rates(trajectory) -> None:
    """Refuse velocities or accelerations that are not finite, naming the input line to blame.

    A rate column's bad sample is its own line. A rate derived by the spline (which is global:
    one extreme sample makes every derived value overflow) blames the sample with the largest
    value for its spacing, |q| / dt (|q| / dt^2 for an acceleration), the likeliest cause.
    """
    t, lines, path = trajectory.t, trajectory.lines, trajectory.path
    v, a, _ = complete_rates(t, trajectory.q, trajectory.velocity, trajectory.acceleration)
    sources = (("velocity", v, trajectory.velocity, trajectory.q, 1),
               ("acceleration", a, trajectory.acceleration,
                trajectory.velocity if trajectory.velocity is not None else trajectory.q,
                1 if trajectory.velocity is not None else 2))
    for what, values, given, source, order in sources:
        if np.isfinite(values).all():
            continue
        if given is not None:
            first_non_finite(values, t, lines, path, what, PSM_JOINTS, "the input's rates are too large")
        gaps = np.diff(t) if len(t) > 1 else np.ones(1)
        spacing = np.minimum(np.r_[gaps[:1], gaps], np.r_[gaps, gaps[-1:]])
        with np.errstate(all="ignore"):
            scale = np.abs(source) / spacing[:, None] ** order
        scale[~np.isfinite(scale)] = np.inf
        k, j = np.unravel_index(int(np.argmax(scale)), scale.shape)
        kind = "velocity" if source is trajectory.velocity else "position"
        raise InputFileError(path, int(lines[k]) if lines is not None else None,
                             f"the {what} of {PSM_JOINTS[j]} derived by the spline is not finite: the {kind} "
                             f"{float(source[k, j]):g} at t = {float(t[k]):g} s is too large for samples "
                             f"{float(spacing[k]):g} s apart")


def _check_step_count(t: np.ndarray, step: float) -> None:
    """Refuse a simulation of more than MAX_STEPS Runge-Kutta steps, before any work."""
    count = step_count(t, step)
    if count <= MAX_STEPS:
        return
    duration = float(t[-1] - t[0])
    if len(t) - 1 > MAX_STEPS // 2:
        raise InvalidValueError(f"--simulate would take {count:.4g} Runge-Kutta steps, more than {MAX_STEPS}: "
                             f"the trajectory has {len(t)} samples; simulate a shorter or sparser one")
    raise InvalidValueError(f"--simulate would take {count:.4g} Runge-Kutta steps ({duration:g} s at --step {step:g}), "
                         f"more than {MAX_STEPS}: use a larger --step (at least about "
                         f"{duration / (MAX_STEPS - len(t)):.3g} s) or a shorter trajectory")


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
