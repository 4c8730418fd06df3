"""A parameter set as the dVRK controller's gravity file (``kinematic_gc``), exact through first moments.

The 7 rows are psm-model's own DH frames (rcm_link the base) with the parallelogram folded onto
the pitch axis (three bars of zero length, driven q2, -q2, q2) and the insertion offset split
over the two prismatic rows::

    yaw         alpha  pi/2  A 0  theta  pi/2  D 0
    int. yaw    alpha -pi/2  A 0  theta -pi/2  D 0        (passive)
    pitch1-3    alpha  0     A 0  theta  0     D 0
    insertion1  alpha  pi/2  A 0  theta  0     D -L/2     (L: rcm_link to insertion_link at q = 0)
    insertion2  alpha  0     A 0  theta  0     D -L/2

Gravity efforts depend on a body only through its mass and first moment, so every body of
psm-model (the parallelogram's five, the instrument at its zero) is carried exactly by three
rows: the yaw row (what turns with yaw alone), pitch1 (what turns with pitch) and insertion2
(what moves with insertion: its mass is all that insertion carries). Their masses and centres
of mass are solved (linear least squares at three independent gravity directions, so the match
holds at every mounting pitch) so that the controller's efforts, computed as it computes them
(:func:`psm_model.description.saw_gc.controller_efforts`), equal psm-model's gravity torques on
yaw, pitch and insertion with the instrument joints at 0. What 7 rows cannot express, the
instrument's centre of mass off the shaft as roll and the wrist move, is measured (on seeded
instrument configurations) and stated in the file.

The inertias written on the three rows (``Ixx, Iyy, Izz`` with axes ``x1..z3``, as cisst reads
them: axes e1 = (x1, x2, x3), e2 = (y1, y2, y3), e3 = (z1, z2, z3) the columns of V, the tensor
about the centre of mass V^T D V, in the row's frame) are those of the set's yaw_link,
pitch_link and insertion_link alone; gravity does not use them.
"""

from __future__ import annotations

import json
import logging
import math
from dataclasses import dataclass, replace

import numpy as np

from psm_model.description.params import PARALLELOGRAM_BODIES, ParameterSet
from psm_model.description.saw_gc import (EFFORT_MAP, ROW_DRIVE, GravityFile, GravityRow, parse_gravity_file,
                                          row_efforts, row_frames)
from psm_model.errors import DescriptionError

logger = logging.getLogger(__name__)

#: Largest yaw/pitch/insertion mismatch accepted for an export [N m, N].
EXACT = 1e-9
#: Seeded arm configurations the rows are solved on (each at three gravity directions).
SAMPLES = 16
#: Row names, types and modes in the controller's layout.
ROW_NAMES = ("yaw", "intermediate yaw", "pitch1", "pitch2", "pitch3", "insertion1", "insertion2")
_MODES = ("active", "passive", "active", "active", "active", "active", "active")
#: The rows that carry bodies: yaw, pitch1, insertion2.
BODY_ROWS = (0, 2, 6)


@dataclass(frozen=True)
class GravityExport:
    """An exported gravity file.

    Attributes:
        gc: the file's rows, as the controller reads them.
        text: the file (JSON with a header comment).
        residual: largest |controller - psm-model| on yaw, pitch, insertion, instrument at 0 [N m, N].
        instrument_residual: the same with the instrument joints moved (seeded, within limits).
        configuration: the arm-configuration lines to paste (``kinematic_gc``, ``mounting_pitch``).
    """

    gc: GravityFile
    text: str
    residual: float
    instrument_residual: float
    configuration: str


def export_geometry(insertion_offset: float) -> list[GravityRow]:
    """The rows of the module docstring, massless, for ``insertion_offset`` L [m]."""
    half = math.pi / 2
    figures = ((half, half, 0.0), (-half, -half, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0),
               (half, 0.0, -insertion_offset / 2), (0.0, 0.0, -insertion_offset / 2))
    return [GravityRow(name=ROW_NAMES[k], alpha=alpha, a=0.0, theta=theta, d=d, prismatic=k >= 5, mass=0.0,
                       com=np.zeros(3)) for k, (alpha, theta, d) in enumerate(figures)]


def _with_bodies(rows: list[GravityRow], bodies: dict[int, tuple[float, np.ndarray]], label: str) -> GravityFile:
    out = [replace(row, mass=bodies[k][0], com=bodies[k][1]) if k in bodies else row for k, row in enumerate(rows)]
    return GravityFile(rows=tuple(out), label=label)


