"""Build a :class:`~psm_model.backends.poe.tree.RigidBodyTree` from a URDF parsed by yourdfpy.

This is the independent model source of the ``poe`` backend: nothing here uses Pinocchio.

- Links are visited depth first from the root, the child joints of each link in order of
  joint name (the order of Pinocchio's URDF parser, so the actuated joints come out in the
  same order as in :class:`psm_model.backends.pinocchio.PsmModel`).
- Every ``revolute``, ``continuous`` or ``prismatic`` joint starts a body; its frame is the
  joint's child link frame, its screw axis in that frame is ``(axis, 0)`` (revolute) or
  ``(0, axis)`` (prismatic), with the URDF axis normalised.
- A ``fixed`` joint merges its child link into the parent's body: the link's inertia is
  re-expressed in the body frame and added, and the link's pose in the body frame is kept so
  its frame can be evaluated (links fixed to the root are attached to the world, body -1).
- ``<mimic>`` joints stay bodies of the full tree; the coupling
  ``q_full = G q + b`` (:class:`psm_model.mimic.MimicMap`) maps the actuated joints (the
  movable joints that mimic nothing) to every joint, following chains of mimics.
- ``floating`` and ``planar`` joints are refused.
"""

from __future__ import annotations

import logging
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from psm_model.errors import DescriptionError
from psm_model.mimic import MimicMap
from psm_model.lie import spatial_inertia, transform_inertia
from psm_model.backends.poe.tree import RigidBodyTree

logger = logging.getLogger(__name__)

_MOVABLE = ("revolute", "continuous", "prismatic")


@dataclass(frozen=True, eq=False)
class UrdfTree:
    """A rigid-body tree with its URDF bookkeeping.

    Attributes:
        tree: the bodies (one per movable joint of the full tree).
        coupling: ``q_full = G q + b``; ``coupling.full_joint_names`` equals ``tree.joint_names``.
        attachments: link name -> (body index, ``transform_link_to_body``); body -1 is the
            world (links fixed to the root), and the pose is then in the world frame.
        lower_limits: (nq,) lower limits of the actuated joints, [rad] / [m].
        upper_limits: (nq,) upper limits.
        joint_types: ``"revolute"`` or ``"prismatic"`` for each body (continuous joints are revolute).
        root_link: the URDF's root link, whose frame is the world frame.
        source: the file (or a description) the tree was read from.
    """

    tree: RigidBodyTree
    coupling: MimicMap
    attachments: dict[str, tuple[int, np.ndarray]]
    lower_limits: np.ndarray
    upper_limits: np.ndarray
    joint_types: tuple[str, ...]
    root_link: str
    source: str


def load_urdf(path: str | os.PathLike):
    """Parse a URDF file with yourdfpy (no meshes, no scene graph).

    Raises:
        DescriptionError: the file is missing or not a URDF yourdfpy can read.
    """
    import yourdfpy

    path = Path(path)
    if not path.is_file():
        raise DescriptionError(f"{path}: no such URDF file")
    try:
        return yourdfpy.URDF.load(str(path), build_scene_graph=False, load_meshes=False,
                                  build_collision_scene_graph=False, load_collision_meshes=False)
    except Exception as exc:  # yourdfpy / lxml raise many types
        message = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise DescriptionError(f"{path}: yourdfpy cannot parse the URDF: {message}") from None


def _link_inertia(link) -> np.ndarray:
    """Spatial inertia of a URDF link in its own frame (zero when it has no <inertial>)."""
    inertial = link.inertial
    if inertial is None or inertial.mass is None:
        return np.zeros((6, 6))
    mass = float(inertial.mass)
    rotational = np.zeros((3, 3)) if inertial.inertia is None else np.asarray(inertial.inertia, dtype=float)
    origin = np.eye(4) if inertial.origin is None else np.asarray(inertial.origin, dtype=float)
    at_com = spatial_inertia(mass, np.zeros(3), rotational)  # in the inertial frame
    return transform_inertia(origin, at_com)


