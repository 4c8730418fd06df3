"""Gravity from the arm's mounting pitch, as the dVRK controller sets it.

The controller tilts the PSM on its setup joints by ``mounting_pitch`` (an arm configuration's
key, in radians; -45 degrees for PSM1/2 on a Si patient cart) and computes gravity efforts with
the base acceleration ``a0 = g0 (0, sin p, cos p)`` in the DH base frame (psm-model's
``rcm_link``), ``g0 = 9.81`` m/s^2. Gravity is its negative::

    gravity(p) = -g0 (0, sin p, cos p)      [m/s^2, rcm_link]

so ``p = 0`` gives psm-model's default ``(0, 0, -9.81)``.
"""

from __future__ import annotations

import math

import numpy as np

from psm_model.errors import InvalidValueError

#: The controller's gravitational acceleration [m/s^2].
CONTROLLER_G = 9.81
#: The largest mounting pitch magnitude [rad]: a half turn (a larger one is degrees given by mistake).
MAX_MOUNTING_PITCH = math.pi


def base_acceleration(mounting_pitch: float) -> np.ndarray:
    """The base acceleration ``g0 (0, sin p, cos p)`` [m/s^2] in rcm_link that stands in for gravity.

    Raises:
        InvalidValueError: a pitch that is not a finite number of radians within a half turn
            (:data:`MAX_MOUNTING_PITCH`; -45 is refused as the degrees it probably is).
    """
    if isinstance(mounting_pitch, bool) or not isinstance(mounting_pitch, (int, float, np.floating, np.integer)):
        raise InvalidValueError(f"mounting pitch must be a number of radians, got {type(mounting_pitch).__name__}")
    pitch = float(mounting_pitch)
    if not math.isfinite(pitch):
        raise InvalidValueError(f"mounting pitch must be finite, got {pitch!r}")
    if abs(pitch) > MAX_MOUNTING_PITCH:
        hint = f"; if {pitch:g} is in degrees, give {math.radians(pitch):.6g}" if abs(pitch) <= 360.0 else ""
        raise InvalidValueError(f"mounting pitch {pitch:g} rad is beyond a half turn (|p| <= pi): radians are "
                                f"expected{hint}")
    return CONTROLLER_G * np.array([0.0, math.sin(pitch), math.cos(pitch)])


def mounting_gravity(mounting_pitch: float) -> np.ndarray:
    """Gravity [m/s^2] in rcm_link for an arm mounted at ``mounting_pitch`` [rad]: ``-g0 (0, sin p, cos p)``."""
    return 0.0 - base_acceleration(mounting_pitch)  # 0.0 - x: no signed zeros