def _controller_columns(rows: list[GravityRow], qr: np.ndarray, acceleration: np.ndarray) -> np.ndarray:
    """(N, 3, 12): the controller's efforts per unit (m, m cx, m cy, m cz) of each body row."""
    columns = []
    for k in BODY_ROWS:
        base = _with_bodies(rows, {k: (1.0, np.zeros(3))}, "column")
        zero = row_efforts(base, qr, acceleration) @ EFFORT_MAP.T
        columns.append(zero)
        for axis in np.eye(3):
            shifted = _with_bodies(rows, {k: (1.0, axis)}, "column")
            columns.append(row_efforts(shifted, qr, acceleration) @ EFFORT_MAP.T - zero)
    return np.stack(columns, axis=-1)


def _samples(psm, count: int, seed: int, instrument: bool) -> np.ndarray:
    rng = np.random.default_rng(seed)
    lower, upper = np.asarray(psm.lower_limits, dtype=float), np.asarray(psm.upper_limits, dtype=float)
    q = lower + rng.random((count, psm.nq)) * (upper - lower)
    if not instrument:
        q[:, 3:] = 0.0
    return q


def _gravity_efforts(psm, q: np.ndarray, gravity: np.ndarray) -> np.ndarray:
    saved = psm.gravity
    try:
        psm.gravity = gravity
        return np.asarray(psm.gravity_torque(q))[:, :3]
    finally:
        psm.gravity = saved


