"""What a robot model is in psm-model: the one interface every backend implements.

:class:`RobotModel` is a :class:`typing.Protocol`. The Pinocchio-backed
:class:`psm_model.model.PsmModel` and the hand-written :class:`psm_model.poe.PoeModel`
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

from psm_model.constants import DEFAULT_GRAVITY, TIP_FRAME
from psm_model.errors import InvalidChoiceError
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


#: The backends :func:`load_model` builds: Pinocchio (with its mimic workarounds) and the
#: hand-written product-of-exponentials / Newton-Euler module.
BACKENDS = ("pinocchio", "poe")


def load_model(model: str = "full", tool: str | int = "400006", params=None, prefix: str = "",
               gravity=DEFAULT_GRAVITY, backend: str = "pinocchio", arm: str = "classic") -> RobotModel:
    """Load the packaged PSM as a :class:`RobotModel` of the chosen backend.

    Args:
        model: ``"full"`` (parallelogram as mimic joints) or ``"simplified"``.
        tool: a catalogued instrument part (``psm_model.TOOLS``, e.g. ``"400006"``).
        params: inertial parameter set, by name or YAML path (default
                :data:`psm_model.constants.DEFAULT_PARAMETER_SET`, the identified arm).
        prefix: link and joint name prefix.
        gravity: gravity vector in rcm_link, [m/s^2].
        backend: one of :data:`BACKENDS`.
        arm: ``"classic"`` (default) or ``"si"`` (the PSM Si).

    Raises:
        InvalidChoiceError: an unknown backend (or model, tool, arm, parameter set).
    """
    if backend == "pinocchio":
        from psm_model.model import PsmModel

        return PsmModel.from_variant(model=model, tool=tool, params=params, prefix=prefix, gravity=gravity, arm=arm)
    if backend == "poe":
        from psm_model.poe.model import PoeModel

        return PoeModel.from_variant(model=model, tool=tool, params=params, prefix=prefix, gravity=gravity, arm=arm)
    raise InvalidChoiceError("backend", backend, BACKENDS)