def _link_graph(robot, links: dict, source: str) -> tuple[dict, str, dict]:
    """The URDF's link graph: ``(child_of, root, children)``, with ``child_of`` link name ->
    the joint whose child it is, ``root`` the one link without a parent joint, and ``children``
    link name -> its child joints sorted by joint name.

    Raises:
        DescriptionError: a link with two parents, a joint naming a missing link, or not
            exactly one root.
    """
    joints = list(robot.joints)
    child_of = {}
    for joint in joints:
        if joint.child in child_of:
            raise DescriptionError(f"{source}: link {joint.child!r} is the child of two joints "
                                   f"({child_of[joint.child].name!r}, {joint.name!r})")
        for end in (joint.parent, joint.child):
            if end not in links:
                raise DescriptionError(f"{source}: joint {joint.name!r} names the missing link {end!r}")
        child_of[joint.child] = joint
    roots = [name for name in links if name not in child_of]
    if len(roots) != 1:
        raise DescriptionError(f"{source}: expected one root link, found {len(roots)}: {roots}")
    root = roots[0]
    children: dict[str, list] = {name: [] for name in links}
    for joint in joints:
        children[joint.parent].append(joint)
    for kids in children.values():
        kids.sort(key=lambda j: j.name)
    return child_of, root, children


def _depth_first(root: str, children: dict) -> list[str]:
    """The link names in depth-first order from ``root``, the children of each link in order
    of joint name."""
    stack = [root]
    order = []  # links in depth-first order, children by joint name
    while stack:
        link_name = stack.pop()
        order.append(link_name)
        stack.extend(j.child for j in reversed(children[link_name]))
    return order


@dataclass
class _Bodies:
    """The bodies collected by :func:`_collect_bodies`, one entry per movable joint in tree order.

    Attributes:
        names: the body (child link) names.
        joint_names: the movable joints' names.
        parents: each body's parent body index (-1 the world).
        homes: each body frame's pose in its parent body frame at q = 0, 4 x 4 [m].
        screws: the screw axes in the body frames, (angular, linear), unit.
        inertias: the spatial inertias in the body frames, 6 x 6 [kg, kg m, kg m^2].
        types: ``"revolute"`` or ``"prismatic"``.
        limits: joint name -> (lower, upper) [rad] / [m].
    """

    names: list[str]
    joint_names: list[str]
    parents: list[int]
    homes: list[np.ndarray]
    screws: list[np.ndarray]
    inertias: list[np.ndarray]
    types: list[str]
    limits: dict[str, tuple[float, float]]


def _joint_axis(joint, source: str) -> np.ndarray:
    """The joint's unit axis (3,) in its child link frame (URDF default x).

    Raises:
        DescriptionError: a zero or non-finite axis.
    """
    axis = np.array([1.0, 0.0, 0.0]) if joint.axis is None else np.asarray(joint.axis, dtype=float)
    norm = np.linalg.norm(axis)
    if not np.isfinite(norm) or norm == 0.0:
        raise DescriptionError(f"{source}: joint {joint.name!r} has the axis {axis.tolist()}")
    return axis / norm


def _joint_limits(joint) -> tuple[float, float]:
    """The joint's (lower, upper) limits [rad] / [m]; (-pi, pi) for a continuous joint or one
    without both limits."""
    limit = joint.limit
    if joint.type == "continuous" or limit is None or limit.lower is None or limit.upper is None:
        return (-math.pi, math.pi)
    return (float(limit.lower), float(limit.upper))


def _add_body(bodies: _Bodies, joint, link, body: int, child_in_body: np.ndarray, source: str) -> int:
    """Append the body started by the movable ``joint`` (child ``link``, parent body ``body``,
    home pose ``child_in_body``) and return its index.

    Raises:
        DescriptionError: an unsupported joint type or a bad axis.
    """
    kind = joint.type
    if kind not in _MOVABLE:
        raise DescriptionError(f"{source}: joint {joint.name!r} has type {kind!r}; "
                               f"supported types: {', '.join(_MOVABLE + ('fixed',))}")
    axis = _joint_axis(joint, source)
    index = len(bodies.names)
    bodies.names.append(link.name)
    bodies.joint_names.append(joint.name)
    bodies.parents.append(body)
    bodies.homes.append(child_in_body)
    revolute = kind in ("revolute", "continuous")
    bodies.screws.append(np.concatenate([axis, np.zeros(3)]) if revolute else np.concatenate([np.zeros(3), axis]))
    bodies.inertias.append(_link_inertia(link))
    bodies.types.append("revolute" if revolute else "prismatic")
    bodies.limits[joint.name] = _joint_limits(joint)
    return index


