"""An independent reference for mimic models: the same URDF with every joint independent, reduced by G.

G and b are built here from the URDF's ``<mimic>`` tags, parsed with ElementTree (not from
Pinocchio's mimic model), and the full tree is loaded by ``pin.buildModelFromUrdf(...,
mimic=False)`` directly. Then for actuated joints q, v, a:

    q_full = G q + b,  v_full = G v,  a_full = G a,
    tau = G^T tau_full,  M = G^T M_full G,  J = J_full G.

It shares nothing with :class:`psm_model.PsmModel` or :class:`psm_model.mimic.MimicMap` but
Pinocchio's mimic-free algorithms (no import from psm_model). Units SI, frames as in the URDF
(the root link is the world frame; Jacobians linear rows first, Pinocchio's layout).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin


class ReducedReference:
    """A mimic-free Pinocchio model of a URDF plus G and b from its XML.

    Args:
        urdf_file: the URDF.
        joint_names: the actuated joint names, in the column order wanted for G.
        gravity: gravity in the root frame, [m/s^2].
    """

    def __init__(self, urdf_file: Path, joint_names, gravity=(0.0, 0.0, -9.81)):
        self.model = pin.buildModelFromUrdf(str(urdf_file), mimic=False)
        self.model.gravity = pin.Motion(np.asarray(gravity, dtype=float), np.zeros(3))
        self.data = self.model.createData()
        self.joint_names = tuple(joint_names)
        mimics = {}
        for joint in ET.parse(urdf_file).getroot().iter("joint"):
            tag = joint.find("mimic")
            if tag is not None:
                mimics[joint.get("name")] = (tag.get("joint"), float(tag.get("multiplier", 1.0)),
                                             float(tag.get("offset", 0.0)))
        nq_full = self.model.nq
        self.G = np.zeros((nq_full, len(self.joint_names)))
        self.b = np.zeros(nq_full)
        self.full_joint_names = [""] * nq_full
        for index in range(1, self.model.njoints):
            name = self.model.names[index]
            row = self.model.joints[index].idx_q
            self.full_joint_names[row] = name
            if name in mimics:
                primary, multiplier, offset = mimics[name]
                self.G[row, self.joint_names.index(primary)] = multiplier
                self.b[row] = offset
            else:
                self.G[row, self.joint_names.index(name)] = 1.0

    def q_full(self, q):
        """The full tree's configuration ``G q + b`` of actuated joints q (nq,)."""
        return self.G @ np.asarray(q) + self.b

    def rnea(self, q, v, a):
        """``G^T rnea_full(G q + b, G v, G a)``: efforts of the actuated joints [N m, N]."""
        tau_full = pin.rnea(self.model, self.data, self.q_full(q), self.G @ v, self.G @ a)
        return self.G.T @ tau_full

    def mass_matrix(self, q):
        """``G^T M_full G`` (nq x nq) [kg m^2, kg].

        crba of the mimic-free tree in its default convention, which is right without mimic
        joints (a different path from PsmModel's WORLD-convention call).
        """
        M = pin.crba(self.model, self.data, self.q_full(q))
        M = np.triu(M) + np.triu(M, 1).T
        return self.G.T @ M @ self.G

    def _frame_id(self, frame: str) -> int:
        fid = self.model.getFrameId(frame)
        if fid >= self.model.nframes:
            raise KeyError(f"no frame {frame!r} in the mimic-free tree")
        return fid

    def frame_jacobian(self, q, frame, reference):
        """``J_full G`` (6 x nq, linear rows first) of a frame; reference a ``pin.ReferenceFrame``."""
        fid = self._frame_id(frame)
        J = pin.computeFrameJacobian(self.model, self.data, self.q_full(q), fid, reference)
        return J @ self.G

    def frame_pose(self, q, frame):
        """Pose of a frame in the root frame (4 x 4) at ``G q + b``."""
        fid = self._frame_id(frame)
        pin.framesForwardKinematics(self.model, self.data, self.q_full(q))
        return self.data.oMf[fid].homogeneous.copy()

    def coriolis_matrix(self, q, v):
        """``G^T C_full(G q + b, G v) G`` (nq x nq)."""
        C = pin.computeCoriolisMatrix(self.model, self.data, self.q_full(q), self.G @ v)
        return self.G.T @ C @ self.G

    def kinetic_energy(self, q, v):
        """Kinetic energy [J] of the mimic-free tree at ``G q + b``, ``G v``."""
        return float(pin.computeKineticEnergy(self.model, self.data, self.q_full(q), self.G @ v))
