#!/usr/bin/env python
"""CPU time of the identification's two fits on the shared real logs.

Usage::

    python scripts/bench_identify.py [--reference DIR] [--check]

Times, as process CPU time (``time.process_time``, all threads) after the imports and one
untimed model load:

- the default fit (``psm_model.identification.identify``, smoothing ``auto``: six validation
  fits and the final one) of the whole 2018 log (30 s at 200 Hz); target under 10 s;
- the actuation refit (``psm_model.identification.refit.refit``) of ``wpi2018`` on the first
  10 s of the 2019 log; target under 3 s.

The logs are read from ``DIR/dvrk_logs`` (default: ``../shared/reference`` beside the
checkout, or beside its parent for a worktree); without them the script says so and exits 2.
Set ``OPENBLAS_NUM_THREADS=1`` as ``psm-identify`` does: the fits' matrices are small and
more BLAS threads only spin.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _reference(given: Path | None) -> Path:
    if given is not None:
        return given
    for candidate in (ROOT.parent / "shared" / "reference", ROOT.parent.parent / "shared" / "reference"):
        if candidate.is_dir():
            return candidate
    return ROOT.parent / "shared" / "reference"


#: The CPU targets [s]: the default fit of the 30 s log, and the actuation refit.
TARGETS = {"fit": 10.0, "refit": 3.0}


def get_argument_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="bench_identify.py", description=__doc__.splitlines()[0])
    parser.add_argument("--reference", type=Path, metavar="DIR", help="the shared reference folder")
    parser.add_argument("--check", action="store_true",
                        help="exit 1 when a time misses its target (CPU time on this machine: informative, not a test)")
    return parser


def main(argv=None) -> int:
    args = get_argument_parser().parse_args(argv)
    logs = _reference(args.reference) / "dvrk_logs"
    train, drift = logs / "wpi_psm_excitation1_2018.csv", logs / "wpi_psm_excitation1_2019.csv"
    if not train.is_file() or not drift.is_file():
        print(f"bench_identify.py: the dVRK logs are not in {logs}", file=sys.stderr)
        return 2
    from psm_model.backends import load_model
    from psm_model.description.parameter_files import load_parameter_set
    from psm_model.identification import identify, read_log
    from psm_model.identification.refit import refit
    from psm_model.identification.split import time_split

    load_model("simplified", params="rbe501")  # the rendering and its cache, untimed
    log_2018, log_2019 = read_log(train), read_log(drift)
    start = time.process_time()
    identify([log_2018])
    times = {"fit": time.process_time() - start}
    head = time_split(log_2019, 10.0 / ((len(log_2019) - 400) / log_2019.sample_rate))[0]
    base = load_parameter_set("wpi2018")
    start = time.process_time()
    refit(base, [head])
    times["refit"] = time.process_time() - start
    print(f"default fit of the 30 s 2018 log: {times['fit']:.2f} s CPU (target < {TARGETS['fit']:g} s)")
    print(f"actuation refit on 10 s of the 2019 log: {times['refit']:.2f} s CPU (target < {TARGETS['refit']:g} s)")
    missed = [name for name, seconds in times.items() if seconds >= TARGETS[name]]
    if args.check and missed:
        print(f"bench_identify.py: over target: {', '.join(missed)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
