"""The dVRK controller's gravity-compensation file (sawIntuitiveResearchKit ``kinematic_gc``).

The file is JSON with ``//`` and ``/* */`` comments: ``{"DH": {"convention": "modified",
"joints": [7 rows]}}``, each row with ``alpha`` [rad], ``A`` [m], ``theta`` [rad], ``D`` [m],
``type`` (``revolute`` / ``prismatic``), ``mode`` and, for a row that carries a body,
``mass`` [kg] and ``cx``, ``cy``, ``cz`` (the centre of mass [m] in the row's frame); cisst
also reads principal moments ``Ixx``, ``Iyy``, ``Izz`` [kg m^2] about the centre of mass and
axes ``x1 .. z3`` (e1 = (x1, x2, x3), e2 = (y1, y2, y3), e3 = (z1, z2, z3) the columns of V,
the tensor V^T D V in the row's frame); they are range-checked here, and gravity does not use them.

Row ``k``'s frame is the previous one times the modified-DH transform
``Rx(alpha) Tx(A) Rz(theta + qr_k) Tz(D)`` (revolute) or ``... Rz(theta) Tz(D + qr_k)``
(prismatic), from the DH base frame (psm-model's ``rcm_link``). The controller drives the rows
with ``qr = (q1, 0, q2, -q2, q2, q3/2, q3/2)`` from the arm's yaw, pitch and insertion, runs
the recursive Newton-Euler algorithm at rest with the base acceleration
``a0 = 9.81 (0, sin p, cos p)`` m/s^2 (``p`` the arm's ``mounting_pitch``; gravity is ``-a0``)
and keeps ``yaw = e0``, ``pitch = e2 - e3 + e4``, ``insertion = e6`` of the row efforts ``e``
(the efforts that hold the arm: N m, N). :func:`controller_efforts` computes exactly that.

Every error is one line naming the file, the row (1-based, with its name) and the key. The
file states no units, so values that cannot be metres, radians or kilograms (a length over
:data:`~psm_model.constants.MAX_LINK_LENGTH`, an angle over 2 pi, a mass over
:data:`~psm_model.constants.MAX_LINK_MASS`: a file in millimetres or degrees) are refused
rather than read as such.
"""

from __future__ import annotations

import json
import math
import os
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from psm_model._files import display_path, read_input_bytes, shorten
from psm_model.constants import MAX_LINK_LENGTH, MAX_LINK_MASS
from psm_model.description.mounting import base_acceleration
from psm_model.errors import ParameterSetError, PsmModelError

#: Largest gravity file read [bytes] (the shipped one is 4 kB).
MAX_GC_BYTES = 1024 * 1024
#: The row types the controller's mapping needs, in row order.
ROW_TYPES = ("revolute", "revolute", "revolute", "revolute", "revolute", "prismatic", "prismatic")
#: The rows' modes: the second is the passive "intermediate yaw" row the controller holds at 0.
ROW_MODES = ("active", "passive", "active", "active", "active", "active", "active")
#: How the arm's (yaw, pitch, insertion) drive the rows: qr = ROW_DRIVE @ q.
ROW_DRIVE = np.array([[1, 0, 0], [0, 0, 0], [0, 1, 0], [0, -1, 0], [0, 1, 0], [0, 0, 0.5], [0, 0, 0.5]], dtype=float)
#: How the row efforts give the arm's: (yaw, pitch, insertion) = EFFORT_MAP @ e.
EFFORT_MAP = np.array([[1, 0, 0, 0, 0, 0, 0], [0, 0, 1, -1, 1, 0, 0], [0, 0, 0, 0, 0, 0, 1]], dtype=float)

_GEOMETRY = ("alpha", "A", "theta", "D")
_INERTIA = ("Ixx", "Iyy", "Izz", "x1", "y1", "z1", "x2", "y2", "z2", "x3", "y3", "z3")
_KNOWN = set(_GEOMETRY) | {"name", "type", "mode", "mass", "cx", "cy", "cz", "offset", "qmin", "qmax", "ftmax"} | set(_INERTIA)


@dataclass(frozen=True)
class GravityRow:
    """One modified-DH row of a gravity file.

    Attributes:
        name: the row's name ("" when the file gives none).
        alpha, a, theta, d: the modified-DH figures [rad, m, rad, m].
        prismatic: whether the joint variable is added to ``d`` (else to ``theta``).
        mass: [kg] (0 for a row without a body).
        com: centre of mass in the row's frame [m], (3,).
    """

    name: str
    alpha: float
    a: float
    theta: float
    d: float
    prismatic: bool
    mass: float
    com: np.ndarray


