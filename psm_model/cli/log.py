"""``psm-log``: a recording (ROS bag, dVRK CSV export, joints CSV) as the joints CSV the commands use.

- ``psm-log REC -o joints.csv``: ``t`` from 0 [s], the joints [rad; m], ``<joint>_vel`` and
  ``<joint>_effort`` where recorded, on a uniform grid; a recording split by gaps gives one
  file per segment (``joints-1.csv``, ``joints-2.csv`` ...). Without ``-o`` the CSV goes to
  stdout (one segment only).
- ``psm-log REC --info``: the topics (types, counts, rates, jitter, duration) and what the
  commands would read.

Input errors give one line on stderr, exit 2, and write nothing.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
from pathlib import Path

import numpy as np

from psm_model._files import OutputSet, display_path
from psm_model.cli._common import (output_path, ArgumentParser, Progress, add_verbosity, check_outputs, check_stdout,
                                   configure_logging, report_errors)
from psm_model.constants import ARM_JOINTS, PSM_JOINTS
from psm_model.errors import InputFileError
from psm_model.io import format_rows
from psm_model.cli._outputs import warn_not_written
from psm_model.cli._recording_options import add_recording_options, recording_options, segments

PROGRAM = "psm-log"


def get_argument_parser() -> argparse.ArgumentParser:
    """The argument parser of ``psm-log``."""
    parser = ArgumentParser(
        prog=PROGRAM,
        description="Read a dVRK recording (ROS 1 .bag, ROS 2 bag folder / .db3 / .mcap, the dVRK's CSV exports, or "
                    "a joints CSV under ROS joint names) and write the joints CSV that psm-id, psm-view and "
                    "psm-identify use: t from 0 on a uniform grid, the joints, _vel and _effort columns.",
        epilog="example: psm-log run.bag --info && psm-log run.bag -o joints.csv && "
               "psm-identify fit joints.csv -o my_arm.yaml",
    )
    parser.add_argument("recording", type=Path, metavar="REC", help="the recording: a file, a ROS 2 bag folder, or - "
                        "(a joints CSV on stdin)")
    parser.add_argument("-o", "--output", type=output_path, metavar="CSV",
                        help="write the joints CSV here (atomically; one file per segment, -1, -2 ... before the "
                             "suffix, when gaps split the recording) instead of stdout")
    parser.add_argument("--info", action="store_true", help="list the topics and what would be read; write no CSV")
    add_recording_options(parser)
    add_verbosity(parser)
    return parser


def joints_csv(part) -> str:
    """A segment as a joints CSV: t from the segment's start, joints, _vel and _effort columns."""
    joints = PSM_JOINTS if part.has_jaw else ARM_JOINTS
    columns = [PSM_JOINTS.index(j) for j in joints]
    header = ["t", *joints]
    data = [part.t - part.t[0], part.q[:, columns]]
    for suffix, values in (("vel", part.velocity), ("effort", part.effort)):
        if values is not None:
            header += [f"{j}_{suffix}" for j in joints]
            data.append(values[:, columns])
    return format_rows(header, np.column_stack(data))


def _segment_paths(output: Path, count: int) -> list[Path]:
    if count == 1:
        return [output]
    return [output.with_name(f"{output.stem}-{k}{output.suffix}") for k in range(1, count + 1)]


def stale_segments(output: Path, written: list[Path]) -> list[Path]:
    """Files beside ``output`` that look like segments of it (``stem-K.suffix``, and ``output``
    itself when the run writes segments) but are not among ``written``: an earlier run's."""
    pattern = re.compile(rf"{re.escape(output.stem)}-([0-9]+){re.escape(output.suffix)}")
    folder = output.parent
    found = [(int(match.group(1)), folder / name) for name in os.listdir(folder)
             if (match := pattern.fullmatch(name)) is not None]
    stale = [path for _, path in sorted(found) if path not in written]
    if output not in written and output.exists():
        stale.insert(0, output)
    return stale


def _info(args, options) -> int:
    from psm_model.recordings.info import topic_lines

    for line in topic_lines(args.recording, options.max_bytes):
        print(line)
    parts, report = segments(args.recording, options, uniform=True)
    first = parts[0]
    print(f"read: {first.source}" + ("" if first.has_jaw else " (no jaw)") + ", positions"
          + (", velocities" if first.velocity is not None else "") + (", efforts" if first.effort is not None else ""))
    print(f"stamps: {report.describe()}")
    for k, part in enumerate(parts, start=1):
        print(f"segment {k}: t = {part.t[0] - parts[0].t[0]:.6g} .. {part.t[-1] - parts[0].t[0]:.6g} s, "
              f"{len(part):,} samples at {(len(part) - 1) / (part.t[-1] - part.t[0]):.6g} Hz")
    return 0


@report_errors(PROGRAM)
def main(argv=None) -> int:
    """Run ``psm-log``; returns the exit code."""
    parser = get_argument_parser()
    args = parser.parse_args(argv)
    if args.info and args.output is not None:
        parser.error("--info writes no CSV; leave -o out")
    configure_logging(args.verbose)
    options = recording_options(args)
    if args.info:
        return _info(args, options)
    check_outputs([("-o", args.output)], [("the recording", args.recording)])
    if args.output is None:
        check_stdout("the joints CSV")
    progress = Progress(PROGRAM)
    try:
        parts, report = segments(args.recording, options, uniform=True, progress=progress.update)
    finally:
        progress.close()
    if args.output is None and len(parts) > 1:
        start, length = report.gaps[0]
        raise InputFileError(args.recording, None, f"{len(parts)} segments (a gap of {length:.4g} s at t = {start:.6g} "
                             "s) do not fit on stdout: give -o FILE (one file per segment) or --start/--end")
    paths = _segment_paths(args.output, len(parts)) if args.output is not None else []
    if len(paths) > 1:
        check_outputs([("-o", p) for p in paths], [("the recording", args.recording)])
    messages = sys.stderr if args.output is None else sys.stdout
    stale = stale_segments(args.output, paths) if args.output is not None else []
    with OutputSet() as outputs:
        for k, part in enumerate(parts):
            text = joints_csv(part)
            if args.output is None:
                outputs.add_stdout(text)
            else:
                outputs.add(paths[k], text.encode("utf-8"), "-o")
        outputs.commit()
    print(f"{PROGRAM}: {display_path(args.recording)}: {parts[0].source}; {report.describe()}", file=messages)
    if paths:
        print(f"{PROGRAM}: wrote {', '.join(display_path(p) for p in paths)}", file=messages)
    warn_not_written(PROGRAM, [display_path(p) for p in stale], "named like this run's segments but not written by "
                     "it: ", " (an earlier run's? left as they are)")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
