"""Mesh files (COLLADA, OBJ, STL, ...) read with trimesh into coloured triangle sets for meshcat.

A file is read whole (every node of its scene graph placed by the graph's transforms), its
triangles grouped by material colour, scaled from file units to metres by the URDF's
``<mesh scale>`` (the dVRK OBJ files are drawn in decimetres, scale 0.1), and its vertices
merged by position and split again at sharp edges (30 degrees), so that the browser's
per-vertex normals give flat faces and rounded curves. A file with more than
:data:`MAX_FACES` triangles is decimated by vertex clustering on a grid until it fits (none of
the dVRK PSM files needs it; their counts are in docs/viewer.md). Coordinates are in the mesh's
own frame (the URDF visual frame), metres.
"""

from __future__ import annotations

import logging
import os
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from psm_model.errors import DescriptionError

logger = logging.getLogger(__name__)

#: More triangles than this in one file are decimated for a smooth browser view (software
#: WebGL included).
MAX_FACES = 60_000
#: Edges sharper than this stay sharp in the browser's shading [rad].
SHARP_EDGE = np.radians(30.0)
#: The colour of a triangle set whose file names no material (RGBA in [0, 1]).
DEFAULT_RGBA = (0.7, 0.7, 0.72, 1.0)


@dataclass(frozen=True, eq=False)
class MeshPart:
    """Triangles of one colour from a mesh file.

    Attributes:
        vertices: (V, 3) float32 positions in the mesh frame [m] (scale applied).
        faces: (F, 3) uint32 vertex indices, counter-clockwise seen from outside.
        rgba: the material's diffuse colour and opacity, each in [0, 1].
    """

    vertices: np.ndarray
    faces: np.ndarray
    rgba: tuple[float, float, float, float]


@dataclass(frozen=True, eq=False)
class MeshFile:
    """A mesh file as shown.

    Attributes:
        path: the file.
        parts: its triangle sets, one per colour.
        file_vertices: vertex count as read (trimesh, before merging).
        file_faces: triangle count as read.
        decimated: whether vertex clustering reduced it.
    """

    path: Path
    parts: tuple[MeshPart, ...]
    file_vertices: int
    file_faces: int
    decimated: bool

    @property
    def vertex_count(self) -> int:
        """Vertices sent to the browser."""
        return sum(len(p.vertices) for p in self.parts)

    @property
    def face_count(self) -> int:
        """Triangles sent to the browser."""
        return sum(len(p.faces) for p in self.parts)


def _colour_of(geometry) -> tuple[float, float, float, float]:
    visual = getattr(geometry, "visual", None)
    colour = None
    try:
        if visual is not None and getattr(visual, "kind", None) == "texture":
            colour = visual.material.main_color
        elif visual is not None and getattr(visual, "kind", None) in ("face", "vertex"):
            colour = visual.main_color
    except (AttributeError, ValueError):
        colour = None
    if colour is None:
        return DEFAULT_RGBA
    values = [float(c) / 255.0 for c in np.asarray(colour).ravel()[:4]]
    values += [1.0] * (4 - len(values))
    return (values[0], values[1], values[2], values[3])


def cluster_vertices(vertices: np.ndarray, faces: np.ndarray, cell: float) -> tuple[np.ndarray, np.ndarray]:
    """Vertex-clustering decimation: vertices in one grid cell become their mean.

    Args:
        vertices: (V, 3) positions [m].
        faces: (F, 3) indices.
        cell: the grid's cell edge [m]; every vertex moves by at most ``sqrt(3) * cell``.

    Returns:
        ``(vertices, faces)`` with degenerate and repeated triangles removed.
    """
    keys = np.floor((vertices - vertices.min(axis=0)) / cell).astype(np.int64)
    _, cluster, counts = np.unique(keys, axis=0, return_inverse=True, return_counts=True)
    cluster = cluster.ravel()
    merged = np.zeros((len(counts), 3))
    np.add.at(merged, cluster, vertices)
    merged /= counts[:, None]
    new_faces = cluster[faces]
    keep = ((new_faces[:, 0] != new_faces[:, 1]) & (new_faces[:, 1] != new_faces[:, 2])
            & (new_faces[:, 0] != new_faces[:, 2]))
    new_faces = new_faces[keep]
    _, first = np.unique(np.sort(new_faces, axis=1), axis=0, return_index=True)
    return merged, new_faces[np.sort(first)]


