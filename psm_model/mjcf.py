"""Write an MJCF (MuJoCo's XML) directly from a URDF, every number printed round-trip.

Nothing here imports ``mujoco``: the file is written from the URDF's XML (the rendered xacro of
the packaged PSM, or any URDF with revolute, continuous, prismatic, fixed and mimic joints).
MuJoCo's own URDF importer and ``MjSpec.to_xml()`` are not used: they print 6 significant
digits (1.3e-5 N m of error on the PSM's efforts) and, before MuJoCo 3.13, drop ``<mimic>``.

How the URDF maps to MJCF (frames are the URDF's, units SI, angles in radians):

- every link is a ``<body>`` (the root link a child of ``<worldbody>``, welded; a ``fixed``
  joint welds its child link to its parent, kept as a body so that its frame, e.g.
  ``tool_tip_link``, can be asked for by name); a movable joint's ``<origin>`` is the child
  body's ``pos``/``quat`` and its axis the ``<joint axis>`` at the body origin;
- ``<inertial>`` is copied exactly: ``pos``, ``quat`` (from ``rpy``), ``mass`` and
  ``fullinertia="ixx iyy izz ixy ixz iyz"``, with ``inertiafromgeom="false"`` and neither
  ``balanceinertia`` nor ``boundmass``; an inertia MuJoCo would refuse (a negative mass, a
  tensor that is not positive definite or breaks the triangle inequality, a moving body with
  no mass) raises :class:`~psm_model.errors.DescriptionError` naming the link;
- each ``<mimic>`` joint becomes an unlimited joint and a joint equality
  ``q_mimic = offset + multiplier q_primary`` (``polycoef="offset multiplier 0 0 0"``); only the
  joints that mimic nothing carry a ``range`` and a ``<motor>`` (gear 1, no control limits, so
  ``ctrl`` is the joint effort in N m or N);
- visuals become geoms that collide with nothing (``contype="0" conaffinity="0"``, group 1);
  box, cylinder and sphere primitives directly, OBJ and STL meshes as ``<mesh>`` assets with
  their scale; other mesh formats are skipped with one log line each; with ``inline_meshes``
  (``mjcf_text(meshes=...)``, ``psm-mjcf --meshes``) every mesh, COLLADA included, is read with
  the viewer's loader and embedded as inline ``<mesh vertex face>`` assets, one per colour, and
  ``visual_only_links`` (the dVRK jaw halves) are drawn as geoms of their parent body at their
  joint's zero (no body, joint or equality: the dynamics are unchanged);
- a ``tool_tip`` site at the tool-tip link's origin (when the URDF has ``tool_tip_link``), a
  ``home`` keyframe at the zero configuration, ``<option timestep="0.001"
  integrator="implicitfast">`` and the gravity asked for;
- the equalities and the joint limits are stiff soft constraints (a time constant of two
  steps, impedance 0.9999): see :data:`EQUALITY_SOLIMP` and :data:`LIMIT_SOLIMP`.

See docs/mujoco.md for the parallelogram's constraint settings and the closure error they give.
"""

from __future__ import annotations

import copy
import logging
import math
import os
import xml.etree.ElementTree as ET
from collections.abc import Collection, Mapping
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import unquote, urlparse

import numpy as np

from psm_model.constants import DEFAULT_GRAVITY, TIP_FRAME
from psm_model.description.meshes import MeshSource
from psm_model.description.urdf_xml import parse_urdf
from psm_model.description.variant import Variant, as_variant
from psm_model.errors import DescriptionError, InvalidValueError

logger = logging.getLogger(__name__)

#: The simulation step written into ``<option>`` [s].
DEFAULT_TIMESTEP = 0.001

#: Equality-constraint reference (time constant [s], damping ratio) for the parallelogram:
#: the time constant is twice the step, the stiffest MuJoCo allows (it clamps smaller ones).
#: See the comment written into the file and docs/mujoco.md.
EQUALITY_SOLREF_STEPS = 2.0
#: Equality-constraint impedance (dmin, dmax, width, midpoint, power).
EQUALITY_SOLIMP = (0.9999, 0.9999, 0.001, 0.5, 2.0)

#: Joint-limit constraints: the same stiff settings (a time constant of twice the step). MuJoCo's
#: default limits (solref 0.02) let a joint hitting its limit at speed go 0.27 rad past it on
#: the open-loop crown; these stop it within about one step of travel (|v| x timestep).
LIMIT_SOLREF_STEPS = 2.0
LIMIT_SOLIMP = EQUALITY_SOLIMP

#: Joint actuation parameters a parameter set may give per joint (MuJoCo joint attributes):
#: armature [kg m^2; kg], damping [N m s/rad; N s/m], frictionloss [N m; N] (non-negative) and
#: stiffness [N m/rad; N/m] (any sign, the spring's rest position springref 0).
ACTUATION_FIELDS = ("armature", "damping", "frictionloss", "stiffness")
#: The fields that may be negative.
_SIGNED_FIELDS = ("stiffness",)

_MOVABLE = ("revolute", "continuous", "prismatic")
_MESH_FORMATS = (".obj", ".stl")

_CONSTRAINT_COMMENT = (
    " The parallelogram: each joint that mimics pitch in the URDF is a free hinge here, tied to\n"
    "     its primary by a joint equality q_mimic = offset + multiplier q_primary. MuJoCo keeps\n"
    "     equalities as soft constraints; its defaults (solref 0.02 1, solimp 0.9 0.95) let the\n"
    "     loop open by about 7e-3 rad and the tip move about 5 mm under computed torque. A time\n"
    "     constant of 2 timesteps (the stiffest MuJoCo accepts) and an impedance of 0.9999 keep\n"
    "     the closure error max |q_mimic - m q_pitch| near 1e-7 rad at a 1 ms step\n"
    "     (docs/mujoco.md gives the measurement). ")


@dataclass(frozen=True)
class _Joint:
    name: str
    kind: str
    parent: str
    child: str
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]
    axis: tuple[float, float, float]
    lower: float | None
    upper: float | None
    mimic: tuple[str, float, float] | None  # (primary, multiplier, offset)


def format_number(value: float) -> str:
    """A float as the shortest text that reads back to the same double (``repr``)."""
    value = float(value)
    if not math.isfinite(value):
        raise InvalidValueError(f"cannot write the non-finite number {value!r} into an MJCF")
    return repr(value)


def _numbers(values) -> str:
    return " ".join(format_number(v) for v in values)


