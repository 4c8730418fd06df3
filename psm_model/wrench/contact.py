"""Contact detection: per-axis bands learned from a free-space recording, with hysteresis.

A model error leaves a free-space wrench that drifts slowly with the pose (a link mass off by
10 % is about 1 N at the tip). So the detector compares each wrench with a **baseline**: a
causal first-order follower of the wrench (time constant ``baseline_time`` [s]) that tracks
free space and is frozen while in contact; ``baseline_time = 0`` makes it the fixed centre.
The first ``baseline_time`` of a recording is never contact (the baseline and the estimator
settle).

Calibration (:func:`learn_bands`) runs the baseline over the estimated wrenches of a recording
where nothing touches the instrument: per axis, the centre is the median wrench [N; N m] and the
band ``max(factor * std, floor)`` of the wrench less its baseline (``floor`` keeps a quiet
axis from a zero band). Detection (:func:`detect_contact`, :class:`ContactDetector` one sample
at a time, causal): contact starts when any judged axis (the forces by default) leaves its band
about the baseline and ends only when every judged axis is back within ``release`` times its band (hysteresis: no chatter on the
edge). Samples whose wrench is not observable keep the previous state.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from psm_model.errors import InvalidValueError
from psm_model.wrench.mapping import WRENCH_AXES

logger = logging.getLogger(__name__)

#: The axes judged by default: the forces (the moments at the instrument, from the wrist
#: joints' small efforts, carry the wrist's model error: on the real 2019 log, bands learned
#: on 2018 are left a third of the time on ty, never on a force axis).
DEFAULT_DETECT = ("fx", "fy", "fz")
#: Band half-width in standard deviations of free space, the smallest bands [N; N m] and the
#: release fraction.
DEFAULT_FACTOR = 5.0
DEFAULT_FLOOR = (0.05, 0.05, 0.05, 0.005, 0.005, 0.005)
DEFAULT_RELEASE = 0.5
#: The baseline's time constant [s]: 0 by default (fixed centre); a frozen baseline can stay in
#: contact while the pose, and so the model error, drifts.
DEFAULT_BASELINE_TIME = 0.0


@dataclass
class ContactBands:
    """Per-axis free-space bands.

    Attributes:
        center: (6,) the free-space median per axis [N; N m].
        band: (6,) the half-width per axis, > 0.
        release: the fraction of the band contact must fall within to end, in (0, 1].
        baseline_time: the baseline's time constant [s] (0: the fixed centre).
        detect: the axes whose bands contact is judged on (names of :data:`WRENCH_AXES`).
    """

    center: np.ndarray
    band: np.ndarray
    release: float = DEFAULT_RELEASE
    baseline_time: float = DEFAULT_BASELINE_TIME
    detect: tuple[str, ...] = DEFAULT_DETECT

    def __post_init__(self):
        self.center = np.asarray(self.center, dtype=float)
        self.band = np.asarray(self.band, dtype=float)
        if self.center.shape != (6,) or self.band.shape != (6,):
            raise InvalidValueError("contact bands need 6 centres and 6 bands (fx, fy, fz, tx, ty, tz)")
        if not (np.all(np.isfinite(self.center)) and np.all(np.isfinite(self.band)) and np.all(self.band > 0)):
            raise InvalidValueError(f"contact bands must be finite with positive widths, got {self.band.tolist()}")
        if not (np.isfinite(self.release) and 0 < self.release <= 1):
            raise InvalidValueError(f"the release fraction must lie in (0, 1], got {self.release!r}")
        if not (np.isfinite(self.baseline_time) and self.baseline_time >= 0):
            raise InvalidValueError(f"the baseline time must be >= 0 s, got {self.baseline_time!r}")
        self.detect = tuple(self.detect)
        unknown = [a for a in self.detect if a not in WRENCH_AXES]
        if unknown or not self.detect:
            raise InvalidValueError(f"contact axes must be among {', '.join(WRENCH_AXES)}, got {list(self.detect)}")

    @property
    def mask(self) -> np.ndarray:
        """(6,) True on the axes judged."""
        return np.array([a in self.detect for a in WRENCH_AXES])

    def to_dict(self) -> dict:
        """The bands as plain data (YAML-ready)."""
        return {"release": float(self.release), "baseline_time": float(self.baseline_time), "detect": list(self.detect),
                "axes": {a: {"center": float(c), "band": float(b)} for a, c, b in zip(WRENCH_AXES, self.center, self.band)}}

    @classmethod
    def from_dict(cls, data: object, where: str = "bands") -> ContactBands:
        """Read :meth:`to_dict`'s form; errors name the field."""
        if not isinstance(data, dict) or not isinstance(data.get("axes"), dict):
            raise InvalidValueError(f"{where}: expected a mapping with 'axes' (fx .. tz: center, band) and 'release'")
        center: list[float] = []
        band: list[float] = []
        for axis in WRENCH_AXES:
            entry = data["axes"].get(axis)
            if not isinstance(entry, dict):
                raise InvalidValueError(f"{where}.axes.{axis}: missing (expected center and band)")
            for key, target in (("center", center), ("band", band)):
                value = entry.get(key)
                if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
                    raise InvalidValueError(f"{where}.axes.{axis}.{key}: must be a finite number, got {value!r}")
                target.append(float(value))
        scalars = []
        for key, default in (("release", DEFAULT_RELEASE), ("baseline_time", DEFAULT_BASELINE_TIME)):
            value = data.get(key, default)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise InvalidValueError(f"{where}.{key}: must be a number, got {value!r}")
            scalars.append(float(value))
        detect = data.get("detect", list(DEFAULT_DETECT))
        if not isinstance(detect, list) or not all(isinstance(a, str) for a in detect):
            raise InvalidValueError(f"{where}.detect: expected a list of axis names")
        return cls(np.array(center), np.array(band), scalars[0], scalars[1], tuple(detect))


