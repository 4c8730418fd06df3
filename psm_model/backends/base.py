"""What a robot model is in psm-model: the one interface every backend implements.

:class:`RobotModel` is a :class:`typing.Protocol`. The Pinocchio-backed
:class:`psm_model.backends.pinocchio.PsmModel` and the hand-written :class:`psm_model.backends.poe.PoeModel`
implement it exactly, and so does any further backend; inverse dynamics, simulation, IK and
the command-line tools take a ``RobotModel`` and nothing else (see docs/architecture.md).

Conventions shared by every implementation:

- SI units: positions [rad] or [m] (prismatic), velocities [rad/s] / [m/s], accelerations
  [rad/s^2] / [m/s^2], efforts [N m] / [N], masses [kg], energies [J].
- Joint order :attr:`RobotModel.joint_names` (actuated joints only; mimic joints follow them
  through :attr:`RobotModel.mimic_map`, ``q_full = G q + b``).
- The world frame is the URDF root (``rcm_link`` for the PSM); gravity is a vector in it.
- Poses are 4 x 4 homogeneous matrices ``transform_frame_to_world`` (Pinocchio's ``oMf``).
- Frame Jacobians use **Pinocchio's row layout, linear rows first**, with the reference names
  ``"WORLD"``, ``"LOCAL"`` and ``"LOCAL_WORLD_ALIGNED"`` (default) as in Pinocchio.
- **Batching, one rule**: every array argument is one sample (shape ``(n,)``) or a batch with
  the sample index first (``(N, n)``); one sample gives an unbatched result, a batch gives
  results with a leading ``N`` axis (``(N, 4, 4)`` poses, ``(N, 6, nv)`` Jacobians,
  ``(N, nv, nv)`` mass matrices, ``(N,)`` energies). Arguments of one call must agree: all
  single, or batches of one size (:class:`psm_model.errors.DimensionError` otherwise).
- Frame and joint names are accepted with or without the model's prefix.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from psm_model.constants import TIP_FRAME
from psm_model._arrays import as_batch
from psm_model.errors import UnknownJointError
from psm_model.description.variant import Variant
from psm_model.mimic import MimicMap

#: The frame-Jacobian reference names (Pinocchio's ``ReferenceFrame``).
JACOBIAN_REFERENCES = ("LOCAL", "WORLD", "LOCAL_WORLD_ALIGNED")


@runtime_checkable
class RobotModel(Protocol):
    """Kinematics and rigid-body dynamics of a robot with mimic joints (see the module doc)."""

    #: Where the model came from (a URDF path or a description of the variant).
    source: str
    #: The link and joint name prefix ("" for none).
    prefix: str
    #: The backend's name, e.g. ``"pinocchio"`` or ``"poe"``.
    backend: str

    @property
    def nq(self) -> int:
        """Number of actuated joint positions."""

    @property
    def nv(self) -> int:
        """Number of actuated joint velocities (equal to ``nq`` for every backend here)."""

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Actuated joint names, in configuration order."""

    @property
    def joint_units(self) -> tuple[str, ...]:
        """Each actuated joint's position unit: ``"rad"`` (revolute) or ``"m"`` (prismatic)."""

    @property
    def link_names(self) -> tuple[str, ...]:
        """The URDF links, each usable as ``frame``."""

    @property
    def mimic_map(self) -> MimicMap:
        """The map ``q_full = G q + b`` from the actuated joints to every joint of the tree."""

    @property
    def lower_limits(self) -> np.ndarray:
        """Lower position limits, (nq,), [rad] / [m]."""

    @property
    def upper_limits(self) -> np.ndarray:
        """Upper position limits, (nq,), [rad] / [m]."""

    @property
    def gravity(self) -> np.ndarray:
        """Gravity in the world frame, (3,), [m/s^2]; settable."""

    @gravity.setter
    def gravity(self, value) -> None: ...

    def joint_index(self, name: str) -> int:
        """Index of an actuated joint in q (prefix optional); UnknownJointError otherwise."""

    def random_configuration(self, rng: np.random.Generator, size: int | None = None) -> np.ndarray:
        """Uniform samples within the limits: (nq,) or (size, nq)."""

    def within_limits(self, q, tolerance: float = 0.0):
        """Whether q is inside the limits widened by ``tolerance``: a bool or (N,) bools."""

    # kinematics
    def forward_kinematics(self, q, frame: str = TIP_FRAME) -> np.ndarray:
        """Pose of ``frame`` in the world: (4, 4) or (N, 4, 4)."""

    def link_poses(self, q) -> dict[str, np.ndarray]:
        """Pose of every link in the world: name -> (4, 4) or (N, 4, 4)."""

    def frame_jacobian(self, q, frame: str = TIP_FRAME, reference: str = "LOCAL_WORLD_ALIGNED") -> np.ndarray:
        """Frame Jacobian, rows (linear, angular): (6, nv) or (N, 6, nv)."""

    # dynamics
    def rnea(self, q, v, a) -> np.ndarray:
        """Inverse dynamics ``tau = M(q) a + C(q, v) v + g(q)``: (nv,) or (N, nv)."""

    def mass_matrix(self, q) -> np.ndarray:
        """Joint-space inertia ``M(q)``, symmetric: (nv, nv) or (N, nv, nv)."""

    def gravity_torque(self, q) -> np.ndarray:
        """Generalized gravity ``g(q) = rnea(q, 0, 0)``: (nv,) or (N, nv)."""

    def nonlinear_effects(self, q, v) -> np.ndarray:
        """``h(q, v) = C(q, v) v + g(q) = rnea(q, v, 0)``: (nv,) or (N, nv)."""

    def coriolis_matrix(self, q, v) -> np.ndarray:
        """A Coriolis matrix with ``C(q, v) v = h(q, v) - g(q)`` and ``dM/dt - 2C`` skew: (nv, nv) or (N, nv, nv)."""

    def forward_dynamics(self, q, v, tau) -> np.ndarray:
        """Accelerations solving ``M(q) a = tau - h(q, v)``: (nv,) or (N, nv)."""

    def kinetic_energy(self, q, v):
        """``1/2 v^T M(q) v``, [J]: a float or (N,)."""


