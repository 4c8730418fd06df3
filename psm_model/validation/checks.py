"""What a cross-check is: a named quantity, its independent reference, one tolerance, a measure.

A :class:`Check` is one row of docs/validation.md. Its :class:`Tolerance` is typed once, here in
the library; the test suite (``tests/validation/``) runs every check and asserts that
tolerance, and ``scripts/validation_report.py`` prints the same rows with the figures measured
again. A check's ``measure(context)`` returns the worst error it finds over seeded random
states (a float in the unit or scaling its tolerance names); it raises :class:`CheckSkipped`
when an optional reference is absent (the official dVRK URDF beside the repository).

Adding a check (see docs/validation.md, "Adding a check"): write one function in the section
module where it belongs and decorate it::

    @check(SECTION, "tip pose, 4 variants", "modified-DH table", at_most(1e-9))
    def tip_vs_dh_table(ctx: Context) -> float:
        ...
        return worst_difference(actual, expected)

Checks whose figures come from one shared computation use :meth:`Context.memo`, so the work
runs once per context whichever check asks first.
"""

from __future__ import annotations

import logging
import math
import zlib
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import cast
from pathlib import Path

import numpy as np

from psm_model.constants import DEFAULT_TOOL

LOGGER = logging.getLogger(__name__)

#: The PSM variants every kinematics check covers: (model, tool).
VARIANTS = tuple((model, tool) for model in ("full", "simplified") for tool in ("400006", "420006"))


class CheckSkipped(Exception):
    """Raised by a measure whose reference is not available (the message says which and where)."""


@dataclass(frozen=True)
class Tolerance:
    """The bound a measured figure must respect.

    Attributes:
        bound: the bound, in the unit (or the scaling) of ``scale``.
        sense: ``"<="`` the figure must not exceed the bound (an error); ``">"`` it must exceed
            it (a gap that must still be open, or a quantity that must stay positive).
        scale: how the error is measured when not absolute in SI units (shown in the table),
            e.g. ``"over 1 + |ref|"``, or its unit (``"m"``, ``"rad"``, ``"count"``).
    """

    bound: float
    sense: str = "<="
    scale: str = ""

    def __post_init__(self):
        if self.sense not in ("<=", ">"):
            raise ValueError(f"sense must be '<=' or '>', got {self.sense!r}")
        if not math.isfinite(self.bound):
            raise ValueError(f"bound must be finite, got {self.bound!r}")

    def accepts(self, value: float | None) -> bool:
        """True when ``value`` is a finite number on the right side of the bound (NaN never is)."""
        if value is None or not math.isfinite(value):
            return False
        return value <= self.bound if self.sense == "<=" else value > self.bound

    def __str__(self) -> str:
        return f"{self.sense} {format_number(self.bound)}" + (f" ({self.scale})" if self.scale else "")


def at_most(bound: float, scale: str = "") -> Tolerance:
    """A tolerance on an error: the measured figure must be ``<= bound``."""
    return Tolerance(float(bound), "<=", scale)


def above(bound: float, scale: str = "") -> Tolerance:
    """A lower bound: the measured figure must be ``> bound`` (a gap still open, a margin)."""
    return Tolerance(float(bound), ">", scale)


@dataclass(frozen=True)
class Check:
    """One cross-check: what is measured, against which independent reference, and its bound.

    Attributes:
        section: the section title (a heading of docs/validation.md).
        name: an identifier unique within the section (the measure function's name).
        quantity: what is computed, in words.
        against: the independent reference it is compared with.
        tolerance: the bound, typed once.
        measure: ``measure(context) -> float``, the worst error over the context's states.
        also: unit tests in ``tests/`` (``path::name``) asserting the same property on their own.
    """

    section: str
    name: str
    quantity: str
    against: str
    tolerance: Tolerance
    measure: Callable[[Context], float] = field(compare=False, repr=False)
    also: tuple[str, ...] = ()

    @property
    def id(self) -> str:
        """``section-key.name``, e.g. ``urdf.tip_vs_dh_table`` (the pytest id)."""
        return f"{SECTION_KEYS.get(self.section, self.section)}.{self.name}"

    def run(self, context: Context) -> Result:
        """Measure and judge this check (a skip is a result too, never an exception)."""
        try:
            value = float(self.measure(context))
        except CheckSkipped as exc:
            return Result(self, None, skipped=str(exc))
        return Result(self, value)


@dataclass(frozen=True)
class Result:
    """A check's measured figure (None when skipped, with the reason)."""

    check: Check
    value: float | None
    skipped: str = ""

    @property
    def ok(self) -> bool:
        """Within the bound, or skipped."""
        return bool(self.skipped) or self.check.tolerance.accepts(self.value)


#: Section title -> short key (the first part of a check id), in report order.
SECTION_KEYS: dict[str, str] = {}
#: Every registered check, in report order within its section.
REGISTRY: list[Check] = []


def section(title: str, key: str) -> str:
    """Declare a section (its title in the docs and its key in check ids); returns the title."""
    if SECTION_KEYS.get(title, key) != key or (key in SECTION_KEYS.values() and title not in SECTION_KEYS):
        raise ValueError(f"section {title!r} / key {key!r} clashes with {SECTION_KEYS}")
    SECTION_KEYS[title] = key
    return title


