"""Contact detection: per-axis bands learned from a free-space recording, with hysteresis.

Calibration (:func:`learn_bands`) takes the estimated wrenches of a recording where nothing
touches the instrument: per axis, the centre is the median [N; N m] and the band
``max(factor * std, floor)`` around it (``floor`` keeps a quiet axis from a zero band).
Detection (:func:`detect_contact`, :class:`ContactDetector` one sample at a time, causal):
contact starts when any axis leaves its band and ends only when every axis is back within
``release`` times its band (hysteresis: no chatter on the edge). Samples whose wrench is not
observable keep the previous state.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from psm_model.errors import InvalidValueError
from psm_model.wrench.mapping import WRENCH_AXES

logger = logging.getLogger(__name__)

#: Band half-width in standard deviations of free space, the smallest bands [N; N m] and the
#: release fraction.
DEFAULT_FACTOR = 5.0
DEFAULT_FLOOR = (0.05, 0.05, 0.05, 0.005, 0.005, 0.005)
DEFAULT_RELEASE = 0.5


@dataclass
class ContactBands:
    """Per-axis free-space bands.

    Attributes:
        center: (6,) the free-space median per axis [N; N m].
        band: (6,) the half-width per axis, > 0.
        release: the fraction of the band contact must fall within to end, in (0, 1].
    """

    center: np.ndarray
    band: np.ndarray
    release: float = DEFAULT_RELEASE

    def __post_init__(self):
        self.center = np.asarray(self.center, dtype=float)
        self.band = np.asarray(self.band, dtype=float)
        if self.center.shape != (6,) or self.band.shape != (6,):
            raise InvalidValueError("contact bands need 6 centres and 6 bands (fx, fy, fz, tx, ty, tz)")
        if not (np.all(np.isfinite(self.center)) and np.all(np.isfinite(self.band)) and np.all(self.band > 0)):
            raise InvalidValueError(f"contact bands must be finite with positive widths, got {self.band.tolist()}")
        if not (np.isfinite(self.release) and 0 < self.release <= 1):
            raise InvalidValueError(f"the release fraction must lie in (0, 1], got {self.release!r}")

    def to_dict(self) -> dict:
        """The bands as plain data (YAML-ready)."""
        return {"release": float(self.release),
                "axes": {a: {"center": float(c), "band": float(b)} for a, c, b in zip(WRENCH_AXES, self.center, self.band)}}

    @classmethod
    def from_dict(cls, data: object, where: str = "bands") -> ContactBands:
        """Read :meth:`to_dict`'s form; errors name the field."""
        if not isinstance(data, dict) or not isinstance(data.get("axes"), dict):
            raise InvalidValueError(f"{where}: expected a mapping with 'axes' (fx .. tz: center, band) and 'release'")
        center, band = [], []
        for axis in WRENCH_AXES:
            entry = data["axes"].get(axis)
            if not isinstance(entry, dict):
                raise InvalidValueError(f"{where}.axes.{axis}: missing (expected center and band)")
            for key, target in (("center", center), ("band", band)):
                value = entry.get(key)
                if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
                    raise InvalidValueError(f"{where}.axes.{axis}.{key}: must be a finite number, got {value!r}")
                target.append(float(value))
        release = data.get("release", DEFAULT_RELEASE)
        if isinstance(release, bool) or not isinstance(release, (int, float)):
            raise InvalidValueError(f"{where}.release: must be a number, got {release!r}")
        return cls(np.array(center), np.array(band), float(release))


def learn_bands(wrench, observable=None, factor: float = DEFAULT_FACTOR, floor=DEFAULT_FLOOR,
                release: float = DEFAULT_RELEASE) -> ContactBands:
    """Bands from free-space wrenches (N, 6); ``observable`` (N,) masks samples out.

    Raises:
        InvalidValueError: fewer than 10 observable samples.
    """
    wrench = np.asarray(wrench, dtype=float)
    mask = np.ones(len(wrench), dtype=bool) if observable is None else np.asarray(observable, dtype=bool)
    data = wrench[mask & np.all(np.isfinite(wrench), axis=1)]
    if len(data) < 10:
        raise InvalidValueError(f"learning contact bands needs at least 10 observable samples, got {len(data)}")
    center = np.median(data, axis=0)
    spread = np.std(data - center, axis=0)
    return ContactBands(center, np.maximum(factor * spread, np.asarray(floor, dtype=float)), release)


class ContactDetector:
    """Causal contact detection with hysteresis, one sample at a time."""

    def __init__(self, bands: ContactBands):
        self.bands = bands
        self.active = False

    def update(self, wrench, observable: bool = True) -> bool:
        """The contact state after one wrench (6,)."""
        if not observable:
            return self.active
        excess = np.abs(np.asarray(wrench, dtype=float) - self.bands.center)
        if self.active:
            self.active = bool(np.any(excess > self.bands.release * self.bands.band))
        else:
            self.active = bool(np.any(excess > self.bands.band))
        return self.active


def detect_contact(wrench, bands: ContactBands, observable=None) -> np.ndarray:
    """The contact state along wrenches (N, 6): (N,) booleans (the same as the streaming detector)."""
    wrench = np.asarray(wrench, dtype=float)
    mask = np.ones(len(wrench), dtype=bool) if observable is None else np.asarray(observable, dtype=bool)
    detector = ContactDetector(bands)
    return np.array([detector.update(w, m) for w, m in zip(wrench, mask)], dtype=bool)
