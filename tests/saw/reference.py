"""An independent model of the dVRK controller's gravity computation, written from the file's
semantics (../shared/reference/saw/README.md), not from psm_model's code.

The efforts are the gradient of the potential energy: a body of mass m whose centre of mass
sits at p in the base frame has potential m a0 . p (so V = a0 . sum m p), with a0 = 9.81 (0, sin p, cos p) the base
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


def _fixed_part(row: dict) -> np.ndarray:
    """Rx(alpha) Tx(A): the part of a row's transform that no joint moves."""
    c, s = np.cos(row["alpha"]), np.sin(row["alpha"])
    rx = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, c, -s, 0.0], [0.0, s, c, 0.0], [0.0, 0.0, 0.0, 1.0]])
    tx = np.eye(4)
    tx[0, 3] = row["A"]
    return rx @ tx


def _moving_part(theta: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Rz(theta) Tz(d), (N, 4, 4), complex allowed."""
    T = np.zeros(theta.shape + (4, 4), dtype=complex)
    T[:, 0, 0], T[:, 0, 1] = np.cos(theta), -np.sin(theta)
    T[:, 1, 0], T[:, 1, 1] = np.sin(theta), np.cos(theta)
    T[:, 2, 2] = T[:, 3, 3] = 1.0
    T[:, 2, 3] = d
    return T


def first_moment(rows: list[dict], qr: np.ndarray) -> np.ndarray:
    """sum_k m_k p_k (N, 3) for row variables qr (N, 7), complex allowed: the potential energy is
    its dot product with a0."""
    n = qr.shape[0]
    pose = np.broadcast_to(np.eye(4, dtype=complex), (n, 4, 4))
    total = np.zeros((n, 3), dtype=complex)
    for k, row in enumerate(rows):
        revolute = row["type"] == "revolute"
        theta = row["theta"] + (qr[:, k] if revolute else 0.0 * qr[:, k])
        d = row["D"] + (0.0 * qr[:, k] if revolute else qr[:, k])
        pose = (pose @ _fixed_part(row)) @ _moving_part(theta, d)
        centre = np.array([row.get("cx", 0.0), row.get("cy", 0.0), row.get("cz", 0.0), 1.0])
        total = total + row.get("mass", 0.0) * (pose[:, :3, :] @ centre)
    return total


def arm_gradient(rows: list[dict], q: np.ndarray) -> np.ndarray:
    """(N, 3, 3): row i is how yaw, pitch, insertion's efforts depend on a0 (efforts = G @ a0):
    the row gradients dF/dqr_j of F = sum m p, by the complex step, mapped as the controller maps them."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    q1, q2, q3 = q[:, 0], q[:, 1], q[:, 2]
    qr = np.stack([q1, 0 * q1, q2, -q2, q2, q3 / 2, q3 / 2], axis=-1).astype(complex)
    e = np.empty((len(q), 7, 3))
    for j in range(7):
        shifted = qr.copy()
        shifted[:, j] += 1j * STEP
        e[:, j] = first_moment(rows, shifted).imag / STEP
    return np.stack([e[:, 0], e[:, 2] - e[:, 3] + e[:, 4], e[:, 6]], axis=1)


def base_acceleration(mounting_pitch: float) -> np.ndarray:
    """a0 = 9.81 (0, sin p, cos p) [m/s^2], as the README states."""
    return 9.81 * np.array([0.0, np.sin(mounting_pitch), np.cos(mounting_pitch)])


def controller_efforts(rows: list[dict], q: np.ndarray, mounting_pitch: float) -> np.ndarray:
    """(N, 3) yaw [N m], pitch [N m], insertion [N] for arm joints q (N, >= 3)."""
    return arm_gradient(rows, q) @ base_acceleration(mounting_pitch)
