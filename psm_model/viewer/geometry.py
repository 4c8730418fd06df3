"""The arm's visual shapes, placed by Pinocchio forward kinematics.

The URDF's visuals are loaded with ``pinocchio.buildGeomFromUrdfString(..., VISUAL)`` against
the mimic model, so placing them with ``pinocchio.updateGeometryPlacements`` moves the
parallelogram bars (mimic joints of pitch) and the jaw with the actuated joints. Primitives
(boxes, cylinders, spheres with per-link colours) are drawn as such; mesh visuals (the dVRK's
own meshes, see :mod:`psm_model.description.meshes`) are read with trimesh
(:mod:`psm_model.description.mesh_files`) and drawn as one shape per colour. The two tip frames,
the report's ``tool_tip_link`` and the dVRK controller's ``tool_cp_link``, are marked frames
(:attr:`ArmGeometry.frames`) placed by the model's FK. Poses are in the model's world frame,
rcm_link for the PSM, which is also the meshcat world frame.
"""

from __future__ import annotations

import logging
from pathlib import Path
from dataclasses import dataclass, field
from functools import cached_property

import meshcat.geometry as mg
import numpy as np
import pinocchio as pin

from psm_model._arrays import as_batch
from psm_model.constants import CP_FRAME, TIP_FRAME
from psm_model.errors import DescriptionError, UnknownFrameError
from psm_model.backends.pinocchio import PsmModel
from psm_model.description.mesh_files import MeshPart, load_mesh_file

logger = logging.getLogger(__name__)

#: meshcat (three.js) cylinders run along their local y axis, URDF cylinders along z: the
#: meshcat object's pose is the URDF pose times this rotation about x by +90 degrees.
CYLINDER_Y_TO_Z = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]])

#: The frames drawn as triads, with their axis length [m]: the report's and dvrk_model's tool
#: tip, and the dVRK controller's control point (``measured_cp``), 0.0102 m behind it along z.
#: A model without one of them (e.g. the official dVRK URDF has no ``tool_cp_link``) shows
#: the other.
MARKED_FRAMES: dict[str, float] = {TIP_FRAME: 0.010, CP_FRAME: 0.006}


@dataclass(frozen=True, eq=False)
class Shape:
    """One visual primitive of the arm.

    Attributes:
        name: the Pinocchio geometry name (``<link>_<k>``), unique.
        link: the URDF link carrying it.
        kind: ``"box"``, ``"cylinder"``, ``"sphere"`` or ``"mesh"``.
        half_extents: half sizes of the shape's bounding box in its own frame [m], (3,).
        size: box edge lengths (3,), cylinder (radius, length) or sphere (radius,) [m]; for a
            mesh, the URDF scale (3,).
        rgba: colour and opacity from the URDF material (a mesh: its file's material), each
            in [0, 1].
        center: centre of the shape's bounding box in its own frame [m], (3,) (zero for the
            primitives).
        part: a mesh's triangles (in the visual frame, metres), else None.
        mesh_file: a mesh's file, else None.
        outline: points in the shape's frame [m], (K, 3), whose convex hull holds the shape:
            the 8 corners of its box for a primitive, its convex hull's vertices for a mesh
            (what the camera frames).
    """

    name: str
    link: str
    kind: str
    half_extents: np.ndarray
    size: tuple
    rgba: tuple
    center: np.ndarray = field(default_factory=lambda: np.zeros(3))
    part: MeshPart | None = None
    mesh_file: str | None = None
    outline: np.ndarray | None = None

    def outline_points(self) -> np.ndarray:
        """:attr:`outline`, or the 8 corners of the shape's box when it has none, (K, 3) [m]."""
        if self.outline is not None:
            return self.outline
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
        return self.center + signs * self.half_extents

    @property
    def colour(self) -> int:
        """The colour as 0xRRGGBB."""
        r, g, b = (int(round(255 * min(max(c, 0.0), 1.0))) for c in self.rgba[:3])
        return (r << 16) | (g << 8) | b

    def meshcat_object(self) -> mg.Mesh:
        """A meshcat mesh (geometry and Phong material) for this shape."""
        if self.kind == "mesh":
            geometry = mg.TriangularMeshGeometry(self.part.vertices, self.part.faces)
        elif self.kind == "box":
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


def _mesh_shapes(geometry_object, link: str) -> list[Shape]:
    """One shape per colour of a mesh visual (the file read with trimesh, scaled)."""
    scale = tuple(float(c) for c in geometry_object.meshScale)
    mesh = load_mesh_file(geometry_object.meshPath, scale)
    shapes = []
    for k, part in enumerate(mesh.parts):
        lower, upper = part.vertices.min(axis=0).astype(float), part.vertices.max(axis=0).astype(float)
        name = geometry_object.name if len(mesh.parts) == 1 else f"{geometry_object.name}_part{k}"
        shapes.append(Shape(name, link, "mesh", (upper - lower) / 2, scale, part.rgba, center=(upper + lower) / 2,
                            part=part, mesh_file=str(geometry_object.meshPath), outline=_hull(part.vertices)))
    return shapes


