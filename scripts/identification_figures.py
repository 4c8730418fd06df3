#!/usr/bin/env python
"""The tables and the figure of docs/identification.md, from the shared dVRK logs.

Usage::

    python scripts/identification_figures.py [--logs DIR] [--figure PNG] [--check]

Reads ``wpi_psm_excitation1_2018.csv`` (train) and ``wpi_psm_excitation1_2019.csv`` (drift)
from ``DIR`` (default ``<repo>/../shared/reference/dvrk_logs``; the logs are never copied into
the repository), and prints, as Markdown, the metric of the ``rbe501`` set, the shipped
``wpi2018`` set and Wang et al.'s published figures:

- on the 2018 log (the training log of wpi2018);
- on a time split of it: fitted (the same way as wpi2018, its smoothing) on the first 60 %,
  evaluated on the last 40 % that the fit never saw; also the unconstrained weighted least
  squares of the same split (not physical: negative masses), to show what consistency costs;
- on the 2019 re-recording (drift).

The figure (default ``docs/figures/identification_wpi2018.png``) shows measured and predicted
efforts per metric row on the 2019 log, for wpi2018 and rbe501. Everything goes through the
public API (``psm_model.identification``). ``--check`` writes nothing: it exits 1 when
docs/identification.md does not hold every table as printed. Exit codes: 0; 1 (``--check``
found the page out of date); 2 for a bad option or when the logs are not there.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from psm_model.cli import ArgumentParser, figure_png
from psm_model.description.parameter_files import load_parameter_set
from psm_model.identification import (
    WANG_2019,
    check_parameter_set,
    identify,
    preprocess,
    read_log,
)
from psm_model.identification.metric import METRIC_ROWS, to_metric_space
from psm_model.io import write_bytes_atomically

REPO = Path(__file__).resolve().parents[1]
LOGS = REPO.parent / "shared" / "reference" / "dvrk_logs"
FIGURE = REPO / "docs" / "figures" / "identification_wpi2018.png"
DOCUMENT = REPO / "docs" / "identification.md"
PROGRAM = "identification_figures.py"


def _row(name: str, values, digits: str = ".3f") -> str:
    return f"| {name} | " + " | ".join(format(v, digits) for v in values) + " |"


def _table(title: str, rows: list[tuple[str, np.ndarray]], digits: str = ".3f") -> str:
    head = "| " + title + " | " + " | ".join(r.replace("wrist_motor_", "wrist motor ") for r in METRIC_ROWS) + " |"
    rule = "|---" * (len(METRIC_ROWS) + 1) + "|"
    return "\n".join([head, rule] + [_row(name, values, digits) for name, values in rows])


def get_argument_parser() -> ArgumentParser:
    parser = ArgumentParser(prog=PROGRAM, description=__doc__.splitlines()[0])
    parser.add_argument("--logs", type=Path, default=LOGS, help="folder of the dVRK logs (default: %(default)s)")
    parser.add_argument("--figure", type=Path, default=FIGURE, help="the PNG written (default: %(default)s)")
    parser.add_argument("--check", action="store_true",
                        help="write nothing; exit 1 when docs/identification.md does not hold the tables")
    return parser


def main(argv=None) -> int:
    args = get_argument_parser().parse_args(argv)
    train_path = args.logs / "wpi_psm_excitation1_2018.csv"
    drift_path = args.logs / "wpi_psm_excitation1_2019.csv"
    missing = [path.name for path in (train_path, drift_path) if not path.is_file()]
    if missing:
        print(f"{PROGRAM}: {' and '.join(missing)} not in {args.logs}: give the folder of the dVRK logs with "
              "--logs DIR", file=sys.stderr)
        return 2
    train, drift = preprocess(read_log(train_path)), preprocess(read_log(drift_path))
    wang = np.array([WANG_2019[r] for r in METRIC_ROWS])
    shipped = load_parameter_set("wpi2018")

    checks = {(name, log.name): check_parameter_set(name, log) for name in ("rbe501", "wpi2018")
              for log in (train, drift)}
    cut = int(0.6 * len(train))
    head, tail = train.select(slice(0, cut)), train.select(slice(cut, len(train)))
    split = identify([head], model="simplified", smoothing=shipped.actuation.smoothing)
    split_wls = identify([head], model="simplified", smoothing=shipped.actuation.smoothing, consistent=False)

    tables = []
    tables.append(_table("2018 log (train)", [
        ("rbe501 (full model)", checks[("rbe501", train.name)].table.window_relative),
        ("wpi2018", checks[("wpi2018", train.name)].table.window_relative),
        ("Wang et al., their held-out log", wang)]))
    tables.append(_table("time split", [
        ("consistent (as wpi2018)", split.evaluate(tail).relative),
        ("unconstrained least squares (not physical)", split_wls.evaluate(tail).relative),
        ("Wang et al., their held-out log", wang)]))
    tables.append(_table("2019 log (drift)", [
        ("rbe501 (full model)", checks[("rbe501", drift.name)].table.window_relative),
        ("wpi2018", checks[("wpi2018", drift.name)].table.window_relative),
        ("Wang et al., their held-out log", wang)]))
    tables.append(_table("rms error", [
        ("wpi2018, 2018", checks[("wpi2018", train.name)].table.rms),
        ("wpi2018, 2019", checks[("wpi2018", drift.name)].table.rms)], digits=".2g"))
    if args.check:
        page = DOCUMENT.read_text(encoding="utf-8")
        stale = [table.splitlines()[0] for table in tables if table not in page]
        if stale:
            print(f"{PROGRAM}: {DOCUMENT} does not hold the table {stale[0]!r} as computed; "
                  f"paste `python scripts/identification_figures.py` output into it", file=sys.stderr)
            return 1
        print(f"{PROGRAM}: {DOCUMENT} holds the {len(tables)} tables as computed")
        return 0
    titles = ("Relative error in Wang et al.'s window (the first 1,111 samples after the cut):",
              "Relative error over the last 40 % of the 2018 log, fitted on the first 60 %:",
              "Relative error in the window on the 2019 re-recording (drift):",
              "rms error [N m; N] over the whole processed log:")
    print("\n\n".join(f"{title}\n\n{table}" for title, table in zip(titles, tables)))

    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    measured = to_metric_space(drift.effort)
    figure = Figure(figsize=(9, 11))
    FigureCanvasAgg(figure)
    figure.subplots_adjust(left=0.12, right=0.98, bottom=0.05, top=0.95, hspace=0.3)
    window = slice(0, 1111)
    t = drift.t[window]
    first = None
    for k, row in enumerate(METRIC_ROWS):
        axes = figure.add_subplot(len(METRIC_ROWS), 1, k + 1, sharex=first)
        first = first or axes
        axes.plot(t, measured[window, k], color="k", lw=1.2, label="measured (filtered)")
        axes.plot(t, to_metric_space(checks[("wpi2018", drift.name)].predicted)[window, k], color="tab:red",
                  lw=1.0, label="wpi2018")
        rbe = to_metric_space(checks[("rbe501", drift.name)].predicted)[window, k]
        axes.plot(t, np.clip(rbe, *_limits(measured[window, k])), color="tab:blue", lw=0.8, ls="--",
                  label="rbe501 (clipped)")
        axes.set_ylabel(f"{row.replace('_', ' ')}\n[{'N' if row == 'insertion' else 'N m'}]", fontsize="small")
        axes.grid(alpha=0.3)
        if k == 0:
            axes.set_title("2019 re-recording (not fitted on), Wang et al.'s window", fontsize="medium")
            axes.legend(fontsize="small", loc="upper right", ncol=3)
    figure.axes[-1].set_xlabel("t [s]")
    write_bytes_atomically(args.figure, figure_png(figure, dpi=80))
    print(f"\nwrote {args.figure}")
    return 0


def _limits(values: np.ndarray) -> tuple[float, float]:
    span = float(np.max(values) - np.min(values))
    return float(np.min(values) - 0.5 * span), float(np.max(values) + 0.5 * span)


if __name__ == "__main__":
    sys.exit(main())
