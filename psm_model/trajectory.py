"""Tool-tip paths (crown, circle, line) and the quintic time scaling of the report's eq 19.

Everything is in ``rcm_link`` (origin at the remote centre of motion; at zero joints the tool
shaft points along -z), SI units. Paths are sampled at ``samples`` times from 0 to
``duration`` and carry the tip position, velocity and acceleration; their orientation is
fixed (angular velocity zero), by default :data:`HOME_ORIENTATION`, the tip's orientation at
zero joints (tool pointing straight down the -z axis). Any fixed orientation can be passed as
a 3 x 3 rotation or a quaternion ``(qx, qy, qz, qw)``.

Timing: each path's parameter (crown and circle angle, line fraction) follows the quintic of
eq 19 from rest to rest (zero velocity and acceleration at both ends) unless
``timing="uniform"`` (constant speed, as a ``linspace`` of the parameter).

The crown: the report (section 5.1) prints ``x = y = a sin(theta)``, which is a straight line
in the vertical plane x = y, not the crown of its Fig. 6. Here ``x = a cos(theta)``,
``y = a sin(theta)``, ``z = b sin(3 theta) - c``: a circle of radius a at depth c below the
RCM whose height oscillates by +-b three times around it. ``preset="report"`` gives the
report's sizes a = 0.1, b = 0.05, c = 0.1 m (partly outside the PSM's pitch limit; see
docs/ik.md); the defaults are a = 0.04, b = 0.02, c = 0.10 m, inside the workspace.

Example::

    from psm_model import trajectory
    path = trajectory.crown(samples=200, duration=10.0)
    path.t, path.position, path.rotation, path.quaternion, path.transforms
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from psm_model.errors import DimensionError, InvalidChoiceError, InvalidValueError

#: Tip orientation at zero joints in rcm_link (columns: tip x, y, z axes): the tool points
#: down -z. The default orientation of every path.
HOME_ORIENTATION = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])

#: Parameter presets of :func:`crown`: radius a, amplitude b, depth c [m].
CROWN_PRESETS = {
    "default": {"radius": 0.04, "amplitude": 0.02, "depth": 0.10},
    "report": {"radius": 0.1, "amplitude": 0.05, "depth": 0.1},
}

TIMINGS = ("quintic", "uniform")


@dataclass
class CartesianPath:
    """Tool-tip targets in rcm_link over time.

    Attributes:
        t: sample times [s], (N,).
        position: tip positions [m], (N, 3).
        rotation: tip orientations (N, 3, 3), or None for position-only targets.
        velocity: tip linear velocities [m/s], (N, 3), or None when unknown.
        acceleration: tip linear accelerations [m/s^2], (N, 3), or None.
        angular_velocity: tip angular velocities in rcm_link [rad/s], (N, 3), or None.
        name: what the path is, for messages and plots.
        angular_acceleration: tip angular accelerations in rcm_link [rad/s^2], (N, 3), or None.
    """

    t: np.ndarray
    position: np.ndarray
    rotation: np.ndarray | None = None
    velocity: np.ndarray | None = None
    acceleration: np.ndarray | None = None
    angular_velocity: np.ndarray | None = None
    name: str = "path"
    angular_acceleration: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.t)

    @property
    def quaternion(self) -> np.ndarray | None:
        """Orientations as (N, 4) unit quaternions ``(qx, qy, qz, qw)`` (scalar last), or None."""
        if self.rotation is None:
            return None
        return Rotation.from_matrix(self.rotation).as_quat()

    @property
    def transforms(self) -> np.ndarray:
        """``transform_tip_to_rcm`` per sample, (N, 4, 4) (identity rotation if none)."""
        out = np.zeros((len(self.t), 4, 4))
        out[:, :3, :3] = np.eye(3) if self.rotation is None else self.rotation
        out[:, :3, 3] = self.position
        out[:, 3, 3] = 1.0
        return out

    def csv_columns(self) -> tuple[list[str], np.ndarray]:
        """Header and data of the targets CSV format (``t,x,y,z[,qx,qy,qz,qw]``)."""
        header = ["t", "x", "y", "z"]
        data = [self.t[:, None], self.position]
        quaternion = self.quaternion
        if quaternion is not None:
            header += ["qx", "qy", "qz", "qw"]
            data.append(quaternion)
        return header, np.hstack(data)


@dataclass
class JointPath:
    """A joint-space trajectory.

    Attributes:
        t: sample times [s], (N,).
        q: positions (N, n) [rad, m].
        velocity: (N, n) [rad/s, m/s].
        acceleration: (N, n) [rad/s^2, m/s^2].
    """

    t: np.ndarray
    q: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray

    def __len__(self) -> int:
        return len(self.t)


# ---------------------------------------------------------------------------- eq 19
def quintic_coefficients(t0: float, tf: float, start, end, start_velocity=0.0, end_velocity=0.0,
                         start_acceleration=0.0, end_acceleration=0.0) -> np.ndarray:
    """Coefficients a0..a5 of ``x(t) = sum a_k t^k`` meeting the six boundary conditions (eq 19).

    Solves the report's 6 x 6 system for every component at once.

    Args:
        t0, tf: start and end times [s], tf > t0.
        start, end: boundary positions, scalars or (n,) vectors (any unit u).
        start_velocity, end_velocity: boundary velocities [u/s].
        start_acceleration, end_acceleration: boundary accelerations [u/s^2].

    Returns:
        (6, n) coefficients (a0 first).

    Raises:
        DimensionError: boundary values of different sizes.
        InvalidValueError: tf <= t0 or non-finite values.
    """
    t0, tf = float(t0), float(tf)
    if not (math.isfinite(t0) and math.isfinite(tf) and tf > t0):
        raise InvalidValueError(f"quintic needs finite times with tf > t0, got t0={t0!r}, tf={tf!r}")
    try:
        values = np.broadcast_arrays(*(np.atleast_1d(np.asarray(v, dtype=float)) for v in (
            start, start_velocity, start_acceleration, end, end_velocity, end_acceleration)))
    except ValueError:
        raise DimensionError("quintic boundary values have different sizes") from None
    rhs = np.stack(values)
    if rhs.ndim != 2 or not np.all(np.isfinite(rhs)):
        raise InvalidValueError("quintic boundary values must be finite scalars or (n,) vectors")

    def rows(t):
        return [[1.0, t, t ** 2, t ** 3, t ** 4, t ** 5],
                [0.0, 1.0, 2 * t, 3 * t ** 2, 4 * t ** 3, 5 * t ** 4],
                [0.0, 0.0, 2.0, 6 * t, 12 * t ** 2, 20 * t ** 3]]

    matrix = np.array(rows(t0) + rows(tf))
    return np.linalg.solve(matrix, rhs)


def evaluate_quintic(coefficients: np.ndarray, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Position, velocity and acceleration of a quintic at times ``t`` (N,): each (N, n)."""
    t = np.asarray(t, dtype=float)[:, None]
    a = np.asarray(coefficients, dtype=float)
    powers = t ** np.arange(6)
    position = powers @ a
    velocity = powers[:, :5] @ (a[1:] * np.arange(1, 6)[:, None])
    acceleration = powers[:, :4] @ (a[2:] * np.array([2.0, 6.0, 12.0, 20.0])[:, None])
    return position, velocity, acceleration


