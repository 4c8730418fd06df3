#!/usr/bin/env python
"""Benchmarks of psm-model against Pinocchio and, where installed, roboticstoolbox-python.

Usage::

    python scripts/bench.py [--json FILE] [--quick | --check] [--single-calls] [--scaling] [--excite] [--rounds N]

What is timed (all on the ``full`` model, tool 400006, the rbe501 inertial set):

- single-call overheads: one sample through the public API of the Pinocchio backend
  (:class:`psm_model.PsmModel`) and of the hand-written one (:class:`psm_model.PoeModel`),
  each against the bare Pinocchio call computing the same thing on the same model and data:
  tip FK (``forwardKinematics`` + ``updateFramePlacement``), tip Jacobian
  (``computeFrameJacobian``, LOCAL_WORLD_ALIGNED), RNEA (``rnea``), the mass matrix
  (``crba``, WORLD convention) and gravity (``computeGeneralizedGravity``), printed as ratios
  to the bare call; the target is PsmModel at most 2 x the bare call;
- psm-id's code path (:func:`psm_model.inverse_dynamics.effort_profile`, file I/O excluded)
  on a 10,000-sample trajectory (the closed-form IK of a crown), both backends, with the rates
  given (as from ``<joint>_vel`` / ``<joint>_acc`` columns) and derived by the spline; and, as
  its reference, ``pin.rneaInParallel`` called directly on two threads;
- IK along a 1,000-pose crown (uniform parameter timing): the closed form called pose by
  pose (each call given the previous answer), the closed form on all poses at once, and the
  iterative method warm-started along the path (``psm_model.ik.solve_path``, defaults);
- with roboticstoolbox-python importable (optional, never a dependency): its C++ ``ik_LM`` on
  the ETS of a ``DHRobot`` built from the dVRK modified-DH table, warm-started along the same
  path, and its ``rne`` on the serial PSM (the ``simplified`` variant, whose link frames are
  the DH frames) given the same inertial parameters; both are checked first (FK of every
  ``ik_LM`` answer, ``rne`` against Pinocchio on the same variant).

Every figure is the median over rounds (the minimum and quartiles are kept too); within one
round every benchmark runs once, in a rotated order, so that the compared figures share the
machine's load. Each timing repeats its call until it lasts at least 20 ms (2 ms quick), with
the garbage collector off, after untimed warm-up calls (three for the calls that run
``rneaInParallel``: its worker threads, asleep after other work, take milliseconds to wake).
The table goes to stdout; progress goes to stderr on a terminal only.

``--json FILE`` writes the figures (microseconds; keys ending in ``_us`` are per call,
``_us_per_sample`` / ``_us_per_pose`` per sample), the ratios, the targets, the checks and the
machine, atomically. ``--quick`` uses small sizes and few rounds (a few seconds).
``--scaling`` adds psm-ik and psm-id cost against trajectory length (1e2 .. 1e5 samples),
through the library and through the command-line programs. ``--excite`` adds one excitation
design with ``psm-identify excite``'s defaults (wall and CPU time; the target is under 60 s).
``--single-calls`` times only the
single-call overheads (for iterating on them). ``--check`` runs everything once
at tiny sizes (about a second of timing) and exits 1 when a check of what is timed fails
(psm-id against ``pin.rneaInParallel``, PoeModel against PsmModel, IK answers through FK, each
to the tolerance in :data:`CHECK_TOLERANCES`); speed is never a pass/fail criterion. Targets
are reported as met or missed. Exit codes: 0, 1 (``--check`` found a wrong result), 2 (a bad
option).

The benchmarks, their timing and checks live in :mod:`psm_model.validation.benchmarks` and the
machine's description in :mod:`psm_model.validation.machine`; this script parses, prints and writes.
"""

from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

import psm_model
from psm_model.cli import ArgumentParser, Progress
from psm_model.io import write_text_atomically
from psm_model.validation.benchmarks import (CHECK, CHECK_TOLERANCES, IK_LM_DEFAULT_TOLERANCE, IK_LM_TOLERANCE, QUICK,
                                            SEED, SINGLE_CALL_TARGET, SINGLE_CALLS, THREADS, Benchmark, Sizes, build,
                                            failed_checks, paired_ratios, ratios_and_targets, run_excite, run_interleaved,
                                            run_scaling, single_call_ratio_key)
from psm_model.validation.machine import machine_description

PROGRAM = "bench.py"


