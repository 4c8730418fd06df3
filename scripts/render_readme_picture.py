#!/usr/bin/env python3
"""Render the README picture, docs/figures/psm_arm.png: the PSM tracing psm-ik's circle.

The same pipeline as ``psm-ik circle -o j.csv && psm-view j.csv --html arm.html``, then a
screenshot of the page in headless Chromium (software WebGL, network off) at one trajectory
time (the page's ``#t=`` fragment), without meshcat's control panel.

    python scripts/render_readme_picture.py [--time 2.5] [--size 960x600] [-o docs/figures/psm_arm.png]

Needs Chromium (Debian: ``apt-get install chromium``).
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from psm_model.cli.ik import main as psm_ik
from psm_model.io import read_joint_trajectory
from psm_model.robot_model import load_model
from psm_model.viewer import ArmGeometry, prepare_replay, write_replay_html

REPO = Path(__file__).resolve().parents[1]


def find_browser() -> str:
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        found = shutil.which(name)
        if found:
            return found
    sys.exit("render_readme_picture: no chromium on PATH (Debian: apt-get install chromium)")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--time", type=float, default=2.5, help="trajectory time shown [s] (default: 2.5)")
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
        replay = prepare_replay(ArmGeometry(load_model()), trajectory, aspect=width / height)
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
    print(f"wrote {args.output} ({width} x {height}, t = {args.time:g} s of psm-ik's circle)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
