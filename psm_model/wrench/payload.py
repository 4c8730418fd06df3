"""Payload: the mass of a point load on a named link, from a recording's joint efforts.

A point mass m on link L at the point c (link L's frame; given as the point ``p`` in rcm_link
with the arm at q = 0, so ``c = T_L(0)^-1 p``) needs the extra joint efforts ::

    tau_payload = m y,   y = J_c(q)^T (a_c - g)

(J_c the linear Jacobian of the point in rcm_link axes, ``J_c = J_lin + skew(R c)^T J_ang``, g
gravity [m/s^2], a_c the point's acceleration): the gravity regressor of a point mass
``-J_c^T g`` plus its inertia. On a moving arm the inertia matters: the load 0.535 m above the
RCM swinging at 0.4 Hz needs ``r w^2 / g``, about 35 %, more than its weight alone, in phase
with it, so a gravity-only fit would read the mass that much too high. a_c is the derivative
(``numpy.gradient``) of the point's velocity ``J_c v`` along the recording. The measured efforts less the
model's (rigid bodies plus actuation, zero-phase filtered: this is an offline fit, not causal)
give ``e = tau - tau_model ~ m y(q)``; over the six arm joints, m is their least-squares
ratio. Its uncertainty is the standard error of the four estimates on the recording's
quarters (``std / sqrt(4)``).

The free-location fit leaves the point unknown: ``tau = m (-J_lin^T g) + J_ang^T skew(g) R (m c)``
is linear in (m, m c). On a link turning about the RCM (every link of the PSM's arm but the
insertion stage's sliding bodies) the link origin sits at the RCM, the first column vanishes,
and gravity sees the first moment m c [kg m] only, mass times lever: the fit says so rather
than report a mass.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from psm_model.constants import ARM_JOINTS
from psm_model.errors import InvalidValueError
from psm_model.wrench.bounds import check_point, require_finite

logger = logging.getLogger(__name__)

#: Relative singular value under which the mass is not separable from its lever.
SEPARABLE_RATIO = 1e-3


def link_point(model, link: str, point) -> np.ndarray:
    """The point ``point`` (rcm_link at q = 0, [m]) in link ``link``'s frame, (3,)."""
    pose = np.asarray(model.forward_kinematics(np.zeros(model.nq), frame=link))
    return pose[:3, :3].T @ (np.asarray(point, dtype=float) - pose[:3, 3])


def point_mass_regressor(model, q, link: str, local_point, v=None, t=None) -> np.ndarray:
    """The joint efforts [N m/kg; N/kg] of 1 kg at the point, (N, nv).

    ``-J_c(q)^T g`` (gravity alone) when ``v`` is None; with the rates v (N, nv) and the sample
    times t (N,) [s], ``J_c^T (a_c - g)`` with a_c the derivative of ``J_c v``.
    """
    q = np.atleast_2d(np.asarray(q, dtype=float))
    jac = np.asarray(model.frame_jacobian(q, frame=link, reference="LOCAL_WORLD_ALIGNED")).reshape(len(q), 6, -1)
    rotation = np.asarray(model.forward_kinematics(q, frame=link)).reshape(len(q), 4, 4)[:, :3, :3]
    offset = rotation @ np.asarray(local_point, dtype=float)  # R c, (N, 3)
    g = np.asarray(model.gravity, dtype=float)
    # J_c = J_lin - skew(R c) J_ang, so J_c^T f = J_lin^T f + J_ang^T (R c x f)
    point_jacobian = jac[:, :3] - np.einsum("nij,njk->nik", _skew_batch(offset), jac[:, 3:])
    force = np.broadcast_to(-g, offset.shape)
    if v is not None:
        velocity = np.einsum("nij,nj->ni", point_jacobian, np.atleast_2d(np.asarray(v, dtype=float)))
        force = force + np.gradient(velocity, np.asarray(t, dtype=float), axis=0)
    return np.einsum("nij,ni->nj", point_jacobian, force)


def _skew_batch(x: np.ndarray) -> np.ndarray:
    out = np.zeros(x.shape[:-1] + (3, 3))
    out[..., 0, 1], out[..., 0, 2], out[..., 1, 2] = -x[..., 2], x[..., 1], -x[..., 0]
    out[..., 1, 0], out[..., 2, 0], out[..., 2, 1] = x[..., 2], -x[..., 1], x[..., 0]
    return out


