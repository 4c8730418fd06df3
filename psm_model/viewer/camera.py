"""Framing meshcat's camera on a bounding box.

meshcat's default camera hangs at ``/Cameras/default/rotated/<object>``: ``rotated`` turns
three.js's y-up frame into meshcat's z-up world (a rotation of +90 degrees about x) and the
camera's ``position`` property is its eye point in that y-up frame. Its orbit controls always
look at the scene's origin (three.js ``lookAt`` takes world coordinates, so moving
``/Cameras/default`` moves the eye but not the point looked at). The viewer therefore keeps
``/Cameras/default`` at the origin and instead translates the ``/meshcat`` node, which holds the
arm and the paths, by ``-target``: the target is then the scene's origin and the orbit controls
turn about it. A world offset (dx, dy, dz) of the eye from the target is the y-up camera
position (dx, dz, -dy).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from psm_model.errors import DimensionError

#: meshcat's default perspective camera: vertical field of view [deg].
MESHCAT_VERTICAL_FOV_DEG = 75.0


@dataclass(frozen=True)
class CameraView:
    """Where the camera looks from, in the world (rcm_link) frame.

    Attributes:
        target: the point looked at [m], (3,).
        eye: the camera position [m], (3,).
    """

    target: np.ndarray
    eye: np.ndarray

    @property
    def position_in_rotated_frame(self) -> list[float]:
        """The eye relative to the target in meshcat's y-up camera frame, the ``position``
        property of ``/Cameras/default/rotated/<object>``."""
        dx, dy, dz = (self.eye - self.target).tolist()
        return [dx, dz, -dy]

    @property
    def scene_transform(self) -> np.ndarray:
        """The 4 x 4 transform of the ``/meshcat`` node: a translation by ``-target``, so that
        the target is the origin the camera looks at."""
        transform = np.eye(4)
        transform[:3, 3] = -self.target
        return transform


def _basis(direction):
    direction = np.asarray(direction, dtype=float)
    norm = np.linalg.norm(direction)
    backward = direction / norm if norm > 0 else direction
    right = np.cross(np.array([0.0, 0.0, 1.0]), backward)
    if norm == 0 or np.linalg.norm(right) < 1e-6:
        raise DimensionError(f"the view direction must be nonzero and not along z, got {direction.tolist()}")
    right /= np.linalg.norm(right)
    return backward, right, np.cross(backward, right)


def _centre_on_axis(along: np.ndarray, depth_coordinate: np.ndarray, eye_depth: float) -> float:
    """The eye coordinate ``u`` on one picture axis that makes the points' extent symmetric:
    max((a - u) / d) = -min((a - u) / d), d = b - eye_depth > 0 (bisection; f decreases in u)."""
    depth = depth_coordinate - eye_depth
    low, high = float(along.min()), float(along.max())
    for _ in range(100):
        middle = (low + high) / 2
        tangents = (along - middle) / depth
        if tangents.max() + tangents.min() > 0:
            low = middle
        else:
            high = middle
    return (low + high) / 2


def frame_points(points, direction=(1.0, 0.3, 0.35), fill: float = 0.85, aspect: float = 4.0 / 3.0,
                 vertical_fov_deg: float = MESHCAT_VERTICAL_FOV_DEG) -> CameraView:
    """The closest view from ``direction`` that holds all ``points``, centred on them.

    The camera looks along ``-direction`` with the world z axis up in the picture. Keeping a
    point inside ``fill`` times the half field of view is, for that fixed orientation, a
    linear condition on the eye position; the closest eye meeting all of them puts the
    left and right (or top and bottom) borders of the shrunk view on extreme points, which
    fixes the eye's depth and its position on that axis in closed form. On the other axis the
    eye is placed so that the points' extent there is symmetric too. The target (the point
    the orbit controls turn about) is on the view axis at the depth of the points' centre.

    Args:
        points: world points to show [m], (M, 3), e.g. the corners of the arm's shapes.
        direction: from the target towards the eye, in the world frame (normalised here; not
            parallel to z).
        fill: fraction of the view (from the centre to each border) the points may span,
            0 < fill <= 1.
        aspect: expected width / height of the view, for the horizontal field of view.
        vertical_fov_deg: the camera's vertical field of view [deg].

    Returns:
        The camera view.
    """
    points = np.asarray(points, dtype=float)
    if points.ndim != 2 or points.shape[1] != 3 or len(points) == 0 or not np.all(np.isfinite(points)):
        raise DimensionError(f"points must be a finite (M, 3) array with M >= 1, got shape {points.shape}")
    if not (0 < fill <= 1) or not aspect > 0:
        raise DimensionError(f"need 0 < fill <= 1 and aspect > 0; got {fill}, {aspect}")
    backward, right, up = _basis(direction)
    forward = -backward
    tangent = {"horizontal": np.tan(np.radians(vertical_fov_deg) / 2) * aspect * fill,
               "vertical": np.tan(np.radians(vertical_fov_deg) / 2) * fill}
    along = {"horizontal": points @ right, "vertical": points @ up}
    depth = points @ forward
    # |a_i - u| <= t (b_i - w) for all i  <=>  u - t w >= max(a - t b) and u + t w <= min(a + t b)
    solution = {}
    for axis in along:
        t, a = tangent[axis], along[axis]
        first, last = float(np.max(a - t * depth)), float(np.min(a + t * depth))
        solution[axis] = ((first + last) / 2, (last - first) / (2 * t))  # (u, w)
    binding = min(solution, key=lambda axis: solution[axis][1])
    eye_depth = solution[binding][1]
    coordinate = {axis: solution[axis][0] if axis == binding else _centre_on_axis(along[axis], depth, eye_depth)
                  for axis in along}
    eye = coordinate["horizontal"] * right + coordinate["vertical"] * up + eye_depth * forward
    centre = (points.min(axis=0) + points.max(axis=0)) / 2
    target = eye + max(float(centre @ forward) - eye_depth, 1e-3) * forward
    return CameraView(target=target, eye=eye)


def frame_box(lower, upper, **options) -> CameraView:
    """:func:`frame_points` of the 8 corners of a box (``lower``, ``upper``: its corners [m],
    (3,) each, in the world frame); options as for :func:`frame_points`."""
    lower = np.asarray(lower, dtype=float)
    upper = np.asarray(upper, dtype=float)
    if lower.shape != (3,) or upper.shape != (3,) or np.any(upper < lower):
        raise DimensionError(f"the box needs lower <= upper, both (3,), got {lower} and {upper}")
    corners = np.array([[x, y, z] for x in (lower[0], upper[0]) for y in (lower[1], upper[1])
                        for z in (lower[2], upper[2])])
    return frame_points(corners, **options)
