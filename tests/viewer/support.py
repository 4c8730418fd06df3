"""Helpers of the viewer tests: joint trajectories, decoding exported HTML, headless Chromium."""

from __future__ import annotations

import base64
import json
import os
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest
import umsgpack

from psm_model.constants import PSM_JOINTS
from psm_model.io import write_csv

#: Window size of the browser screenshots [px].
WINDOW = (640, 480)


def sinusoidal_joints(duration: float = 3.0, rate: float = 50.0):
    """A few seconds of smooth joint motion inside the limits: (t (N,), q (N, 7)).

    Every joint moves; pitch swings by +-0.5 rad (the parallelogram visibly folds), the jaw
    opens from 0.1 to 0.9 rad.
    """
    t = np.linspace(0.0, duration, int(round(duration * rate)) + 1)
    phase = 2 * np.pi * t / duration
    q = np.column_stack([
        0.4 * np.sin(phase),                 # yaw
        0.5 * np.sin(2 * phase),             # pitch
        0.12 + 0.06 * np.sin(phase),         # insertion
        0.8 * np.sin(phase),                 # roll
        0.6 * np.sin(2 * phase),             # wrist_pitch
        0.4 * np.cos(phase),                 # wrist_yaw
        0.5 - 0.4 * np.cos(phase),           # jaw
    ])
    return t, q


def write_joints(path: Path, t, q, jaw: bool = True) -> Path:
    """A joints CSV (psm-ik output format) at ``path``."""
    columns = PSM_JOINTS if jaw else PSM_JOINTS[:-1]
    return write_csv(path, ("t",) + columns, np.column_stack([t, np.asarray(q)[:, :len(columns)]]))


def decode_html_commands(text: str) -> list[dict]:
    """The meshcat commands embedded in a page written by ``psm_model.viewer.export``."""
    match = re.search(r"var commands = (\[.*?\]);", text, flags=re.S)
    assert match, "no command list in the page"
    return [umsgpack.unpackb(base64.b64decode(item)) for item in json.loads(match.group(1))]


def chromium_or_skip() -> str:
    """The Chromium executable; skips the test when there is none, unless CI is set (fails)."""
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        found = shutil.which(name)
        if found:
            return found
    message = "no chromium executable on PATH (Debian: apt-get install chromium)"
    if os.environ.get("CI"):
        pytest.fail(f"{message}; CI is set, so the browser test must run")
    pytest.skip(message)


def screenshot(browser: str, page: Path, png: Path, fragment: str = "", window=WINDOW,
               offline: bool = True, budget_ms: int = 4000) -> np.ndarray:
    """Render a local page in headless Chromium and return the screenshot, (H, W, 3) uint8.

    With ``offline`` every host name fails to resolve, so a page that needed the network
    would not render.
    """
    from PIL import Image

    with tempfile.TemporaryDirectory(prefix="psm-view-chromium-") as profile:
        command = [browser, "--headless", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader",
                   "--disable-background-networking", f"--user-data-dir={profile}", "--hide-scrollbars",
                   f"--window-size={window[0]},{window[1]}", f"--virtual-time-budget={budget_ms}",
                   f"--screenshot={png}"]
        if offline:
            command.append("--host-resolver-rules=MAP * ~NOTFOUND")
        command.append(page.resolve().as_uri() + fragment)
        result = subprocess.run(command, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0 and png.is_file(), f"chromium failed ({result.returncode}): {result.stderr[-2000:]}"
    with Image.open(png) as image:
        return np.asarray(image.convert("RGB"))


#: The dVRK meshes beside the repository (not in it: they are dvrk_model's).
SHARED_MESHES = Path(__file__).resolve().parents[2].parent / "shared" / "reference" / "dvrk_model_meshes"


def shared_meshes_or_skip(required_in_ci: bool = False) -> Path:
    """The shared dVRK meshes folder; skips the test when it is absent (fails instead when
    ``required_in_ci`` and the environment variable CI is set)."""
    if (SHARED_MESHES / "arms").is_dir():
        return SHARED_MESHES
    message = f"dVRK meshes not available: {SHARED_MESHES} (needs ../shared/reference beside the repo)"
    if required_in_ci and os.environ.get("CI"):
        pytest.fail(f"{message}; CI is set, so this test must run")
    pytest.skip(message)
