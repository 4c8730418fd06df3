"""Positions in the wrong unit: degrees for radians, millimetres for metres.

A PSM's revolute joints stay within about +-4.6 rad (roll, the widest) and its insertion
within 0 .. 0.24 m (the Si arm's 0.29 m). A log in degrees has revolute values beyond +-2 pi,
or values outside the joint ranges by a factor of :data:`OUTSIDE_FACTOR` or more that fit
once divided by 180 / pi; a log in millimetres has an
insertion beyond 1 m. Either gives wrong efforts silently, so both are refused with the fix
(``--degrees`` converts the revolute joints' positions and velocities).
"""

from __future__ import annotations

import math

import numpy as np

from psm_model.constants import PSM_JOINTS
from psm_model.errors import InputFileError

#: The widest range of each joint over the Classic and Si arms and the catalogued instruments
#: (rad; insertion m), with a margin: used only to recognise a unit mistake.
JOINT_RANGES = {
    "yaw": (-1.6, 1.6), "pitch": (-0.95, 0.95), "insertion": (-0.01, 0.3), "roll": (-4.6, 4.6),
    "wrist_pitch": (-1.6, 1.6), "wrist_yaw": (-1.6, 1.6), "jaw": (-0.8, 1.6),
}
REVOLUTE = tuple(j for j in PSM_JOINTS if j != "insertion")
#: Insertion beyond this [m] is taken for millimetres.
MAX_INSERTION = 1.0
#: No joint of a PSM reaches this many degrees or millimetres: a larger value is no unit
#: mistake but an absurd input (left to the commands' own checks, which name its line).
MAX_IN_UNITS = 400.0
DEGREE = 180.0 / math.pi
#: A joint this many times beyond its range (and every joint inside once divided by 57.3) is in
#: degrees; a value a little outside its range is an excursion (the commands warn about it).
OUTSIDE_FACTOR = 5.0


def _looks_like_degrees(q: np.ndarray) -> str | None:
    """The reason a log's revolute positions look like degrees, or None."""
    for joint in REVOLUTE:
        column = q[:, PSM_JOINTS.index(joint)]
        peak = float(np.max(np.abs(column)))
        if 2 * math.pi < peak <= MAX_IN_UNITS:
            return f"{joint} reaches {peak:.4g}, beyond +-2 pi"
    outside = []
    for joint in REVOLUTE:
        column = q[:, PSM_JOINTS.index(joint)]
        low, high = JOINT_RANGES[joint]
        if column.min() < OUTSIDE_FACTOR * low or column.max() > OUTSIDE_FACTOR * high:
            outside.append(joint)
    if not outside:
        return None
    converted = q / DEGREE
    inside = all(JOINT_RANGES[j][0] <= converted[:, PSM_JOINTS.index(j)].min()
                 and converted[:, PSM_JOINTS.index(j)].max() <= JOINT_RANGES[j][1] for j in REVOLUTE)
    if inside:
        joint = outside[0]
        return (f"{joint} lies {OUTSIDE_FACTOR:g} times beyond its range {JOINT_RANGES[joint]}, and every joint / 57.3 "
                f"within its own")
    return None


def check_units(q: np.ndarray, where, degrees: bool = False) -> None:
    """Refuse positions (N, 7) [rad; m] that look like degrees or millimetres.

    Args:
        q: positions in PSM_JOINTS order, after any ``--degrees`` conversion.
        where: the file, for messages.
        degrees: the positions were converted from degrees (the degree test is skipped).

    Raises:
        InputFileError: naming the joint and value, and the fix.
    """
    q = np.asarray(q, dtype=float)
    if not len(q):
        return
    if not degrees:
        reason = _looks_like_degrees(q)
        if reason is not None:
            raise InputFileError(where, None, f"the joint positions look like degrees ({reason}); give --degrees to "
                                 "convert the revolute joints to radians")
    insertion = q[:, PSM_JOINTS.index("insertion")]
    peak = float(np.max(np.abs(insertion)))
    if MAX_INSERTION < peak <= MAX_IN_UNITS:
        raise InputFileError(where, None, f"insertion reaches {peak:.4g} m, beyond {MAX_INSERTION:g} m: it looks like "
                             "millimetres; the insertion must be in metres (divide by 1000)")


#: The largest joint rate a recording or trajectory may give [rad/s; m/s] and acceleration
#: [rad/s^2; m/s^2]: the dVRK's joints move at a few rad/s; beyond these it is a unit or a column mix-up.
MAX_RATE = 1e3
MAX_ACCELERATION = 1e6


def check_rates(velocity, acceleration, where, lines=None) -> None:
    """Refuse velocities or accelerations (N, 7) no PSM reaches, naming the joint, sample and line.

    Raises:
        InputFileError: the first value beyond :data:`MAX_RATE` / :data:`MAX_ACCELERATION`.
    """
    for what, values, bound in (("velocity", velocity, MAX_RATE), ("acceleration", acceleration, MAX_ACCELERATION)):
        if values is None:
            continue
        values = np.asarray(values, dtype=float)
        beyond = np.argwhere(np.abs(values) > bound)
        if beyond.size:
            k, j = (int(i) for i in beyond[0])
            line = int(lines[k]) if lines is not None else None
            raise InputFileError(where, line, f"the {what} of {PSM_JOINTS[j]} is {values[k, j]:.3g}, beyond "
                                 f"{bound:g} (rad or m per second{'' if what == 'velocity' else ' squared'}): "
                                 "not a PSM's motion")


def degrees_to_radians(values: np.ndarray) -> np.ndarray:
    """Revolute columns of a (N, 7) array divided by 180 / pi (insertion left as is)."""
    out = np.array(values, dtype=float)
    columns = [PSM_JOINTS.index(j) for j in REVOLUTE]
    out[:, columns] = out[:, columns] / DEGREE
    return out
