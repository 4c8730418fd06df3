"""The recording options every joints-reading command shares, and the reading behind them.

:func:`add_recording_options` adds ``--topic``, ``--jaw-topic``, ``--time-unit``, ``--rate``,
``--start``, ``--end``, ``--gaps``, ``--degrees`` and ``--max-bytes`` to a parser once;
:func:`load_trajectory` (``psm-id``, ``psm-view``) and :func:`load_logs` (``psm-identify``)
read a recording with them. A plain joints CSV read without any of these options goes through
:func:`psm_model.io.read_joint_trajectory` exactly as before (its time unit and the degree and
millimetre checks added); every other input is read by :func:`read_recording`, checked,
cropped and, where it must be uniform, resampled (:mod:`psm_model.recordings.resample`).
"""

from __future__ import annotations

import argparse
import logging
import os
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from psm_model.constants import PSM_JOINTS
from psm_model.errors import InputFileError
from psm_model.recordings.bounds import check_joint_values
from psm_model.recordings.joint_log import RecordedJoints
from psm_model.recordings.own_csv import is_canonical
from psm_model.recordings.reader import ReadOptions, container, read_recording
from psm_model.recordings.resample import MAX_RATE, Timing, crop, resample, timing
from psm_model.recordings.timebase import TIME_UNITS, detect_time_unit
from psm_model.recordings.units import check_rates, check_units, degrees_to_radians

logger = logging.getLogger(__name__)

#: Largest relative deviation of a psm-model CSV's intervals from their median that
#: psm-identify takes as uniform without resampling (the identification's own tolerance).
CSV_UNIFORM_TOLERANCE = 0.05
#: The slowest and fastest --rate a recording is resampled at [Hz] (the fastest the recordings'
#: own bound, :data:`psm_model.recordings.resample.MAX_RATE`; the grid's size is checked there too).
RESAMPLE_RATE_RANGE = (0.1, MAX_RATE)


@dataclass
class RecordingOptions:
    """The shared options (see :func:`add_recording_options`), defaults None / False."""

    topic: str | None = None
    jaw_topic: str | None = None
    time_unit: str | None = None
    rate: float | None = None
    start: float | None = None
    end: float | None = None
    gaps: str = "split"
    degrees: bool = False
    max_bytes: int | None = None

    @property
    def default(self) -> bool:
        """Whether no option was given."""
        return self == RecordingOptions()

    def read_options(self) -> ReadOptions:
        return ReadOptions(self.topic, self.jaw_topic, self.time_unit, self.max_bytes)


def add_recording_options(parser: argparse.ArgumentParser) -> None:
    """Add the recording options to ``parser`` (one group, documented in docs/cli.md)."""
    from psm_model.cli._common import bounded_int, non_negative_float, positive_float  # noqa: F401
    from psm_model.cli._types import bounded_float

    group = parser.add_argument_group("recordings (ROS bags, dVRK CSV exports; docs/identification.md)")
    group.add_argument("--topic", metavar="NAME", help="the arm's JointState topic (default: found, e.g. "
                       "/PSM1/measured_js or /dvrk/PSM1/state_joint_current)")
    group.add_argument("--jaw-topic", metavar="NAME", help="the jaw's JointState topic, merged by stamps (default: "
                       "found beside the arm topic)")
    group.add_argument("--time-unit", choices=tuple(TIME_UNITS), help="the unit of a CSV's time column (default: "
                       "detected from its steps; an ambiguous one is refused)")
    group.add_argument("--rate", type=bounded_float(*RESAMPLE_RATE_RANGE, " Hz"), metavar="HZ",
                       help=f"resample onto a uniform grid at this rate, 0.1 to {MAX_RATE:g} Hz, at most psm_model.io's "
                            "MAX_ROWS samples (default: a recording's median rate; a plain joints CSV as it is)")
    group.add_argument("--start", type=non_negative_float, metavar="S", help="skip the first S seconds")
    group.add_argument("--end", type=non_negative_float, metavar="S", help="stop S seconds after the start of the "
                       "recording")
    group.add_argument("--gaps", choices=("split", "refuse"), default="split", help="a pause longer than 5 samples: "
                       "split the recording into segments (each with its own edges), or refuse it (default: split)")
    group.add_argument("--degrees", action="store_true", help="the revolute joints' positions and velocities are in "
                       "degrees: convert them")
    group.add_argument("--max-bytes", type=bounded_int(1, 2 ** 50), metavar="N", help="the largest input read, in "
                       "bytes (default: 2 GiB for a CSV, 8 GiB for a bag)")


def recording_options(args: argparse.Namespace) -> RecordingOptions:
    """The options parsed by a parser given :func:`add_recording_options`."""
    return RecordingOptions(**{name: getattr(args, name) for name in RecordingOptions.__dataclass_fields__})


def _plain_csv(path) -> bool:
    """Whether ``path`` is read as before: stdin, a pipe, or a CSV whose header is psm-model's own."""
    if os.fspath(path) == "-" or not os.path.isfile(path):
        return container(path) == "csv"
    if container(path) != "csv":
        return False
    with open(path, "rb") as handle:
        for raw in handle:
            line = raw.decode("utf-8", "replace").lstrip("\ufeff").strip()
            if line and not line.startswith("#"):
                return is_canonical([c.strip() for c in line.split(",")])
    return True