def register(item: Check) -> Check:
    """Add a check to :data:`REGISTRY` (ids must be unique)."""
    if any(existing.id == item.id for existing in REGISTRY):
        raise ValueError(f"two checks named {item.id}")
    REGISTRY.append(item)
    return item


def check(section_title: str, quantity: str, against: str, tolerance: Tolerance, also=()):
    """Decorator: register ``function(context) -> float`` as a check named after the function."""

    def decorate(function: Callable[[Context], float]):
        register(Check(section_title, function.__name__, quantity, against, tolerance, function,
                       (also,) if isinstance(also, str) else tuple(also)))
        return function

    return decorate


def figure(group: Callable[[Context], dict], key: str) -> Callable[[Context], float]:
    """A measure reading ``key`` of a shared computation ``group(context) -> dict`` (memoised)."""

    def measure(context: Context) -> float:
        return context.memo(group)[key]

    measure.__name__ = key
    return measure


# ---------------------------------------------------------------------------------- context
def default_shared_reference() -> Path:
    """``<repository>/../shared/reference``: the reference data beside a source checkout."""
    return Path(__file__).resolve().parents[3] / "shared" / "reference"


class Context:
    """Seeded generators, cached models, the sample count and memoised shared computations.

    Args:
        samples: random states per dynamics comparison (the IK uses 10 x samples poses per
            variant; some checks use a fraction, at least 2).
        seed: seed of every generator.
        shared_reference: the folder of the optional references (the official dVRK URDF).
    """

    def __init__(self, samples: int = 200, seed: int = 0, shared_reference: Path | None = None):
        if int(samples) < 1:
            raise ValueError(f"samples must be >= 1, got {samples}")
        self.samples = int(samples)
        self.seed = int(seed)
        self.shared_reference = Path(shared_reference) if shared_reference is not None \
            else default_shared_reference()
        self._models: dict = {}
        self._memo: dict = {}

    def rng(self, name: str) -> np.random.Generator:
        """A generator per name, so that checks do not change each other's states."""
        return np.random.default_rng([self.seed, zlib.crc32(name.encode())])

    def psm(self, model: str = "full", tool: str = DEFAULT_TOOL):
        """A cached Pinocchio-backed model of a variant (do not mutate)."""
        return self.model("pinocchio", model, tool)

    def poe(self, model: str = "full", tool: str = DEFAULT_TOOL):
        """A cached hand-written (PoE / RNE) model of a variant (do not mutate)."""
        return self.model("poe", model, tool)

    def model(self, backend: str, model: str = "full", tool: str = DEFAULT_TOOL):
        """A cached model of a variant from any backend :func:`psm_model.load_model` knows (do not mutate)."""
        key = (backend, model, str(tool))
        if key not in self._models:
            from psm_model.backends import load_model

            self._models[key] = load_model(model, tool=str(tool), params="rbe501", backend=backend)
        return self._models[key]

    @property
    def official_urdf(self) -> Path:
        """The official dVRK PSM1 URDF (raises :class:`CheckSkipped` when it is absent)."""
        path = self.shared_reference / "dvrk_model_PSM1_400006.urdf"
        if not path.is_file():
            raise CheckSkipped(f"{path} absent")
        return path

    def memo(self, function: Callable[[Context], object]):
        """``function(self)``, computed once per context."""
        if function not in self._memo:
            LOGGER.debug("computing %s", function.__qualname__)
            self._memo[function] = function(self)
        return self._memo[function]


# ---------------------------------------------------------------------------------- measures
def default_path(name: str, **options):
    """psm-ik's path ``name`` (``crown``, ``circle``, ``line``) with its defaults, as a CartesianPath."""
    from psm_model import trajectory

    generator = cast(Callable[..., trajectory.CartesianPath], trajectory.PATHS[name])
    return generator(**options)


def worst_difference(actual, expected) -> float:
    """Largest absolute difference (after broadcasting)."""
    return float(np.max(np.abs(np.asarray(actual, dtype=float) - np.asarray(expected, dtype=float))))


def worst_relative_one(actual, expected) -> float:
    """Largest ``|a - e| / (1 + |e|)``: within t exactly when ``|a - e| <= t + t |e|``."""
    expected = np.asarray(expected, dtype=float)
    return float(np.max(np.abs(np.asarray(actual, dtype=float) - expected) / (1.0 + np.abs(expected))))


def worst_scaled(actual, expected) -> float:
    """Largest ``|a - e| / max(1, max |e|)`` per sample (the first index)."""
    out = 0.0
    for a_k, e_k in zip(np.asarray(actual, dtype=float), np.asarray(expected, dtype=float)):
        out = max(out, float(np.max(np.abs(a_k - e_k))) / max(1.0, float(np.max(np.abs(e_k)))))
    return out


def format_number(x: float | None) -> str:
    """A figure for the tables: 0, 0.033, 48, 3.5e-16, 1e-9."""
    if x is None:
        return "-"
    if x == 0:
        return "0"
    if not math.isfinite(x):
        return str(x)
    if 1e-2 <= abs(x) < 1e3:
        return f"{x:.3g}"
    mantissa, exponent = f"{x:.1e}".split("e")
    mantissa = mantissa[:-2] if mantissa.endswith(".0") else mantissa
    return f"{mantissa}e{int(exponent)}"