def first_moment_regressor(model, q, link: str) -> np.ndarray:
    """The free-location regressor (N, nv, 4): columns m and the first moment m c (link frame)."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    jac = np.asarray(model.frame_jacobian(q, frame=link, reference="LOCAL_WORLD_ALIGNED")).reshape(len(q), 6, -1)
    rotation = np.asarray(model.forward_kinematics(q, frame=link)).reshape(len(q), 4, 4)[:, :3, :3]
    g = np.asarray(model.gravity, dtype=float)
    gx = np.array([[0.0, -g[2], g[1]], [g[2], 0.0, -g[0]], [-g[1], g[0], 0.0]])
    mass_column = -np.einsum("nij,i->nj", jac[:, :3], g)
    moment_columns = np.einsum("nij,ik,nkl->njl", jac[:, 3:], gx, rotation)  # J_ang^T skew(g) R
    return np.concatenate([mass_column[:, :, None], moment_columns], axis=2)


@dataclass
class PayloadEstimate:
    """A point mass estimated from a recording.

    Attributes:
        mass_kg: the mass [kg] at the given point.
        uncertainty_kg: the standard error over the recording's quarters [kg].
        quarters_kg: the four quarters' estimates [kg].
        link: the link carrying it; point_link: the point in the link's frame [m].
        residual_rms: rms of the arm joints' residual before and after the payload [N m; N].
    """

    mass_kg: float
    uncertainty_kg: float
    quarters_kg: list[float]
    link: str
    point_link: list[float]
    residual_rms: tuple[float, float]


@dataclass
class FreeLocationFit:
    """The fit of (m, m c) with the point unknown.

    Attributes:
        first_moment: m c [kg m] in the link's frame.
        mass_kg: m [kg], or None when gravity cannot separate it from the lever.
        separable: whether the mass is separable.
        message: a plain sentence saying what was seen.
    """

    first_moment: list[float]
    mass_kg: float | None
    separable: bool
    message: str


def _ratio(y: np.ndarray, e: np.ndarray) -> float:
    denominator = float(np.sum(y * y))
    if denominator <= 0.0:
        raise InvalidValueError("the payload's gravity efforts are zero along this recording: the mass is not seen")
    return float(np.sum(y * e) / denominator)


@np.errstate(over="ignore", invalid="ignore")  # an overflow is refused whole, below
def estimate_payload(model, q, residual, link: str, point, v=None, t=None) -> PayloadEstimate:
    """The point mass at ``point`` (rcm_link at q = 0, [m]) on ``link``.

    Args:
        model: the RobotModel (its gravity).
        q: positions (N, nq); residual: measured less model efforts ``tau - tau_model`` (N, nq).
        v, t: rates (N, nq) and times (N,) [s] for the load's inertia, or None (gravity only).
    Raises:
        InvalidValueError: fewer than 8 samples, a point beyond the instrument's reach, a point
            whose gravity effort is zero, or an estimate that is not finite.
    """
    q = np.asarray(q, dtype=float)
    residual = np.asarray(residual, dtype=float)
    if len(q) < 8:
        raise InvalidValueError(f"a payload fit needs at least 8 samples, got {len(q)}")
    arm = [list(model.joint_names).index(j) for j in ARM_JOINTS]
    local = link_point(model, link, check_point(point))
    y = point_mass_regressor(model, q, link, local, v, t)[:, arm]
    e = residual[:, arm]
    mass = _ratio(y, e)
    quarters = [_ratio(y[part], e[part]) for part in np.array_split(np.arange(len(q)), 4)]
    before = float(np.sqrt(np.mean(e * e)))
    after = float(np.sqrt(np.mean((e - mass * y) ** 2)))
    require_finite("payload estimate", [mass, *quarters, before, after])
    logger.info("payload on %s: %.4f kg (quarters %s)", link, mass, quarters)
    return PayloadEstimate(mass, float(np.std(quarters, ddof=1) / 2.0), quarters, link, local.tolist(),
                           (before, after))


@np.errstate(over="ignore", invalid="ignore")  # an overflow is refused whole, below
def fit_free_location(model, q, residual, link: str) -> FreeLocationFit:
    """The least-squares (m, m c) on ``link`` with the point unknown (see the module docstring)."""
    arm = [list(model.joint_names).index(j) for j in ARM_JOINTS]
    regressor = first_moment_regressor(model, q, link)[:, arm, :].reshape(-1, 4)
    e = np.asarray(residual, dtype=float)[:, arm].reshape(-1)
    scale = np.linalg.norm(regressor, axis=0)
    scale[scale == 0] = 1.0
    _, s, vt = np.linalg.svd(regressor / scale, full_matrices=False)
    mass_alone = abs(vt[-1, 0]) > 0.9 and s[-1] < SEPARABLE_RATIO * s[0]
    separable = not mass_alone and bool(np.linalg.norm(regressor[:, 0]) > SEPARABLE_RATIO * np.linalg.norm(regressor))
    if separable:
        theta = np.linalg.lstsq(regressor, e, rcond=None)[0]
        moment, mass = theta[1:], float(theta[0])
        message = f"mass {mass:.4g} kg at {np.round(moment / mass, 4).tolist()} m in {link}'s frame"
    else:
        moment, mass = np.linalg.lstsq(regressor[:, 1:], e, rcond=None)[0], None
        message = (f"{link} turns about the RCM: gravity sees mass x lever only, first moment "
                   f"{np.round(moment, 5).tolist()} kg m ({np.linalg.norm(moment):.4g} kg m); "
                   "give the point (--at) to get a mass")
    require_finite("free-location fit", [*moment, 0.0 if mass is None else mass])
    return FreeLocationFit([float(x) for x in moment], mass, separable, message)