def _collect_bodies(order: list[str], child_of: dict, links: dict, root: str,
                    source: str) -> tuple[_Bodies, dict[str, tuple[int, np.ndarray]]]:
    """Walk the links in ``order`` (the root first): each movable joint starts a body, each
    fixed joint merges its child link (and inertia) into its parent's body. Returns the bodies
    and the attachments (link name -> (body index, link pose in the body frame)).

    Raises:
        DescriptionError: an unsupported joint type, a bad axis, or no movable joint.
    """
    bodies = _Bodies(names=[], joint_names=[], parents=[], homes=[], screws=[], inertias=[], types=[], limits={})
    attachments: dict[str, tuple[int, np.ndarray]] = {root: (-1, np.eye(4))}
    for link_name in order[1:]:
        joint = child_of[link_name]
        body, link_in_body = attachments[joint.parent]
        origin = np.eye(4) if joint.origin is None else np.asarray(joint.origin, dtype=float)
        child_in_body = link_in_body @ origin
        if joint.type == "fixed":
            attachments[link_name] = (body, child_in_body)
            if body >= 0:
                bodies.inertias[body] = bodies.inertias[body] + transform_inertia(
                    child_in_body, _link_inertia(links[link_name]))
            continue
        index = _add_body(bodies, joint, links[link_name], body, child_in_body, source)
        attachments[link_name] = (index, np.eye(4))
    if not bodies.names:
        raise DescriptionError(f"{source}: the URDF has no movable joint")
    return bodies, attachments


def build_tree(urdf, source: str = "<urdf>") -> UrdfTree:
    """Build the rigid-body tree of a parsed URDF.

    Args:
        urdf: a ``yourdfpy.URDF`` (or its ``.robot``).
        source: a name for messages (the file path).

    Raises:
        DescriptionError: no single root, a link with two parents, an unsupported joint type,
            or a mimic of a missing, fixed or circular joint.
    """
    robot = getattr(urdf, "robot", urdf)
    links = {link.name: link for link in robot.links}
    child_of, root, children = _link_graph(robot, links, source)
    bodies, attachments = _collect_bodies(_depth_first(root, children), child_of, links, root, source)
    tree = RigidBodyTree(
        names=tuple(bodies.names),
        joint_names=tuple(bodies.joint_names),
        parents=np.array(bodies.parents, dtype=int),
        home_in_parent=np.array(bodies.homes),
        screws=np.array(bodies.screws),
        inertias=np.array(bodies.inertias),
    )
    coupling = _coupling({j.name: j for j in robot.joints}, tuple(bodies.joint_names), source)
    lower = np.array([bodies.limits[name][0] for name in coupling.joint_names])
    upper = np.array([bodies.limits[name][1] for name in coupling.joint_names])
    logger.debug("%s: %d bodies, %d actuated joints", source, tree.size, len(coupling.joint_names))
    return UrdfTree(tree=tree, coupling=coupling, attachments=attachments, lower_limits=lower,
                    upper_limits=upper, joint_types=tuple(bodies.types), root_link=root, source=source)


def _coupling(joints: dict, full_names: tuple[str, ...], source: str) -> MimicMap:
    """G and b of ``q_full = G q + b`` from the <mimic> tags."""
    actuated = tuple(name for name in full_names if joints[name].mimic is None)
    if not actuated:
        raise DescriptionError(f"{source}: every movable joint is a mimic joint")
    column = {name: k for k, name in enumerate(actuated)}
    rows: dict[str, tuple[np.ndarray, float]] = {}

    def resolve(name: str, seen: tuple[str, ...]) -> tuple[np.ndarray, float]:
        if name in rows:
            return rows[name]
        if name in seen:
            raise DescriptionError(f"{source}: mimic joints form a cycle: {' -> '.join(seen + (name,))}")
        joint = joints[name]
        if joint.mimic is None:
            row = np.zeros(len(actuated))
            row[column[name]] = 1.0
            rows[name] = (row, 0.0)
            return rows[name]
        primary = joint.mimic.joint
        if primary not in joints or primary not in full_names:
            raise DescriptionError(f"{source}: joint {name!r} mimics {primary!r}, which is not a movable joint")
        multiplier = 1.0 if joint.mimic.multiplier is None else float(joint.mimic.multiplier)
        offset = 0.0 if joint.mimic.offset is None else float(joint.mimic.offset)
        primary_row, primary_offset = resolve(primary, seen + (name,))
        rows[name] = (multiplier * primary_row, multiplier * primary_offset + offset)
        return rows[name]

    matrix = np.array([resolve(name, ())[0] for name in full_names])
    offset = np.array([resolve(name, ())[1] for name in full_names])
    return MimicMap(matrix=matrix, offset=offset, full_joint_names=full_names, joint_names=actuated)