def sample_times(samples: int, duration: float) -> np.ndarray:
    """``samples`` equally spaced times from 0 to ``duration`` [s] (both included).

    Raises:
        InvalidValueError: fewer than 2 samples or a non-positive duration.
    """
    if int(samples) != samples or samples < 2:
        raise InvalidValueError(f"samples must be an integer >= 2, got {samples!r}")
    if not (math.isfinite(duration) and duration > 0):
        raise InvalidValueError(f"duration must be positive [s], got {duration!r}")
    return np.linspace(0.0, float(duration), int(samples))


def time_scaling(samples: int, duration: float, timing: str = "quintic"):
    """Path fraction s(t) from 0 to 1 and its rates at the sample times.

    ``"quintic"``: eq 19 with s(0) = 0, s(T) = 1 and zero velocity and acceleration at both
    ends; ``"uniform"``: s = t / T.

    Returns:
        (t, s, s_dot, s_ddot), each (N,) [s, 1, 1/s, 1/s^2].
    """
    t = sample_times(samples, duration)
    if timing == "quintic":
        s, s_dot, s_ddot = evaluate_quintic(quintic_coefficients(0.0, duration, 0.0, 1.0), t)
        return t, s[:, 0], s_dot[:, 0], s_ddot[:, 0]
    if timing == "uniform":
        return t, t / duration, np.full_like(t, 1.0 / duration), np.zeros_like(t)
    raise InvalidChoiceError("timing", timing, TIMINGS)


