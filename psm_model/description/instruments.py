"""The dVRK instrument catalogue: every sawIntuitiveResearchKit tool file as numbers.

The catalogue is one data file, ``urdf/instruments.yaml`` (read by the xacro too, so the URDF
and this module share one source). Each entry is one tool file of
``jhu-dvrk/sawIntuitiveResearchKit`` ``share/tool/`` (the file is named in ``source``); the
tool files round pi/2 to 1.5708 and sqrt(1/2) to 0.7071, and the catalogue stores the exact
values instead (said in the file's header).

Quick use::

    from psm_model.description.instruments import available_instruments, get_instrument

    lnd = get_instrument("400006")
    lnd.rows[0].d            # roll row's d: instrument base to wrist-pitch axis [m]
    lnd.coupling             # 4 x 4 actuator-to-joint positions (roll, wrist_pitch, wrist_yaw, jaw)
    available_instruments()  # ('400001', '400003', ...)

Frames: the rows are Craig's modified DH, ``Rx(alpha) Tx(a) Rz(q + theta_offset) Tz(d)``, and
follow the arm's insertion row (DH frame 3, ``insertion_link``); ``tooltip_offset`` is the
transform from the last DH frame to the dVRK controller's control point (``measured_cp``,
the URDF's ``tool_cp_link``). Units: m, rad.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
import yaml

from psm_model.description.resources import urdf_directory
from psm_model.errors import DescriptionError, InvalidChoiceError

logger = logging.getLogger(__name__)

#: The catalogue's file name inside the packaged ``urdf/`` folder.
CATALOGUE_FILE = "instruments.yaml"

@dataclass(frozen=True)
class DHRow:
    """One modified-DH (Craig) row of an instrument: ``Rx(alpha) Tx(a) Rz(q + theta_offset) Tz(d)``.

    Attributes:
        joint: the URDF joint name (``roll``, ``wrist_pitch``, ``wrist_yaw``; for the snake
            wrists also ``wrist_yaw2``, ``wrist_pitch2``).
        alpha: twist about the previous x axis [rad].
        a: length along the previous x axis [m].
        d: offset along the new z axis [m].
        theta_offset: joint angle at q = 0 [rad].
        lower: lower joint limit [rad].
        upper: upper joint limit [rad].
        mimic: the joint this row follows with multiplier 1 (snake wrists), or None.
        file_joint: the joint's name in the tool file when it differs from ``joint``.
    """

    joint: str
    alpha: float
    a: float
    d: float
    theta_offset: float
    lower: float
    upper: float
    mimic: str | None = None
    file_joint: str | None = None

    def transform(self, q: float = 0.0) -> np.ndarray:
        """The 4 x 4 transform of this row at joint angle ``q`` [rad]."""
        ca, sa = math.cos(self.alpha), math.sin(self.alpha)
        ct, st = math.cos(q + self.theta_offset), math.sin(q + self.theta_offset)
        return np.array([
            [ct, -st, 0.0, self.a],
            [ca * st, ca * ct, -sa, -sa * self.d],
            [sa * st, sa * ct, ca, ca * self.d],
            [0.0, 0.0, 0.0, 1.0],
        ])


@dataclass(frozen=True)
class Instrument:
    """One catalogued dVRK instrument (one tool file).

    Attributes:
        part: the catalogue key, the part number (``"420006"``; a part's "(Geared)" file is
            ``"420006-geared"``).
        part_number: the part number proper.
        name: the instrument's name in the tool file.
        generation: ``"Classic"`` or ``"S"`` (S/Si tools have the longer shaft).
        source: the tool file the numbers come from.
        snake_like: whether the wrist is the 5 mm snake-like one (four wrist rows, two mimic).
        rows: the DH rows after the arm's insertion row (roll first).
        jaw_lower: lower jaw limit [rad].
        jaw_upper: upper jaw limit [rad].
        tooltip_offset: 4 x 4 transform from the last DH frame to the control point [m].
        coupling: the 4 x 4 ``actuator_to_joint_position`` matrix over (roll, wrist_pitch,
            wrist_yaw, jaw) [rad / rad].
    """

    part: str
    part_number: str
    name: str
    generation: str
    source: str
    snake_like: bool
    rows: tuple[DHRow, ...]
    jaw_lower: float
    jaw_upper: float
    tooltip_offset: np.ndarray
    coupling: np.ndarray

    @property
    def dh_rows(self) -> tuple[DHRow, ...]:
        """The DH rows after the arm's insertion row (the same as :attr:`rows`)."""
        return self.rows

    @property
    def actuated_rows(self) -> tuple[DHRow, ...]:
        """The rows of the actuated joints (roll, wrist_pitch, wrist_yaw), in order."""
        return tuple(row for row in self.rows if row.mimic is None)

    @property
    def jaw_limits(self) -> tuple[float, float]:
        """(lower, upper) jaw limits [rad]."""
        return (self.jaw_lower, self.jaw_upper)

    @property
    def joint_limits(self) -> dict[str, tuple[float, float]]:
        """``{joint: (lower, upper)}`` for every row and the jaw [rad]."""
        limits = {row.joint: (row.lower, row.upper) for row in self.rows}
        limits["jaw"] = (self.jaw_lower, self.jaw_upper)
        return limits

    @property
    def shaft_length(self) -> float:
        """d of the roll row: instrument base (DH frame 3) to the wrist-pitch axis [m]."""
        return self.rows[0].d

    @property
    def pitch_to_yaw(self) -> float:
        """a of the wrist-yaw row: wrist-pitch axis to wrist-yaw axis [m] (standard wrists)."""
        return self.rows[2].a

    def wrist_transform(self, q_wrist) -> np.ndarray:
        """Transform from DH frame 3 (``insertion_link``) to the last DH frame.

        Args:
            q_wrist: roll, wrist_pitch, wrist_yaw [rad] (mimic rows follow their joint).
        """
        values = dict(zip(("roll", "wrist_pitch", "wrist_yaw"), (float(v) for v in q_wrist)))
        pose = np.eye(4)
        for row in self.rows:
            pose = pose @ row.transform(values[row.mimic or row.joint])
        return pose


