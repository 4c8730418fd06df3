"""``psm-view``: show a joint trajectory on the PSM, live in the browser or as one HTML file."""

from __future__ import annotations

import argparse
import contextlib
import os
import signal
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from psm_model.cli._meshes_option import meshes_value
from psm_model.cli._common import (output_path, ArgumentParser, add_model_options, add_verbosity, check_outputs,
                                   check_input_file, configure_logging, display_path, first_non_finite,
                                   limits_warning, report_errors, warn)
from psm_model.description.meshes import locate_meshes
from psm_model.errors import DimensionError
from psm_model.io import read_targets
from psm_model.cli._types import bounded_float, span
from psm_model.cli._recording_options import add_recording_options, load_trajectory, recording_options
from psm_model.backends import load_model
from psm_model.viewer.timeline import MAX_FRAMES, frame_count

PROGRAM = "psm-view"
#: The slowest and fastest --speed (x real time): a 10 s trajectory plays 1000 s to 0.1 s.
SPEED_RANGE = (0.01, 100.0)
#: The fewest and most --fps (frames or updates per second; a browser draws at most about 120).
FPS_RANGE = (1.0, 240.0)


def get_argument_parser() -> argparse.ArgumentParser:
    """The argument parser of ``psm-view``."""
    parser = ArgumentParser(
        prog=PROGRAM,
        description="Show a joint trajectory (a psm-ik output CSV: t,yaw,pitch,insertion,roll,wrist_pitch,"
                    "wrist_yaw[,jaw]) on the PSM with meshcat: live in a browser (a server on 127.0.0.1, "
                    "until Ctrl-C), or with --html as one self-contained HTML animation.",
        epilog="examples: psm-view joints.csv --targets circle.csv;  psm-view joints.csv --html arm.html "
               "(open arm.html#t=2.5 to pause at t = 2.5 s);  psm-view joints.csv --meshes ~/dvrk_model/meshes "
               "--html arm.html",
    )
    parser.add_argument("joints", type=Path, metavar="JOINTS.csv|REC",
                        help="the joint trajectory, or a recording (ROS bag, dVRK CSV export, see psm-log)")
    parser.add_argument("--html", type=output_path, metavar="FILE",
                        help="write one self-contained HTML animation here (atomically) instead of serving")
    parser.add_argument("--targets", type=Path, metavar="CSV",
                        help="also draw this target path (a psm-ik input CSV: t,x,y,z[,qx,qy,qz,qw])")
    add_model_options(parser, params=False)
    parser.add_argument("--meshes", nargs="?", const="", default=None, type=meshes_value, metavar="DIR|package",
                        help="draw the dVRK's own meshes from dvrk_model's meshes folder DIR; 'package': the "
                             "dvrk_model package on ROS_PACKAGE_PATH / AMENT_PREFIX_PATH; alone: $DVRK_MODEL_MESHES, "
                             "else that package (default: primitive shapes)")
    parser.add_argument("--urdf", type=Path, metavar="FILE",
                        help="show this PSM URDF instead (e.g. dvrk_model's PSM1.urdf; its joints matched to the CSV's "
                             "by name; --model and --tool are then not used)")
    parser.add_argument("--speed", type=bounded_float(*SPEED_RANGE), default=1.0, metavar="X",
                        help=f"playback speed, 2 = twice real time, {span(SPEED_RANGE)} (default: 1)")
    parser.add_argument("--loop", action="store_true", help="repeat the playback (default: play once)")
    parser.add_argument("--fps", type=bounded_float(*FPS_RANGE), default=30.0, metavar="N",
                        help=f"animation frames (HTML) or updates (live) per second, {span(FPS_RANGE)} (default: 30)")
    parser.add_argument("--no-wait", action="store_true",
                        help="live: start playing at once instead of when a browser opens the page")
    add_recording_options(parser)
    add_verbosity(parser)
    return parser


def _check_frame_count(trajectory, args) -> None:
    """Refuse more than MAX_FRAMES animation frames, before any work."""
    count = frame_count(trajectory.t, args.fps, args.speed)
    if count <= MAX_FRAMES:
        return
    duration = float(trajectory.t[-1] - trajectory.t[0]) / args.speed
    raise DimensionError(f"--fps {args.fps:g} would make {count:.4g} animation frames ({duration:g} s of playback "
                         f"at --speed {args.speed:g}), more than {MAX_FRAMES}: use a lower --fps (at most about "
                         f"{max(MAX_FRAMES - 2, 1) / duration:.3g}) or a higher --speed")


