"""The dVRK's own meshes on psm-model's URDF: find them, check them, hang them on the links.

The meshes are jhu-dvrk/dvrk_model's (MIT licence); psm-model does not ship them. Users have
them in their dvrk_model checkout, as ``meshes/<path>`` (e.g. ``arms/Classic/PSM/PSM_base.dae``).
A folder of meshes is found from, in this order of the options of :func:`locate_meshes`:

- a folder given explicitly (``--meshes DIR``): the ``meshes`` folder itself, or a dvrk_model
  checkout holding one;
- the environment variable ``DVRK_MODEL_MESHES`` (a folder, as above);
- a ``dvrk_model`` package on ``ROS_PACKAGE_PATH`` (ROS 1: a folder whose ``package.xml`` names
  dvrk_model, at most three levels below an entry) or ``AMENT_PREFIX_PATH`` (ROS 2:
  ``<prefix>/share/dvrk_model``).

Since dvrk_model moved its meshes to Git LFS, a plain clone holds pointer files (a few lines
starting ``version https://git-lfs.github.com/spec/``) in place of meshes: those count as
missing, and the message says so.

:func:`apply_meshes` edits a rendered psm-model URDF (XML in, XML out; the xacro is not
touched): every link named in :data:`LINK_MESHES` (``prefix + name``) has its primitive visuals
replaced by the dVRK mesh, placed by dvrk_model's visual origin mapped into psm-model's link
frame; links without an entry (or whose mesh is missing) keep their primitives. The jaw becomes
two visual-only halves (:data:`JAW_HALVES`), massless links on joints mimicking ``jaw`` by
+-1/2, as in dvrk_model; ``jaw_link`` keeps its inertial (the dynamics keep one jaw body) and
loses its visual. Collision geometry is not added (psm-model's URDF has none). Frames and units:
every origin is in the psm-model link frame, metres and radians; a mesh's ``scale`` turns its
file units into metres (0.1 for the OBJ files drawn in decimetres).

:func:`localize_package_uris` serves URDFs that name dvrk_model's meshes by
``package://dvrk_model/meshes/...`` (the official dVRK URDF): it points them at a local folder.
"""

from __future__ import annotations

import logging
import math
import os
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from psm_model.errors import DescriptionError

logger = logging.getLogger(__name__)

#: The environment variable naming a meshes folder.
ENV_VARIABLE = "DVRK_MODEL_MESHES"
#: The ROS package holding the meshes.
PACKAGE = "dvrk_model"
#: URI prefix of a mesh in the ROS package (a mesh's relative path follows).
PACKAGE_URI = f"package://{PACKAGE}/meshes/"
#: The first bytes of a Git LFS pointer file.
LFS_POINTER_HEADER = b"version https://git-lfs.github.com/spec/"
#: The value of ``--meshes`` that writes package URIs.
PACKAGE_OPTION = "package"
#: How deep below a ROS_PACKAGE_PATH entry a package.xml is looked for.
_ROS_SEARCH_DEPTH = 3

_HALF_PI = math.pi / 2


@dataclass(frozen=True)
class MeshVisual:
    """One dVRK mesh and where it hangs in a psm-model link.

    Attributes:
        mesh: path relative to dvrk_model's ``meshes`` folder.
        xyz: origin of the mesh frame in the link frame [m].
        rpy: orientation of the mesh frame in the link frame, URDF roll-pitch-yaw [rad].
        scale: file units to metres (1 for the COLLADA files, 0.1 for the OBJ files in
            decimetres).
        dvrk_link: the dvrk_model link (without prefix) the mesh hangs on there.
    """

    mesh: str
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]
    scale: float = 1.0
    dvrk_link: str = ""