def _floats(value, shape, where: str) -> np.ndarray:
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise DescriptionError(f"{where}: not numbers: {value!r}") from None
    if array.shape != shape or not np.all(np.isfinite(array)):
        raise DescriptionError(f"{where}: expected finite numbers of shape {shape}, got {value!r}")
    return array


def _row(entry, where: str) -> DHRow:
    if not isinstance(entry, dict):
        raise DescriptionError(f"{where}: a row must be a mapping, got {entry!r}")
    try:
        alpha, a, d, offset = (float(_floats(entry[k], (), f"{where} {k}"))
                               for k in ("alpha", "a", "d", "theta_offset"))
        lower, upper = _floats(entry["limits"], (2,), f"{where} limits")
        joint = str(entry["joint"])
    except KeyError as missing:
        raise DescriptionError(f"{where}: missing {missing}") from None
    if not lower < upper:
        raise DescriptionError(f"{where}: limits {lower:g} .. {upper:g} are not increasing")
    mimic = entry.get("mimic")
    file_joint = entry.get("file_joint")
    return DHRow(joint, alpha, a, d, offset, float(lower), float(upper),
                 None if mimic is None else str(mimic), None if file_joint is None else str(file_joint))


def _instrument(part: str, entry, where: str) -> Instrument:
    if not isinstance(entry, dict):
        raise DescriptionError(f"{where}: an instrument must be a mapping")
    try:
        rows = tuple(_row(r, f"{where} row {k}") for k, r in enumerate(entry["rows"]))
        jaw_lower, jaw_upper = _floats(entry["jaw_limits"], (2,), f"{where} jaw_limits")
        instrument = Instrument(
            part=part, part_number=str(entry["part_number"]), name=str(entry["name"]),
            generation=str(entry["generation"]), source=str(entry["source"]),
            snake_like=bool(entry["snake_like"]), rows=rows,
            jaw_lower=float(jaw_lower), jaw_upper=float(jaw_upper),
            tooltip_offset=_floats(entry["tooltip_offset"], (4, 4), f"{where} tooltip_offset"),
            coupling=_floats(entry["coupling"], (4, 4), f"{where} coupling"),
        )
    except KeyError as missing:
        raise DescriptionError(f"{where}: missing {missing}") from None
    names = [row.joint for row in instrument.actuated_rows]
    if names != ["roll", "wrist_pitch", "wrist_yaw"] or rows[0].joint != "roll":
        raise DescriptionError(f"{where}: the actuated rows must be roll, wrist_pitch, wrist_yaw, got {names}")
    for row in rows:
        if row.mimic is not None and row.mimic not in ("wrist_pitch", "wrist_yaw"):
            raise DescriptionError(f"{where}: row {row.joint} mimics {row.mimic!r}, not a wrist joint")
    if not instrument.jaw_lower < instrument.jaw_upper:
        raise DescriptionError(f"{where}: jaw limits are not increasing")
    for matrix in (instrument.tooltip_offset, instrument.coupling):
        matrix.setflags(write=False)
    return instrument