@dataclass(frozen=True)
class GravityFile:
    """A validated gravity file: its 7 rows, and where it came from (``label`` names it in messages)."""

    rows: tuple[GravityRow, ...]
    label: str
    path: Path | None = None


def strip_comments(text: str) -> str:
    """``text`` with every ``//`` and ``/* */`` comment outside strings replaced by spaces
    (newlines kept, so JSON errors keep their line and column)."""
    out = list(text)
    i, n, in_string = 0, len(text), False
    while i < n:
        char = text[i]
        if in_string:
            if char == "\\":
                i += 2
                continue
            in_string = char != '"'
        elif char == '"':
            in_string = True
        elif text.startswith("//", i):
            end = text.find("\n", i)
            end = n if end < 0 else end
            out[i:end] = " " * (end - i)
            i = end
            continue
        elif text.startswith("/*", i):
            end = text.find("*/", i + 2)
            if end < 0:
                line = text.count("\n", 0, i) + 1
                raise ValueError(f"line {line}: a /* comment that is never closed")
            out[i:end + 2] = ["\n" if c == "\n" else " " for c in text[i:end + 2]]
            i = end + 2
            continue
        i += 1
    return "".join(out)


def _no_duplicates(pairs):
    keys = [k for k, _ in pairs]
    for key in keys:
        if keys.count(key) > 1:
            raise ValueError(f"duplicate key {shorten(key, 40)}")
    return dict(pairs)


#: The longest number accepted in a gravity file [characters] (the shipped ones have at most 12).
MAX_NUMBER_CHARACTERS = 40


class _RefusedToken(ValueError):
    """A JSON token refused while decoding; ``token`` is looked up in the text for its line and column."""

    def __init__(self, token: str, why: str):
        super().__init__(why)
        self.token = token


def _refuse_constant(name: str):
    raise _RefusedToken(name, f"{name} is not a number the controller reads")


def _bounded_number(kind):
    def parse(text: str):
        if len(text) > MAX_NUMBER_CHARACTERS:
            raise _RefusedToken(text, f"a number of {len(text):,} characters (at most {MAX_NUMBER_CHARACTERS})")
        return kind(text)
    return parse


def _where_token(label: str, text: str, token: str) -> str:
    """``label:line:col`` of the first occurrence of ``token`` outside a string, else ``label``."""
    for match in re.finditer(re.escape(token), text):
        before = text[:match.start()]
        if before.count('"') % 2 == 0:  # not inside a string (the files hold no escaped quotes)
            line = before.count("\n") + 1
            return f"{label}:{line}:{match.start() - before.rfind(chr(10))}"
    return label


def _decode(payload: bytes, label: str) -> object:
    if payload.startswith(b"\xef\xbb\xbf"):
        payload = payload[3:]
    try:
        text = payload.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ParameterSetError(f"{label}: not UTF-8 text (byte 0x{payload[exc.start]:02x} at offset {exc.start})") from None
    try:
        text = strip_comments(text)
    except ValueError as exc:
        raise ParameterSetError(f"{label}: not a gravity file: {exc}") from None
    try:
        return json.loads(text, object_pairs_hook=_no_duplicates, parse_constant=_refuse_constant,
                          parse_int=_bounded_number(int), parse_float=_bounded_number(float))
    except json.JSONDecodeError as exc:
        raise ParameterSetError(f"{label}:{exc.lineno}:{exc.colno}: not valid JSON: {exc.msg}") from None
    except _RefusedToken as exc:
        raise ParameterSetError(f"{_where_token(label, text, exc.token)}: {exc}") from None
    except RecursionError:
        raise ParameterSetError(f"{label}: not a gravity file: JSON nested too deeply") from None
    except ValueError as exc:
        raise ParameterSetError(f"{label}: not a gravity file: {exc}") from None