def _first_message(exc: BaseException) -> str:
    """The informative line of a Pinocchio / coal error: the one after ``message:`` (with the
    next line, which says why), else the first line."""
    lines = [line.strip() for line in str(exc).strip().splitlines() if line.strip()]
    for k, line in enumerate(lines):
        if line.startswith("message:"):
            return " ".join([line[len("message:"):].strip()] + lines[k + 1:k + 2])
    return lines[0] if lines else type(exc).__name__


def _hull(vertices: np.ndarray) -> np.ndarray:
    """The convex hull's vertices of a point set (all points when the hull is degenerate)."""
    from scipy.spatial import ConvexHull, QhullError

    points = np.asarray(vertices, dtype=float)
    try:
        return points[ConvexHull(points).vertices]
    except (QhullError, ValueError):
        return points


def _has_frame(psm: PsmModel, name: str) -> bool:
    try:
        psm.frame_id(name)
    except UnknownFrameError:
        return False
    return True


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
    """The visual shapes of a :class:`~psm_model.backends.pinocchio.PsmModel` and their poses.

    Box, cylinder and sphere visuals are shown as such, mesh visuals as their triangles (one
    shape per colour); other kinds are skipped with a logged warning.

    Attributes:
        psm: the model.
        shapes: the shown shapes, in Pinocchio's geometry order.
        frames: the marked frames the model has (names of :data:`MARKED_FRAMES`, without
            prefix), in that order.
    """

    def __init__(self, psm: PsmModel):
        self.psm = psm
        source = psm.urdf_path if psm.urdf_path is not None else psm.source
        try:
            # relative mesh paths resolve beside the URDF file, when there is one
            folders = [str(Path(psm.urdf_path).parent)] if psm.urdf_path is not None else []
            self._geometry_model = pin.buildGeomFromUrdfString(psm.model, psm.urdf_text, pin.GeometryType.VISUAL,
                                                               package_dirs=folders)
        except (RuntimeError, ValueError) as exc:
            raise DescriptionError(f"{source}: Pinocchio cannot load the visuals: {_first_message(exc)}") from None
        self._geometry_data = pin.GeometryData(self._geometry_model)
        self._indices = []
        shapes = []
        for index, geometry_object in enumerate(self._geometry_model.geometryObjects):
            link = psm.model.frames[geometry_object.parentFrame].name
            shape = _shape_of(geometry_object, link)
            found = [shape] if shape is not None else []
            if not found and Path(geometry_object.meshPath).is_file():
                found = _mesh_shapes(geometry_object, link)
            if not found:
                logger.warning("skipping visual %s of link %s: %s is not a box, cylinder, sphere or mesh file",
                               geometry_object.name, link, type(geometry_object.geometry).__name__)
                continue
            self._indices.extend([index] * len(found))
            shapes.extend(found)
        if not shapes:
            raise DescriptionError(f"{source}: no box, cylinder, sphere or mesh visuals to show")
        self.shapes: tuple[Shape, ...] = tuple(shapes)
        self.frames: tuple[str, ...] = tuple(name for name in MARKED_FRAMES if _has_frame(psm, name))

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

    def frame_poses(self, q) -> np.ndarray:
        """Poses of the marked frames (:attr:`frames`) in the world frame, the model's FK.

        Args:
            q: joint positions (nq,) or (N, nq) [rad] / [m].

        Returns:
            (F, 4, 4), or (N, F, 4, 4) for a batch, F = ``len(frames)``.
        """
        poses = [np.asarray(self.psm.forward_kinematics(q, frame)) for frame in self.frames]
        if not poses:
            batch, single = as_batch(q, self.psm.nq, "q")
            return np.empty((0, 4, 4)) if single else np.empty((len(batch), 0, 4, 4))
        return np.stack(poses, axis=-3)

    def meshcat_transforms(self, q) -> np.ndarray:
        """The poses to give the meshcat objects: :meth:`placements` with cylinders turned so
        that meshcat's y-axis cylinders lie along the URDF's z axis. Same shapes as
        :meth:`placements`."""
        poses = self.placements(q)
        cylinders = np.array([s.kind == "cylinder" for s in self.shapes])
        poses[..., cylinders, :, :] = poses[..., cylinders, :, :] @ CYLINDER_Y_TO_Z
        return poses

    def corner_points(self, q) -> np.ndarray:
        """The outline points of every shape (its box's corners, a mesh's hull vertices) in the
        world frame.

        Args:
            q: joint positions (nq,) or (N, nq).

        Returns:
            (N * P, 3) points [m], P the outline points of all shapes (a cylinder counts as its
            enclosing box).
        """
        poses = self.placements(q).reshape(-1, len(self.shapes), 4, 4)
        local, owner = self._outlines
        placed = poses[:, owner]  # (N, P, 4, 4)
        world = np.einsum("npij,pj->npi", placed[..., :3, :3], local) + placed[..., :3, 3]
        return world.reshape(-1, 3)

    @cached_property
    def _outlines(self) -> tuple[np.ndarray, np.ndarray]:
        points = [s.outline_points() for s in self.shapes]
        owner = np.concatenate([np.full(len(p), k) for k, p in enumerate(points)])
        return np.vstack(points), owner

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
