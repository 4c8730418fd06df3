"""Statics of a rendered URDF: the efforts that hold its links still under a uniform acceleration.

Only what the description itself says is used (the joints' origins, axes and ``<mimic>``
couplings), so a parameter file can be related to a variant without loading a dynamics
backend. Frames: the URDF's root link (``rcm_link`` for the PSM, the DH base frame); units SI.

A *load* on a link is a mass ``m`` [kg] and a first moment ``h = m c`` [kg m] in the link's
frame (``c`` its centre of mass). Under the base acceleration ``a`` (gravity's negative, as the
dVRK controller gives it) the load needs the force ``m a``; a revolute joint with world axis
``z`` through ``o`` holds it with ``z . ((m p + R h - m o) x a)`` and a prismatic joint with
``z . (m a)``, where ``(R, p)`` is the link's pose. A joint that mimics another (``q_j =
k q_i + b``) passes ``k`` times its effort on to the joint it follows.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Mapping, Sequence

import numpy as np

from psm_model.description.urdf_xml import parse_urdf
from psm_model.errors import DescriptionError
from psm_model.lie import exp_rotation

_MOVABLE = ("revolute", "continuous", "prismatic")


@dataclass(frozen=True)
class StaticJoint:
    """One URDF joint: its kind, links, origin (4 x 4, in the parent link) and unit axis (in the
    joint frame); ``mimic`` is (joint followed, multiplier, offset) or None; ``limits`` the
    ``<limit>`` (lower, upper) [rad, m] when given."""

    name: str
    kind: str
    parent: str
    child: str
    origin: np.ndarray
    axis: np.ndarray
    mimic: tuple[str, float, float] | None
    limits: tuple[float, float] | None = None


@dataclass(frozen=True)
class StaticChain:
    """A URDF's joints, parents before children, and each link's mass [kg] and centre of mass [m]."""

    root: str
    joints: tuple[StaticJoint, ...]
    inertials: dict[str, tuple[float, np.ndarray]]

    @cached_property
    def _parents(self) -> dict[str, StaticJoint]:
        return {joint.child: joint for joint in self.joints}

    @cached_property
    def _drivers(self) -> dict[str, tuple[str, float, float]]:
        return {joint.name: self._follow(joint.name) for joint in self.joints if joint.kind != "fixed"}

    def parent_joint(self, link: str) -> StaticJoint | None:
        """The joint whose child is ``link`` (None for the root)."""
        return self._parents.get(link)

    def driver(self, name: str) -> tuple[str, float, float]:
        """(independent joint, multiplier, offset) of movable joint ``name``, following chains of mimics.

        Raises:
            DescriptionError: a chain of mimics (of any joint) that does not end at an independent joint.
        """
        return self._drivers[name]

    def _follow(self, name: str) -> tuple[str, float, float]:
        by_name = {joint.name: joint for joint in self.joints}
        multiplier, offset, seen = 1.0, 0.0, {name}
        joint = by_name[name]
        while joint.mimic is not None:
            followed, k, b = joint.mimic
            if followed not in by_name or followed in seen:
                raise DescriptionError(f"joint {name!r}: its mimic chain does not end at an independent joint")
            seen.add(followed)
            multiplier, offset = multiplier * k, offset + multiplier * b
            joint = by_name[followed]
        return joint.name, multiplier, offset


def _floats(text: str | None, count: int, where: str) -> np.ndarray:
    try:
        values = np.array([float(v) for v in (text or " ".join(["0"] * count)).split()])
    except ValueError:
        raise DescriptionError(f"{where}: not {count} numbers: {text!r}") from None
    if values.shape != (count,) or not np.all(np.isfinite(values)):
        raise DescriptionError(f"{where}: not {count} finite numbers: {text!r}")
    return values


def _pose(element, where: str) -> np.ndarray:
    """The 4 x 4 transform of an ``<origin xyz rpy>`` element (identity when absent)."""
    pose = np.eye(4)
    if element is None:
        return pose
    roll, pitch, yaw = _floats(element.get("rpy"), 3, where)
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch),
                              math.cos(yaw), math.sin(yaw))
    pose[:3, :3] = [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                    [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                    [-sp, cp * sr, cp * cr]]
    pose[:3, 3] = _floats(element.get("xyz"), 3, where)
    return pose


def _joint(element, document: str) -> StaticJoint:
    name = element.get("name", "")
    where = f"{document}: joint {name!r}"
    parent, child = element.find("parent"), element.find("child")
    if parent is None or child is None:
        raise DescriptionError(f"{where}: needs <parent> and <child>")
    axis = _floats(element.find("axis").get("xyz") if element.find("axis") is not None else "1 0 0", 3, where)
    mimic = element.find("mimic")
    coupling = None
    if mimic is not None:
        coupling = (mimic.get("joint", ""), float(mimic.get("multiplier", "1")), float(mimic.get("offset", "0")))
    kind = element.get("type", "")
    limit = element.find("limit")
    limits = None
    if limit is not None and limit.get("lower") is not None and limit.get("upper") is not None:
        low, high = _floats(f"{limit.get('lower')} {limit.get('upper')}", 2, f"{where} <limit>")
        limits = (float(low), float(high))
    if kind not in (*_MOVABLE, "fixed"):
        raise DescriptionError(f"{where}: type {kind!r} is not handled (revolute, continuous, prismatic, fixed)")
    norm = float(np.linalg.norm(axis))
    if kind in _MOVABLE and norm == 0.0:
        raise DescriptionError(f"{where}: zero axis")
    return StaticJoint(name=name, kind=kind, parent=parent.get("link", ""), child=child.get("link", ""),
                       origin=_pose(element.find("origin"), where), axis=axis / (norm or 1.0), mimic=coupling,
                       limits=limits)


def _inertial(link, document: str) -> tuple[float, np.ndarray]:
    inertial = link.find("inertial")
    if inertial is None or inertial.find("mass") is None:
        return 0.0, np.zeros(3)
    where = f"{document}: link {link.get('name')!r}"
    mass = float(_floats(inertial.find("mass").get("value"), 1, where)[0])
    return mass, _pose(inertial.find("origin"), where)[:3, 3]


def parse_chain(urdf_text: str, document: str) -> StaticChain:
    """The :class:`StaticChain` of a URDF text (``document`` names it in messages)."""
    robot = parse_urdf(urdf_text, document)
    joints = {j.child: j for j in (_joint(e, document) for e in robot.findall("joint"))}
    inertials = {link.get("name", ""): _inertial(link, document) for link in robot.findall("link")}
    roots = [name for name in inertials if name not in joints]
    if len(roots) != 1:
        raise DescriptionError(f"{document}: expected one root link, found {len(roots)}")
    ordered: list[StaticJoint] = []
    frontier = [roots[0]]
    while frontier:
        link = frontier.pop(0)
        children = sorted((j for j in joints.values() if j.parent == link), key=lambda j: j.name)
        ordered.extend(children)
        frontier.extend(j.child for j in children)
    return StaticChain(root=roots[0], joints=tuple(ordered), inertials=inertials)


def _motion(joint: StaticJoint, q: np.ndarray) -> np.ndarray:
    """(N, 4, 4) joint motion for joint values ``q`` (N,)."""
    n = len(q)
    motion = np.broadcast_to(np.eye(4), (n, 4, 4)).copy()
    if joint.kind == "prismatic":
        motion[:, :3, 3] = q[:, None] * joint.axis
    elif joint.kind != "fixed":
        motion[:, :3, :3] = exp_rotation(joint.axis, q)
    return motion


def link_poses(chain: StaticChain, q: Mapping[str, np.ndarray], n: int) -> dict[str, np.ndarray]:
    """World poses (N, 4, 4) of every link and of every joint frame (key ``joint:<name>``).

    Args:
        q: values (N,) [rad, m] of independent joints by name; those not given are 0.
        n: N.
    """
    poses = {chain.root: np.broadcast_to(np.eye(4), (n, 4, 4))}
    for joint in chain.joints:
        frame = poses[joint.parent] @ joint.origin
        value = np.zeros(n)
        if joint.kind != "fixed":
            driver, multiplier, offset = chain.driver(joint.name)
            value = multiplier * np.asarray(q.get(driver, np.zeros(n)), dtype=float) + offset
        poses[f"joint:{joint.name}"] = frame
        poses[joint.child] = frame @ _motion(joint, value)
    return poses


def holding_efforts(chain: StaticChain, poses: dict[str, np.ndarray], acceleration,
                    loads: Mapping[str, tuple[float, np.ndarray]], joints: Sequence[str]) -> np.ndarray:
    """The efforts (N, len(joints)) [N m, N] on independent ``joints`` that hold ``loads``.

    Args:
        poses: :func:`link_poses` of the configurations.
        acceleration: (3,) base acceleration [m/s^2] in the root frame (gravity's negative).
        loads: link -> (mass [kg], first moment [kg m] in the link frame).
    """
    a = np.asarray(acceleration, dtype=float)
    n = len(poses[chain.root])
    out = np.zeros((n, len(joints)))
    column = {name: k for k, name in enumerate(joints)}
    for link, (mass, moment) in loads.items():
        weighted = mass * poses[link][:, :3, 3] + poses[link][:, :3, :3] @ np.asarray(moment, dtype=float)
        joint = chain.parent_joint(link)
        while joint is not None:
            if joint.kind != "fixed":
                frame = poses[f"joint:{joint.name}"]
                axis = frame[:, :3, :3] @ joint.axis
                if joint.kind == "prismatic":
                    effort = mass * (axis @ a)
                else:
                    effort = np.einsum("ni,ni->n", axis, np.cross(weighted - mass * frame[:, :3, 3], a))
                driver, multiplier, _ = chain.driver(joint.name)
                if driver in column:
                    out[:, column[driver]] += multiplier * effort
            joint = chain.parent_joint(joint.parent)
    return out
