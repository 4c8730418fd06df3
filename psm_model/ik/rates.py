"""Joint velocities and accelerations along a Cartesian path, through the tip Jacobian.

For a pose path with tip velocity ``v``, angular velocity ``w``, acceleration ``a`` and
angular acceleration ``dw`` (all in rcm_link), the arm joints follow from

    J(q) qd = (v, w)                    and    J(q) qdd = (a, dw) - dJ(q, qd) qd,

with ``J`` the tip's ``LOCAL_WORLD_ALIGNED`` frame Jacobian from Pinocchio (arm columns; rows
**linear first**, Pinocchio's order) and ``dJ`` its time derivative
(:meth:`~psm_model.backends.pinocchio.PsmModel.frame_jacobian_time_variation`). The paths of
:mod:`psm_model.trajectory` carry all four; for a path without ``angular_acceleration`` it is
taken from the angular velocity by finite differences.
"""

from __future__ import annotations

import numpy as np

from psm_model.errors import DimensionError
from psm_model.ik.solve import solve_path
from psm_model.trajectory import JointPath


def joint_path(psm, path, method: str | None = None, q_previous=None, jaw: float | None = None) -> JointPath:
    """IK along a Cartesian pose path, with exact joint rates from the Jacobian.

    Args:
        psm: a :class:`~psm_model.backends.pinocchio.PsmModel`.
        path: a :class:`~psm_model.trajectory.CartesianPath` with rotations, velocities and
            accelerations (as :func:`~psm_model.trajectory.crown`, ``circle`` and ``line``
            give).
        method: IK method for the positions (default closed form).
        q_previous: the arm joints before the first sample.
        jaw: when given, append a constant jaw column [rad] (zero rates) so that the result
            has ``psm.nq`` columns.

    Returns:
        A :class:`~psm_model.trajectory.JointPath` with ``q``, ``velocity`` and
        ``acceleration`` (N, 6) [rad, m, /s, /s^2], or (N, 7) with ``jaw``.

    Raises:
        UnreachableError: a sample is unreachable (names the rows).
        DimensionError: the path has no orientations, velocities or accelerations, or the
            Jacobian is singular at a sample.
    """
    if path.rotation is None or path.velocity is None or path.acceleration is None:
        raise DimensionError("joint rates need a pose path with velocities and accelerations")
    result = solve_path(psm, path, method=method, mode="pose", q_previous=q_previous).raise_for_status()
    count = len(path.t)
    angular_velocity = np.zeros((count, 3)) if path.angular_velocity is None else np.asarray(path.angular_velocity)
    angular_acceleration = getattr(path, "angular_acceleration", None)
    if angular_acceleration is None:
        angular_acceleration = (np.gradient(angular_velocity, path.t, axis=0) if count > 2
                                else np.zeros((count, 3)))
    twist = np.hstack([path.velocity, angular_velocity])  # linear first, as Pinocchio's rows
    twist_rate = np.hstack([path.acceleration, angular_acceleration])
    configurations = result.configurations()
    velocity = np.empty((count, 6))
    acceleration = np.empty((count, 6))
    full_velocity = np.zeros(psm.nv)
    for k in range(count):
        jacobian = psm.frame_jacobian(configurations[k])[:, :6]
        if np.linalg.cond(jacobian) > 1e12:
            raise DimensionError(f"sample {k} (t={path.t[k]:g} s): the tip Jacobian is singular")
        velocity[k] = np.linalg.solve(jacobian, twist[k])
        full_velocity[:6] = velocity[k]
        drift = psm.frame_jacobian_time_variation(configurations[k], full_velocity)[:, :6] @ velocity[k]
        acceleration[k] = np.linalg.solve(jacobian, twist_rate[k] - drift)
    q = result.q
    if jaw is not None:
        q = np.column_stack([q, np.full(count, float(jaw))])
        velocity = np.column_stack([velocity, np.zeros(count)])
        acceleration = np.column_stack([acceleration, np.zeros(count)])
    return JointPath(t=np.asarray(path.t, dtype=float), q=np.asarray(q), velocity=velocity, acceleration=acceleration)