def joint_quintic(q_start, q_end, duration: float, samples: int, start_velocity=0.0, end_velocity=0.0,
                  start_acceleration=0.0, end_acceleration=0.0) -> JointPath:
    """A joint-space quintic (eq 19) between two configurations.

    Args:
        q_start, q_end: (n,) joint positions [rad, m].
        duration: [s].
        samples: number of samples, >= 2 (0 and ``duration`` included).
        start_velocity .. end_acceleration: boundary rates, scalars or (n,).
    """
    coefficients = quintic_coefficients(0.0, duration, q_start, q_end, start_velocity, end_velocity,
                                        start_acceleration, end_acceleration)
    t = sample_times(samples, duration)
    q, qd, qdd = evaluate_quintic(coefficients, t)
    return JointPath(t=t, q=q, velocity=qd, acceleration=qdd)


# ---------------------------------------------------------------------------- paths
def as_orientation(orientation) -> np.ndarray:
    """A fixed tip orientation: None (home), a 3 x 3 rotation, or a quaternion (qx, qy, qz, qw).

    Raises:
        DimensionError: neither a (3, 3) matrix nor a (4,) quaternion.
        InvalidValueError: not a rotation, or a zero or non-finite quaternion.
    """
    if orientation is None:
        return HOME_ORIENTATION.copy()
    value = np.asarray(orientation, dtype=float)
    if not np.all(np.isfinite(value)):
        raise InvalidValueError("orientation has non-finite entries")
    if value.shape == (4,):
        norm = np.linalg.norm(value)
        if norm < 1e-9:
            raise InvalidValueError("orientation quaternion is zero")
        return Rotation.from_quat(value / norm).as_matrix()
    if value.shape == (3, 3):
        if np.abs(value.T @ value - np.eye(3)).max() > 1e-9 or np.linalg.det(value) < 0:
            raise InvalidValueError("orientation matrix is not a rotation")
        return value.copy()
    raise DimensionError(f"orientation must be a (3, 3) rotation or a (4,) quaternion, got shape {value.shape}")


def _vector(value, size: int, name: str) -> np.ndarray:
    array = np.asarray(value, dtype=float)
    if array.shape != (size,):
        raise DimensionError(f"{name} must be {size} finite numbers, got {value!r}")
    if not np.all(np.isfinite(array)):
        raise InvalidValueError(f"{name} must be {size} finite numbers, got {value!r}")
    return array


def _positive(value, name: str) -> float:
    value = float(value)
    if not (math.isfinite(value) and value > 0):
        raise InvalidValueError(f"{name} must be positive, got {value!r}")
    return value


def _fixed_orientation_path(t, position, velocity, acceleration, orientation, name) -> CartesianPath:
    rotation = np.broadcast_to(as_orientation(orientation), (len(t), 3, 3)).copy()
    return CartesianPath(t=t, position=position, rotation=rotation, velocity=velocity, acceleration=acceleration,
                         angular_velocity=np.zeros_like(position), name=name,
                         angular_acceleration=np.zeros_like(position))


