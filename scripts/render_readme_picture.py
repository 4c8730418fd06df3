#!/usr/bin/env python3
"""Render the README picture, docs/figures/psm_arm.png: the PSM, drawn with the dVRK's own
meshes, tracing psm-ik's circle.

The same pipeline as ``psm-ik circle -o j.csv && psm-view j.csv --meshes DIR --html arm.html``,
then a screenshot of the page in headless Chromium (software WebGL, network off) at one
trajectory time (the page's ``#t=`` fragment), without meshcat's control panel. The camera is
framed on the pose shown (psm-view frames the whole trajectory), from ``--direction``.

    python scripts/render_readme_picture.py [--meshes DIR] [--time 2.5] [--size 960x600] [-o FILE]
    python scripts/render_readme_picture.py --check

The meshes folder defaults to ``$DVRK_MODEL_MESHES``, else ``../shared/reference/dvrk_model_meshes``
beside the repository (``--meshes none`` draws the URDF's primitives). ``--check`` renders to a
temporary file and writes nothing: it checks that Chromium produced a PNG of the requested
size. Needs Chromium (Debian: ``apt-get install chromium``). Exit codes: 0; 1 when Chromium
fails or its picture is not the requested PNG; 2 for a bad option, no Chromium or a library
error (one line).
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import io
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from psm_model import PsmModel
from psm_model.cli import ArgumentParser, finite_float, non_negative_float, report_errors
from psm_model.cli.ik import main as psm_ik
from psm_model.description.meshes import ENV_VARIABLE, MeshSource, locate_meshes
from psm_model.io import read_joint_trajectory, write_bytes_atomically
from psm_model.viewer import ArmGeometry, frame_points, interpolate_joints, prepare_replay, write_replay_html
from psm_model.viewer.models import with_dvrk_meshes

PROGRAM = "render_readme_picture.py"
REPO = Path(__file__).resolve().parents[1]
DEFAULT_OUTPUT = REPO / "docs" / "figures" / "psm_arm.png"
SHARED_MESHES = REPO.parent / "shared" / "reference" / "dvrk_model_meshes"
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")


def picture_size(text: str) -> tuple[int, int]:
    """argparse type: ``WxH`` in pixels, each 16 .. 8192."""
    match = re.fullmatch(r"(\d+)[xX](\d+)", text.strip())
    if not match or not all(16 <= int(v) <= 8192 for v in match.groups()):
        raise argparse.ArgumentTypeError(f"not WxH with 16 .. 8192 pixels each: {text!r}")
    return int(match.group(1)), int(match.group(2))


class MissingMeshes(Exception):
    """The default meshes folder is absent and none was given."""


def mesh_source(value: str | None) -> MeshSource | None:
    """The meshes to draw: ``none``, a folder, else ``$DVRK_MODEL_MESHES`` or the shared folder."""
    if value == "none":
        return None
    if value is None and not os.environ.get(ENV_VARIABLE):
        if not SHARED_MESHES.is_dir():
            raise MissingMeshes(f"no dVRK meshes: ${ENV_VARIABLE} is not set and {SHARED_MESHES} is absent; give "
                                f"dvrk_model's meshes folder with --meshes DIR or {ENV_VARIABLE}=DIR "
                                "(--meshes none draws the primitives)")
        value = str(SHARED_MESHES)
    return locate_meshes(value)


def get_argument_parser() -> ArgumentParser:
    parser = ArgumentParser(prog=PROGRAM, description=__doc__.splitlines()[0])
    parser.add_argument("--meshes", metavar="DIR|none",
                        help=f"dvrk_model's meshes folder (default: ${ENV_VARIABLE}, else {SHARED_MESHES})")
    parser.add_argument("--time", type=non_negative_float, default=2.5,
                        help="trajectory time shown [s] (default: 2.5)")
    parser.add_argument("--direction", type=finite_float, nargs=3, default=(1.0, 0.3, 0.35),
                        metavar=("X", "Y", "Z"),
                        help="from the arm towards the eye, in rcm_link (default: psm-view's, 1 0.3 0.35)")
    parser.add_argument("--size", type=picture_size, default=(960, 600),
                        help="picture size WxH [px] (default: 960x600)")
    parser.add_argument("-o", "--output", type=Path, default=DEFAULT_OUTPUT, help="the PNG (default: %(default)s)")
    parser.add_argument("--check", action="store_true", help="render to a temporary file, check it, write nothing")
    return parser


def png_size(payload: bytes) -> tuple[int, int] | None:
    """Width and height of a PNG, or None when ``payload`` is not one."""
    if not payload.startswith(PNG_SIGNATURE) or payload[12:16] != b"IHDR":
        return None
    return struct.unpack(">II", payload[16:24])


def render(browser: str, source: MeshSource | None, time: float, direction, width: int, height: int) -> bytes:
    """The PNG of psm-ik's circle at ``time`` [s], ``width`` x ``height`` pixels."""
    with tempfile.TemporaryDirectory(prefix="psm-readme-") as name:
        folder = Path(name)
        joints = folder / "circle_joints.csv"
        with contextlib.redirect_stdout(io.StringIO()):  # psm-ik's summary line
            status = psm_ik(["circle", "-o", str(joints)])
        if status != 0:
            raise RuntimeError("psm-ik circle failed")
        trajectory = read_joint_trajectory(joints)
        psm = PsmModel.from_variant()
        if source is not None:
            psm = with_dvrk_meshes(psm, source)
        arm = ArmGeometry(psm)
        replay = prepare_replay(arm, trajectory, aspect=width / height)
        # frame the camera on the pose shown (psm-view frames the whole trajectory)
        shown = interpolate_joints(trajectory.t, trajectory.q, np.array([time]))
        points = np.vstack([arm.corner_points(shown), replay.tip_path])
        replay = dataclasses.replace(replay, view=frame_points(points, direction=direction, aspect=width / height,
                                                               fill=0.9))
        page = write_replay_html(folder / "arm.html", replay, controls=False, title="PSM")
        picture = folder / "psm_arm.png"
        command = [browser, "--headless", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader",
                   "--disable-background-networking", "--host-resolver-rules=MAP * ~NOTFOUND",
                   f"--user-data-dir={folder / 'profile'}", "--hide-scrollbars", f"--window-size={width},{height}",
                   "--virtual-time-budget=5000", f"--screenshot={picture}", f"{page.as_uri()}#t={time!r}"]
        result = subprocess.run(command, capture_output=True, text=True, timeout=300)
        if result.returncode != 0 or not picture.is_file():
            raise RuntimeError(f"chromium failed ({result.returncode}): {result.stderr.strip()[-300:]}")
        return picture.read_bytes()