def _read(path: Path) -> tuple[dict, dict[str, Instrument]]:
    """The catalogue file's raw mapping and its instruments (parsed once per file content)."""
    try:
        text = path.read_text()
    except OSError as exc:
        raise DescriptionError(f"{path}: cannot read the instrument catalogue: {exc.strerror or exc}") from None
    return _parse(text, str(path))


@lru_cache(maxsize=4)
def _parse(text: str, where: str) -> tuple[dict, dict[str, Instrument]]:
    """Parse catalogue text (libyaml's safe loader when available: 50x faster than PyYAML's)."""
    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    try:
        document = yaml.load(text, Loader=loader)  # noqa: S506 - a safe loader
    except yaml.YAMLError as exc:
        raise DescriptionError(f"{where}: cannot read the instrument catalogue: {str(exc).splitlines()[0]}") from None
    if not isinstance(document, dict) or not isinstance(document.get("instruments"), dict):
        raise DescriptionError(f"{where}: the instrument catalogue has no 'instruments' mapping")
    instruments = {str(part): _instrument(str(part), entry, f"{where}: instrument {part}")
                   for part, entry in document["instruments"].items()}
    return document, instruments


def catalogue_extract(part: str | int) -> str:
    """A catalogue document (YAML text) holding the one entry ``part``, numbers unchanged.

    The xacro reads the whole catalogue with PyYAML's pure-Python loader (about 0.5 s);
    :mod:`psm_model.description.render` hands it this extract instead (same URDF, faster).
    """
    document, instruments = _read(catalogue_path())
    if str(part) not in instruments:
        raise InvalidChoiceError("tool", part, sorted(instruments))
    key = str(part)
    entry = document["instruments"][key]
    return yaml.safe_dump({"instruments": {key: entry}}, default_flow_style=None, sort_keys=False)


def catalogue_path() -> Path:
    """The catalogue file (``instruments.yaml`` in the packaged ``urdf/`` folder)."""
    return urdf_directory() / CATALOGUE_FILE


def available_instruments() -> tuple[str, ...]:
    """Every catalogued part (the keys ``--tool`` and ``load_model(tool=)`` accept), sorted."""
    return tuple(sorted(_read(catalogue_path())[1]))


def get_instrument(part: str | int) -> Instrument:
    """The catalogued instrument ``part`` (a part number such as ``"420093"``, or ``"<part>-geared"``).

    Raises:
        InvalidChoiceError: ``part`` is not catalogued (the message lists the valid parts).
    """
    instruments = _read(catalogue_path())[1]
    key = str(part)
    if key not in instruments:
        raise InvalidChoiceError("tool", part, sorted(instruments))
    return instruments[key]


__all__ = ["CATALOGUE_FILE", "DHRow", "Instrument", "available_instruments", "catalogue_extract",
           "catalogue_path", "get_instrument"]
