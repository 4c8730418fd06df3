"""The arm's visual shapes, placed by Pinocchio forward kinematics.

The URDF's visuals are primitives (boxes, cylinders, spheres with per-link colours). They are
loaded with ``pinocchio.buildGeomFromUrdf(..., VISUAL)`` against the mimic model, so placing
them with ``pinocchio.updateGeometryPlacements`` moves the parallelogram bars (mimic joints of
pitch) and the jaw with the actuated joints. Poses are in the model's world frame, rcm_link for
the PSM, which is also the meshcat world frame.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import meshcat.geometry as mg
import numpy as np
import pinocchio as pin

from psm_model._arrays import as_batch
from psm_model.errors import DescriptionError
from psm_model.model import PsmModel

logger = logging.getLogger(__name__)

#: meshcat (three.js) cylinders run along their local y axis, URDF cylinders along z: the
#: meshcat object's pose is the URDF pose times this rotation about x by +90 degrees.
CYLINDER_Y_TO_Z = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class Shape:
    """One visual primitive of the arm.

    Attributes:
        name: the Pinocchio geometry name (``<link>_<k>``), unique.
        link: the URDF link carrying it.
        kind: ``"box"``, ``"cylinder"`` or ``"sphere"``.
        half_extents: half sizes of the shape's bounding box in its own frame [m], (3,).
        size: box edge lengths (3,), cylinder (radius, length) or sphere (radius,) [m].
        rgba: colour and opacity from the URDF material, each in [0, 1].
    """

    name: str
    link: str
    kind: str
    half_extents: np.ndarray
    size: tuple
    rgba: tuple

    @property
    def colour(self) -> int:
        """The colour as 0xRRGGBB."""
        r, g, b = (int(round(255 * min(max(c, 0.0), 1.0))) for c in self.rgba[:3])
        return (r << 16) | (g << 8) | b

    def meshcat_object(self) -> mg.Mesh:
        """A meshcat mesh (geometry and Phong material) for this shape."""
        if self.kind == "box":
            geometry = mg.Box(list(self.size))
        elif self.kind == "cylinder":
            radius, length = self.size
            geometry = mg.Cylinder(length, radius)
        else:
            geometry = mg.Sphere(self.size[0])
        opacity = float(self.rgba[3])
        material = mg.MeshPhongMaterial(color=self.colour, opacity=opacity, transparent=opacity < 1.0,
                                        shininess=30)
        return mg.Mesh(geometry, material)


def _shape_of(geometry_object, link: str) -> Shape | None:
    primitive = geometry_object.geometry
    kind = type(primitive).__name__
    rgba = tuple(float(c) for c in geometry_object.meshColor)
    if kind == "Box":
        half = np.array(primitive.halfSide, dtype=float)
        return Shape(geometry_object.name, link, "box", half, tuple(2 * half), rgba)
    if kind == "Cylinder":
        r, h = float(primitive.radius), float(primitive.halfLength)
        return Shape(geometry_object.name, link, "cylinder", np.array([r, r, h]), (r, 2 * h), rgba)
    if kind == "Sphere":
        r = float(primitive.radius)
        return Shape(geometry_object.name, link, "sphere", np.array([r, r, r]), (r,), rgba)
    return None


class ArmGeometry:
    """The visual shapes of a :class:`~psm_model.model.PsmModel` and their poses.

    Only primitive visuals are shown; meshes (e.g. in the official dVRK URDF) are skipped with a
    logged warning.

    Attributes:
        psm: the model.
        shapes: the shown primitives, in Pinocchio's geometry order.
    """

    def __init__(self, psm: PsmModel):
        if psm.urdf_path is None:
            raise DescriptionError("the viewer needs a model loaded from a URDF file")
        self.psm = psm
        try:
            self._geometry_model = pin.buildGeomFromUrdf(psm.model, str(psm.urdf_path), pin.GeometryType.VISUAL)
        except (RuntimeError, ValueError) as exc:
            message = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise DescriptionError(f"{psm.urdf_path}: Pinocchio cannot load the visuals: {message}") from None
        self._geometry_data = pin.GeometryData(self._geometry_model)
        self._indices = []
        shapes = []
        for index, geometry_object in enumerate(self._geometry_model.geometryObjects):
            link = psm.model.frames[geometry_object.parentFrame].name
            shape = _shape_of(geometry_object, link)
            if shape is None:
                logger.warning("skipping visual %s of link %s: %s is not a box, cylinder or sphere",
                               geometry_object.name, link, type(geometry_object.geometry).__name__)
                continue
            self._indices.append(index)
            shapes.append(shape)
        if not shapes:
            raise DescriptionError(f"{psm.urdf_path}: no box, cylinder or sphere visuals to show")
        self.shapes: tuple[Shape, ...] = tuple(shapes)

    @property
    def names(self) -> tuple[str, ...]:
        """The shape names, in :attr:`shapes` order."""
        return tuple(s.name for s in self.shapes)

    def placements(self, q) -> np.ndarray:
        """Poses of the shapes in the world frame (``oMg``, the URDF visual frames).

        Args:
            q: joint positions (nq,) or (N, nq) [rad] / [m].

        Returns:
            (S, 4, 4), or (N, S, 4, 4) for a batch, S = ``len(shapes)``.
        """
        batch, single = as_batch(q, self.psm.nq, "q")
        out = np.empty((len(batch), len(self.shapes), 4, 4))
        model, data = self.psm.model, self.psm.data
        for k, qk in enumerate(batch):
            pin.forwardKinematics(model, data, qk)
            pin.updateGeometryPlacements(model, data, self._geometry_model, self._geometry_data)
            for s, index in enumerate(self._indices):
                out[k, s] = self._geometry_data.oMg[index].homogeneous
        return out[0] if single else out

    def meshcat_transforms(self, q) -> np.ndarray:
        """The poses to give the meshcat objects: :meth:`placements` with cylinders turned so
        that meshcat's y-axis cylinders lie along the URDF's z axis. Same shapes as
        :meth:`placements`."""
        poses = self.placements(q)
        cylinders = np.array([s.kind == "cylinder" for s in self.shapes])
        poses[..., cylinders, :, :] = poses[..., cylinders, :, :] @ CYLINDER_Y_TO_Z
        return poses

    def corner_points(self, q) -> np.ndarray:
        """The corners of every shape's own bounding box, in the world frame.

        Args:
            q: joint positions (nq,) or (N, nq).

        Returns:
            (N * S * 8, 3) points [m] (a cylinder counts as its enclosing box).
        """
        poses = self.placements(q).reshape(-1, len(self.shapes), 4, 4)
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
        half = np.array([s.half_extents for s in self.shapes])  # (S, 3)
        corners = signs[None, :, :] * half[:, None, :]  # (S, 8, 3)
        world = np.einsum("nsij,skj->nski", poses[..., :3, :3], corners) + poses[:, :, None, :3, 3]
        return world.reshape(-1, 3)

    def bounding_box(self, q) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned box in the world frame holding every shape at every configuration
        (the box of :meth:`corner_points`, so slightly generous around cylinders).

        Args:
            q: joint positions (nq,) or (N, nq).

        Returns:
            ``(lower, upper)`` corners [m], each (3,).
        """
        points = self.corner_points(q)
        return points.min(axis=0), points.max(axis=0)