# ---------------------------------------------------------------------------------- output
def format_table(benchmarks: list[Benchmark], ratios: dict, targets: dict, checks: dict) -> str:
    lines = [f"{'benchmark':<46} {'median':>9} {'quartiles':>19} {'minimum':>9}  unit"]
    for bench in benchmarks:
        low, high = bench.spread
        lines.append(f"{bench.label:<46} {bench.median:9.3f} {low:9.3f}..{high:<8.3f} {bench.minimum:9.3f}"
                     f"  us/{bench.unit:<7} [{bench.key}]")
    lines.append("")
    lines.append("ratios")
    for key, value in ratios.items():
        lines.append(f"  {key:<56} {value:10.3f}")
    lines.append("")
    lines.append("targets")
    for text, target in targets.items():
        state = "n/a (not measured in this run, or roboticstoolbox not installed)" if target["met"] is None else \
            f"{target['value']:.3f} ({'met' if target['met'] else 'MISSED'})"
        lines.append(f"  {text}: {state}")
    lines.append("")
    lines.append("checks")
    for key, value in checks.items():
        lines.append(f"  {key}: {value}")
    return "\n".join(lines)


def format_single_calls(figures: dict, ratios: dict) -> str:
    """The single-call overheads: each call's time and its ratio to the bare Pinocchio call
    (of the medians, and the median of the rounds' ratios, which the target judges)."""
    lines = [f"single-call overheads (one sample, us per call; ratios to the bare pin call, "
             f"target PsmModel <= {SINGLE_CALL_TARGET:g} on the rounds' ratio)",
             f"  {'call':<16} {'bare pin':>9} {'PsmModel':>9} {'ratio':>7} {'rounds':>7} {'PoeModel':>9} {'ratio':>7}"]
    for name, raw, wrapper, poe in SINGLE_CALLS:
        bare = figures[raw]
        judged = ratios[single_call_ratio_key(wrapper, ratios)]
        lines.append(f"  {name:<16} {bare:9.2f} {figures[wrapper]:9.2f} {figures[wrapper] / bare:7.2f} {judged:7.2f}"
                     f" {figures[poe]:9.2f} {figures[poe] / bare:7.2f}"
                     + ("" if judged <= SINGLE_CALL_TARGET else "  (above the target)"))
    se3 = figures["fk_pinocchio_se3_us"]
    lines.append(f"  (the bare FK is timed to the 4 x 4 array PsmModel returns; to Pinocchio's SE3 alone it"
                 f" takes {se3:.2f} us, and PsmModel is {figures['fk_pinocchio_us'] / se3:.2f} x that)")
    return "\n".join(lines)

SCALING_COLUMNS = (
    ("ik_closed_form_s", "psm-ik cf", "us"), ("ik_iterative_s", "psm-ik it", "us"),
    ("id_pinocchio_s", "id pin", "us"), ("id_poe_s", "id poe", "us"), ("spline_rates_s", "spline", "us"),
    ("id_pinocchio_rates_given_s", "id pin v,a", "us"), ("id_poe_rates_given_s", "id poe v,a", "us"),
    ("psm_ik_program_s", "psm-ik prog", "s"), ("psm_id_program_s", "psm-id prog", "s"),
    ("psm_id_poe_program_s", "poe prog", "s"), ("csv_read_22_columns_s", "csv read 22", "us"),
)


def format_scaling(scaling: dict) -> str:
    lines = ["cost against trajectory length: library calls in us per sample, programs in s (wall time)",
             f"{'samples':>8} " + " ".join(f"{label:>11}" for _, label, _ in SCALING_COLUMNS)]
    for row in scaling["rows"]:
        cells = []
        for key, _, unit in SCALING_COLUMNS:
            cells.append(f"{row[key] / row['samples'] * 1e6:11.3f}" if unit == "us" else f"{row[key]:11.2f}")
        lines.append(f"{row['samples']:>8} " + " ".join(cells))
    lines.append(f"python start and imports of the programs: {scaling['python_and_imports_s']:.2f} s")
    return "\n".join(lines)


def format_excite(excite: dict) -> str:
    """The excitation design's line: wall and CPU time [s], iterations, condition number, the target."""
    return (f"\nexcitation design (psm-identify excite defaults): {excite['wall_s']:.1f} s wall, "
            f"{excite['cpu_s']:.1f} s CPU, {excite['iterations']} iterations, condition number "
            f"{excite['start_condition_number']:.4g} -> {excite['condition_number']:.4g}; "
            f"target < 60 s {'met' if excite['met'] else 'missed'}")