@report_errors(PROGRAM)
def main(argv=None) -> int:
    parser = get_argument_parser()
    args = parser.parse_args(argv)
    try:
        source = mesh_source(args.meshes)
    except MissingMeshes as exc:
        print(f"{PROGRAM}: {exc}", file=sys.stderr)
        return 2
    browser = next((found for found in map(shutil.which, BROWSERS) if found), None)
    if browser is None:
        parser.error("no chromium on PATH (Debian: apt-get install chromium)")
        return 2  # not reached: parser.error exits
    width, height = args.size
    try:
        payload = render(browser, source, args.time, args.direction, width, height)
    except RuntimeError as exc:
        print(f"{PROGRAM}: {exc}", file=sys.stderr)
        return 1
    if png_size(payload) != (width, height):
        print(f"{PROGRAM}: chromium's picture is not a {width} x {height} PNG (size {png_size(payload)})",
              file=sys.stderr)
        return 1
    drawn = "the URDF's primitives" if source is None else f"dVRK meshes from {source.folder}"
    if args.check:
        print(f"{PROGRAM}: chromium rendered a {width} x {height} PNG ({len(payload)} bytes, {drawn}); "
              "nothing written")
        return 0
    write_bytes_atomically(args.output, payload)
    print(f"wrote {args.output} ({width} x {height}, t = {args.time:g} s of psm-ik's circle, {drawn})",
          file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