def _value(where: str, row: dict, key: str, bound: float, unit: str) -> float:
    value = row[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterSetError(f"{where}: {key} must be a number, got {shorten(str(value), 30)}")
    try:
        number = float(value)
    except OverflowError:
        number = math.inf
    if not math.isfinite(number) or abs(number) > bound:
        text = repr(value)
        shown = text if len(text) <= 30 else f"{text[:30]}... ({len(text):,} digits)"
        raise ParameterSetError(f"{where}: {key} = {shown} is not {unit} (|{key}| > {bound:g}); the controller "
                                "reads metres, radians and kilograms")
    return number


def _parse_row(label: str, index: int, row: object) -> GravityRow:
    where = f"{label}: row {index + 1}"
    if not isinstance(row, dict):
        raise ParameterSetError(f"{where}: expected an object with alpha, A, theta, D, type, got {type(row).__name__}")
    name = row.get("name", "")
    if not isinstance(name, str):
        raise ParameterSetError(f"{where}: name must be text, got {shorten(str(name), 30)}")
    where = f"{where} {shorten(name, 30)}" if name else where
    unknown = sorted(set(row) - _KNOWN)
    if unknown:
        raise ParameterSetError(f"{where}: unknown key {shorten(unknown[0], 30)}; valid: {', '.join(sorted(_KNOWN))}")
    for key in (*_GEOMETRY, "type"):
        if key not in row:
            raise ParameterSetError(f"{where}: missing {key!r}")
    mode = row.get("mode", ROW_MODES[index])
    if mode != ROW_MODES[index]:
        raise ParameterSetError(f"{where}: mode must be {ROW_MODES[index]!r} (the controller drives row 2 as a "
                                f"passive row at 0, the others from the arm's joints), got {shorten(str(mode), 30)}")
    if row["type"] != ROW_TYPES[index]:
        raise ParameterSetError(f"{where}: type must be {ROW_TYPES[index]!r} (the controller drives rows 1-5 as "
                                f"revolute, 6-7 as prismatic), got {shorten(str(row['type']), 30)}")
    alpha, theta = (_value(where, row, k, 2 * math.pi + 1e-6, "an angle in radians") for k in ("alpha", "theta"))
    a, d = (_value(where, row, k, MAX_LINK_LENGTH, "a length in metres") for k in ("A", "D"))
    mass = _value(where, row, "mass", MAX_LINK_MASS, "a mass in kilograms") if "mass" in row else 0.0
    if mass < 0.0:
        raise ParameterSetError(f"{where}: mass must not be negative, got {row['mass']!r}")
    missing = [k for k in ("cx", "cy", "cz") if k not in row]
    if mass > 0.0 and missing:
        raise ParameterSetError(f"{where}: a row with mass {mass:g} kg needs cx, cy, cz; missing {missing[0]!r}")
    com = np.array([_value(where, row, k, MAX_LINK_LENGTH, "a length in metres") if k in row else 0.0
                    for k in ("cx", "cy", "cz")])
    for key in _INERTIA:
        if key in row:
            _value(where, row, key, MAX_LINK_MASS, "an inertia in kg m^2" if key.startswith("I") else "an axis component")
    return GravityRow(name=name, alpha=alpha, a=a, theta=theta, d=d, prismatic=ROW_TYPES[index] == "prismatic",
                      mass=mass, com=com)


def parse_gravity_file(payload: bytes, label: str, path: str | os.PathLike | None = None) -> GravityFile:
    """Validate a gravity file from its bytes.

    Args:
        payload: the file's bytes (UTF-8 JSON with comments).
        label: the file as named in messages.
        path: where it was read from (recorded), if anywhere.

    Raises:
        ParameterSetError: one line naming ``label`` and the row and key at fault.
    """
    data = _decode(payload, label)
    dh = data.get("DH") if isinstance(data, dict) else None
    if not isinstance(dh, dict) or not isinstance(dh.get("joints"), list):
        raise ParameterSetError(f"{label}: not a gravity file: expected {{\"DH\": {{\"convention\": \"modified\", "
                                "\"joints\": [...]}}")
    unknown = sorted(set(data) - {"DH"}) if isinstance(data, dict) else []
    if unknown:
        raise ParameterSetError(f"{label}: unknown top-level key {shorten(unknown[0], 30)}; a gravity file holds "
                                "only \"DH\"")
    extra = sorted(set(dh) - {"convention", "joints"})
    if extra:
        raise ParameterSetError(f"{label}: unknown key DH.{shorten(extra[0], 30)}; valid: convention, joints")
    if dh.get("convention") != "modified":
        raise ParameterSetError(f"{label}: DH convention must be 'modified' (the controller's gravity model), got "
                                f"{shorten(str(dh.get('convention')), 30)}")
    joints = dh["joints"]
    if len(joints) != len(ROW_TYPES):
        raise ParameterSetError(f"{label}: expected exactly {len(ROW_TYPES)} DH rows (yaw, intermediate yaw, "
                                f"pitch1-3, insertion1-2, as the controller requires), got {len(joints)}")
    rows = tuple(_parse_row(label, k, row) for k, row in enumerate(joints))
    return GravityFile(rows=rows, label=label, path=None if path is None else Path(path))


def read_gravity_file(path: str | os.PathLike) -> GravityFile:
    """Read and validate a gravity file (at most :data:`MAX_GC_BYTES`).

    Raises:
        ParameterSetError: unreadable or invalid (see :func:`parse_gravity_file`).
    """
    try:
        payload, label = read_input_bytes(path, "a gravity file", MAX_GC_BYTES)
    except PsmModelError as exc:
        raise ParameterSetError(str(exc)) from None
    return parse_gravity_file(payload, label, path)


def looks_like_gravity_file(path: str | os.PathLike, payload: bytes) -> bool:
    """Whether a parameter file is a controller gravity file rather than a YAML set: a
    ``.json`` suffix, or a first non-blank character (after comments) of ``{`` with a ``"DH"`` key."""
    if os.fspath(path).lower().endswith(".json"):
        return True
    try:
        text = strip_comments(payload.decode("utf-8", errors="replace")).lstrip("\ufeff \t\r\n")
    except ValueError:
        return payload.lstrip().startswith(b"/*")
    return text.startswith("{") and '"DH"' in text


def row_frames(gc: GravityFile, qr: np.ndarray) -> np.ndarray:
    """The rows' frames in the DH base frame, (N, 7, 4, 4), for row variables ``qr`` (N, 7) [rad, m]."""
    n = len(qr)
    frames = np.empty((n, len(gc.rows), 4, 4))
    pose = np.broadcast_to(np.eye(4), (n, 4, 4)).copy()
    for k, row in enumerate(gc.rows):
        theta = row.theta + (0.0 if row.prismatic else qr[:, k])
        d = row.d + (qr[:, k] if row.prismatic else 0.0)
        ca, sa = math.cos(row.alpha), math.sin(row.alpha)
        ct, st = np.cos(theta) * np.ones(n), np.sin(theta) * np.ones(n)
        step = np.zeros((n, 4, 4))
        step[:, 0, :] = np.stack([ct, -st, np.zeros(n), np.full(n, row.a)], axis=-1)
        step[:, 1, :] = np.stack([st * ca, ct * ca, np.full(n, -sa), -sa * d * np.ones(n)], axis=-1)
        step[:, 2, :] = np.stack([st * sa, ct * sa, np.full(n, ca), ca * d * np.ones(n)], axis=-1)
        step[:, 3, 3] = 1.0
        pose = pose @ step
        frames[:, k] = pose
    return frames


def row_efforts(gc: GravityFile, qr: np.ndarray, acceleration: np.ndarray) -> np.ndarray:
    """The rows' static Newton-Euler efforts (N, 7) [N m, N] at row variables ``qr`` (N, 7), for
    the base acceleration ``acceleration`` (3,) [m/s^2] in the DH base frame (gravity is its
    negative): the efforts that hold the chain still."""
    frames = row_frames(gc, qr)
    masses = np.array([row.mass for row in gc.rows])
    centres = np.einsum("nkij,kj->nki", frames[:, :, :3, :3], np.array([row.com for row in gc.rows]))
    centres += frames[:, :, :3, 3]
    forces = masses[:, None] * np.asarray(acceleration, dtype=float)  # (7, 3): what holds each body
    efforts = np.empty((len(qr), len(gc.rows)))
    for k, row in enumerate(gc.rows):
        axis = frames[:, k, :3, 2]
        if row.prismatic:
            efforts[:, k] = axis @ forces[k:].sum(axis=0)
        else:
            arms = centres[:, k:] - frames[:, k, None, :3, 3]
            moment = np.cross(arms, forces[k:]).sum(axis=1)
            efforts[:, k] = np.einsum("ni,ni->n", axis, moment)
    return efforts


def controller_efforts(gc: GravityFile, q, mounting_pitch: float = 0.0) -> np.ndarray:
    """The controller's gravity-compensation efforts on yaw, pitch, insertion.

    Args:
        gc: the gravity file.
        q: the arm's joints, (3,) or (N, 3) -- or (N, n >= 3), whose first three are yaw [rad],
            pitch [rad], insertion [m] (the instrument's are ignored, as the controller does).
        mounting_pitch: the arm configuration's ``mounting_pitch`` [rad].

    Returns:
        (3,) or (N, 3): yaw [N m], pitch [N m], insertion [N], the efforts that hold the arm.
    """
    qb = np.asarray(q, dtype=float)
    single = qb.ndim == 1
    qb = np.atleast_2d(qb)[:, :3]
    efforts = row_efforts(gc, qb @ ROW_DRIVE.T, base_acceleration(mounting_pitch)) @ EFFORT_MAP.T
    return efforts[0] if single else efforts


def describe(gc: GravityFile) -> str:
    """A one-line summary of the file's bodies, for logs."""
    bodies = ", ".join(f"{row.name or k + 1} {row.mass:g} kg" for k, row in enumerate(gc.rows) if row.mass > 0)
    return f"{display_path(gc.label)}: 7 rows; bodies {bodies}"