def json_document(benchmarks: list[Benchmark], ratios: dict, targets: dict, targets_on_minima: dict, checks: dict,
                  failed: list[str], machine: dict, args, sizes: Sizes, wall_time_s: float) -> dict:
    """The --json document: the medians [us], quartiles, minima, ratios, targets, checks, machine and settings."""
    document = {bench.key: bench.median for bench in benchmarks}
    document.update({
        "quartiles_us": {bench.key: list(bench.spread) for bench in benchmarks},
        "minimum_us": {bench.key: bench.minimum for bench in benchmarks},
        "rounds_us": {bench.key: bench.samples for bench in benchmarks},
        "ratios": ratios,
        "targets": targets,
        "targets_on_minima": {text: target["value"] for text, target in targets_on_minima.items()},
        "checks": checks,
        "check_tolerances": {key: value for key, value in CHECK_TOLERANCES.items() if key in checks},
        "checks_failed": failed,
        "machine": machine,
        "settings": {"quick": args.quick, "check": args.check, "rounds": sizes.rounds,
                     "min_time_s": sizes.min_time, "id_samples": sizes.id_samples, "ik_poses": sizes.ik_poses,
                     "threads": THREADS, "ik_LM_tolerance": IK_LM_TOLERANCE,
                     "ik_LM_default_tolerance": IK_LM_DEFAULT_TOLERANCE, "seed": SEED,
                     "wall_time_s": wall_time_s},
    })
    return document


def get_argument_parser() -> ArgumentParser:
    parser = ArgumentParser(prog=PROGRAM, description=__doc__.split("\n\n")[0])
    parser.add_argument("--json", type=Path, metavar="FILE", help="write the figures here (atomically)")
    parser.add_argument("--quick", action="store_true", help="small sizes and few rounds (seconds)")
    parser.add_argument("--check", action="store_true",
                        help="tiny sizes; exit 1 if a check of what is timed fails (never judges speed)")
    parser.add_argument("--scaling", action="store_true",
                        help="also measure psm-ik and psm-id against trajectory length (1e2 .. 1e5 samples)")
    parser.add_argument("--excite", action="store_true",
                        help="also time one excitation design with psm-identify excite's defaults (under a minute)")
    parser.add_argument("--rounds", type=int, metavar="N", help="interleaved rounds (default 15; quick 3)")
    parser.add_argument("--single-calls", action="store_true",
                        help="time only the single-call overheads (PsmModel, PoeModel, bare pin; seconds)")
    return parser


def main(argv=None) -> int:
    parser = get_argument_parser()
    args = parser.parse_args(argv)
    sizes = CHECK if args.check else QUICK if args.quick else Sizes()
    if args.rounds is not None:
        if args.rounds < 1:
            parser.error("--rounds must be at least 1")
        sizes.rounds = args.rounds
    if args.json is not None and not (args.json.parent if str(args.json.parent) else Path(".")).is_dir():
        parser.error(f"no such folder for --json: {args.json.parent}")
    progress = Progress()
    machine = machine_description(psm_model.__version__, Path(__file__).resolve().parent)
    started = time.perf_counter()
    progress.update("bench: building the models and the problems")
    benchmarks, checks = build(sizes, single_calls_only=args.single_calls)
    run_interleaved(benchmarks, sizes, progress)
    progress.close()
    figures = {bench.key: bench.median for bench in benchmarks}
    ratios, targets = ratios_and_targets(figures, paired_ratios(benchmarks))
    _, targets_on_minima = ratios_and_targets({bench.key: bench.minimum for bench in benchmarks})
    mode = " (check)" if args.check else " (quick)" if args.quick else ""
    print(f"psm-model benchmarks on {machine['cpu']} ({machine['logical_cpus']} logical CPUs), "
          f"medians of {sizes.rounds} interleaved rounds{mode}")
    print(format_single_calls(figures, ratios))
    print()
    print(format_table(benchmarks, ratios, targets, checks))
    print("the same targets on the minima (the least loaded rounds): " + "; ".join(
        f"{target['value']:.3g}" for target in targets_on_minima.values() if target["value"] is not None))
    scaling = None
    if args.scaling:
        scaling = run_scaling(sizes, progress)
        print()
        print(format_scaling(scaling))
    excite = run_excite(progress) if args.excite else None
    if excite is not None:
        print(format_excite(excite))
    if hasattr(os, "getloadavg"):
        machine["load_average_1min_at_end"] = round(os.getloadavg()[0], 2)
    failed = failed_checks(checks)
    if args.json is not None:
        document = json_document(benchmarks, ratios, targets, targets_on_minima, checks, failed, machine, args, sizes,
                                 round(time.perf_counter() - started, 1))
        if scaling is not None:
            document["scaling"] = scaling
        if excite is not None:
            document["excite"] = excite
        write_text_atomically(args.json, json.dumps(document, indent=2, allow_nan=False) + "\n")
        print(f"wrote {args.json}")
    if failed:
        print(f"{PROGRAM}: {len(failed)} check(s) of what is timed failed: " + "; ".join(failed), file=sys.stderr)
        return 1
    if args.check:
        print(f"every check of what is timed holds ({len([k for k in CHECK_TOLERANCES if k in checks])} checks)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