def crown(samples: int = 200, duration: float = 10.0, radius: float | None = None, amplitude: float | None = None,
          depth: float | None = None, lobes: int = 3, center=(0.0, 0.0), theta_start: float = -math.pi,
          theta_end: float = math.pi, orientation=None, timing: str = "quintic",
          preset: str = "default") -> CartesianPath:
    """The report's crown: ``x = cx + a cos th, y = cy + a sin th, z = b sin(lobes th) - c``.

    Args:
        samples: number of samples (>= 2).
        duration: [s].
        radius: a [m] (default from ``preset``).
        amplitude: b, the height of the crown's teeth [m].
        depth: c, the mean depth below the RCM [m].
        lobes: teeth around the circle (3 in the report).
        center: (cx, cy) offset of the circle's centre in rcm_link [m].
        theta_start, theta_end: the angle range [rad] (-pi .. pi in the report).
        orientation: fixed tip orientation (default :data:`HOME_ORIENTATION`).
        timing: ``"quintic"`` (eq 19, rest to rest) or ``"uniform"``.
        preset: ``"default"`` (inside the workspace) or ``"report"`` (a = 0.1, b = 0.05,
            c = 0.1 m); explicit sizes override it.
    """
    if preset not in CROWN_PRESETS:
        raise InvalidChoiceError("crown preset", preset, CROWN_PRESETS)
    sizes = dict(CROWN_PRESETS[preset])
    for key, value in (("radius", radius), ("amplitude", amplitude), ("depth", depth)):
        if value is not None:
            sizes[key] = value
    a = _positive(sizes["radius"], "radius")
    b = float(sizes["amplitude"])
    c = float(sizes["depth"])
    cx, cy = _vector(center, 2, "center")
    if not (math.isfinite(b) and math.isfinite(c) and math.isfinite(theta_start) and math.isfinite(theta_end)):
        raise InvalidValueError("crown parameters must be finite")
    t, s, s_dot, s_ddot = time_scaling(samples, duration, timing)
    span = theta_end - theta_start
    th = theta_start + span * s
    th_dot = span * s_dot
    th_ddot = span * s_ddot
    k = float(lobes)
    position = np.column_stack([cx + a * np.cos(th), cy + a * np.sin(th), b * np.sin(k * th) - c])
    d_position = np.column_stack([-a * np.sin(th), a * np.cos(th), b * k * np.cos(k * th)])
    dd_position = np.column_stack([-a * np.cos(th), -a * np.sin(th), -b * k * k * np.sin(k * th)])
    velocity = d_position * th_dot[:, None]
    acceleration = dd_position * (th_dot ** 2)[:, None] + d_position * th_ddot[:, None]
    return _fixed_orientation_path(t, position, velocity, acceleration, orientation, f"crown ({preset})")


def circle(samples: int = 200, duration: float = 10.0, radius: float = 0.03, center=(0.0, 0.0, -0.10),
           normal=(0.0, 0.0, 1.0), turns: float = 1.0, phase: float = 0.0, orientation=None,
           timing: str = "quintic") -> CartesianPath:
    """A circle (section 5.2): ``center + r (cos ph e1 + sin ph e2)``, ph from ``phase`` over ``turns``.

    ``e1`` is the unit projection of rcm_link's x axis (its y axis if x is along the normal)
    onto the circle's plane and ``e2 = normal x e1``.

    Args:
        samples, duration: as for :func:`crown`.
        radius: [m].
        center: the centre in rcm_link [m].
        normal: the plane's normal (any length).
        turns: number of turns (negative: clockwise about the normal).
        phase: the starting angle [rad].
        orientation, timing: as for :func:`crown`.
    """
    r = _positive(radius, "radius")
    centre = _vector(center, 3, "center")
    n = _vector(normal, 3, "normal")
    if np.linalg.norm(n) < 1e-12:
        raise InvalidValueError("normal must not be zero")
    n = n / np.linalg.norm(n)
    reference = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = reference - (reference @ n) * n
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(n, e1)
    t, s, s_dot, s_ddot = time_scaling(samples, duration, timing)
    span = 2.0 * math.pi * float(turns)
    ph = float(phase) + span * s
    ph_dot = span * s_dot
    ph_ddot = span * s_ddot
    cos, sin = np.cos(ph)[:, None], np.sin(ph)[:, None]
    position = centre + r * (cos * e1 + sin * e2)
    d_position = r * (-sin * e1 + cos * e2)
    dd_position = -r * (cos * e1 + sin * e2)
    velocity = d_position * ph_dot[:, None]
    acceleration = dd_position * (ph_dot ** 2)[:, None] + d_position * ph_ddot[:, None]
    return _fixed_orientation_path(t, position, velocity, acceleration, orientation, "circle")