def solve_bodies(psm, parameter_set: ParameterSet, rows: list[GravityRow]) -> tuple[dict, float]:
    """Masses and centres of mass of :data:`BODY_ROWS` matching ``psm``'s gravity (instrument at 0),
    and the largest residual [N m, N] on the samples."""
    q = _samples(psm, SAMPLES, 0, instrument=False)
    qr = q[:, :3] @ ROW_DRIVE.T
    gravities = 9.81 * np.eye(3)
    A = np.concatenate([_controller_columns(rows, qr, -g) for g in gravities]).reshape(-1, 4 * len(BODY_ROWS))
    b = np.concatenate([_gravity_efforts(psm, q, g) for g in gravities]).reshape(-1)
    fixed = {0: parameter_set.links["yaw_link"].mass, 2: parameter_set.links["pitch_link"].mass}
    free = [c for c in range(A.shape[1]) if not (c % 4 == 0 and BODY_ROWS[c // 4] in fixed)]
    rhs = b - sum(A[:, 4 * BODY_ROWS.index(k)] * m for k, m in fixed.items())
    x, *_ = np.linalg.lstsq(A[:, free], rhs, rcond=None)
    theta = np.zeros(A.shape[1])
    theta[free] = x
    for k, m in fixed.items():
        theta[4 * BODY_ROWS.index(k)] = m
    residual = float(np.max(np.abs(A @ theta - b)))
    bodies = {}
    for j, k in enumerate(BODY_ROWS):
        mass = theta[4 * j]
        if not mass > 0.0:
            raise DescriptionError(f"the insertion stage of {parameter_set.name!r} has no mass ({mass:g} kg): "
                                   "the controller's file cannot carry it")
        bodies[k] = (float(mass), theta[4 * j + 1:4 * j + 4] / mass)
    return bodies, residual


def _principal(inertia: np.ndarray) -> dict[str, float]:
    """``Ixx, Iyy, Izz`` and ``x1 .. z3`` such that cisst's V^T D V is ``inertia`` (row-frame axes)."""
    moments, Q = np.linalg.eigh(0.5 * (inertia + inertia.T))
    if np.linalg.det(Q) < 0:
        Q[:, 2] = -Q[:, 2]
    V = Q.T  # V^T D V = Q D Q^T; cisst's columns of V are e1 = (x1, x2, x3), e2, e3
    out = {"Ixx": float(moments[0]), "Iyy": float(moments[1]), "Izz": float(moments[2])}
    for j, letter in enumerate("xyz"):
        for i in range(3):
            out[f"{letter}{i + 1}"] = float(V[i, j])
    return out


def _row_inertias(psm, parameter_set: ParameterSet, gc: GravityFile) -> dict[int, dict[str, float]]:
    """The set's yaw, pitch and insertion link inertias in the frames of rows 0, 2, 6."""
    q0 = np.zeros(psm.nq)
    frames = row_frames(gc, np.zeros((1, 7)))[0]
    # the first listed parallelogram body present turns with pitch (as link_bodies reads it); none: pitch_link
    pitch_frame = next((name for name in PARALLELOGRAM_BODIES if name in psm.link_names), "pitch_link")
    out = {}
    for k, link, frame in ((0, "yaw_link", "yaw_link"), (2, "pitch_link", pitch_frame),
                           (6, "insertion_link", "insertion_link")):
        relative = frames[k, :3, :3].T @ np.asarray(psm.forward_kinematics(q0, frame))[:3, :3]
        out[k] = _principal(relative @ parameter_set.links[link].inertia @ relative.T)
    return out


def _row_text(row: GravityRow, inertia: dict[str, float] | None) -> str:
    fields = {"name": row.name, "alpha": row.alpha, "A": row.a, "theta": row.theta, "D": row.d,
              "type": "prismatic" if row.prismatic else "revolute", "mode": _MODES[ROW_NAMES.index(row.name)],
              "mass": row.mass}
    if row.mass > 0.0:
        fields |= {"cx": float(row.com[0]), "cy": float(row.com[1]), "cz": float(row.com[2])}
        fields |= inertia or {}
    return "            " + json.dumps(fields, allow_nan=False)


def instrument_residual(psm, gc: GravityFile) -> float:
    """Largest |controller - psm-model| on yaw, pitch, insertion [N m, N] with the instrument's
    joints moved within their limits (seeded), at three gravity directions."""
    from psm_model.description.saw_gc import controller_efforts
    from psm_model.description.mounting import mounting_gravity

    q = _samples(psm, 200, 1, instrument=True)
    worst = 0.0
    for pitch in (0.0, -math.pi / 4, math.pi / 2):
        worst = max(worst, float(np.max(np.abs(_gravity_efforts(psm, q, mounting_gravity(pitch))
                                              - controller_efforts(gc, q, pitch)))))
    return worst


def export_gravity_file(psm, parameter_set: ParameterSet, file_name: str, mounting_pitch: float = 0.0,
                        description: str = "") -> GravityExport:
    """The controller gravity file of ``parameter_set`` on the variant ``psm`` is built with.

    Args:
        psm: a :class:`psm_model.backends.pinocchio.PsmModel` loaded with ``parameter_set``.
        parameter_set: the set (its yaw_link and pitch_link masses are kept).
        file_name: the file's name, for the ``kinematic_gc`` line.
        mounting_pitch: the arm's mounting pitch [rad], for the ``mounting_pitch`` line.
        description: what the set is, for the header comment.

    Raises:
        DescriptionError: the set cannot be expressed to :data:`EXACT` (it always can for
            psm-model's variants; this guards the rows' geometry).
    """
    insertion_offset = float(np.linalg.norm(np.asarray(psm.forward_kinematics(np.zeros(psm.nq),
                                                                              "insertion_link"))[:3, 3]))
    rows = export_geometry(insertion_offset)
    bodies, residual = solve_bodies(psm, parameter_set, rows)
    if residual > EXACT:
        raise DescriptionError(f"the controller's 7 rows reproduce {parameter_set.name!r} only to {residual:.2g} "
                               f"N m (more than {EXACT:g}): psm-model's joint axes differ from the rows'")
    gc = _with_bodies(rows, bodies, file_name)
    inertias = _row_inertias(psm, parameter_set, gc)
    moved = instrument_residual(psm, gc)
    configuration = f'"kinematic_gc": "kinematic/{file_name}",\n"mounting_pitch": {float(mounting_pitch)!r}'
    header = _header(description or parameter_set.name, residual, moved, configuration)
    body = ",\n".join(_row_text(row, inertias.get(k)) for k, row in enumerate(gc.rows))
    text = header + '{\n    "DH": {\n        "convention": "modified",\n        "joints": [\n' + body + "\n        ]\n    }\n}\n"
    check = parse_gravity_file(text.encode("utf-8"), file_name)  # what the controller will read
    logger.info("gravity file %s: efforts equal psm-model's to %.2g N m (instrument moved: %.2g)", file_name,
                residual, moved)
    return GravityExport(gc=check, text=text, residual=residual, instrument_residual=moved,
                         configuration=configuration)


def _header(description: str, residual: float, moved: float, configuration: str) -> str:
    lines = [
        f"Gravity compensation for the dVRK controller, written by psm-identify export from {description}.",
        "Rows: psm-model's DH frames with the parallelogram folded onto the pitch axis (bars of zero",
        "length); the three bodies carry psm-model's exactly through their first moments. The controller's",
        f"yaw, pitch and insertion efforts equal psm-model's gravity torques to {residual:.1e} N m at any",
        f"mounting pitch with the instrument joints at 0; with them moved, to {moved:.1e} N m (the",
        "instrument's centre of mass off the shaft, which 7 rows cannot express). Units: rad, m, kg, kg m^2.",
        "In the arm's configuration file:",
        *("    " + line for line in configuration.splitlines()),
    ]
    return "/*\n" + "\n".join(" * " + line if line else " *" for line in lines) + "\n */\n"