#: The dVRK Classic PSM meshes (instrument 400006) keyed by psm-model link name (without
#: prefix). dvrk_model's link frames equal psm-model's to about 1e-5 (its rotations are written
#: with 1.5708 for pi/2) except the carrier: psm-model's carrier pivot is derived so the loop
#: closes through the RCM, unlike dvrk_model's (-0.520, 0, -0.0155), so dvrk_model's carrier
#: frame moves in psm-model's carrier_link by (-1.50 .. -0.90, -1.20 .. +1.20, 14.0) mm over
#: the pitch range; the carrier mesh is placed at the middle of that range (it is at most
#: 1.25 mm from where dvrk_model draws it). The other origins are dvrk_model's figures.
LINK_MESHES: dict[str, MeshVisual] = {
    "base_link": MeshVisual("arms/Classic/PSM/PSM_base.dae", (0.039, -0.40788, -0.07879), (1.5708, 0.0, 3.1416),
                            dvrk_link="base_link"),
    "yaw_link": MeshVisual("arms/Classic/PSM/PSM_yaw.dae", (0.0125, 0.0, 0.5265), (3.1416, 0.0, 1.5708),
                           dvrk_link="yaw_link"),
    "back_bar_link": MeshVisual("arms/Classic/PSM/PSM_pitch_2.dae", (0.0, 0.0, 0.0), (0.0, 0.0, -0.27129),
                                dvrk_link="pitch_2_link"),
    "front_bar_link": MeshVisual("arms/Classic/PSM/PSM_pitch_3.dae", (0.0, 0.0, 0.0), (0.0, 0.0, -0.27129),
                                 dvrk_link="pitch_3_link"),
    "bottom_bar_link": MeshVisual("arms/Classic/PSM/PSM_pitch_4.dae", (0.009, 0.0, 0.0), (0.0, -1.5708, 0.0),
                                  dvrk_link="pitch_4_link"),
    "top_bar_link": MeshVisual("arms/Classic/PSM/PSM_pitch_5.dae", (0.009, 0.0, 0.0), (0.0, -1.5708, 0.0),
                               dvrk_link="pitch_5_link"),
    "carrier_link": MeshVisual("arms/Classic/PSM/PSM_insertion.dae", (0.02528 - 0.0012, 0.429, 0.014),
                               (0.0, -1.5708, 1.5708), dvrk_link="insertion_link"),
    # psm-model's insertion_link is dvrk_model's adaptor_link, which carries housing_link fixed
    "insertion_link": MeshVisual("instruments/housing/Classic/housing_Classic_body.dae", (0.0, 0.0, 0.0904),
                                 (0.0, 0.0, _HALF_PI), dvrk_link="housing_link"),
    "roll_link": MeshVisual("instruments/roll/4670/roll_4670.obj", (0.0, 0.0, 0.02975), (-_HALF_PI, 0.0, _HALF_PI),
                            scale=0.1, dvrk_link="roll_link"),
    "wrist_pitch_link": MeshVisual("instruments/wrist_pitch/0091/wrist_pitch_0091.obj", (0.0295, 0.0, 0.0),
                                   (0.0, _HALF_PI, _HALF_PI), scale=0.1, dvrk_link="wrist_pitch_link"),
    "wrist_yaw_link": MeshVisual("instruments/wrist_yaw/0091/wrist_yaw_0091.obj", (0.0, 0.0, -0.000236),
                                 (0.0, 0.0, 0.0), dvrk_link="wrist_yaw_link"),
}


@dataclass(frozen=True)
class JawHalf:
    """One visual half of the jaw: a massless link on a joint mimicking ``jaw``.

    Attributes:
        link: the new link's name (without prefix).
        joint: the new joint's name (without prefix); revolute about z of :data:`JAW_PARENT`,
            at its origin (the wrist-yaw axis), turning by ``multiplier * jaw``.
        multiplier: the mimic multiplier.
        visual: the mesh, in the new link's frame.
    """

    link: str
    joint: str
    multiplier: float
    visual: MeshVisual


#: The link the jaw halves hang on, and the joint they mimic (without prefix).
JAW_PARENT = "wrist_yaw_link"
JAW_JOINT = "jaw"
#: The one-body jaw of the dynamics; its visual goes when the halves come.
JAW_LINK = "jaw_link"
#: The jaw halves, as dvrk_model's jaw_1 / jaw_2 (each turns by +-jaw/2).
JAW_HALVES: tuple[JawHalf, ...] = (
    JawHalf("jaw_1_link", "jaw_1", 0.5, MeshVisual("instruments/tip/006/tip_006_1.obj", (0.0, 0.0, 0.0),
                                                   (0.0, 0.0, 0.0), dvrk_link="jaw_1_link")),
    JawHalf("jaw_2_link", "jaw_2", -0.5, MeshVisual("instruments/tip/006/tip_006_2.obj", (0.0, 0.0, 0.0),
                                                    (0.0, 0.0, 0.0), dvrk_link="jaw_2_link")),
)
#: Limits written on the jaw-half joints [rad] (as dvrk_model's; a mimic joint's own limits
#: are not used by Pinocchio or yourdfpy).
_JAW_HALF_LIMIT = 1.5707