def learn_bands(t, wrench, observable=None, factor: float = DEFAULT_FACTOR, floor=DEFAULT_FLOOR,
                release: float = DEFAULT_RELEASE, baseline_time: float = DEFAULT_BASELINE_TIME,
                detect=DEFAULT_DETECT) -> ContactBands:
    """Bands from free-space wrenches (N, 6) at times t (N,) [s]; ``observable`` (N,) masks samples out.

    Raises:
        InvalidValueError: fewer than 10 observable samples.
    """
    wrench = np.asarray(wrench, dtype=float)
    mask = np.ones(len(wrench), dtype=bool) if observable is None else np.asarray(observable, dtype=bool)
    mask = mask & np.all(np.isfinite(wrench), axis=1)
    if mask.sum() < 10:
        raise InvalidValueError(f"learning contact bands needs at least 10 observable samples, got {int(mask.sum())}")
    center = np.median(wrench[mask], axis=0)
    baseline = Baseline(baseline_time)
    deviation = np.array([baseline.deviation(tk, w, False) if m else np.zeros(6)
                          for tk, w, m in zip(np.asarray(t, dtype=float), wrench - center, mask)])
    spread = np.sqrt(np.mean(deviation[mask] ** 2, axis=0))
    return ContactBands(center, np.maximum(factor * spread, np.asarray(floor, dtype=float)), release, baseline_time,
                        tuple(detect))


class Baseline:
    """A causal first-order follower of the wrench (time constant ``time`` [s]), frozen in contact."""

    def __init__(self, time: float):
        self.time = float(time)
        self.value: np.ndarray | None = None
        self._t: float | None = None

    def deviation(self, t: float, wrench: np.ndarray, frozen: bool) -> np.ndarray:
        """The wrench less the baseline before this sample; then the baseline follows (unless frozen)."""
        if self.time == 0.0:
            return wrench
        if self.value is None or self._t is None:
            self.value, self._t = wrench.copy(), float(t)
            return np.zeros_like(wrench)
        out = wrench - self.value
        if not frozen:
            self.value = self.value + (1.0 - np.exp(-(float(t) - self._t) / self.time)) * out
        self._t = float(t)
        return out


class ContactDetector:
    """Causal contact detection with hysteresis, one sample at a time."""

    def __init__(self, bands: ContactBands):
        self.bands = bands
        self._mask = bands.mask
        self.reset()

    def reset(self) -> None:
        """Out of contact, the baseline forgotten."""
        self.active = False
        self.baseline = Baseline(self.bands.baseline_time)
        self._start: float | None = None

    def update(self, t: float, wrench, observable: bool = True) -> bool:
        """The contact state after one wrench (6,) at time t [s]."""
        if not observable:
            return self.active
        relative = np.asarray(wrench, dtype=float) - self.bands.center
        excess = np.abs(self.baseline.deviation(t, relative, self.active))[self._mask]
        if self._start is None:
            self._start = float(t)
        if float(t) - self._start < self.bands.baseline_time:  # the baseline settles first
            return False
        band = self.bands.band[self._mask]
        if self.active:
            self.active = bool(np.any(excess > self.bands.release * band))
        else:
            self.active = bool(np.any(excess > band))
        return self.active

    def tare(self, wrench) -> np.ndarray:
        """The wrench less the current baseline (and centre): the contact wrench."""
        relative = np.asarray(wrench, dtype=float) - self.bands.center
        return relative if self.baseline.value is None else relative - self.baseline.value


def detect_contact(t, wrench, bands: ContactBands, observable=None) -> tuple[np.ndarray, np.ndarray]:
    """The contact state (N,) and the tared wrench (N, 6) along wrenches (N, 6) at times t (N,).

    The same as the streaming :class:`ContactDetector`.
    """
    wrench = np.asarray(wrench, dtype=float)
    mask = np.ones(len(wrench), dtype=bool) if observable is None else np.asarray(observable, dtype=bool)
    detector = ContactDetector(bands)
    state = np.zeros(len(wrench), dtype=bool)
    tared = np.zeros_like(wrench)
    for k, (tk, w, m) in enumerate(zip(np.asarray(t, dtype=float), wrench, mask)):
        state[k] = detector.update(tk, w, bool(m))
        tared[k] = detector.tare(w)
    return state, tared
