"""An independent model of the dVRK controller's gravity computation, written from the file's
semantics (../shared/reference/saw/README.md), not from psm_model's code.

The efforts are the gradient of the potential energy: a body of mass m whose centre of mass
sits at p in the base frame has potential m a0 . p, with a0 = 9.81 (0, sin p, cos p) the base
acceleration that stands in for gravity; row j's effort is dV/dqr_j, taken by the complex step
(exact to rounding: Im V(qr + i h e_j) / h with h = 1e-30), and the arm's efforts are
yaw = e0, pitch = e2 - e3 + e4, insertion = e6 with qr = (q1, 0, q2, -q2, q2, q3/2, q3/2).
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np

STEP = 1e-30


def read_rows(path: Path) -> list[dict]:
    """The rows of a gravity file: comments removed by regular expressions, then plain JSON."""
    text = Path(path).read_text()
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    text = re.sub(r"//[^\n]*", " ", text)
    return json.loads(text)["DH"]["joints"]


def _rot_x(angle):
    c, s = np.cos(angle), np.sin(angle)
    one, zero = np.ones_like(c), np.zeros_like(c)
    return np.stack([np.stack([one, zero, zero, zero], -1), np.stack([zero, c, -s, zero], -1),
                     np.stack([zero, s, c, zero], -1), np.stack([zero, zero, zero, one], -1)], -2)


def _rot_z(angle):
    c, s = np.cos(angle), np.sin(angle)
    one, zero = np.ones_like(c), np.zeros_like(c)
    return np.stack([np.stack([c, -s, zero, zero], -1), np.stack([s, c, zero, zero], -1),
                     np.stack([zero, zero, one, zero], -1), np.stack([zero, zero, zero, one], -1)], -2)


def _translate(x, y, z):
    x, y, z = np.broadcast_arrays(x, y, z)
    T = np.zeros(x.shape + (4, 4), dtype=np.result_type(x, complex))
    T[..., 0, 0] = T[..., 1, 1] = T[..., 2, 2] = T[..., 3, 3] = 1.0
    T[..., 0, 3], T[..., 1, 3], T[..., 2, 3] = x, y, z
    return T


def potential(rows: list[dict], qr: np.ndarray, a0: np.ndarray) -> np.ndarray:
    """V = sum_k m_k a0 . p_k for row variables qr (N, 7), complex allowed."""
    n = qr.shape[0]
    pose = np.broadcast_to(np.eye(4, dtype=complex), (n, 4, 4))
    V = np.zeros(n, dtype=complex)
    for k, row in enumerate(rows):
        theta = row["theta"] + (qr[:, k] if row["type"] == "revolute" else 0.0 * qr[:, k])
        d = row["D"] + (qr[:, k] if row["type"] == "prismatic" else 0.0 * qr[:, k])
        zero = 0.0 * qr[:, k]
        step = (_rot_x(np.full(n, row["alpha"], dtype=complex)) @ _translate(row["A"] + zero, zero, zero)
                @ _rot_z(theta) @ _translate(zero, zero, d))
        pose = pose @ step
        centre = np.array([row.get("cx", 0.0), row.get("cy", 0.0), row.get("cz", 0.0), 1.0])
        V = V + row.get("mass", 0.0) * (pose[:, :3, :] @ centre) @ a0
    return V


def controller_efforts(rows: list[dict], q: np.ndarray, mounting_pitch: float) -> np.ndarray:
    """(N, 3) yaw [N m], pitch [N m], insertion [N] for arm joints q (N, >= 3)."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    q1, q2, q3 = q[:, 0], q[:, 1], q[:, 2]
    qr = np.stack([q1, 0 * q1, q2, -q2, q2, q3 / 2, q3 / 2], axis=-1).astype(complex)
    a0 = 9.81 * np.array([0.0, np.sin(mounting_pitch), np.cos(mounting_pitch)])
    e = np.empty((len(q), 7))
    for j in range(7):
        shifted = qr.copy()
        shifted[:, j] += 1j * STEP
        e[:, j] = potential(rows, shifted, a0).imag / STEP
    return np.stack([e[:, 0], e[:, 2] - e[:, 3] + e[:, 4], e[:, 6]], axis=-1)