def rpy_to_quaternion(rpy) -> np.ndarray:
    """URDF roll-pitch-yaw (R = Rz(yaw) Ry(pitch) Rx(roll)) to a unit quaternion (w, x, y, z)."""
    roll, pitch, yaw = (0.5 * float(a) for a in rpy)
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return np.array([
        cy * cp * cr + sy * sp * sr,
        cy * cp * sr - sy * sp * cr,
        cy * sp * cr + sy * cp * sr,
        sy * cp * cr - cy * sp * sr,
    ])


def _triple(text: str | None, default, what: str, source: str) -> tuple[float, float, float]:
    if text is None:
        return tuple(default)
    parts = text.split()
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        values = ()
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise DescriptionError(f"{source}: {what}: expected three finite numbers, got {text!r}")
    return values


def _float(text: str | None, what: str, source: str, default: float | None = None) -> float | None:
    if text is None:
        return default
    try:
        value = float(text)
    except ValueError:
        raise DescriptionError(f"{source}: {what}: not a number: {text!r}") from None
    if not math.isfinite(value):
        raise DescriptionError(f"{source}: {what}: not finite: {text!r}")
    return value


def _number(text: str | None, what: str, source: str, default: float) -> float:
    """:func:`_float` with a default, so always a number."""
    value = _float(text, what, source, default)
    return default if value is None else value


