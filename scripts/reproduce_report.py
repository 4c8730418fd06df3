#!/usr/bin/env python
"""Regenerate the RBE501 report's results from this project's model, in one command.

Usage: ``python scripts/reproduce_report.py [--out DIR] [--check]`` (default ``docs/figures/report``).

What it computes (docs/report.md sets each result beside the report's claim):

- **Figs. 6-8, the crown.** The default crown of :func:`psm_model.trajectory.crown` solved by
  the report's iterative IK (section 4.1, gradient steps above an error of 0.1, damped
  least squares below) on the ``simplified`` model; the same joints drive the ``full``
  (parallelogram) model, as the report did, and both tip paths are checked through
  Pinocchio's forward kinematics; the closed-form IK solves the same targets independently.
  The error over iterations (Fig. 8) for every sample, warm-started along the path and
  cold-started from the home configuration.
- **The report's crown preset** (a = 0.1, b = 0.05, c = 0.1 m): which samples the joint
  limits make unreachable, the pitch each one needs, and the report's literal equation
  (x = y = a sin(theta)), which traces an arc in the vertical plane x = y.
- **Fig. 10, efforts.** Inverse dynamics (RNEA, full model, rbe501 parameters) along the
  circle and the line, with the gravity part, the simplified model, and the hand-written
  ``poe`` backend as a cross-check.
- **Figs. 9 and 14, tracking under simulation.** The efforts integrated by the forward
  dynamics (RK4, 1 ms) under feedforward alone and under computed torque, for the crown, the
  circle and the line: tip paths and tip errors over time.
- **Sections 3.1-3.2, tables.** The S and M tables (``psm_model.validation.screw_tables``), the
  report's printed ones and their differences, the report's M01..M67 product with its
  printed and corrected M67, and the link inertias against the report's G (/100).

Outputs in DIR: ``fig06_08_crown_ik.png``, ``crown_report_preset.png``,
``fig10_efforts_circle_line.png``, ``fig09_14_simulated_tracking.png``, ``tables.md`` and
``summary.json`` (the key numbers). Everything is computed and rendered first and written
only at the end, each file to a temporary name and renamed, so a failed run writes nothing.
Progress goes to stderr on a terminal only; the summary lines go to stdout. ``--check`` writes
nothing: it computes the summary and the tables (not the figures) and compares them with
``summary.json`` and ``tables.md`` in DIR (numbers to 1e-9 + 1e-6 relative, the rest exactly).
Exit codes: 0; 1 when ``--check`` finds DIR out of date (one line naming the first
difference); 2 with one line on stderr for a bad option, a bad ``--out`` or a library error.

The computations live in :mod:`psm_model.validation.report_results`, the summary, tables.md and
the ``--check`` comparisons in :mod:`psm_model.validation.report_summary`, the figures in
:mod:`psm_model.validation.report_figures`; this script parses, reports progress and writes.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from psm_model.validation.report_figures import figure_crown, figure_efforts, figure_report_crown, figure_tracking
from psm_model.validation.report_results import crown_ik, dynamics, report_crown, tables
from psm_model.validation.report_summary import differences, summary, tables_markdown, text_differences

SCRIPT_DIR = Path(__file__).resolve().parent
REPO_ROOT = SCRIPT_DIR.parent
DEFAULT_OUT = REPO_ROOT / "docs" / "figures" / "report"
PROGRAM = "reproduce_report.py"
#: Output file names.
OUTPUTS = ("fig06_08_crown_ik.png", "crown_report_preset.png", "fig10_efforts_circle_line.png",
           "fig09_14_simulated_tracking.png", "tables.md", "summary.json")


# ------------------------------------------------------------------------------ writing
def _write_atomically(path: Path, payload: bytes) -> None:
    from psm_model.io import write_bytes_atomically

    write_bytes_atomically(path, payload)


def get_argument_parser() -> argparse.ArgumentParser:
    from psm_model.cli import ArgumentParser

    parser = ArgumentParser(prog=PROGRAM, description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, metavar="DIR",
                        help=f"output folder, created if missing (default: {DEFAULT_OUT.relative_to(REPO_ROOT)})")
    parser.add_argument("--check", action="store_true",
                        help="write nothing: compare the computed summary.json and tables.md with those in DIR")
    return parser


def check(out: Path) -> int:
    """Compute the summary and tables (no figures) and compare them with the files in ``out``.

    Numbers agree within 1e-9 + 1e-6 of the committed value (rounding-level figures such as
    1e-15 move with the library's kernels); everything else must be equal.
    """
    result, tables_md = compute(figures=False)
    committed = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    found = differences(json.loads(json.dumps(result, allow_nan=False)), committed)
    found += text_differences(tables_md, (out / "tables.md").read_text(encoding="utf-8"), "tables.md")
    if found:
        print(f"{PROGRAM}: {out} is out of date ({len(found)} differences; first: {found[0]}); "
              f"regenerate it: python scripts/reproduce_report.py --out {out}", file=sys.stderr)
        return 1
    print(f"{PROGRAM}: {out / 'summary.json'} and tables.md are current")
    return 0


def run(out: Path) -> dict:
    """Compute everything, then write every output into ``out``; returns the summary."""
    result, payloads = compute(figures=True)
    out.mkdir(parents=True, exist_ok=True)
    for name in OUTPUTS:
        _write_atomically(out / name, payloads[name])
    return result


def compute(figures: bool = True):
    """(summary, payloads by file name), or (summary, tables.md text) when ``figures`` is False."""
    import matplotlib

    matplotlib.use("Agg")
    import psm_model

    from psm_model.cli import Progress

    status = Progress(PROGRAM)
    started = time.perf_counter()

    def progress(message: str) -> None:
        """A stage message on stderr when it is a terminal; silent when piped."""
        status.line(f"[{time.perf_counter() - started:5.1f} s] {message}")

    progress("loading the full and simplified models")
    full = psm_model.load_model("full", params="rbe501")  # the report's set, by name
    simplified = psm_model.load_model("simplified", params="rbe501")
    progress("crown IK (Figs. 6-8)")
    crown = crown_ik(full, simplified)
    progress("the report's crown preset")
    report = report_crown(full, simplified)
    progress("inverse dynamics and forward simulation (Figs. 9, 10, 14)")
    dyn = dynamics(full, simplified)
    progress("tables")
    tab = tables(full, simplified)
    result = summary(crown, report, dyn, tab, full, getattr(psm_model, "__version__", "unknown"))
    if not figures:
        progress(f"done in {time.perf_counter() - started:.1f} s")
        return result, tables_markdown(tab, result["tables"])
    progress("figures")
    payloads = {
        "fig06_08_crown_ik.png": figure_crown(crown, full, simplified),
        "crown_report_preset.png": figure_report_crown(report, full),
        "fig10_efforts_circle_line.png": figure_efforts(dyn),
        "fig09_14_simulated_tracking.png": figure_tracking(dyn, full),
    }
    payloads["tables.md"] = tables_markdown(tab, result["tables"]).encode()
    payloads["summary.json"] = (json.dumps(result, indent=1, allow_nan=False) + "\n").encode()
    progress(f"done in {time.perf_counter() - started:.1f} s")
    return result, payloads


def main(argv=None) -> int:
    args = get_argument_parser().parse_args(argv)
    out = args.out
    if out.exists() and not out.is_dir():
        print(f"{PROGRAM}: error: --out {str(out)!r} exists and is not a folder", file=sys.stderr)
        return 2
    from psm_model.errors import PsmModelError

    started = time.perf_counter()
    try:
        if args.check:
            return check(out)
        result = run(out)
    except (PsmModelError, OSError) as error:
        print(f"{PROGRAM}: error: {error}", file=sys.stderr)
        return 2
    crown, preset = result["crown_default"], result["crown_report_preset"]
    print(f"{PROGRAM}: crown: {crown['samples']} samples, iterative IK tip residual "
          f"{crown['tip_position_residual_max_m']['simplified']:.2g} m (simplified), "
          f"{crown['tip_position_residual_max_m']['full']:.2g} m (full, same joints)")
    print(f"{PROGRAM}: report crown preset: samples {preset['unreachable_runs']} outside the limits "
          f"({', '.join(preset['unreachable_reasons'])}), "
          f"largest pitch needed {preset['largest_pitch_needed_rad']:.4g} rad")
    for name in ("crown", "circle", "line"):
        entry = result["simulation"][name]
        leaves = entry["feedforward_tip_error_exceeds_1e-3_m_at_s"]
        print(f"{PROGRAM}: {name}: computed-torque tip error max "
              f"{entry['computed_torque']['tip_position_error_max_m']:.2g} m; feedforward alone "
              + ("stays within 1 mm" if leaves is None else f"leaves 1 mm at t = {leaves:.3g} s"))
    print(f"{PROGRAM}: report M7 with the printed M67 misses the tip by "
          f"{result['tables']['report_M7_printed_M67_tip_miss_m'] * 1000:.4g} mm")
    print(f"{PROGRAM}: wrote {len(OUTPUTS)} files to {out} in {time.perf_counter() - started:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
