#!/usr/bin/env python3
"""Render the README picture, docs/figures/psm_arm.png: the PSM, drawn with the dVRK's own
meshes, tracing psm-ik's circle.

The same pipeline as ``psm-ik circle -o j.csv && psm-view j.csv --meshes DIR --html arm.html``,
then a screenshot of the page in headless Chromium (software WebGL, network off) at one
trajectory time (the page's ``#t=`` fragment), without meshcat's control panel. The camera is framed on the
pose shown (psm-view frames the whole trajectory), from ``--direction``.

    python scripts/render_readme_picture.py [--meshes DIR] [--time 2.5] [--size 960x600] [-o docs/figures/psm_arm.png]

The meshes folder defaults to ``$DVRK_MODEL_MESHES``, else ``../shared/reference/dvrk_model_meshes``
beside the repository (``--meshes none`` draws the URDF's primitives). Needs Chromium (Debian:
``apt-get install chromium``).
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from psm_model.cli.ik import main as psm_ik
from psm_model.description.meshes import ENV_VARIABLE, MeshSource, locate_meshes
from psm_model.io import read_joint_trajectory
from psm_model.robot_model import load_model
from psm_model.viewer import ArmGeometry, frame_points, interpolate_joints, prepare_replay, write_replay_html
from psm_model.viewer.models import with_dvrk_meshes

REPO = Path(__file__).resolve().parents[1]
SHARED_MESHES = REPO.parent / "shared" / "reference" / "dvrk_model_meshes"


def mesh_source(value: str | None) -> MeshSource | None:
    if value == "none":
        return None
    if value is None and not os.environ.get(ENV_VARIABLE):
        value = str(SHARED_MESHES)
    return locate_meshes(value)


def find_browser() -> str:
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        found = shutil.which(name)
        if found:
            return found
    sys.exit("render_readme_picture: no chromium on PATH (Debian: apt-get install chromium)")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--meshes", metavar="DIR|none",
                        help=f"dvrk_model's meshes folder (default: ${ENV_VARIABLE}, else {SHARED_MESHES})")
    parser.add_argument("--time", type=float, default=2.5, help="trajectory time shown [s] (default: 2.5)")
    parser.add_argument("--direction", type=float, nargs=3, default=(1.0, 0.3, 0.35), metavar=("X", "Y", "Z"),
                        help="from the arm towards the eye, in rcm_link (default: psm-view's, 1 0.3 0.35)")
    parser.add_argument("--size", default="960x600", help="picture size WxH [px] (default: 960x600)")
    parser.add_argument("-o", "--output", type=Path, default=REPO / "docs" / "figures" / "psm_arm.png")
    args = parser.parse_args()
    width, height = (int(v) for v in args.size.lower().split("x"))
    browser = find_browser()
    with tempfile.TemporaryDirectory(prefix="psm-readme-") as folder:
        folder = Path(folder)
        joints = folder / "circle_joints.csv"
        if psm_ik(["circle", "-o", str(joints)]) != 0:
            return 1
        trajectory = read_joint_trajectory(joints)
        psm = load_model()
        source = mesh_source(args.meshes)
        if source is not None:
            psm = with_dvrk_meshes(psm, source)
        arm = ArmGeometry(psm)
        replay = prepare_replay(arm, trajectory, aspect=width / height)
        # frame the camera on the pose shown (psm-view frames the whole trajectory)
        shown = interpolate_joints(trajectory.t, trajectory.q, np.array([args.time]))
        points = np.vstack([arm.corner_points(shown), replay.tip_path])
        replay = dataclasses.replace(replay, view=frame_points(points, direction=args.direction, aspect=width / height,
                                                               fill=0.9))
        page = write_replay_html(folder / "arm.html", replay, controls=False, title="PSM")
        picture = folder / "psm_arm.png"
        command = [browser, "--headless", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader",
                   "--disable-background-networking", "--host-resolver-rules=MAP * ~NOTFOUND",
                   f"--user-data-dir={folder / 'profile'}", "--hide-scrollbars", f"--window-size={width},{height}",
                   "--virtual-time-budget=5000", f"--screenshot={picture}",
                   f"{page.as_uri()}#t={args.time!r}"]
        result = subprocess.run(command, capture_output=True, text=True, timeout=300)
        if result.returncode != 0 or not picture.is_file():
            sys.exit(f"render_readme_picture: chromium failed ({result.returncode}): {result.stderr[-2000:]}")
        args.output.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(picture, args.output)
    drawn = "the URDF's primitives" if source is None else f"dVRK meshes from {source.folder}"
    print(f"wrote {args.output} ({width} x {height}, t = {args.time:g} s of psm-ik's circle, {drawn})", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
