"""The exported HTML in a real browser: headless Chromium (software WebGL) renders the arm, with
the network switched off, and the arm moves between two animation times; once with the URDF's
primitives, once with the dVRK's own meshes (from ../shared/reference beside the repository).

Skips when there is no Chromium or no ../shared, unless the environment variable CI is set (then
it fails).
"""

from __future__ import annotations

import numpy as np
import pytest

from psm_model.cli.view import main
from psm_model.viewer import ArmGeometry, RecordingWindow, prepare_replay, set_stage, write_html
from psm_model.io import read_joint_trajectory

from psm_model.description.meshes import MeshSource
from psm_model.viewer.models import with_dvrk_meshes

from .support import WINDOW, chromium_or_skip, screenshot, shared_meshes_or_skip, sinusoidal_joints, write_joints


def _changed(a: np.ndarray, b: np.ndarray, threshold: int = 40) -> np.ndarray:
    """Pixels whose colour differs by more than ``threshold`` (sum over RGB, 0..765)."""
    return np.abs(a.astype(int) - b.astype(int)).sum(axis=2) > threshold


def _saturated(image: np.ndarray, threshold: int = 90) -> np.ndarray:
    """Strongly coloured pixels (max - min channel above ``threshold``): the arm's paints, not
    the grey-blue background, the grid or the black shaft."""
    pixels = image.astype(int)
    return pixels.max(axis=2) - pixels.min(axis=2) > threshold


@pytest.fixture(scope="module")
def pictures(tmp_path_factory, full_psm):
    browser = chromium_or_skip()
    folder = tmp_path_factory.mktemp("browser")
    t, q = sinusoidal_joints(duration=3.0, rate=30.0)
    joints = write_joints(folder / "joints.csv", t, q)
    page = folder / "arm.html"
    assert main([str(joints), "--html", str(page)]) == 0
    # the same stage (background, floor, camera) without the arm or paths
    replay = prepare_replay(ArmGeometry(full_psm), read_joint_trajectory(joints))
    window = RecordingWindow()
    set_stage(window.visualizer(), replay.view, replay.box)
    empty = write_html(folder / "empty.html", window)
    return {
        "empty": screenshot(browser, empty, folder / "empty.png"),
        "start": screenshot(browser, page, folder / "start.png", "#t=0"),
        "quarter": screenshot(browser, page, folder / "quarter.png", "#t=0.75"),
        "period": screenshot(browser, page, folder / "period.png", "#t=3.0"),
        "folder": folder,
    }


@pytest.mark.slow  # about a minute or more on 2 cores: pytest -m 'not slow' skips it
def test_the_arm_is_in_view(pictures):
    empty, start = pictures["empty"], pictures["start"]
    assert start.shape == (WINDOW[1], WINDOW[0], 3)
    changed = _changed(start, empty)
    share = changed.mean()
    assert share > 0.03, f"only {share:.2%} of the picture differs from the empty scene ({pictures['folder']})"
    rows, columns = np.nonzero(changed)
    width = (columns.max() - columns.min()) / start.shape[1]
    height = (rows.max() - rows.min()) / start.shape[0]
    assert max(width, height) > 0.5, f"the arm spans only {width:.0%} x {height:.0%} of the view"
    coloured = _saturated(start).mean()
    assert _saturated(empty).mean() < 0.001, "the empty scene has coloured pixels"
    assert coloured > 0.005, f"only {coloured:.2%} of the picture shows the arm's colours"


def test_the_arm_moves_between_two_times(pictures):
    moved = _changed(pictures["start"], pictures["quarter"]).mean()
    assert moved > 0.01, f"only {moved:.2%} of the picture changed between t = 0 and t = 0.75 s"
    # the motion is periodic over its 3 s: the page seeks to trajectory times, so t = 3 s looks
    # like t = 0 again
    same = _changed(pictures["start"], pictures["period"]).mean()
    assert same < 0.002, f"{same:.2%} of the picture differs between t = 0 and t = 3 s (one period)"


@pytest.fixture(scope="module")
def mesh_pictures(tmp_path_factory, full_psm):
    browser = chromium_or_skip()
    meshes = shared_meshes_or_skip(required_in_ci=True)
    folder = tmp_path_factory.mktemp("browser-meshes")
    t, q = sinusoidal_joints(duration=3.0, rate=30.0)
    joints = write_joints(folder / "joints.csv", t, q)
    page = folder / "arm.html"
    assert main([str(joints), "--meshes", str(meshes), "--html", str(page)]) == 0
    replay = prepare_replay(ArmGeometry(with_dvrk_meshes(full_psm, MeshSource(meshes))), read_joint_trajectory(joints))
    window = RecordingWindow()
    set_stage(window.visualizer(), replay.view, replay.box)
    empty = write_html(folder / "empty.html", window)
    return {
        "empty": screenshot(browser, empty, folder / "empty.png"),
        "start": screenshot(browser, page, folder / "start.png", "#t=0", budget_ms=8000),
        "quarter": screenshot(browser, page, folder / "quarter.png", "#t=0.75", budget_ms=8000),
        "period": screenshot(browser, page, folder / "period.png", "#t=3.0", budget_ms=8000),
        "folder": folder,
    }


@pytest.mark.slow  # about a minute or more on 2 cores: pytest -m 'not slow' skips it
def test_the_mesh_arm_is_in_view_and_framed(mesh_pictures):
    empty, start = mesh_pictures["empty"], mesh_pictures["start"]
    changed = _changed(start, empty)
    share = changed.mean()
    assert share > 0.05, f"only {share:.2%} of the picture differs from the empty scene ({mesh_pictures['folder']})"
    rows, columns = np.nonzero(changed)
    width = (columns.max() - columns.min()) / start.shape[1]
    height = (rows.max() - rows.min()) / start.shape[0]
    assert max(width, height) > 0.5, f"the arm spans only {width:.0%} x {height:.0%} of the view"
    # framed: nothing of the arm is cut at the picture's edges (meshcat's "Open Controls" button
    # sits in the top right corner of both pictures, so it does not count as a change)
    margin = 2
    assert rows.min() >= margin and rows.max() < start.shape[0] - margin, "the arm touches the top or bottom edge"
    assert columns.min() >= margin and columns.max() < start.shape[1] - margin, "the arm touches a side edge"
    # the dVRK's paint: the parallelogram's red and orange bars (the empty stage has no such colour)
    assert _saturated(empty).mean() < 0.001, "the empty scene has coloured pixels"
    red = (start[..., 0].astype(int) - np.maximum(start[..., 1], start[..., 2]).astype(int) > 90).mean()
    assert red > 0.005, f"only {red:.2%} of the picture shows the bars' red and orange"


def test_the_mesh_arm_moves_between_two_times(mesh_pictures):
    moved = _changed(mesh_pictures["start"], mesh_pictures["quarter"]).mean()
    assert moved > 0.02, f"only {moved:.2%} of the picture changed between t = 0 and t = 0.75 s"
    same = _changed(mesh_pictures["start"], mesh_pictures["period"]).mean()
    assert same < 0.002, f"{same:.2%} of the picture differs between t = 0 and t = 3 s (one period)"