#: The instrument links (without prefix): their meshes are the Large Needle Driver's.
INSTRUMENT_LINKS = frozenset({"insertion_link", "roll_link", "wrist_pitch_link", "wrist_yaw_link"})
#: Instruments drawn with these meshes (the Large Needle Driver and its Si version, whose
#: housing dvrk_model draws with another mesh, not among these); other instruments keep their
#: primitives from the instrument base on.
INSTRUMENT_MESH_TOOLS = ("400006", "420006")
#: The arm these meshes draw (the other, the PSM Si, keeps its primitives up to the instrument).
CLASSIC_ARM = "classic"


def all_meshes() -> tuple[str, ...]:
    """Every mesh path (relative to the meshes folder) :func:`apply_meshes` can use."""
    return tuple(v.mesh for v in LINK_MESHES.values()) + tuple(h.visual.mesh for h in JAW_HALVES)


def is_lfs_pointer(path: Path) -> bool:
    """Whether a file is a Git LFS pointer (the file's content has not been fetched)."""
    try:
        with open(path, "rb") as handle:
            return handle.read(len(LFS_POINTER_HEADER)) == LFS_POINTER_HEADER
    except OSError:
        return False


@dataclass(frozen=True)
class MeshSource:
    """Where the meshes are and how a URDF names them.

    Attributes:
        folder: the local meshes folder (files are checked there), or None when unknown (only
            possible with package URIs: nothing can be checked).
        package_uris: name meshes ``package://dvrk_model/meshes/<path>`` (for ROS tools) rather
            than by ``file://`` URIs of ``folder`` (which load anywhere on this machine).
        found_by: how the folder was found, for messages (``--meshes``, ``$DVRK_MODEL_MESHES``,
            ``ROS_PACKAGE_PATH``, ``AMENT_PREFIX_PATH``).
    """

    folder: Path | None
    package_uris: bool = False
    found_by: str = "--meshes"

    def path(self, mesh: str) -> Path | None:
        """The local file of a mesh (relative path), or None without a folder."""
        return None if self.folder is None else self.folder / mesh

    def uri(self, mesh: str) -> str:
        """What a URDF's ``<mesh filename=...>`` says for a mesh (relative path)."""
        if self.package_uris or self.folder is None:
            return PACKAGE_URI + mesh
        return (self.folder / mesh).resolve().as_uri()

    def problem(self, mesh: str) -> str | None:
        """Why a mesh cannot be used (``"missing"``, ``"a Git LFS pointer"``), or None when it
        can (or cannot be checked, without a folder)."""
        path = self.path(mesh)
        if path is None:
            return None
        if not path.is_file():
            return "missing"
        if is_lfs_pointer(path):
            return "a Git LFS pointer"
        return None

    def describe(self) -> str:
        """The folder and how it was found, for messages."""
        where = str(self.folder) if self.folder is not None else "(not found on this machine)"
        return f"{where} (from {self.found_by})"


def _meshes_folder(candidate: Path) -> Path | None:
    """``candidate`` or its ``meshes`` subfolder if either holds the dVRK meshes' layout."""
    for folder in (candidate, candidate / "meshes"):
        if (folder / "arms").is_dir() or (folder / "instruments").is_dir():
            return folder
    return None


def _package_name(package_xml: Path) -> str | None:
    try:
        root = ET.parse(package_xml).getroot()
    except (ET.ParseError, OSError):
        return None
    name = root.find("name")
    return None if name is None or name.text is None else name.text.strip()


def _find_ros1_package(entry: Path, depth: int = _ROS_SEARCH_DEPTH) -> Path | None:
    """A folder below ``entry`` (at most ``depth`` levels) whose package.xml names dvrk_model."""
    if not entry.is_dir():
        return None
    if (entry / "package.xml").is_file():
        return entry if _package_name(entry / "package.xml") == PACKAGE else None  # packages do not nest
    if depth == 0:
        return None
    try:
        children = sorted(p for p in entry.iterdir() if p.is_dir() and not p.name.startswith("."))
    except OSError:
        return None
    for child in children:
        found = _find_ros1_package(child, depth - 1)
        if found is not None:
            return found
    return None


