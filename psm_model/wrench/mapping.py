"""Joint efforts -> a wrench at a frame: damped pseudo-inverse of J^T over the arm joints.

A wrench ``w = (f, m)`` at a frame (force [N] and moment [N m] about the frame's origin, both in
rcm_link axes) appears in the joint efforts as ``tau = J^T w``, J the frame's Jacobian in
``LOCAL_WORLD_ALIGNED`` (linear rows first). The six arm joints (yaw to wrist_yaw) carry it;
the jaw's effort is the grip [N m], reported apart. Per sample, with ``J_arm^T = U S V^T``::

    w = V diag(s / (s^2 + damping^2)) U^T tau_arm = V diag(1 / (s^2 + damping^2)) V^T J_arm tau_arm

(computed in the second form, from the eigen-decomposition ``J_arm J_arm^T = V S^2 V^T``)
and the smallest singular value ``sigma_min`` (mixed units: m/rad for the lever rows, 1 for the
angular ones). A singular direction (``s < threshold``) is not observable from joint efforts:
its component is left at zero and the sample flagged (``observable`` False), never guessed.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from psm_model.constants import ARM_JOINTS
from psm_model.errors import InvalidValueError

logger = logging.getLogger(__name__)

#: The default frame of the wrench: the instrument's control point.
DEFAULT_FRAME = "tool_cp_link"
#: Damping of the pseudo-inverse and the smallest singular value counted as observable.
DEFAULT_DAMPING = 1e-3
DEFAULT_THRESHOLD = 1e-2
#: Column names of a wrench (N, N m) in rcm_link axes.
WRENCH_AXES = ("fx", "fy", "fz", "tx", "ty", "tz")


@dataclass
class WrenchMap:
    """Wrenches from joint efforts along samples.

    Attributes:
        wrench: (N, 6) ``fx, fy, fz`` [N], ``tx, ty, tz`` [N m], rcm_link axes, about the frame.
        grip: (N,) the jaw's effort [N m] (NaN when the model has no jaw).
        sigma_min: (N,) the smallest singular value of J_arm.
        observable: (N,) False where a direction was below the threshold.
    """

    wrench: np.ndarray
    grip: np.ndarray
    sigma_min: np.ndarray
    observable: np.ndarray


class WrenchMapper:
    """The map of the module docstring for one model and frame.

    Args:
        model: a RobotModel.
        frame: a link or frame name of the model.
        damping: the pseudo-inverse's damping (>= 0).
        threshold: the smallest singular value counted as observable (> 0).
    Raises:
        UnknownFrameError: a frame the model does not have.
        InvalidValueError: a joint of the arm missing, a negative damping or threshold.
    """

    def __init__(self, model, frame: str = DEFAULT_FRAME, damping: float = DEFAULT_DAMPING,
                 threshold: float = DEFAULT_THRESHOLD):
        if not (np.isfinite(damping) and damping >= 0 and np.isfinite(threshold) and threshold > 0):
            raise InvalidValueError(f"damping must be >= 0 and threshold > 0, got {damping!r} and {threshold!r}")
        names = tuple(model.joint_names)
        missing = [j for j in ARM_JOINTS if j not in names]
        if missing:
            raise InvalidValueError(f"the model has no {missing[0]!r} joint: a wrench needs the six arm joints")
        self.model = model
        self.frame = frame
        self.damping = float(damping)
        self.threshold = float(threshold)
        self.arm = [names.index(j) for j in ARM_JOINTS]
        self.jaw = names.index("jaw") if "jaw" in names else None
        model.frame_jacobian(np.zeros(model.nq), frame=frame)  # an unknown frame raises UnknownFrameError

    def jacobian(self, q) -> np.ndarray:
        """The arm columns of the frame's Jacobian, (N, 6, 6) or (6, 6)."""
        full = np.asarray(self.model.frame_jacobian(q, frame=self.frame, reference="LOCAL_WORLD_ALIGNED"))
        return full[..., self.arm]

    def map(self, q, tau) -> WrenchMap:
        """Wrenches from joint efforts: q (N, nq) or (nq,), tau the same shape [N m; N]."""
        q = np.asarray(q, dtype=float)
        tau = np.asarray(tau, dtype=float)
        single = q.ndim == 1
        if single:
            return self._map_one(q, tau)
        qb, tb = np.atleast_2d(q), np.atleast_2d(tau)
        if len(qb) == 0:
            empty = np.zeros(0)
            return WrenchMap(np.zeros((0, 6)), empty, empty, np.zeros(0, dtype=bool))
        jac = self.jacobian(qb).reshape(len(qb), 6, 6)
        squares, vectors = np.linalg.eigh(jac @ np.swapaxes(jac, 1, 2))  # J J^T = V S^2 V^T, ascending
        s = np.sqrt(np.maximum(squares, 0.0))
        keep = s >= self.threshold
        gain = np.where(keep, 1.0 / (squares + self.damping ** 2), 0.0)
        coordinates = np.einsum("nji,nj->ni", vectors, np.einsum("nij,nj->ni", jac, tb[:, self.arm])) * gain
        wrench = np.einsum("nij,nj->ni", vectors, coordinates)
        grip = tb[:, self.jaw] if self.jaw is not None else np.full(len(qb), np.nan)
        return WrenchMap(wrench, np.asarray(grip, dtype=float), s[:, 0], np.all(keep, axis=1))

    def _map_one(self, q: np.ndarray, tau: np.ndarray) -> WrenchMap:
        """:meth:`map` for one sample, without the batch machinery (a 1 kHz loop)."""
        jac = self.jacobian(q)
        squares, vectors = np.linalg.eigh(jac @ jac.T)
        s = np.sqrt(np.maximum(squares, 0.0))
        keep = s >= self.threshold
        gain = np.where(keep, 1.0 / (squares + self.damping ** 2), 0.0)
        wrench = vectors @ (gain * (vectors.T @ (jac @ tau[self.arm])))
        grip = float(tau[self.jaw]) if self.jaw is not None else float("nan")
        return WrenchMap(wrench, np.asarray(grip), np.asarray(s[0]), np.asarray(bool(keep.all())))