def read_checked(path, options: RecordingOptions, progress=None) -> RecordedJoints:
    """The recording read, converted from degrees if asked, checked for unit mistakes, cropped
    (``progress(text)`` hears how far a bag's reading is)."""
    if options.end is not None and options.start is not None and options.end <= options.start:
        raise InputFileError(path, None, f"--end {options.end:g} is not after --start {options.start:g}")
    log = read_recording(path, options.read_options(), progress)
    if options.degrees:
        log = replace(log, q=degrees_to_radians(log.q),
                      velocity=None if log.velocity is None else degrees_to_radians(log.velocity),
                      acceleration=None if log.acceleration is None else degrees_to_radians(log.acceleration))
    check_units(log.q, log.path, options.degrees)
    for note in log.notes:
        logger.warning("%s: %s", path, note)
    return crop(log, options.start, options.end)


def segments(path, options: RecordingOptions, uniform: bool, progress=None) -> tuple[list[RecordedJoints], Timing]:
    """The recording as uniform segments (a plain CSV as it is where ``uniform`` is False or it is uniform)."""
    log = read_checked(path, options, progress)
    report = timing(log.t)
    if log.kind == "csv" and options.rate is None:
        dt = np.diff(log.t)
        if not uniform or (dt.size and np.all(np.abs(dt - report.step) <= CSV_UNIFORM_TOLERANCE * report.step)):
            return [log], report
    parts, report = resample(log, options.rate, options.gaps)
    if report.dropped or report.gaps:
        logger.warning("%s: %s; resampled%s", path, report.describe(),
                       f" into {len(parts)} segments" if len(parts) > 1 else "")
    return parts, report


def one_segment(path, parts: list[RecordedJoints], report: Timing, what: str) -> RecordedJoints:
    """The only segment, or an error naming the first gap."""
    if len(parts) == 1:
        return parts[0]
    start, length = report.gaps[0]
    raise InputFileError(path, None, f"{what} takes one stretch of samples, and the recording has {len(parts)} "
                         f"(a gap of {length:.4g} s at t = {start:.6g} s); choose one with --start/--end")


def load_trajectory(path, options: RecordingOptions):
    """A :class:`psm_model.io.JointTrajectory` for ``psm-id`` / ``psm-view`` from any recording."""
    from psm_model.io import JointTrajectory, read_joint_trajectory

    if options.default and _plain_csv(path):
        trajectory = read_joint_trajectory(path)
        unit, note = detect_time_unit(trajectory.t, trajectory.path, "t", None, seconds_declared=True)
        if note:
            logger.warning("%s: %s", trajectory.path, note)
        if unit != "s":
            trajectory = replace(trajectory, t=(trajectory.t - trajectory.t[0]) * TIME_UNITS[unit])
        check_joint_values(trajectory.path, {"position": trajectory.q, "velocity": trajectory.velocity,
                                             "acceleration": trajectory.acceleration}, PSM_JOINTS, trajectory.lines)
        check_units(trajectory.q, trajectory.path)
        return trajectory
    parts, report = segments(path, options, uniform=False)
    log = one_segment(path, parts, report, "this command")
    t = log.t - log.t[0] if log.kind != "csv" else log.t
    # the readers held the recorded rates to the same bounds; resampling's four-point Lagrange
    # can overshoot them (by up to 1/8 between two samples at the bound), so the grid is checked
    check_rates(log.velocity, log.acceleration, log.path, log.lines)
    return JointTrajectory(t=t, q=log.q, velocity=log.velocity, acceleration=log.acceleration, has_jaw=log.has_jaw,
                           path=Path(log.path), lines=log.lines)


def load_logs(path, options: RecordingOptions, single: str | None = None, minimum: int | None = None,
              needs: str = "identification") -> list:
    """The :class:`psm_model.identification.JointLog` segments of a recording, for ``psm-identify``
    (and ``psm-wrench``).

    Args:
        single: the command that takes one stretch only (e.g. ``"psm-identify check"``): a
            recording of more than one segment is refused naming it (None: every segment).
        minimum: the fewest samples of a segment (None: the identification's
            :data:`~psm_model.identification.logs.MINIMUM_SAMPLES`).
        needs: what needs the jaw and the efforts, named when they are missing.

    Raises:
        InputFileError: no jaw or no efforts recorded, too few samples (every segment), a gap
            with ``single``, or any reading error.
    """
    from psm_model.identification.logs import MINIMUM_SAMPLES, JointLog, check_log

    minimum = MINIMUM_SAMPLES if minimum is None else minimum
    parts, report = segments(path, options, uniform=True)
    first = parts[0]
    if not first.has_jaw:
        raise InputFileError(path, None, f"missing column 'jaw': {needs} needs the jaw (for a bag: its jaw "
                             "topic, --jaw-topic)")
    if first.effort is None:
        raise InputFileError(path, None, f"missing column 'yaw_effort': {needs} needs the measured efforts")
    if single is not None:
        parts = [one_segment(path, parts, report, single)]
    origin = first.t[0] if first.kind != "csv" else 0.0
    logs = [JointLog(t=p.t - origin, q=p.q, effort=p.effort if p.effort is not None else np.zeros_like(p.q),
                     velocity=p.velocity, path=Path(p.path)) for p in parts]
    long_enough = [log for log in logs if len(log) >= minimum]
    if len(logs) > 1 and long_enough and len(long_enough) < len(logs):
        logger.warning("%s: %d of %d segments are shorter than %d samples: left out", path,
                       len(logs) - len(long_enough), len(logs), minimum)
        logs = long_enough
    return [check_log(log, minimum) for log in logs]
