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


def frame_box(lower, upper, direction=(1.0, 0.3, 0.35), fill: float = 0.85, aspect: float = 4.0 / 3.0,
              vertical_fov_deg: float = MESHCAT_VERTICAL_FOV_DEG) -> CameraView:
    """A view of a box's centre from ``direction``, as close as keeps all 8 corners in view.

    The camera looks along ``-direction`` with the world z axis up in the picture, and stands
    back until every corner lies inside ``fill`` times the half field of view, horizontally
    and vertically.

    Args:
        lower: lower corner of the box in the world frame [m], (3,).
        upper: upper corner [m], (3,).
        direction: from the target towards the eye, in the world frame (normalised here; not
            parallel to z).
        fill: fraction of the view (in each direction, from the centre) the box may span,
            0 < fill <= 1.
        aspect: expected width / height of the view, for the horizontal field of view.
        vertical_fov_deg: the camera's vertical field of view [deg].

    Returns:
        The camera view.
    """
    lower = np.asarray(lower, dtype=float)
    upper = np.asarray(upper, dtype=float)
    direction = np.asarray(direction, dtype=float)
    if lower.shape != (3,) or upper.shape != (3,) or np.any(upper < lower):
        raise DimensionError(f"the box needs lower <= upper, both (3,), got {lower} and {upper}")
    norm = np.linalg.norm(direction)
    backward = direction / norm if norm > 0 else direction
    right = np.cross(np.array([0.0, 0.0, 1.0]), backward)
    if not (0 < fill <= 1) or aspect <= 0 or np.linalg.norm(right) < 1e-6:
        raise DimensionError(f"need 0 < fill <= 1, aspect > 0 and a direction not along z; "
                             f"got {fill}, {aspect}, {direction.tolist()}")
    right /= np.linalg.norm(right)
    up = np.cross(backward, right)
    centre = (lower + upper) / 2
    corners = np.array([[x, y, z] for x in (lower[0], upper[0]) for y in (lower[1], upper[1])
                        for z in (lower[2], upper[2])]) - centre
    tan_vertical = np.tan(np.radians(vertical_fov_deg) / 2) * fill
    tan_horizontal = np.tan(np.radians(vertical_fov_deg) / 2) * aspect * fill
    # a corner at offset p is in view when its depth D - p.backward exceeds |p.right| / tan_h
    # and |p.up| / tan_v
    needed = corners @ backward + np.maximum(np.abs(corners @ right) / tan_horizontal,
                                             np.abs(corners @ up) / tan_vertical)
    distance = max(float(needed.max()), 1e-3)
    return CameraView(target=centre, eye=centre + distance * backward)
