"""A free-space correction of the joint residual, learned with the contact bands.

A parameter set is never exact: a link mass off by 10 % leaves a free-space wrench of about
1 N at the tip that changes with the pose, wider than the contacts to be seen. In free space
the joint residual is all model error, so a calibration recording can fit it: per sample,
over the six arm joints, ::

    r_free(q, v) ~ Y(q, v) theta

with Y the gravity regressor of every moving link's mass and first moment
(:func:`psm_model.wrench.payload.first_moment_regressor`: the errors of the set's gravity are
exactly of this form), a constant offset per joint and, per joint, the Coulomb and viscous
shapes ``tanh(v / smoothing)`` and ``v`` (the set's friction error). theta is a ridge
least-squares fit with each joint weighted by the inverse of its residual's rms.
:meth:`FreeSpaceCorrection.apply` takes ``Y theta`` off the residual: causal (the current
sample only). Efforts in N m (insertion N).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from psm_model.constants import ARM_JOINTS
from psm_model.errors import InvalidValueError
from psm_model.wrench.payload import first_moment_regressor

logger = logging.getLogger(__name__)

#: Ridge weight, relative to the mean diagonal of the normal equations.
RIDGE = 1e-6
#: Links of the kinematic tree that do not move or only carry frames.
FIXED_LINKS = ("rcm_link", "base_link", "tool_cp_link", "tool_tip_link")


def moving_links(model) -> tuple[str, ...]:
    """The links whose gravity the correction fits."""
    return tuple(name for name in model.link_names if name not in FIXED_LINKS)


@dataclass
class FreeSpaceCorrection:
    """The fitted correction (see the module docstring).

    Attributes:
        links: the links of the gravity columns (4 each: m, m c_x, m c_y, m c_z).
        smoothing: per arm joint, the Coulomb shape's smoothing [rad/s; m/s].
        coefficients: theta, (4 links + 3 * 6,).
    """

    links: tuple[str, ...]
    smoothing: np.ndarray
    coefficients: np.ndarray

    def __post_init__(self):
        self.links = tuple(self.links)
        self.smoothing = np.asarray(self.smoothing, dtype=float)
        self.coefficients = np.asarray(self.coefficients, dtype=float)
        expected = 4 * len(self.links) + 3 * len(ARM_JOINTS)
        if self.smoothing.shape != (len(ARM_JOINTS),) or np.any(~np.isfinite(self.smoothing)) or np.any(self.smoothing <= 0):
            raise InvalidValueError(f"the correction needs {len(ARM_JOINTS)} positive smoothings")
        if self.coefficients.shape != (expected,) or not np.all(np.isfinite(self.coefficients)):
            raise InvalidValueError(f"the correction needs {expected} finite coefficients, got {self.coefficients.shape}")

    @staticmethod
    def features(model, q, v, links, smoothing) -> np.ndarray:
        """Y (N, 6, n_columns) over the arm joints."""
        q = np.atleast_2d(np.asarray(q, dtype=float))
        v = np.atleast_2d(np.asarray(v, dtype=float))
        arm = [list(model.joint_names).index(j) for j in ARM_JOINTS]
        gravity = [first_moment_regressor(model, q, link)[:, arm, :] for link in links]
        eye = np.eye(len(arm))
        offset = np.broadcast_to(eye, (len(q), len(arm), len(arm)))
        coulomb = np.tanh(v[:, arm] / smoothing)[:, :, None] * eye
        viscous = v[:, arm][:, :, None] * eye
        return np.concatenate(gravity + [offset, coulomb, viscous], axis=2)

    @classmethod
    def learn(cls, model, q, v, residual, smoothing=None) -> FreeSpaceCorrection:
        """Fit theta to a free-space residual (N, nq) at positions q and rates v (N, nq).

        Raises:
            InvalidValueError: fewer samples than coefficients.
        """
        links = moving_links(model)
        arm = [list(model.joint_names).index(j) for j in ARM_JOINTS]
        smoothing = np.full(len(arm), 0.05) if smoothing is None else np.asarray(smoothing, dtype=float)
        y = cls.features(model, q, v, links, smoothing)
        e = np.asarray(residual, dtype=float)[:, arm]
        if len(e) * len(arm) < 2 * y.shape[2]:
            raise InvalidValueError(f"a free-space correction needs at least {2 * y.shape[2] // len(arm) + 1} samples, "
                                    f"got {len(e)}")
        weight = 1.0 / np.maximum(np.sqrt(np.mean(e * e, axis=0)), 1e-9)
        a = (y * weight[None, :, None]).reshape(-1, y.shape[2])
        b = (e * weight).reshape(-1)
        normal = a.T @ a
        normal[np.diag_indices_from(normal)] += RIDGE * np.trace(normal) / len(normal)
        theta = np.linalg.solve(normal, a.T @ b)
        logger.info("free-space correction: residual rms %s -> %s", np.sqrt(np.mean(e * e, axis=0)),
                    np.sqrt(np.mean((e - np.einsum("njk,k->nj", y, theta)) ** 2, axis=0)))
        return cls(links, smoothing, theta)

    def correction(self, model, q, v) -> np.ndarray:
        """``Y theta`` in joint space, (N, nq) or (nq,) (zero on the joints beyond the arm)."""
        single = np.ndim(q) == 1
        y = self.features(model, q, v, self.links, self.smoothing)
        out = np.zeros((len(y), model.nq))
        arm = [list(model.joint_names).index(j) for j in ARM_JOINTS]
        out[:, arm] = np.einsum("njk,k->nj", y, self.coefficients)
        return out[0] if single else out

    def to_dict(self) -> dict:
        """Plain data (YAML-ready)."""
        return {"links": list(self.links), "smoothing": [float(x) for x in self.smoothing],
                "coefficients": [float(x) for x in self.coefficients]}

    @classmethod
    def from_dict(cls, data: object, where: str = "correction") -> FreeSpaceCorrection:
        """Read :meth:`to_dict`'s form; errors name the field."""
        if not isinstance(data, dict) or set(data) != {"links", "smoothing", "coefficients"}:
            raise InvalidValueError(f"{where}: expected links, smoothing and coefficients")
        links = data["links"]
        if not isinstance(links, list) or not all(isinstance(x, str) for x in links):
            raise InvalidValueError(f"{where}.links: expected a list of link names")
        values = []
        for key in ("smoothing", "coefficients"):
            items = data[key]
            if not isinstance(items, list) or not all(isinstance(x, (int, float)) and not isinstance(x, bool)
                                                      for x in items):
                raise InvalidValueError(f"{where}.{key}: expected a list of numbers")
            values.append(np.array(items, dtype=float))
        return cls(tuple(links), values[0], values[1])
