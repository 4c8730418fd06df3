"""Camera framing, checked with an independent pinhole projection (three.js conventions)."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import assert_close

from psm_model.errors import DimensionError
from psm_model.viewer.camera import MESHCAT_VERTICAL_FOV_DEG, frame_box, frame_points


def _project(points, eye, target, vertical_fov_deg, aspect):
    """Normalised image coordinates (x right, y up, both in [-1, 1] inside the view) of points
    seen by a camera at ``eye`` looking at ``target`` with world z up, and their depths."""
    forward = (target - eye) / np.linalg.norm(target - eye)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    relative = points - eye
    depth = relative @ forward
    tan_v = np.tan(np.radians(vertical_fov_deg) / 2)
    return np.column_stack([(relative @ right) / (depth * tan_v * aspect), (relative @ up) / (depth * tan_v)]), depth


def _corners(lower, upper):
    return np.array([[x, y, z] for x in (lower[0], upper[0]) for y in (lower[1], upper[1]) for z in (lower[2], upper[2])])


@pytest.mark.parametrize("aspect", [4 / 3, 1.0, 0.6, 2.0])
@pytest.mark.parametrize("direction", [(1.0, 0.3, 0.35), (-0.2, 1.0, 0.5), (0.5, -0.5, -0.3)])
def test_points_fill_the_view_centred(aspect, direction, rng):
    for _ in range(4):
        centre = rng.uniform(-1, 1, size=3)
        points = centre + rng.normal(size=(60, 3)) * rng.uniform(0.05, 0.5, size=3)
        fill = float(rng.uniform(0.5, 1.0))
        view = frame_points(points, direction=direction, fill=fill, aspect=aspect)
        offset = view.eye - view.target
        assert_close(np.cross(offset, direction), np.zeros(3), 1e-12, what="eye along the direction")
        assert offset @ np.asarray(direction) > 0
        image, depth = _project(points, view.eye, view.target, MESHCAT_VERTICAL_FOV_DEG, aspect)
        assert np.all(depth > 0), "a point is behind the camera"
        # every point inside fill x the view, and one of them on that border (as close as can be)
        assert np.abs(image).max() <= fill + 1e-12, f"point outside the view: {np.abs(image).max()} > {fill}"
        assert_close(np.abs(image).max(), fill, 1e-9, what="largest image coordinate")
        # centred: the extent in the picture is symmetric about the middle
        middle = (image.max(axis=0) + image.min(axis=0)) / 2
        assert_close(middle, [0.0, 0.0], 1e-9, what="middle of the points in the picture")


def test_box_framing_holds_the_corners():
    lower, upper = np.array([-0.3, -0.7, -0.2]), np.array([0.3, 0.2, 0.45])
    view = frame_box(lower, upper, fill=0.9)
    image, depth = _project(_corners(lower, upper), view.eye, view.target, MESHCAT_VERTICAL_FOV_DEG, 4 / 3)
    assert np.all(depth > 0)
    assert_close(np.abs(image).max(), 0.9, 1e-9, what="largest image coordinate")


def test_meshcat_camera_frames():
    view = frame_box([-0.3, -0.7, -0.2], [0.3, 0.2, 0.45])
    # /Cameras/default/rotated is a rotation of +90 degrees about x: y-up position -> world offset
    rotated = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
    assert_close(rotated @ view.position_in_rotated_frame, view.eye - view.target, 1e-15,
                 what="camera position seen from the world")
    transform = view.scene_transform
    assert_close(transform[:3, :3], np.eye(3), 0.0, what="no rotation of /meshcat")
    assert_close(transform @ np.append(view.target, 1.0), [0, 0, 0, 1], 1e-15, what="target moved to the origin")


@pytest.mark.parametrize("arguments", [
    dict(lower=[0, 0, 0], upper=[-1, 1, 1]),
    dict(lower=[0, 0], upper=[1, 1]),
    dict(lower=[0, 0, 0], upper=[1, 1, 1], direction=(0, 0, 1)),
    dict(lower=[0, 0, 0], upper=[1, 1, 1], fill=0.0),
    dict(lower=[0, 0, 0], upper=[1, 1, 1], fill=1.5),
    dict(lower=[0, 0, 0], upper=[1, 1, 1], aspect=-1.0),
])
def test_bad_framing_arguments(arguments):
    with pytest.raises(DimensionError):
        frame_box(**arguments)
    with pytest.raises(DimensionError):
        frame_points(np.zeros((0, 3)))
    with pytest.raises(DimensionError):
        frame_points([[0.0, 0.0, np.nan]])