def _origin(element, what: str, source: str):
    origin = element.find("origin")
    if origin is None:
        return (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
    return (_triple(origin.get("xyz"), (0, 0, 0), f"{what} origin xyz", source),
            _triple(origin.get("rpy"), (0, 0, 0), f"{what} origin rpy", source))


def _place(element: ET.Element, xyz, rpy) -> None:
    """Set ``pos`` and ``quat`` of an MJCF element from a URDF origin (omitted when zero)."""
    if any(v != 0.0 for v in xyz):
        element.set("pos", _numbers(xyz))
    if any(v != 0.0 for v in rpy):
        element.set("quat", _numbers(rpy_to_quaternion(rpy)))


def _parse_joint(element: ET.Element, source: str) -> _Joint:
    name = element.get("name")
    kind = element.get("type")
    if not name:
        raise DescriptionError(f"{source}: a <joint> has no name")
    if kind not in _MOVABLE + ("fixed",):
        raise DescriptionError(f"{source}: joint {name!r} has type {kind!r}; supported types: "
                               f"{', '.join(_MOVABLE + ('fixed',))}")
    parent_element, child_element = element.find("parent"), element.find("child")
    parent = None if parent_element is None else parent_element.get("link")
    child = None if child_element is None else child_element.get("link")
    if not parent or not child:
        raise DescriptionError(f"{source}: joint {name!r} needs <parent link=...> and <child link=...>")
    xyz, rpy = _origin(element, f"joint {name!r}", source)
    axis_element = element.find("axis")
    axis = _triple(None if axis_element is None else axis_element.get("xyz"), (1.0, 0.0, 0.0),
                   f"joint {name!r} axis", source)
    norm = math.sqrt(sum(a * a for a in axis))
    if kind != "fixed" and norm == 0.0:
        raise DescriptionError(f"{source}: joint {name!r} has a zero axis")
    lower = upper = None
    limit = element.find("limit")
    if kind in ("revolute", "prismatic") and limit is not None:
        lower = _number(limit.get("lower"), f"joint {name!r} lower limit", source, 0.0)
        upper = _number(limit.get("upper"), f"joint {name!r} upper limit", source, 0.0)
        if lower > upper:
            raise DescriptionError(f"{source}: joint {name!r}: lower limit {lower!r} above upper limit {upper!r}")
    mimic = None
    mimic_element = element.find("mimic")
    if mimic_element is not None and kind != "fixed":
        primary = mimic_element.get("joint")
        if not primary:
            raise DescriptionError(f"{source}: joint {name!r}: <mimic> names no joint")
        mimic = (primary,
                 _number(mimic_element.get("multiplier"), f"joint {name!r} mimic multiplier", source, 1.0),
                 _number(mimic_element.get("offset"), f"joint {name!r} mimic offset", source, 0.0))
    return _Joint(name, kind, parent, child, xyz, rpy, axis, lower, upper, mimic)


def _check_inertia(link: str, mass: float, tensor: np.ndarray, moving: bool, source: str) -> None:
    """Refuse what MuJoCo's compiler refuses, naming the link (no balanceinertia, no boundmass)."""
    if mass < 0.0:
        raise DescriptionError(f"{source}: link {link!r}: negative mass {mass!r} kg")
    if mass == 0.0 and not np.any(tensor):
        if moving:
            raise DescriptionError(f"{source}: link {link!r}: a moving body needs a positive mass and inertia "
                                   "(MuJoCo refuses a massless moving body)")
        return
    moments = np.linalg.eigvalsh(tensor)
    if moments[0] <= 0.0:
        raise DescriptionError(f"{source}: link {link!r}: inertia is not positive definite "
                               f"(principal moments {moments.tolist()} kg m^2); MuJoCo refuses it")
    # MuJoCo's test on the principal moments, without its balanceinertia repair.
    a, b, c = moments
    if a + b < c:
        raise DescriptionError(f"{source}: link {link!r}: inertia violates the triangle inequality "
                               f"(principal moments {moments.tolist()} kg m^2: A + B < C); MuJoCo refuses it")
    if moving and mass <= 0.0:
        raise DescriptionError(f"{source}: link {link!r}: a moving body needs a positive mass, got {mass!r} kg")


def _inertial(link_element: ET.Element, link: str, moving: bool, source: str) -> ET.Element | None:
    inertial = link_element.find("inertial")
    if inertial is None:
        if moving:
            raise DescriptionError(f"{source}: link {link!r} moves but has no <inertial>; MuJoCo needs a mass "
                                   "and inertia on every moving body (inertiafromgeom is off)")
        return None
    xyz, rpy = _origin(inertial, f"link {link!r} inertial", source)
    mass_element = inertial.find("mass")
    mass = _number(None if mass_element is None else mass_element.get("value"), f"link {link!r} mass", source, 0.0)
    tensor_element = inertial.find("inertia")
    keys = ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
    values = [_number(None if tensor_element is None else tensor_element.get(k), f"link {link!r} inertia {k}",
                      source, 0.0) for k in keys]
    ixx, iyy, izz, ixy, ixz, iyz = values
    tensor = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    _check_inertia(link, mass, tensor, moving, source)
    if mass == 0.0:
        return None
    element = ET.Element("inertial")
    element.set("pos", _numbers(xyz))
    if any(v != 0.0 for v in rpy):
        element.set("quat", _numbers(rpy_to_quaternion(rpy)))
    element.set("mass", format_number(mass))
    element.set("fullinertia", _numbers(values))
    return element


def _rgba(visual: ET.Element, materials: Mapping[str, str]) -> str | None:
    material = visual.find("material")
    if material is None:
        return None
    color = material.find("color")
    text = color.get("rgba") if color is not None else materials.get(material.get("name", ""))
    if text is None:
        return None
    try:
        values = [float(v) for v in text.split()]
    except ValueError:
        return None
    return _numbers(values) if len(values) == 4 else None


def _mesh_file(filename: str, base_directory: Path | None, package_directories: Mapping[str, Path]) -> Path | None:
    """The local file of a URDF mesh reference (``file://``, ``package://`` or a path), or None."""
    parsed = urlparse(filename)
    if parsed.scheme == "package":
        root = package_directories.get(parsed.netloc)
        return None if root is None else Path(root) / unquote(parsed.path).lstrip("/")
    if parsed.scheme == "file":
        return Path(unquote(parsed.path))
    if parsed.scheme not in ("",) and len(parsed.scheme) > 1:
        return None
    path = Path(filename).expanduser()
    if not path.is_absolute() and base_directory is not None:
        path = base_directory / path
    return path


def _float32_numbers(values: np.ndarray) -> str:
    """float32 values as their shortest round-trip text (MuJoCo stores mesh vertices as float32)."""
    return " ".join(str(v) for v in np.asarray(values, dtype=np.float32).ravel())


class _Writer:
    def __init__(self, source: str, base_directory: Path | None, package_directories: Mapping[str, Path],
                 inline_meshes: bool = False):
        self.source = source
        self.base_directory = base_directory
        self.package_directories = package_directories
        self.inline_meshes = inline_meshes
        self.meshes: dict[tuple[str, tuple[float, ...]], str] = {}
        self.inline: dict[tuple[str, tuple[float, ...]], list[tuple[str, str]]] = {}
        self.asset = ET.Element("asset")

    def mesh_asset(self, path: Path, scale: tuple[float, ...]) -> str:
        key = (str(path), scale)
        if key not in self.meshes:
            name = f"mesh_{len(self.meshes)}_{path.stem}"
            mesh = ET.SubElement(self.asset, "mesh")
            mesh.set("name", name)
            mesh.set("file", str(path))
            if scale != (1.0, 1.0, 1.0):
                mesh.set("scale", _numbers(scale))
            self.meshes[key] = name
        return self.meshes[key]

    def inline_mesh_assets(self, path: Path, scale: tuple[float, ...]) -> list[tuple[str, str]]:
        """Inline ``<mesh vertex=.. face=..>`` assets of a mesh file, one per colour; returns
        ``(asset name, rgba text)`` per part. The file is read by the viewer's loader (trimesh,
        every node placed, scale applied, so the vertices are in metres in the visual frame)."""
        from psm_model.description.mesh_files import load_mesh_file

        key = (str(path), scale)
        if key not in self.inline:
            mesh_file = load_mesh_file(path, scale)
            parts = []
            for k, part in enumerate(mesh_file.parts):
                name = f"mesh_{len(self.meshes) + len(self.inline)}_{path.stem}"
                name += f"_part{k}" if len(mesh_file.parts) > 1 else ""
                mesh = ET.SubElement(self.asset, "mesh")
                mesh.set("name", name)
                mesh.set("vertex", _float32_numbers(part.vertices))
                mesh.set("face", " ".join(str(i) for i in np.asarray(part.faces, dtype=np.int64).ravel()))
                parts.append((name, _numbers(part.rgba)))
            self.inline[key] = parts
        return self.inline[key]

    def geoms(self, link_element: ET.Element, link: str, materials: Mapping[str, str]) -> list[ET.Element]:
        """The geoms of a link's visuals, in their order (skipped visuals leave gaps in the numbering)."""
        out = []
        for k, visual in enumerate(link_element.findall("visual")):
            out += self.visual_geoms(visual, link, k, materials)
        return out

    def visual_geoms(self, visual: ET.Element, link: str, k: int, materials: Mapping[str, str]) -> list[ET.Element]:
        """The geoms of visual ``k`` of ``link`` (one per colour for an inline mesh; none when
        it is skipped): shape, placement, no collisions, group 1, colour."""
        geometry = visual.find("geometry")
        shape = None if geometry is None or len(geometry) == 0 else geometry[0]
        if shape is None:
            return []
        geom = ET.Element("geom")
        geom.set("name", f"{link}_visual_{k}")
        what = f"link {link!r} visual {k}"
        parts = self.shape(geom, shape, what)  # inline meshes: (asset, rgba) per colour
        if parts is None:
            return []
        xyz, rpy = _origin(visual, what, self.source)
        _place(geom, xyz, rpy)
        geom.set("contype", "0")
        geom.set("conaffinity", "0")
        geom.set("group", "1")
        rgba = _rgba(visual, materials)
        if rgba is not None:
            geom.set("rgba", rgba)
        return _mesh_parts(geom, parts, f"{link}_visual_{k}")

    def shape(self, geom: ET.Element, shape: ET.Element, what: str) -> list[tuple[str, str]] | None:
        """Set the geom's ``type`` and ``size`` (half extents [m]) or mesh from a URDF shape;
        returns the inline mesh parts (``(asset, rgba)``; empty otherwise), None when skipped."""
        if shape.tag == "box":
            size = _triple(shape.get("size"), (0, 0, 0), f"{what} box size", self.source)
            geom.set("type", "box")
            geom.set("size", _numbers(0.5 * s for s in size))
        elif shape.tag == "cylinder":
            radius = _number(shape.get("radius"), f"{what} cylinder radius", self.source, 0.0)
            length = _number(shape.get("length"), f"{what} cylinder length", self.source, 0.0)
            geom.set("type", "cylinder")
            geom.set("size", _numbers((radius, 0.5 * length)))
        elif shape.tag == "sphere":
            geom.set("type", "sphere")
            geom.set("size", format_number(_number(shape.get("radius"), f"{what} sphere radius",
                                                   self.source, 0.0)))
        elif shape.tag == "mesh":
            return self.mesh_shape(geom, shape, what)
        else:
            logger.info("%s: %s: <%s> skipped: not a box, cylinder, sphere or mesh", self.source, what, shape.tag)
            return None
        return []

    def mesh_shape(self, geom: ET.Element, shape: ET.Element, what: str) -> list[tuple[str, str]] | None:
        """A URDF ``<mesh>``: the geom's mesh asset (by file), or the inline parts; None (with a
        log line) for a format MuJoCo cannot read or a package with no known folder."""
        filename = shape.get("filename", "")
        if not self.inline_meshes and Path(urlparse(filename).path).suffix.lower() not in _MESH_FORMATS:
            logger.info("%s: %s: mesh %r skipped: MuJoCo reads OBJ and STL only", self.source, what, filename)
            return None
        path = _mesh_file(filename, self.base_directory, self.package_directories)
        if path is None:
            logger.info("%s: %s: mesh %r skipped: no folder known for its package", self.source, what,
                        filename)
            return None
        scale = _triple(shape.get("scale"), (1.0, 1.0, 1.0), f"{what} mesh scale", self.source)
        geom.set("type", "mesh")
        if self.inline_meshes:
            return self.inline_mesh_assets(path, scale)
        geom.set("mesh", self.mesh_asset(path, scale))
        return []


def _mesh_parts(geom: ET.Element, parts: list[tuple[str, str]], name: str) -> list[ET.Element]:
    """The geom itself when it has no inline parts, else one copy per part (named ``name_partJ``
    when there are several) with the part's mesh asset and the file's colour."""
    if not parts:
        return [geom]
    out = []
    for j, (asset, part_rgba) in enumerate(parts):
        part = copy.deepcopy(geom)
        if len(parts) > 1:
            part.set("name", f"{name}_part{j}")
        part.set("mesh", asset)
        part.set("rgba", part_rgba)  # the file's colours, as psm-view shows them
        out.append(part)
    return out


@dataclass(frozen=True)
class _UrdfModel:
    """The parse stage's intermediate: a URDF's links, joints and materials, checked to be one tree.

    Each link's ``<inertial>`` and ``<visual>`` elements stay the URDF's (in ``links``): the build
    stage reads them body by body, depth first, so its refusals come in the order of the bodies.
    """

    name: str  # the MJCF model's name: the robot's, or "robot"
    source: str  # the document's name in messages
    links: dict[str, ET.Element]  # link name -> its <link> element, in the URDF's order
    joints: list[_Joint]  # in the URDF's order
    by_name: dict[str, _Joint]  # joint name -> joint
    child_of: dict[str, _Joint]  # child link -> the joint above it
    root: str  # the one link that is no joint's child
    materials: dict[str, str]  # top-level <material> name -> its rgba text

    @property
    def inertials(self) -> dict[str, ET.Element | None]:
        """Link name -> its ``<inertial>`` element (None when it has none)."""
        return {name: element.find("inertial") for name, element in self.links.items()}

    @property
    def visuals(self) -> dict[str, list[ET.Element]]:
        """Link name -> its ``<visual>`` elements."""
        return {name: element.findall("visual") for name, element in self.links.items()}


def _links(robot: ET.Element, source: str) -> dict[str, ET.Element]:
    """Link name -> ``<link>`` element, refusing a nameless or twice-declared link."""
    links = {}
    for element in robot.findall("link"):
        name = element.get("name")
        if not name:
            raise DescriptionError(f"{source}: a <link> has no name")
        if name in links:
            raise DescriptionError(f"{source}: link {name!r} is declared twice")
        links[name] = element
    return links


def _joint_tree(joints: list[_Joint], links: Mapping[str, ET.Element],
                source: str) -> tuple[dict[str, _Joint], dict[str, _Joint]]:
    """(joint name -> joint, child link -> joint), refusing a twice-declared joint, a joint naming
    a missing link and a link that is the child of two joints."""
    by_name = {}
    child_of = {}
    for joint in joints:
        if joint.name in by_name:
            raise DescriptionError(f"{source}: joint {joint.name!r} is declared twice")
        by_name[joint.name] = joint
        for end in (joint.parent, joint.child):
            if end not in links:
                raise DescriptionError(f"{source}: joint {joint.name!r} names the missing link {end!r}")
        if joint.child in child_of:
            raise DescriptionError(f"{source}: link {joint.child!r} is the child of two joints")
        child_of[joint.child] = joint
    return by_name, child_of


def _root(links: Mapping[str, ET.Element], child_of: Mapping[str, _Joint], source: str) -> str:
    """The one link that is no joint's child."""
    roots = [name for name in links if name not in child_of]
    if len(roots) != 1:
        raise DescriptionError(f"{source}: expected one root link, found {len(roots)}: {roots}")
    return roots[0]


def _check_mimics(joints: list[_Joint], by_name: Mapping[str, _Joint], source: str) -> None:
    """Refuse a joint that mimics a missing or fixed joint."""
    for joint in joints:
        if joint.mimic is not None:
            target = by_name.get(joint.mimic[0])
            if target is None or target.kind == "fixed":
                raise DescriptionError(f"{source}: joint {joint.name!r} mimics {joint.mimic[0]!r}, "
                                       "which is not a movable joint")


def _materials(robot: ET.Element) -> dict[str, str]:
    """Top-level ``<material>`` name -> its rgba text (those with both)."""
    materials: dict[str, str] = {}
    for material in robot.findall("material"):
        color = material.find("color")
        material_name, rgba = material.get("name"), None if color is None else color.get("rgba")
        if material_name and rgba:
            materials[material_name] = rgba
    return materials


def _parse_urdf_model(urdf_text: str, source: str = "<urdf>") -> _UrdfModel:
    """Parse stage: URDF text -> :class:`_UrdfModel` (links, joints, the root, the materials).

    Raises:
        DescriptionError: not a URDF, a malformed or unsupported link or joint, not one tree, or a
            mimic of a missing or fixed joint (as :func:`urdf_to_mjcf`).
    """
    robot = parse_urdf(urdf_text, source)
    links = _links(robot, source)
    joints = [_parse_joint(element, source) for element in robot.findall("joint")]
    by_name, child_of = _joint_tree(joints, links, source)
    root = _root(links, child_of, source)
    _check_mimics(joints, by_name, source)
    return _UrdfModel(robot.get("name") or "robot", source, links, joints, by_name, child_of, root,
                      _materials(robot))


def _checked_gravity(gravity) -> tuple[float, ...]:
    """Gravity [m/s^2] as a tuple of three finite floats (else InvalidValueError)."""
    gravity = tuple(float(g) for g in np.asarray(gravity, dtype=float).reshape(-1))
    if len(gravity) != 3 or not all(math.isfinite(g) for g in gravity):
        raise InvalidValueError(f"gravity must be three finite numbers [m/s^2], got {gravity!r}")
    return gravity


def _check_timestep(timestep) -> None:
    """Refuse a timestep [s] that is not a finite positive number."""
    if not (isinstance(timestep, (int, float)) and math.isfinite(timestep) and timestep > 0):
        raise InvalidValueError(f"the MJCF timestep must be a positive number of seconds, got {timestep!r}")


def _checked_actuation(actuation: Mapping[str, Mapping[str, float]] | None) -> dict[str, Mapping[str, float]]:
    """The joint actuation as a dict, refusing an unknown field or a value that is not finite
    (or negative, for a field other than ``stiffness``)."""
    actuation = dict(actuation or {})
    for name, values in actuation.items():
        for key, value in values.items():
            if key not in ACTUATION_FIELDS:
                raise InvalidValueError(f"joint {name!r}: unknown actuation field {key!r}; valid: "
                                        f"{', '.join(ACTUATION_FIELDS)}")
            if not (math.isfinite(float(value)) and (float(value) >= 0.0 or key in _SIGNED_FIELDS)):
                raise InvalidValueError(f"joint {name!r}: {key} must be finite and non-negative, got {value!r}")
    return actuation


def _children(links: Mapping[str, ET.Element], joints: list[_Joint],
              visual_only: Mapping[str, _Joint]) -> dict[str, list[_Joint]]:
    """Link -> the joints to its child bodies (visual-only links left out), sorted by name."""
    children: dict[str, list[_Joint]] = {name: [] for name in links}
    for joint in joints:
        if joint.child not in visual_only:
            children[joint.parent].append(joint)
    for kids in children.values():
        kids.sort(key=lambda j: j.name)  # Pinocchio's order, so actuated joints come out alike
    return children


def _tip_link(links: Mapping[str, ET.Element], tip_frame: str) -> str | None:
    """The first link named ``tip_frame`` or ending with it (a prefixed one), or None."""
    tip_links = [name for name in links if name == tip_frame or name.endswith(tip_frame)]
    return tip_links[0] if tip_links else None


@dataclass(frozen=True)
class _Bodies:
    """What the body tree is built from (see :func:`_add_body`)."""

    model: _UrdfModel
    writer: _Writer
    visual_only: Mapping[str, _Joint]  # visual-only link -> its joint
    children: Mapping[str, list[_Joint]]
    tip_link: str | None
    tip_frame: str
    timestep: float  # [s]
    actuation: Mapping[str, Mapping[str, float]]


def _add_joint(body: ET.Element, joint: _Joint, timestep: float,
               actuation: Mapping[str, Mapping[str, float]]) -> None:
    """A movable joint's ``<joint>`` in its child body: axis, range and stiff limits (joints that
    mimic nothing), the actuation fields that are not zero."""
    element = ET.SubElement(body, "joint")
    element.set("name", joint.name)
    element.set("type", "slide" if joint.kind == "prismatic" else "hinge")
    element.set("axis", _numbers(joint.axis))
    if joint.mimic is None and joint.lower is not None:
        element.set("range", _numbers((joint.lower, joint.upper)))
        element.set("solreflimit", _numbers((LIMIT_SOLREF_STEPS * timestep, 1.0)))
        element.set("solimplimit", _numbers(LIMIT_SOLIMP))
    for key in ACTUATION_FIELDS:
        value = actuation.get(joint.name, {}).get(key, 0.0)
        if float(value) != 0.0:
            element.set(key, format_number(value))


def _add_visual_only(bodies: _Bodies, link: str, body: ET.Element) -> None:
    """The geoms of the visual-only children of ``link``, each in a ``<frame>`` at its joint's zero."""
    for part in sorted((j for j in bodies.visual_only.values() if j.parent == link), key=lambda j: j.name):
        frame = ET.SubElement(body, "frame")  # the visual-only link at its joint's zero
        _place(frame, part.xyz, part.rpy)
        for geom in bodies.writer.geoms(bodies.model.links[part.child], part.child, bodies.model.materials):
            frame.append(geom)


def _add_tip_site(body: ET.Element, tip_link: str, tip_frame: str) -> None:
    """The ``tool_tip`` site (prefixed as the link is) at the tip link's origin."""
    site = ET.SubElement(body, "site")
    site.set("name", "tool_tip" if tip_link == tip_frame else tip_link[: -len(tip_frame)] + "tool_tip")
    site.set("size", "0.002")
    site.set("group", "2")


def _add_body(bodies: _Bodies, link: str, parent_element: ET.Element) -> None:
    """The ``<body>`` of ``link`` under ``parent_element`` (placed at its joint's origin, with its
    inertial, joint, geoms and site), then its child bodies, depth first, children by name."""
    model = bodies.model
    body = ET.SubElement(parent_element, "body")
    body.set("name", link)
    joint = model.child_of.get(link)
    if joint is not None:
        _place(body, joint.xyz, joint.rpy)
    inertial = _inertial(model.links[link], link, joint is not None and joint.kind != "fixed", model.source)
    if inertial is not None:
        body.append(inertial)
    if joint is not None and joint.kind != "fixed":
        _add_joint(body, joint, bodies.timestep, bodies.actuation)
    for geom in bodies.writer.geoms(model.links[link], link, model.materials):
        body.append(geom)
    _add_visual_only(bodies, link, body)
    if link == bodies.tip_link:
        _add_tip_site(body, link, bodies.tip_frame)
    for kid in bodies.children[link]:
        _add_body(bodies, kid.child, body)


def _mjcf_root(name: str, source: str, timestep: float, gravity) -> ET.Element:
    """``<mujoco>`` with its provenance comment, ``<compiler>`` and ``<option>`` (timestep [s],
    gravity [m/s^2])."""
    mujoco = ET.Element("mujoco")
    mujoco.set("model", name)
    mujoco.append(ET.Comment(f" Written by psm-model from {source}; numbers are exact (repr). "))
    compiler = ET.SubElement(mujoco, "compiler")
    compiler.set("angle", "radian")
    compiler.set("autolimits", "true")
    compiler.set("inertiafromgeom", "false")
    option = ET.SubElement(mujoco, "option")
    option.set("timestep", format_number(timestep))
    option.set("integrator", "implicitfast")
    option.set("gravity", _numbers(gravity))
    return mujoco


def _add_equalities(mujoco: ET.Element, mimics: list[_Joint], timestep: float) -> None:
    """The parallelogram's comment and one stiff joint equality per mimic joint (none: nothing)."""
    if not mimics:
        return
    mujoco.append(ET.Comment(_CONSTRAINT_COMMENT))
    equality = ET.SubElement(mujoco, "equality")
    solref = _numbers((EQUALITY_SOLREF_STEPS * timestep, 1.0))
    solimp = _numbers(EQUALITY_SOLIMP)
    for mimic in mimics:
        primary, multiplier, offset = mimic.mimic or ("", 1.0, 0.0)
        element = ET.SubElement(equality, "joint")
        element.set("name", f"{mimic.name}_mimics_{primary}")
        element.set("joint1", mimic.name)
        element.set("joint2", primary)
        element.set("polycoef", _numbers((offset, multiplier, 0.0, 0.0, 0.0)))
        element.set("solref", solref)
        element.set("solimp", solimp)


def _add_actuators(mujoco: ET.Element, actuated: list[_Joint], actuation_notes) -> None:
    """The actuation comment (when there are notes) and one ``<motor>`` (gear 1) per joint."""
    if actuation_notes:
        mujoco.append(ET.Comment(" " + "\n     ".join(actuation_notes) + " "))
    actuator = ET.SubElement(mujoco, "actuator")
    for motor_joint in actuated:
        motor = ET.SubElement(actuator, "motor")
        motor.set("name", motor_joint.name)
        motor.set("joint", motor_joint.name)
        motor.set("gear", "1")


def _add_home_key(mujoco: ET.Element, movable: list[_Joint], actuated: list[_Joint]) -> None:
    """The ``home`` keyframe: every joint at 0, every control 0."""
    keyframe = ET.SubElement(mujoco, "keyframe")
    home = ET.SubElement(keyframe, "key")
    home.set("name", "home")
    home.set("qpos", _numbers(0.0 for _ in movable))
    home.set("ctrl", _numbers(0.0 for _ in actuated))


def _build_mjcf(
    model: _UrdfModel,
    *,
    gravity=DEFAULT_GRAVITY,
    timestep: float = DEFAULT_TIMESTEP,
    actuation: Mapping[str, Mapping[str, float]] | None = None,
    actuation_notes=(),
    base_directory: str | os.PathLike | None = None,
    package_directories: Mapping[str, str | os.PathLike] | None = None,
    tip_frame: str = TIP_FRAME,
    inline_meshes: bool = False,
    visual_only_links: Collection[str] = (),
) -> ET.Element:
    """Build stage: a parsed URDF -> the ``<mujoco>`` element tree (arguments as for
    :func:`urdf_to_mjcf`, already checked: gravity three finite numbers [m/s^2], timestep [s] > 0).

    Raises:
        DescriptionError: a visual-only link that is not a massless unmimicked leaf, an inertia
            MuJoCo would refuse, a malformed visual or a mesh file that cannot be read.
    """
    writer = _Writer(model.source, None if base_directory is None else Path(base_directory),
                     {k: Path(v) for k, v in (package_directories or {}).items()}, inline_meshes=inline_meshes)
    visual_only = _visual_only_joints(visual_only_links, model.links, model.joints, model.child_of, model.source)
    children = _children(model.links, model.joints, visual_only)
    bodies = _Bodies(model, writer, visual_only, children, _tip_link(model.links, tip_frame), tip_frame, timestep,
                     actuation or {})
    mujoco = _mjcf_root(model.name, model.source, timestep, gravity)
    mujoco.append(writer.asset)
    worldbody = ET.SubElement(mujoco, "worldbody")
    _add_body(bodies, model.root, worldbody)
    if len(writer.asset) == 0:
        mujoco.remove(writer.asset)
    movable = [j for j in _depth_first(model.root, children) if j.kind != "fixed"]
    _add_equalities(mujoco, [j for j in movable if j.mimic is not None], timestep)
    actuated = [j for j in movable if j.mimic is None]
    _add_actuators(mujoco, actuated, actuation_notes)
    _add_home_key(mujoco, movable, actuated)
    return mujoco


def _write_mjcf(mujoco: ET.Element) -> str:
    """Write stage: the ``<mujoco>`` element tree -> MJCF text (two-space indents, a final
    newline). Indents the tree in place."""
    ET.indent(mujoco, space="  ")
    return ET.tostring(mujoco, encoding="unicode") + "\n"


def urdf_to_mjcf(
    urdf_text: str,
    *,
    source: str = "<urdf>",
    gravity=DEFAULT_GRAVITY,
    timestep: float = DEFAULT_TIMESTEP,
    actuation: Mapping[str, Mapping[str, float]] | None = None,
    actuation_notes=(),
    base_directory: str | os.PathLike | None = None,
    package_directories: Mapping[str, str | os.PathLike] | None = None,
    tip_frame: str = TIP_FRAME,
    inline_meshes: bool = False,
    visual_only_links: Collection[str] = (),
) -> str:
    """Translate a URDF document into MJCF text.

    Args:
        urdf_text: the URDF document.
        source: a name for the document in messages (e.g. its path).
        gravity: gravity in the root link's frame, [m/s^2], (3,).
        timestep: the simulation step written into ``<option>``, [s], > 0.
        actuation: joint name -> {``armature`` [kg m^2 or kg], ``damping`` [N m s/rad or N s/m],
            ``frictionloss`` [N m or N], ``stiffness`` [N m/rad or N/m]} for the joints that have
            them (0 otherwise).
        actuation_notes: lines of a comment written before ``<actuator>`` (what the actuation
            model has that the joint attributes cannot say; see :func:`joint_actuation`).
        base_directory: the folder relative mesh paths are read from (default: none, so relative
            paths stay relative to the MJCF's folder).
        package_directories: ``package://NAME/...`` mesh references -> the folder of NAME.
        tip_frame: the link (name without prefix, or with it) that gets the ``tool_tip`` site.
        inline_meshes: read every mesh visual (any format trimesh reads, COLLADA included) with
            :func:`psm_model.description.mesh_files.load_mesh_file` and embed it as inline ``<mesh
            vertex=.. face=..>`` assets, one per colour with the file's colour as the geom's
            ``rgba``, so the MJCF is one self-contained file (else OBJ and STL meshes are
            referenced by file and other formats skipped).
        visual_only_links: massless leaf links (e.g. the dVRK jaw halves, which mimic the jaw)
            drawn as geoms of their parent body at their joint's zero, inside a ``<frame>`` at
            the joint's origin: no body, joint or equality, so the dynamics are unchanged.

    Returns:
        The MJCF document (UTF-8 text, no mujoco needed).

    Raises:
        DescriptionError: not a URDF, a malformed or unsupported element, a mimic of a missing or
            fixed joint, or an inertia MuJoCo would refuse (the message names the link); a
            visual-only link that has children or mass, or is mimicked; a mesh file that cannot
            be read (with ``inline_meshes``).
        InvalidValueError: a non-finite gravity or a non-positive timestep, or an actuation value
            that is negative or not finite.
    """
    gravity = _checked_gravity(gravity)
    _check_timestep(timestep)
    model = _parse_urdf_model(urdf_text, source)
    checked = _checked_actuation(actuation)
    tree = _build_mjcf(model, gravity=gravity, timestep=timestep, actuation=checked,
                       actuation_notes=actuation_notes, base_directory=base_directory,
                       package_directories=package_directories, tip_frame=tip_frame,
                       inline_meshes=inline_meshes, visual_only_links=visual_only_links)
    return _write_mjcf(tree)


def _visual_only_joints(names: Collection[str], links: Mapping[str, ET.Element], joints: list[_Joint],
                        child_of: Mapping[str, _Joint], source: str) -> dict[str, _Joint]:
    """Visual-only link -> its joint, after checking that folding it into its parent body
    changes no dynamics (a massless leaf that no joint mimics)."""
    out = {}
    for name in names:
        joint = child_of.get(name)
        if name not in links or joint is None:
            raise DescriptionError(f"{source}: visual-only link {name!r} is not a child link of the URDF")
        if any(j.parent == name for j in joints):
            raise DescriptionError(f"{source}: visual-only link {name!r} has child links")
        if any(j.mimic is not None and j.mimic[0] == joint.name for j in joints):
            raise DescriptionError(f"{source}: visual-only link {name!r}: its joint {joint.name!r} is mimicked")
        mass = links[name].find("inertial/mass")
        if mass is not None and _number(mass.get("value"), f"link {name!r} mass", source, 0.0) != 0.0:
            raise DescriptionError(f"{source}: visual-only link {name!r} has a mass; folding it would change "
                                   "the dynamics")
        out[name] = joint
    return out


def _depth_first(root: str, children: Mapping[str, list[_Joint]]) -> list[_Joint]:
    """Joints in MuJoCo's order: the XML's, which the writer makes depth first, children by name."""
    order = []

    def visit(link):
        for joint in children[link]:
            order.append(joint)
            visit(joint.child)

    visit(root)
    return order


def mjcf_text(
    variant: Variant | str | None = None,
    *,
    timestep: float = DEFAULT_TIMESTEP,
    meshes: MeshSource | str | os.PathLike | None = None,
    **options,
) -> str:
    """The MJCF of a packaged PSM variant (rendered through the URDF cache).

    Args:
        variant: a :class:`~psm_model.description.variant.Variant`, or a model name with the
            variant's other fields as keywords (``tool``, ``params``, ``prefix``, ``arm``,
            ``gravity``; as for :func:`~psm_model.description.variant.as_variant`). The
            parameter set's joint actuation (armature, damping, friction loss), when it has one,
            goes on the joints; the gravity into ``<option>``.
        timestep: the simulation step written into ``<option>``, [s].
        meshes: the dVRK's own meshes as visuals (see :func:`mesh_visuals`): a
            :class:`~psm_model.description.meshes.MeshSource` or a meshes folder; None
            (default) keeps the URDF's primitives.

    Raises:
        InvalidChoiceError, ParameterSetError, DescriptionError: as for
            :func:`psm_model.description.urdf_path`, or an inertia MuJoCo would refuse, or a
            meshes folder that is not one (or a mesh file that cannot be read).
        InvalidValueError: ``meshes`` asks for ``package://`` URIs.
    """
    from psm_model.description.render import variant_urdf

    chosen = as_variant(variant, **options)
    _, text = variant_urdf(chosen)
    parameter_set = chosen.resolved_parameter_set()
    prefix, gravity = chosen.prefix, chosen.gravity
    actuation, notes = ({}, []) if parameter_set.actuation is None else joint_actuation(parameter_set.actuation, prefix)
    source = f"psm {chosen.model} {chosen.tool}"
    if meshes is None:
        return urdf_to_mjcf(text, source=source, gravity=gravity, timestep=timestep,
                            actuation=actuation, actuation_notes=notes)
    urdf, visual_only = mesh_visuals(text, meshes, prefix=prefix, tool=chosen.tool, arm=chosen.arm, document=source)
    return urdf_to_mjcf(urdf, source=source, gravity=gravity, timestep=timestep, actuation=actuation,
                        actuation_notes=notes, inline_meshes=True, visual_only_links=visual_only)


def mesh_visuals(urdf_text: str, meshes: MeshSource | str | os.PathLike, *, prefix: str = "",
                 tool: str | int | None = None, arm: str | None = None,
                 document: str = "<urdf>") -> tuple[str, tuple[str, ...]]:
    """A psm-model URDF with the dVRK's meshes as visuals, ready for :func:`urdf_to_mjcf` with
    ``inline_meshes=True``.

    The meshes are hung on the links by :func:`psm_model.description.meshes.apply_meshes`
    (missing ones keep their primitives, named in one warning). Its two jaw halves, massless
    links on joints mimicking the jaw by +-1/2, are returned as visual-only links: MuJoCo
    draws them as geoms of their parent (the wrist-yaw link) at jaw = 0, closed on the
    wrist-yaw frame, so they do not open in MuJoCo and the dynamics keep one jaw body.

    Args:
        urdf_text: a rendered psm-model URDF.
        meshes: a :class:`~psm_model.description.meshes.MeshSource` with a folder (not
            ``package://`` URIs: MuJoCo resolves no packages) or a meshes folder.
        prefix, tool, arm: as for ``apply_meshes``.
        document: a name for the URDF in messages.

    Returns:
        ``(urdf_text, visual_only_links)``.

    Raises:
        DescriptionError: not a meshes folder.
        InvalidValueError: ``meshes`` asks for ``package://`` URIs.
    """
    from psm_model.description.meshes import JAW_HALVES, apply_meshes, locate_meshes

    source = meshes if isinstance(meshes, MeshSource) else locate_meshes(os.fspath(meshes))
    if source.package_uris or source.folder is None:
        raise InvalidValueError("package:// mesh URIs are meaningless in an MJCF (MuJoCo resolves no ROS packages, "
                                "and the meshes are embedded): give the dvrk_model meshes folder")
    meshed = apply_meshes(urdf_text, source, prefix=prefix, document=document,
                          tool=None if tool is None else str(tool), arm=arm)
    added = all(half.visual.mesh in meshed.used for half in JAW_HALVES)  # only where the jaw fits them
    return meshed.text, tuple(prefix + half.link for half in JAW_HALVES) if added else ()


#: Off-diagonal entries of a motor-side term's joint-space matrix below this fraction of its
#: largest entry count as zero (the term then maps onto per-joint attributes).
_DIAGONAL_TOLERANCE = 1e-12


def joint_actuation(actuation, prefix: str = "") -> tuple[dict[str, dict[str, float]], list[str]]:
    """What MJCF's joint attributes can say of an actuation model, and what they cannot.

    Exactly expressed, per joint: the joint-side ``armature`` (rotor inertia), ``damping``
    (viscous) and ``stiffness`` (spring about 0; MuJoCo's passive force ``-stiffness q`` is the
    model's spring effort ``spring q`` with the sign of a force on the joint). Approximated:
    ``frictionloss`` is the Coulomb magnitude, but MuJoCo's friction loss is a dry-friction
    constraint (the force stays within +-frictionloss and stops the joint, up to the constraint's
    softness), not the model's smooth ``coulomb tanh(v / smoothing)``. A motor-side (wrist)
    armature, viscous or spring term maps onto joint attributes only when its joint-space matrix
    ``A^-T diag(c) A^-1`` is diagonal (it is not for the 400006 coupling); otherwise it is left
    out. Left out always: offsets, Dahl terms, the insertion counterbalance, the motor-side
    Coulomb friction (a tanh of the motor rates, not of one joint's).

    Args:
        actuation: a :class:`psm_model.actuation.ActuationModel`.
        prefix: the joint name prefix of the MJCF.
    Returns:
        (joint name -> {field: value} for :func:`urdf_to_mjcf`'s ``actuation``, the lines of
        the comment naming what was left out or approximated).
    """
    from psm_model.actuation import channel_form

    form = channel_form(actuation)
    names = tuple(actuation.joint_names)
    fields = _joint_side_fields(form, names, prefix)
    left_out = _add_motor_side_fields(fields, actuation, form, names, prefix)
    left_out += _left_out_terms(actuation)
    notes = list(_ACTUATION_NOTE_HEAD)
    notes += [f"- {line}" for line in left_out] if left_out else ["- nothing"]
    for line in notes:
        if "--" in line:  # pragma: no cover - an XML comment cannot hold "--"
            raise DescriptionError(f"actuation note {line!r} cannot go into an XML comment")
    return fields, notes


#: The first lines of :func:`joint_actuation`'s comment (what is exact, what approximated).
_ACTUATION_NOTE_HEAD = (
    "Actuation (psm_model.actuation): joint-side armature, damping (viscous) and stiffness (spring,",
    "springref 0) are exact; frictionloss is the Coulomb magnitude as MuJoCo's dry-friction constraint,",
    "not the model's smooth coulomb tanh(v / smoothing). Not expressed in this file:")


def _joint_side_fields(form, names: tuple[str, ...], prefix: str) -> dict[str, dict[str, float]]:
    """Prefixed joint name -> the joint-side armature [kg m^2; kg], damping [N m s/rad; N s/m],
    frictionloss [N m; N] and stiffness [N m/rad; N/m] of a channel form."""
    fields: dict[str, dict[str, float]] = {}
    for j, name in enumerate(names):
        values = {"armature": form.armature[j], "damping": form.viscous[j], "frictionloss": form.coulomb[j],
                  "stiffness": form.spring[j]}
        fields[prefix + name] = {k: float(v) for k, v in values.items()}
    return fields


def _add_motor_side_fields(fields: dict[str, dict[str, float]], actuation, form, names: tuple[str, ...],
                           prefix: str) -> list[str]:
    """Add to ``fields`` the motor-side armature, viscous and spring terms whose joint-space matrix
    ``A^-T diag(c) A^-1`` is diagonal; returns the note lines of those that are not."""
    left_out: list[str] = []
    motors = list(range(len(names), len(form.selection)))
    if not motors:
        return left_out
    rows = form.selection[motors]
    for term, field_name, unit in (("armature", "armature", "kg m^2"), ("viscous", "damping", "N m s/rad"),
                                   ("spring", "stiffness", "N m/rad")):
        c = getattr(form, term)[motors]
        if not np.any(c != 0.0):
            continue
        matrix = rows.T @ (c[:, None] * rows)
        off = matrix - np.diag(np.diag(matrix))
        if np.abs(off).max() <= _DIAGONAL_TOLERANCE * np.abs(matrix).max():
            for index in np.flatnonzero(np.diag(matrix)):
                fields[prefix + names[int(index)]][field_name] += float(matrix[index, index])
        else:
            left_out.append(f"motor-side {term} {_listing(actuation, 'motor', term)} {unit}: through the "
                            "instrument coupling a full joint-space matrix A^-T diag(c) A^-1, which per-joint "
                            f"{field_name} cannot hold")
    return left_out


def _left_out_terms(actuation) -> list[str]:
    """The note lines of the terms no joint attribute holds: offsets, Dahl terms, the motor-side
    Coulomb friction and the insertion counterbalance (those that are not zero)."""
    left_out = []
    for side in ("joint", "motor"):
        for term, unit, why in (("offset", "N m (insertion N)", "a constant effort"),
                                ("dahl", "N m (insertion N)", "hysteresis with state"),
                                ("coulomb", "N m", "a tanh of the motor rates")):
            if side == "joint" and term == "coulomb":
                continue
            listing = _listing(actuation, side, term)
            if listing:
                left_out.append(f"{side}-side {term} {listing} {unit} ({why})")
    if actuation.counterbalance != 0.0:
        left_out.append(f"insertion counterbalance {format_number(actuation.counterbalance)} kg (opposes gravity "
                        "along the insertion axis)")
    return left_out


def expressed_actuation(actuation):
    """The part of an actuation model that :func:`joint_actuation` writes into the MJCF, as an
    :class:`psm_model.actuation.ActuationModel` (joint-side armature, viscous, Coulomb and spring,
    plus motor-side terms that map onto diagonal joint attributes; Coulomb kept as the tanh)."""
    from psm_model.actuation import Term

    fields, _ = joint_actuation(actuation)
    names = {"armature": "armature", "damping": "viscous", "frictionloss": "coulomb", "stiffness": "spring"}
    coefficients = {}
    for joint, values in fields.items():
        for key, value in values.items():
            label = Term("joint", joint, names[key]).label
            if value != 0.0 and label in actuation.labels:
                coefficients[label] = value
    return type(actuation)(joint_names=actuation.joint_names, coefficients=coefficients,
                           smoothing=dict(actuation.smoothing), dahl_shape=dict(actuation.dahl_shape),
                           coupling=actuation.coupling.copy(), tool=actuation.tool)


def _listing(actuation, side: str, term: str) -> str:
    """``name value, ...`` of the non-zero coefficients of one term on one side, or ''."""
    items = [(t.name, float(actuation.coefficients.get(t.label, 0.0))) for t in actuation.terms
             if t.side == side and t.term == term]
    return ", ".join(f"{name} {format_number(value)}" for name, value in items if value != 0.0)