@contextlib.contextmanager
def _interruptible():
    """SIGINT raises KeyboardInterrupt inside the block (main thread only), then as before."""
    try:
        previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    except ValueError:  # not the main thread
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def _serve(replay, trajectory, args) -> int:
    from psm_model.viewer import MeshcatServer, build_scene, play

    # SIGINT as KeyboardInterrupt even where a parent shell ignores it (a live view runs until
    # stopped); SIGTERM and SIGHUP are report_errors' (128 + N), Ctrl-C 130. The server child is
    # shut down as the exception leaves the context.
    with _interruptible():
        with MeshcatServer() as server:
            vis = server.visualizer
            build_scene(vis, replay, animate=False)
            print(server.web_url, flush=True)
            if not args.no_wait:
                print("psm-view: open the URL above in a browser; playback starts when it connects "
                      "(Ctrl-C to stop)", file=sys.stderr, flush=True)
                server.window.wait_for_browser()
            print(f"psm-view: playing {trajectory.t[-1] - trajectory.t[0]:g} s at speed {args.speed:g}"
                  f"{' in a loop' if args.loop else ''} (Ctrl-C to stop)", file=sys.stderr, flush=True)
            play(vis, replay, trajectory.t, trajectory.q, loop=args.loop, rate=args.fps)
            print("psm-view: done; serving the last pose until Ctrl-C", file=sys.stderr, flush=True)
            while True:
                time.sleep(3600)
    return 0


@report_errors(PROGRAM)
def main(argv=None) -> int:
    """Run ``psm-view``; returns the exit code."""
    args = get_argument_parser().parse_args(argv)
    configure_logging(args.verbose)
    check_outputs([("--html", args.html)], [("the joints file", args.joints), ("the --targets file", args.targets),
                                            ("the --urdf file", args.urdf)])
    if args.urdf is not None and os.path.lexists(args.urdf):  # read by path (meshes beside it): a regular,
        check_input_file(args.urdf, "a URDF file", streams=False)  # bounded file (a missing one: its loader says)
    trajectory = load_trajectory(args.joints, recording_options(args))
    targets = read_targets(args.targets) if args.targets is not None else None
    _check_frame_count(trajectory, args)
    meshes = None if args.meshes is None else locate_meshes(args.meshes or None, need_folder=True)

    from psm_model.viewer import ArmGeometry, prepare_replay, write_replay_html
    from psm_model.viewer.models import csv_columns, load_other_urdf, with_dvrk_meshes

    if args.urdf is not None:
        psm = load_other_urdf(args.urdf, meshes)
        trajectory = replace(trajectory, q=trajectory.q[:, csv_columns(psm)], velocity=None, acceleration=None)
    else:
        psm = load_model(args.model, tool=args.tool, arm=args.arm)
        if meshes is not None:
            psm = with_dvrk_meshes(psm, meshes)
    tip = psm.forward_kinematics(trajectory.q, "tool_tip_link")[:, :3, 3]
    # meshcat draws in single precision: a tip beyond its range cannot be shown.
    first_non_finite(tip.astype(np.float32), trajectory.t, trajectory.lines, trajectory.path, "tool-tip position",
                     ("x", "y", "z"), reason="in single precision, as meshcat draws it; a joint value is too large")
    warning = limits_warning(psm, trajectory.q, trajectory.t, trajectory.lines, trajectory.path, "shown as given")
    if warning is not None:
        warn(warning)
    geometry = ArmGeometry(psm)
    replay = prepare_replay(geometry, trajectory, None if targets is None else targets.position,
                            fps=args.fps, speed=args.speed)
    if args.html is None:
        return _serve(replay, trajectory, args)
    write_replay_html(args.html, replay, loop=args.loop, title=f"psm-view {args.joints.name}")
    print(f"{PROGRAM}: wrote {display_path(args.html)} ({len(replay.q)} frames, {replay.duration:g} s at speed {args.speed:g}; "
          f"open {display_path(args.html)}#t=T to pause at trajectory time T)", file=sys.stderr)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
