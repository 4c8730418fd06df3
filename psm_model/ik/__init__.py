"""Inverse kinematics of the PSM: the closed form and the report's iterative method.

Quick use::

    import psm_model
    from psm_model import ik, trajectory

    psm = psm_model.load_model("full")
    result = ik.solve_path(psm, trajectory.crown())   # closed form (the path has orientations)
    result.raise_for_status()                          # UnreachableError if any sample failed
    result.q                                           # (N, 6): yaw .. wrist_yaw
    psm.forward_kinematics(result.configurations())    # (N, 4, 4), back through Pinocchio

Targets are tool-tip poses or positions in ``rcm_link``; see :func:`solve_path`.
:func:`joint_path` adds the joint velocities and accelerations of a Cartesian path (through
the tip Jacobian), e.g. as a reference trajectory for inverse dynamics.
:func:`solve_iterative` also solves for another frame or on any RobotModel.

This package only re-exports; each concept has its module: :mod:`~psm_model.ik.solve`
(targets, method choice), :mod:`~psm_model.ik.closed_form`, :mod:`~psm_model.ik.iterative`,
:mod:`~psm_model.ik.geometry`, :mod:`~psm_model.ik.rates`, :mod:`~psm_model.ik.result`.
"""

from psm_model.ik.closed_form import solve_pose, solve_position
from psm_model.lie import pose_residuals
from psm_model.constants import ARM_JOINTS
from psm_model.ik.geometry import HOME_CONFIGURATION, PsmGeometry
from psm_model.ik.iterative import MAX_ITERATIONS, MAX_ITERATIONS_LIMIT, IterativeOptions, solve_iterative
from psm_model.ik.rates import joint_path
from psm_model.ik.result import IKResult, IKStatus
from psm_model.ik.solve import METHODS, MODES, geometry_of, solve_path, targets_of

__all__ = [
    "ARM_JOINTS",
    "HOME_CONFIGURATION",
    "MAX_ITERATIONS",
    "MAX_ITERATIONS_LIMIT",
    "METHODS",
    "MODES",
    "IKResult",
    "IKStatus",
    "IterativeOptions",
    "PsmGeometry",
    "geometry_of",
    "joint_path",
    "pose_residuals",
    "solve_iterative",
    "solve_path",
    "solve_pose",
    "solve_position",
    "targets_of",
]