def find_ros_package(environ: Mapping[str, str] | None = None) -> tuple[Path, str] | None:
    """The meshes folder of a ``dvrk_model`` package on the ROS paths, and which path.

    Args:
        environ: the environment (default ``os.environ``).

    Returns:
        ``(folder, variable)`` or None when no dvrk_model package with a meshes folder is
        found.
    """
    environ = os.environ if environ is None else environ
    for entry in filter(None, environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep)):
        package = _find_ros1_package(Path(entry).expanduser())
        if package is not None and (package / "meshes").is_dir():
            return package / "meshes", "ROS_PACKAGE_PATH"
    for entry in filter(None, environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep)):
        meshes = Path(entry).expanduser() / "share" / PACKAGE / "meshes"
        if meshes.is_dir():
            return meshes, "AMENT_PREFIX_PATH"
    return None


def _folder_from(value: str, found_by: str) -> Path:
    path = Path(value).expanduser()
    if not path.is_dir():
        raise DescriptionError(f"{found_by}: {value!r} is not a folder (the dvrk_model meshes folder, or a dvrk_model "
                               "checkout holding one)")
    folder = _meshes_folder(path)
    if folder is None:
        raise DescriptionError(f"{found_by}: {value!r} holds neither arms/ nor instruments/ (not dvrk_model's meshes "
                               "folder, nor a dvrk_model checkout)")
    return folder


def locate_meshes(value: str | os.PathLike | None = None, environ: Mapping[str, str] | None = None, *,
                  need_folder: bool = False) -> MeshSource:
    """Resolve a ``--meshes`` value to a :class:`MeshSource`.

    Args:
        value: a folder; ``"package"`` for ``package://`` URIs (files checked in the dvrk_model
            package if one is found on the ROS paths); or None to search: ``$DVRK_MODEL_MESHES``,
            then the ROS paths.
        environ: the environment (default ``os.environ``).
        need_folder: the caller reads the files (a viewer): ``"package"`` without a package on
            the ROS paths is then an error.

    Raises:
        DescriptionError: the folder is not a meshes folder, or nothing is found (the message
            says where it looked).
    """
    environ = os.environ if environ is None else environ
    if value is not None and str(value) != PACKAGE_OPTION:
        return MeshSource(_folder_from(str(value), "--meshes"), package_uris=False, found_by="--meshes")
    ros = find_ros_package(environ)
    if value is not None:  # "package"
        if ros is None:
            if need_folder:
                raise DescriptionError("--meshes package: no dvrk_model package with a meshes folder on ROS_PACKAGE_PATH "
                                       "or AMENT_PREFIX_PATH; give the meshes folder instead (--meshes DIR)")
            logger.warning("no dvrk_model package on ROS_PACKAGE_PATH or AMENT_PREFIX_PATH: the package:// mesh "
                           "URIs are written unchecked")
            return MeshSource(None, package_uris=True, found_by="--meshes package")
        return MeshSource(ros[0], package_uris=True, found_by=ros[1])
    if environ.get(ENV_VARIABLE):
        return MeshSource(_folder_from(environ[ENV_VARIABLE], f"${ENV_VARIABLE}"), found_by=f"${ENV_VARIABLE}")
    if ros is not None:
        return MeshSource(ros[0], found_by=ros[1])
    raise DescriptionError(f"no dVRK meshes found: ${ENV_VARIABLE} is not set and there is no dvrk_model package on "
                           "ROS_PACKAGE_PATH or AMENT_PREFIX_PATH; give the folder (--meshes DIR)")


@dataclass
class MeshedUrdf:
    """A URDF with dVRK mesh visuals.

    Attributes:
        text: the URDF document.
        source: where the meshes came from.
        used: the meshes (relative paths) the document names.
        missing: meshes that could not be used, with the reason (``"missing"``, ``"a Git LFS
            pointer"``); their links keep their primitives (psm-model) or lose that visual
            (a foreign URDF).
    """

    text: str
    source: MeshSource
    used: list[str] = field(default_factory=list)
    missing: dict[str, str] = field(default_factory=dict)

    def missing_message(self) -> str | None:
        """One line naming the unusable meshes, or None when every mesh is there."""
        if not self.missing:
            return None
        reasons = sorted(set(self.missing.values()))
        listed = ", ".join(f"{mesh} ({reason})" for mesh, reason in self.missing.items())
        hint = ("; a plain clone of dvrk_model holds Git LFS pointers: run `git lfs pull` in it"
                if "a Git LFS pointer" in reasons else "")
        return (f"{len(self.missing)} dVRK mesh(es) not usable in {self.source.describe()}, primitives kept for "
                f"their links: {listed}{hint}")