def line(samples: int = 200, duration: float = 5.0, start=(-0.03, -0.02, -0.08), end=(0.03, 0.02, -0.12),
         orientation=None, start_velocity=(0.0, 0.0, 0.0), end_velocity=(0.0, 0.0, 0.0),
         start_acceleration=(0.0, 0.0, 0.0), end_acceleration=(0.0, 0.0, 0.0)) -> CartesianPath:
    """A line (section 5.2) with Cartesian quintic timing (eq 19) per coordinate.

    With the default zero boundary rates the tip moves along the straight segment from rest
    to rest; non-zero rates give the quintic that meets them (no longer a straight segment).

    Args:
        samples, duration: as for :func:`crown`.
        start, end: end points in rcm_link [m].
        orientation: fixed tip orientation (default :data:`HOME_ORIENTATION`).
        start_velocity .. end_acceleration: boundary tip velocities [m/s] and
            accelerations [m/s^2], (3,).
    """
    return cartesian_quintic(start, end, samples=samples, duration=duration, orientation=orientation,
                             start_velocity=start_velocity, end_velocity=end_velocity,
                             start_acceleration=start_acceleration, end_acceleration=end_acceleration,
                             name="line")


def cartesian_quintic(start, end, samples: int, duration: float, orientation=None, end_orientation=None,
                      start_velocity=(0.0, 0.0, 0.0), end_velocity=(0.0, 0.0, 0.0),
                      start_acceleration=(0.0, 0.0, 0.0), end_acceleration=(0.0, 0.0, 0.0),
                      name: str = "cartesian quintic") -> CartesianPath:
    """Tip position by eq 19 in Cartesian space; orientation fixed or turning on the geodesic.

    Args:
        start, end: tip positions in rcm_link [m], (3,).
        samples, duration: number of samples and [s].
        orientation: the start orientation (default :data:`HOME_ORIENTATION`).
        end_orientation: the end orientation; None keeps ``orientation``. In between the
            rotation follows the geodesic ``R0 exp(s(t) log(R0^T R1))`` with the rest-to-rest
            quintic s(t).
        start_velocity .. end_acceleration: boundary rates of the position, (3,).
        name: the path's name.
    """
    p0, p1 = _vector(start, 3, "start"), _vector(end, 3, "end")
    coefficients = quintic_coefficients(0.0, duration, p0, p1, _vector(start_velocity, 3, "start_velocity"),
                                        _vector(end_velocity, 3, "end_velocity"),
                                        _vector(start_acceleration, 3, "start_acceleration"),
                                        _vector(end_acceleration, 3, "end_acceleration"))
    t = sample_times(samples, duration)
    position, velocity, acceleration = evaluate_quintic(coefficients, t)
    r0 = as_orientation(orientation)
    if end_orientation is None:
        return _fixed_orientation_path(t, position, velocity, acceleration, r0, name)
    r1 = as_orientation(end_orientation)
    _, s, s_dot, s_ddot = time_scaling(samples, duration, "quintic")
    axis_angle = Rotation.from_matrix(r0.T @ r1).as_rotvec()
    rotation = r0 @ Rotation.from_rotvec(s[:, None] * axis_angle).as_matrix()
    axis_in_rcm = r0 @ axis_angle  # R(s) w = R0 w: the axis does not turn
    return CartesianPath(t=t, position=position, rotation=rotation, velocity=velocity, acceleration=acceleration,
                         angular_velocity=s_dot[:, None] * axis_in_rcm, name=name,
                         angular_acceleration=s_ddot[:, None] * axis_in_rcm)


#: Path generators by name, as ``psm-ik`` offers them.
PATHS = {"crown": crown, "circle": circle, "line": line}