def _decimate(vertices: np.ndarray, faces: np.ndarray, budget: int) -> tuple[np.ndarray, np.ndarray]:
    """Cluster on ever coarser grids until at most ``budget`` triangles remain."""
    extent = float(np.max(np.ptp(vertices, axis=0))) or 1.0
    cell = extent / 512.0
    while True:
        new_vertices, new_faces = cluster_vertices(vertices, faces, cell)
        if len(new_faces) <= budget or len(new_faces) == 0:
            return new_vertices, new_faces
        cell *= 1.5


def _shade(mesh):
    import trimesh

    mesh.merge_vertices(merge_tex=True, merge_norm=True)
    try:
        return trimesh.graph.smooth_shade(mesh, angle=SHARP_EDGE)
    except Exception:  # noqa: BLE001 - shading is cosmetic; fall back to flat faces
        return trimesh.Trimesh(mesh.vertices[mesh.faces].reshape(-1, 3),
                               np.arange(3 * len(mesh.faces)).reshape(-1, 3), process=False)


def load_mesh_file(path: str | os.PathLike, scale=(1.0, 1.0, 1.0), max_faces: int = MAX_FACES) -> MeshFile:
    """Read a mesh file into coloured triangle sets in metres (cached per file, size, mtime).

    Args:
        path: the file (any format trimesh reads: .dae needs pycollada).
        scale: the URDF ``<mesh scale>``, file units to metres, (3,).
        max_faces: decimate above this many triangles.

    Raises:
        DescriptionError: the file cannot be read or holds no triangles.
    """
    path = Path(path)
    try:
        stat = path.stat()
    except OSError as exc:
        raise DescriptionError(f"{path}: cannot read the mesh: {exc.strerror}") from None
    scale = tuple(float(s) for s in np.broadcast_to(np.asarray(scale, dtype=float), (3,)))
    return _load(str(path), stat.st_size, stat.st_mtime_ns, scale, int(max_faces))


@lru_cache(maxsize=64)
def _load(path: str, size: int, mtime: int, scale: tuple[float, float, float], max_faces: int) -> MeshFile:
    import trimesh

    try:
        scene: Any = trimesh.load(path, force="scene")
    except Exception as exc:  # noqa: BLE001 - trimesh and its loaders raise many types
        message = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise DescriptionError(f"{path}: cannot read the mesh: {message}") from None
    groups: dict[tuple, list] = {}
    file_vertices = file_faces = 0
    for node in scene.graph.nodes_geometry:
        transform, name = scene.graph[node]
        geometry: Any = scene.geometry.get(name)
        if not isinstance(geometry, trimesh.Trimesh) or len(geometry.faces) == 0:
            continue
        file_vertices += len(geometry.vertices)
        file_faces += len(geometry.faces)
        placed = trimesh.Trimesh(np.asarray(geometry.vertices, dtype=float), np.asarray(geometry.faces),
                                 process=False)
        placed.apply_transform(np.asarray(transform, dtype=float))
        groups.setdefault(_colour_of(geometry), []).append(placed)
    if not groups:
        raise DescriptionError(f"{path}: the mesh holds no triangles")
    decimated = file_faces > max_faces
    parts = []
    for rgba, meshes in groups.items():
        mesh: Any = trimesh.util.concatenate(meshes) if len(meshes) > 1 else meshes[0]
        vertices = np.asarray(mesh.vertices, dtype=np.float64) * np.asarray(scale)
        faces = np.asarray(mesh.faces)
        if np.prod(np.sign(scale)) < 0:  # a mirroring scale turns the triangles inside out
            faces = faces[:, ::-1]
        if decimated:
            budget = max(1, int(max_faces * len(faces) / file_faces))
            vertices, faces = _decimate(vertices, faces, budget)
            if len(faces) == 0:
                continue
        shaded = _shade(trimesh.Trimesh(vertices, faces, process=False))
        parts.append(MeshPart(np.ascontiguousarray(shaded.vertices, dtype=np.float32),
                              np.ascontiguousarray(shaded.faces, dtype=np.uint32), rgba))
    result = MeshFile(Path(path), tuple(parts), file_vertices, file_faces, decimated)
    logger.info("%s: %d vertices, %d triangles in the file; %d vertices, %d triangles shown%s", path,
                file_vertices, file_faces, result.vertex_count, result.face_count,
                " (decimated)" if decimated else "")
    return result
