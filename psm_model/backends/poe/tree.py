"""A rigid-body tree in Lynch & Park's terms: bodies, parent indices, screws, inertias.

Body ``i`` is the rigid body moved by one 1-DoF joint (every link welded to it by fixed
joints merged in). It carries a body frame {i}; in the URDF-built model that is the frame of
the joint's child link, which URDF puts on the joint. The tree is described at the zero
configuration by

- ``parents[i]``: the index of the parent body, or -1 for the fixed root (the world);
  parents come before children (``parents[i] < i``);
- ``home_in_parent[i]``: the pose ``M_{p,i}`` of {i} in its parent's frame (in the world for
  root children) at zero joints (eq 15);
- ``screws[i]``: the joint's screw axis ``A_i`` in {i} (eq 16), angular part first: a unit
  ``(axis, 0)`` for a revolute joint through the frame origin, ``(0, axis)`` for a prismatic
  one; any screw is allowed (the report's models put {i} at the centre of mass, off the axis);
- ``inertias[i]``: the 6 x 6 spatial inertia ``G_i`` in {i}, angular part first, [kg m^2],
  [kg m], [kg].

The joint moves body ``i`` relative to its parent by ``T_{p,i}(theta) = M_{p,i} exp([A_i] theta)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from psm_model.errors import DescriptionError
from psm_model.lie import adjoint


@dataclass(frozen=True, eq=False)
class RigidBodyTree:
    """Bodies of a kinematic tree with their joint screws and inertias (see module docstring).

    Attributes:
        names: body names (the URDF child link of each joint), length nb.
        joint_names: the joint that moves each body, length nb.
        parents: (nb,) parent body indices, -1 for the root.
        home_in_parent: (nb, 4, 4) poses ``M_{p,i}`` at zero joints.
        screws: (nb, 6) screw axes ``A_i`` in the body frames, angular part first.
        inertias: (nb, 6, 6) spatial inertias ``G_i`` in the body frames.
    """

    names: tuple[str, ...]
    joint_names: tuple[str, ...]
    parents: np.ndarray
    home_in_parent: np.ndarray
    screws: np.ndarray
    inertias: np.ndarray

    def __post_init__(self):
        nb = len(self.names)
        shapes = {"parents": (nb,), "home_in_parent": (nb, 4, 4), "screws": (nb, 6), "inertias": (nb, 6, 6)}
        for field, shape in shapes.items():
            if np.shape(getattr(self, field)) != shape:
                raise DescriptionError(f"rigid-body tree: {field} has shape {np.shape(getattr(self, field))}, "
                                       f"expected {shape}")
        for i, parent in enumerate(self.parents):
            if not -1 <= parent < i:
                raise DescriptionError(f"rigid-body tree: body {self.names[i]!r} has parent index {parent}; "
                                       "parents must come before their children")

    @property
    def size(self) -> int:
        """Number of bodies (= joints of the full tree), nb."""
        return len(self.names)

    @cached_property
    def children(self) -> tuple[tuple[int, ...], ...]:
        """The child body indices of each body."""
        kids = [[] for _ in range(self.size)]
        for i, parent in enumerate(self.parents):
            if parent >= 0:
                kids[parent].append(i)
        return tuple(tuple(k) for k in kids)

    @cached_property
    def supports(self) -> tuple[tuple[int, ...], ...]:
        """For each body, the bodies from the root down to and including it."""
        out = []
        for i, parent in enumerate(self.parents):
            out.append((out[parent] if parent >= 0 else ()) + (i,))
        return tuple(out)

    @cached_property
    def support_mask(self) -> np.ndarray:
        """(nb, nb) bool: ``mask[i, j]`` when joint j moves body i."""
        mask = np.zeros((self.size, self.size), dtype=bool)
        for i, support in enumerate(self.supports):
            mask[i, list(support)] = True
        return mask

    @cached_property
    def home_poses(self) -> np.ndarray:
        """(nb, 4, 4) poses ``M_i`` of the body frames in the world at zero joints."""
        out = np.empty((self.size, 4, 4))
        for i, parent in enumerate(self.parents):
            out[i] = self.home_in_parent[i] if parent < 0 else out[parent] @ self.home_in_parent[i]
        return out

    @cached_property
    def space_screws(self) -> np.ndarray:
        """(nb, 6) screw axes ``S_i = Ad_{M_i} A_i`` in the world frame at zero joints."""
        return np.einsum("nij,nj->ni", adjoint(self.home_poses), self.screws)
