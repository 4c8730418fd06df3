#!/usr/bin/env python
"""CPU time of the identification's two fits on the shared real logs.

Usage::

    python scripts/bench_identify.py [--reference DIR] [--check] [--memory ROWS [ROWS ...]]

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

``--memory ROWS ...`` measures instead the peak resident memory and the wall time of
``psm-identify fit`` (the default fit) on long 1 kHz logs of those many rows, each in a
subprocess of its own, and the memory per hour of 1 kHz data (the slope between the smallest
and the largest). The logs are built in a temporary folder (removed after) from the 2018 log:
its positions interpolated to 1 kHz and tiled forward and backward (continuous at the
joins), its efforts those of the ``wpi2018`` set along them plus 2 % seeded noise, so that
the fit is well posed at any length. Below about 60,000 rows the peak is the fixed part
(the imports, cvxpy's programs: about 400 MB, the intercept of the measured 429, 510 and 718 MB
at 60,000, 200,000 and 600,000 rows less 0.55 kB a row) and the slope says little.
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
    parser.add_argument("--memory", type=int, nargs="+", metavar="ROWS",
                        help="peak memory and wall time of psm-identify fit on 1 kHz logs of these many rows instead")
    return parser


#: Samples per second of the long logs of ``--memory``, and samples in an hour of them.
LONG_RATE = 1000.0
HOUR_ROWS = 3_600_000


def _long_log(source: Path, rows: int, path: Path) -> None:
    """Write a 1 kHz log of ``rows`` samples built from ``source`` (module docstring)."""
    import numpy as np
    from scipy.interpolate import CubicSpline

    from psm_model.backends import load_model
    from psm_model.constants import PSM_JOINTS
    from psm_model.description.parameter_files import load_parameter_set
    from psm_model.identification import read_log
    from psm_model.identification.check import predict_efforts
    from psm_model.identification.logs import EFFORT_COLUMNS
    from psm_model.io import write_csv

    log = read_log(source)
    dt = 1.0 / LONG_RATE
    q = CubicSpline(log.t - log.t[0], log.q, axis=0)(np.arange(0.0, log.t[-1] - log.t[0], dt))
    repeats = -(-rows // len(q))
    q = np.concatenate([q if k % 2 == 0 else q[::-1] for k in range(repeats)])[:rows]
    t = dt * np.arange(rows)
    v = np.gradient(q, dt, axis=0)
    a = np.gradient(v, dt, axis=0)
    params = load_parameter_set("wpi2018")
    tau = predict_efforts(load_model(params.identified_for or "simplified", params="wpi2018"), params, q, v, a, t)
    tau += 0.02 * np.sqrt(np.mean(tau**2, axis=0)) * np.random.default_rng(1).normal(size=tau.shape)
    write_csv(path, ("t",) + PSM_JOINTS + EFFORT_COLUMNS, np.column_stack([t, q, tau]))


#: The child of ``--memory``: the command's main, then its own peak resident memory [kB] on stderr.
_CHILD = ("import resource, sys; from psm_model.cli.identify import main; code = main(sys.argv[1:]); "
          "print(f'peak-rss-kb {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss}', file=sys.stderr); "
          "sys.exit(code)")


def _memory(source: Path, sizes: list[int]) -> int:
    """Peak memory and wall time of ``psm-identify fit`` per size (module docstring)."""
    import os
    import subprocess
    import tempfile

    peaks = {}
    with tempfile.TemporaryDirectory(prefix="bench-identify-") as folder:
        for rows in sorted(set(sizes)):
            path = Path(folder) / f"long_{rows}.csv"
            _long_log(source, rows, path)
            env = dict(os.environ, OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1")
            start = time.monotonic()
            done = subprocess.run([sys.executable, "-c", _CHILD, "fit", str(path), "-o", str(Path(folder) / "set.yaml")],
                                  env=env, capture_output=True, text=True)
            wall = time.monotonic() - start
            lines = [line for line in done.stderr.splitlines() if line.startswith("peak-rss-kb ")]
            if done.returncode != 0 or not lines:
                print(f"bench_identify.py: the fit of {rows} rows failed: {done.stderr.strip()[-300:]}", file=sys.stderr)
                return 1
            peaks[rows] = int(lines[-1].split()[1]) / 1024.0
            print(f"psm-identify fit, {rows:,} rows at 1 kHz ({rows / LONG_RATE / 60:.1f} min): "
                  f"peak RSS {peaks[rows]:.0f} MB, wall {wall:.1f} s")
            path.unlink()
    if len(peaks) > 1:
        low, high = min(peaks), max(peaks)
        slope = (peaks[high] - peaks[low]) / (high - low)
        print(f"memory per hour of 1 kHz data ({low:,} to {high:,} rows): {slope * HOUR_ROWS:.0f} MB")
    return 0


def main(argv=None) -> int:
    args = get_argument_parser().parse_args(argv)
    logs = _reference(args.reference) / "dvrk_logs"
    train, drift = logs / "wpi_psm_excitation1_2018.csv", logs / "wpi_psm_excitation1_2019.csv"
    if not train.is_file() or not drift.is_file():
        print(f"bench_identify.py: the dVRK logs are not in {logs}", file=sys.stderr)
        return 2
    if args.memory:
        if min(args.memory) < 2000:
            print("bench_identify.py: --memory needs at least 2000 rows", file=sys.stderr)
            return 2
        return _memory(train, args.memory)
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
