"""The unit of a time column (s, ms, us, ns), found from its steps.

A recording's sample interval is 50 us to 0.1 s (10 Hz to 20 kHz; the dVRK publishes at 100 Hz
by default, up to 1 kHz). A time column's median step, read in each unit, is a plausible
interval in one unit, in two (the unit is ambiguous: refused, naming both and
``--time-unit``), or in none (refused). psm-model's own CSVs declare ``t`` in seconds: there
any step up to :data:`MAX_SECONDS_STEP` (and any step in a file of fewer than
:data:`MIN_RECORDING_SAMPLES` samples) is read as seconds and only a larger one is detected,
so a 1 Hz toy trajectory keeps working while ``rostopic echo -p``'s nanoseconds
(steps of millions) are found; a file of that many samples read slower than :data:`MIN_RATE`
(e.g. millisecond counters under ``t``: steps of 1 to 10) is read as seconds with a warning
naming the unit that would make it a recording and ``--time-unit``.
"""

from __future__ import annotations

import numpy as np

from psm_model.errors import InputFileError

#: Seconds per unit.
TIME_UNITS = {"s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9}
#: Names of the units in messages.
UNIT_NAMES = {"s": "seconds", "ms": "milliseconds", "us": "microseconds", "ns": "nanoseconds"}
#: The plausible sample intervals of a recording [s]: 10 Hz to 20 kHz.
PLAUSIBLE_STEP = (5e-5, 0.1)
#: psm-model's ``t`` column is seconds up to this median step [s].
MAX_SECONDS_STEP = 10.0
#: psm-model's ``t`` column is seconds, whatever its steps, in a file of fewer samples (a
#: hand-made trajectory, not a recording).
MIN_RECORDING_SAMPLES = 100
#: A declared-seconds column read slower than this [Hz] in a file of MIN_RECORDING_SAMPLES or
#: more is read as seconds with a warning naming the unit it may be (e.g. milliseconds).
MIN_RATE = 1.0


def median_step(t: np.ndarray) -> float:
    """The median positive interval of ``t`` (0 when there is none)."""
    steps = np.diff(np.asarray(t, dtype=float))
    steps = steps[steps > 0]
    return float(np.median(steps)) if steps.size else 0.0


def plausible_units(step: float) -> list[str]:
    """The units in which a median step is a plausible recording interval."""
    low, high = PLAUSIBLE_STEP
    return [unit for unit, scale in TIME_UNITS.items() if low <= step * scale <= high]


def slow_seconds_note(step: float, count: int, column: str) -> str | None:
    """A warning for a declared-seconds column read slower than :data:`MIN_RATE` [Hz] in a
    recording-sized file (milliseconds under a ``t`` header read as seconds), else None."""
    if count < MIN_RECORDING_SAMPLES or step * MIN_RATE <= 1.0:
        return None
    hint = "".join(f"; if it is {UNIT_NAMES[u]} ({1.0 / (step * TIME_UNITS[u]):.4g} Hz), give --time-unit {u}"
                   for u in plausible_units(step) if u != "s")
    return (f"{column} read in seconds: its median step {step:g} s is {1.0 / step:.4g} Hz, slower than "
            f"{MIN_RATE:g} Hz{hint or ' (--time-unit to choose)'}")


def detect_time_unit(t: np.ndarray, where, column: str, declared: str | None = None,
                     seconds_declared: bool = False) -> tuple[str, str | None]:
    """The unit of time column ``column`` and a statement of it (None when it is seconds as declared).

    Args:
        t: the column's values, sorted.
        where: the file, for messages.
        column: its name, for messages.
        declared: the unit given with ``--time-unit`` (used as is), or None to detect.
        seconds_declared: the format declares seconds (psm-model's ``t``).

    Raises:
        InputFileError: no unit or two units fit the steps (the message names the choices).
    """
    if declared is not None:
        return declared, None if declared == "s" and seconds_declared else \
            f"{column} read in {UNIT_NAMES[declared]} (--time-unit {declared})"
    step = median_step(t)
    if step <= 0:
        return "s", None
    if seconds_declared and (step <= MAX_SECONDS_STEP or len(t) < MIN_RECORDING_SAMPLES):
        return "s", slow_seconds_note(step, len(t), column)
    units = plausible_units(step)
    if seconds_declared:
        units = [u for u in units if u != "s"]
    rates = ", ".join(f"{u}: {1.0 / (step * TIME_UNITS[u]):.4g} Hz" for u in TIME_UNITS)
    if len(units) == 1:
        unit = units[0]
        return unit, (f"{column} read in {UNIT_NAMES[unit]}: its median step {step:g} is "
                      f"{1.0 / (step * TIME_UNITS[unit]):.4g} Hz (--time-unit to choose)")
    if units:
        choices = " or ".join(f"{UNIT_NAMES[u]} ({1.0 / (step * TIME_UNITS[u]):.4g} Hz)" for u in units)
        raise InputFileError(where, None, f"the unit of {column} is ambiguous: its median step {step:g} could be "
                             f"{choices}; give --time-unit {'|'.join(units)}")
    raise InputFileError(where, None, f"the unit of {column} is unknown: its median step {step:g} is no recording's "
                         f"rate in any unit ({rates}); give --time-unit s|ms|us|ns")
