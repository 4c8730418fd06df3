"""The model backends behind one interface and one registry.

- :mod:`~psm_model.backends.base`: :class:`RobotModel` (the contract) and
  :class:`RobotModelBase` (the bookkeeping every backend shares);
- :mod:`~psm_model.backends.registry`: :func:`load_model` and :data:`BACKENDS`;
- :mod:`~psm_model.backends.pinocchio` (``PsmModel``), :mod:`~psm_model.backends.poe`
  (``PoeModel``, hand-written) and :mod:`~psm_model.backends.mujoco` (``MujocoModel``, optional).

A new backend is one module with a :class:`RobotModelBase` subclass and one line in the
registry; the conformance suite (tests/test_robot_model.py) then runs on it.
"""

from psm_model.backends.base import JACOBIAN_REFERENCES, RobotModel, RobotModelBase
from psm_model.backends.registry import BACKENDS, available_backends, load_model, mujoco_available

__all__ = [
    "BACKENDS",
    "JACOBIAN_REFERENCES",
    "RobotModel",
    "RobotModelBase",
    "available_backends",
    "load_model",
    "mujoco_available",
]
