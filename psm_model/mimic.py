"""The map between a mimic model's actuated joints and the full (all-independent) tree.

Loaded with ``mimic=False``, every joint of a URDF is independent (the "full tree", ``nq_full``
entries). Loaded with ``mimic=True``, the mimic joints follow their primaries
(``q_mimic = multiplier * q_primary + offset``) and only the actuated joints remain (``nq``).
The two are related by

    q_full = G q + b,   v_full = G v,   a_full = G a,   tau = G^T tau_full,
    M = G^T M_full G,   J = J_full G

with G (nq_full x nq) holding a 1 for each actuated joint and the multiplier for each mimic,
and b the offsets. Pinocchio has no built-in for G (stack-of-tasks/pinocchio #2601, #2602).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from psm_model.errors import DescriptionError


@dataclass(frozen=True)
class MimicMap:
    """G and b of ``q_full = G q + b``.

    Attributes:
        matrix: G, shape (nq_full, nq).
        offset: b, shape (nq_full,).
        full_joint_names: joint names in the full tree's configuration order.
        joint_names: actuated joint names in the mimic model's order.
    """

    matrix: np.ndarray
    offset: np.ndarray
    full_joint_names: tuple[str, ...]
    joint_names: tuple[str, ...]

    def full_configuration(self, q: np.ndarray) -> np.ndarray:
        """``G q + b`` for q of shape (nq,) or a batch (N, nq)."""
        return np.asarray(q) @ self.matrix.T + self.offset

    def full_rate(self, v: np.ndarray) -> np.ndarray:
        """``G v`` (velocities or accelerations), shape (nq,) or (N, nq)."""
        return np.asarray(v) @ self.matrix.T

    def reduce_effort(self, tau_full: np.ndarray) -> np.ndarray:
        """``G^T tau_full``, shape (nq_full,) or (N, nq_full)."""
        return np.asarray(tau_full) @ self.matrix


def _single_dof(model, index: int) -> bool:
    joint = model.joints[index]
    return joint.nq == 1 and joint.nv == 1


def mimic_map(mimic_model, full_model) -> MimicMap:
    """Build G and b from the same URDF loaded with ``mimic=True`` and ``mimic=False``.

    Args:
        mimic_model: the Pinocchio model built with ``mimic=True``.
        full_model: the Pinocchio model built with ``mimic=False``.

    Raises:
        DescriptionError: the models do not come from the same tree, or a joint has more than
            one configuration entry (only 1-DoF joints are supported).
    """
    actuated, mimics = [], {}
    for index in range(1, mimic_model.njoints):
        joint = mimic_model.joints[index]
        name = mimic_model.names[index]
        if joint.shortname() == "JointModelMimic":
            mimic = joint.extract()
            mimics[name] = (mimic.idx_q, float(mimic.scaling), float(mimic.offset))
        elif _single_dof(mimic_model, index):
            actuated.append((joint.idx_q, name))
        else:
            raise DescriptionError(f"joint {name!r} has nq={joint.nq}, nv={joint.nv}; only 1-DoF joints are supported")
    actuated.sort()
    joint_names = tuple(name for _, name in actuated)
    nq = mimic_model.nq
    nq_full = full_model.nq
    matrix = np.zeros((nq_full, nq))
    offset = np.zeros(nq_full)
    full_names = [""] * nq_full
    for index in range(1, full_model.njoints):
        name = full_model.names[index]
        if not _single_dof(full_model, index):
            raise DescriptionError(f"joint {name!r} has more than one degree of freedom; unsupported")
        row = full_model.joints[index].idx_q
        full_names[row] = name
        if name in mimics:
            column, scaling, shift = mimics[name]
            matrix[row, column] = scaling
            offset[row] = shift
        elif mimic_model.existJointName(name):
            matrix[row, mimic_model.joints[mimic_model.getJointId(name)].idx_q] = 1.0
        else:
            raise DescriptionError(f"joint {name!r} of the full tree is missing from the mimic model")
    return MimicMap(matrix=matrix, offset=offset, full_joint_names=tuple(full_names), joint_names=joint_names)