def _parse(urdf_text: str, document: str) -> ET.Element:
    from psm_model.description.urdf_xml import parse_urdf

    return parse_urdf(urdf_text, document)


def _number(value: float) -> str:
    return repr(float(value))


def _mesh_visual(visual: MeshVisual, source: MeshSource) -> ET.Element:
    element = ET.Element("visual")
    ET.SubElement(element, "origin", xyz=" ".join(map(_number, visual.xyz)), rpy=" ".join(map(_number, visual.rpy)))
    geometry = ET.SubElement(element, "geometry")
    mesh = ET.SubElement(geometry, "mesh", filename=source.uri(visual.mesh))
    if visual.scale != 1.0:
        mesh.set("scale", " ".join([_number(visual.scale)] * 3))
    return element


def _to_text(root: ET.Element) -> str:
    ET.indent(root, space="  ")
    return '<?xml version="1.0" ?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def _usable(result: MeshedUrdf, mesh: str) -> bool:
    """Whether ``mesh`` can be used from ``result.source``; if not, its problem is recorded in
    ``result.missing`` (the first one kept)."""
    problem = result.source.problem(mesh)
    if problem is not None:
        result.missing.setdefault(mesh, problem)
        return False
    return True


def _replace_link_visuals(links: dict, prefix: str, result: MeshedUrdf, instrument: bool, classic: bool) -> None:
    """Replace the visuals of each link of :data:`LINK_MESHES` present in ``links`` (the
    instrument's links when ``instrument``, the arm's when ``classic``) by its dVRK mesh, when
    the mesh is usable; the meshes used are appended to ``result.used``."""
    for name, visual in LINK_MESHES.items():
        link = links.get(prefix + name)
        wanted = instrument if name in INSTRUMENT_LINKS else classic
        if link is None or not wanted or not _usable(result, visual.mesh):
            continue
        for old in link.findall("visual"):
            link.remove(old)
        link.append(_mesh_visual(visual, result.source))
        result.used.append(visual.mesh)


def _joint_parent(root: ET.Element, joint_name: str) -> str | None:
    """The parent link of the (last) joint named ``joint_name`` that has a parent, or None."""
    joint_parent = None
    for joint in root.findall("joint"):
        element = joint.find("parent")
        if joint.get("name") == joint_name and element is not None:
            joint_parent = element.get("link")
    return joint_parent


def _add_jaw_half(root: ET.Element, half: JawHalf, prefix: str, result: MeshedUrdf) -> None:
    """Add one jaw half: its link with its mesh visual and its revolute joint on
    :data:`JAW_PARENT`, mimicking the jaw with the half's multiplier (limits +-
    :data:`_JAW_HALF_LIMIT` [rad])."""
    link = ET.SubElement(root, "link", name=prefix + half.link)
    link.append(_mesh_visual(half.visual, result.source))
    joint = ET.SubElement(root, "joint", name=prefix + half.joint, type="revolute")
    ET.SubElement(joint, "parent", link=prefix + JAW_PARENT)
    ET.SubElement(joint, "child", link=prefix + half.link)
    ET.SubElement(joint, "origin", xyz="0 0 0", rpy="0 0 0")
    ET.SubElement(joint, "axis", xyz="0 0 1")
    ET.SubElement(joint, "limit", lower=_number(-_JAW_HALF_LIMIT), upper=_number(_JAW_HALF_LIMIT),
                  effort="1000", velocity="0.4")
    ET.SubElement(joint, "mimic", joint=prefix + JAW_JOINT, multiplier=_number(half.multiplier), offset="0")
    result.used.append(half.visual.mesh)