class RobotModelBase:
    """The bookkeeping every backend shares, written once (as pink's ``Task`` holds its own).

    A backend subclasses this and fills in what is its own: :attr:`mimic_map`, the limits,
    the settable :attr:`gravity` and the algorithms (``rnea`` and the rest of
    :class:`RobotModel`). From those this class gives the sizes and names, the prefix-tolerant
    joint lookup, the limit test, uniform random configurations and the gravity and
    nonlinear-effect terms as RNEA calls (a backend may override them with faster kernels).
    """

    backend: str
    prefix: str = ""
    #: The packaged PSM's identity, or None for a model loaded from a foreign URDF or MJCF.
    variant: Variant | None = None

    @property
    def mimic_map(self) -> MimicMap:  # pragma: no cover - every backend defines it
        """G and b of ``q_full = G q + b``."""
        raise NotImplementedError

    @property
    def lower_limits(self) -> np.ndarray:  # pragma: no cover - every backend defines it
        """Lower joint limits (nq,), [rad] / [m]."""
        raise NotImplementedError

    @property
    def upper_limits(self) -> np.ndarray:  # pragma: no cover - every backend defines it
        """Upper joint limits (nq,), [rad] / [m]."""
        raise NotImplementedError

    @property
    def nq(self) -> int:
        """Number of actuated joint positions."""
        return len(self.mimic_map.joint_names)

    @property
    def nv(self) -> int:
        """Number of actuated joint velocities (= nq: every joint is one revolute or prismatic axis)."""
        return self.nq

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Actuated joint names in configuration order."""
        return self.mimic_map.joint_names

    def resolve_name(self, name, names, error):
        """``name`` or ``prefix + name`` if it is in ``names``; ``error(name, names)`` raised otherwise."""
        if isinstance(name, str):
            for candidate in (name, self.prefix + name):
                if candidate in names:
                    return candidate
        raise error(name, names)

    def joint_index(self, name: str) -> int:
        """The index of an actuated joint in q (with or without the prefix).

        Raises:
            UnknownJointError: no such actuated joint; the message lists them.
        """
        return self.joint_names.index(self.resolve_name(name, self.joint_names, UnknownJointError))

    def within_limits(self, q, tolerance: float = 0.0) -> bool | np.ndarray:
        """Whether each configuration is inside the limits widened by ``tolerance``: a bool or (N,) bools."""
        batch, single = as_batch(q, self.nq, "q")
        lower, upper = self.lower_limits, self.upper_limits
        inside = np.all((batch >= lower - tolerance) & (batch <= upper + tolerance), axis=1)
        return bool(inside[0]) if single else inside

    def random_configuration(self, rng: np.random.Generator, size: int | None = None) -> np.ndarray:
        """Uniform samples within the joint limits: (nq,) or (size, nq)."""
        shape = (self.nq,) if size is None else (size, self.nq)
        return rng.uniform(self.lower_limits, self.upper_limits, size=shape)

    def rnea(self, q, v, a) -> np.ndarray:  # pragma: no cover - every backend defines it
        raise NotImplementedError

    def gravity_torque(self, q) -> np.ndarray:
        """Generalized gravity ``g(q) = rnea(q, 0, 0)``: (nv,) or (N, nv)."""
        zeros = np.zeros_like(np.asarray(q, dtype=float))
        return self.rnea(q, zeros, zeros)

    def nonlinear_effects(self, q, v) -> np.ndarray:
        """``h(q, v) = C(q, v) v + g(q) = rnea(q, v, 0)``: (nv,) or (N, nv)."""
        return self.rnea(q, v, np.zeros_like(np.asarray(v, dtype=float)))