def _add_jaw_halves(root: ET.Element, links: dict, joints: set, prefix: str, result: MeshedUrdf,
                    instrument: bool) -> None:
    """Replace the jaw link's visuals by the two jaw halves (:data:`JAW_HALVES`) when they fit:
    an instrument with meshes, the jaw joint on :data:`JAW_PARENT`, a jaw link, no half
    already present, and both halves' meshes usable (each missing one recorded)."""
    jaw_link = links.get(prefix + JAW_LINK)
    halves_fit = (instrument and _joint_parent(root, prefix + JAW_JOINT) == prefix + JAW_PARENT
                  and jaw_link is not None
                  and not any(prefix + h.link in links or prefix + h.joint in joints for h in JAW_HALVES))
    if jaw_link is not None and halves_fit and all([_usable(result, h.visual.mesh) for h in JAW_HALVES]):  # noqa: C419 - report both
        for old in jaw_link.findall("visual"):
            jaw_link.remove(old)
        for half in JAW_HALVES:
            _add_jaw_half(root, half, prefix, result)


def apply_meshes(urdf_text: str, source: MeshSource, prefix: str = "", document: str = "<urdf>",
                 tool: str | None = None, arm: str | None = None) -> MeshedUrdf:
    """Replace psm-model's primitive visuals by the dVRK meshes and add the two jaw halves.

    Args:
        urdf_text: a rendered psm-model URDF (any variant; links absent from it are skipped).
        source: where the meshes are and how to name them.
        prefix: the link and joint name prefix of the URDF.
        document: a name for the document in messages.
        tool: the instrument's part number; one not in :data:`INSTRUMENT_MESH_TOOLS` gets the
            arm's meshes only (None: assume a Large Needle Driver).
        arm: ``"classic"`` (or None) gets the Classic arm's meshes; another arm (``"si"``)
            keeps its primitives up to the instrument base.

    Returns:
        The new document, the meshes used and those missing. The missing ones are logged once,
        as one warning.

    Raises:
        DescriptionError: the text is not a URDF.
    """
    root = _parse(urdf_text, document)
    links = {link.get("name"): link for link in root.findall("link")}
    joints = {joint.get("name") for joint in root.findall("joint")}
    result = MeshedUrdf(text="", source=source)
    instrument = tool is None or str(tool) in INSTRUMENT_MESH_TOOLS
    classic = arm is None or arm == CLASSIC_ARM
    if not instrument:
        logger.info("%s: instrument %s has no dVRK meshes here; its links keep their primitives", document, tool)
    if not classic:
        logger.info("%s: the %s arm has no dVRK meshes here; its links keep their primitives", document, arm)
    _replace_link_visuals(links, prefix, result, instrument, classic)
    _add_jaw_halves(root, links, joints, prefix, result, instrument)
    result.text = _to_text(root)
    message = result.missing_message()
    if message is not None:
        logger.warning("%s", message)
    logger.info("%s: %d dVRK mesh visuals from %s", document, len(result.used), source.describe())
    return result


def localize_package_uris(urdf_text: str, source: MeshSource, document: str = "<urdf>") -> MeshedUrdf:
    """Point a URDF's ``package://dvrk_model/meshes/...`` meshes at a local folder.

    Visuals and collisions whose mesh is missing (or a Git LFS pointer) are dropped; the
    missing meshes are logged once, as one warning.

    Args:
        urdf_text: the URDF (e.g. the official dVRK one).
        source: the meshes; its folder must be known.
        document: a name for the document in messages.

    Raises:
        DescriptionError: the text is not a URDF, or ``source`` has no folder.
    """
    if source.folder is None:
        raise DescriptionError(f"{document}: a meshes folder is needed to resolve {PACKAGE_URI} URIs")
    root = _parse(urdf_text, document)
    result = MeshedUrdf(text="", source=MeshSource(source.folder, package_uris=False, found_by=source.found_by))
    for link in root.findall("link"):
        for element in [e for e in link if e.tag in ("visual", "collision")]:
            mesh = element.find("geometry/mesh")
            filename = "" if mesh is None else mesh.get("filename", "")
            if mesh is None or not filename.startswith(PACKAGE_URI):
                continue
            relative = filename[len(PACKAGE_URI):]
            problem = result.source.problem(relative)
            if problem is not None:
                result.missing.setdefault(relative, problem)
                link.remove(element)
                continue
            mesh.set("filename", result.source.uri(relative))
            if element.tag == "visual" and relative not in result.used:
                result.used.append(relative)
    result.text = _to_text(root)
    message = result.missing_message()
    if message is not None:
        logger.warning("%s", message.replace("primitives kept for their links", "their visuals dropped"))
    return result
