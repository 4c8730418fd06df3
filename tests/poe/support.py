"""Shared pieces of the psm_model.backends.poe tests: Pinocchio references, robots, tolerances.

The example-robot-data robots in Pinocchio are a public independent reference
(:mod:`psm_model.validation.example_robots`), re-exported here for the tests.

Pinocchio is the independent reference: it parses the URDF with its own parser (urdfdom) and
runs its own algorithms. For the PSM, ``psm_model.load_model`` (mimic=True, crba with
``pin.Convention.WORLD``) is used; for the example-robot-data robots, Pinocchio directly, with
the same workarounds (WORLD-convention crba, forward dynamics by solving with it).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from helpers import assert_close
from psm_model.backends.poe import PoeModel
from psm_model.validation.example_robots import ROBOTS, PinocchioRobot, robot_pair, robots_directory  # noqa: F401

#: Relative tolerance of every comparison with Pinocchio (scaled by the reference's magnitude).
PINOCCHIO_TOLERANCE = 1e-9

#: The PSM variants: (model, tool).
PSM_VARIANTS = [(m, t) for m in ("full", "simplified") for t in ("400006", "420006")]


def assert_scaled(actual, expected, what: str, tolerance: float = PINOCCHIO_TOLERANCE):
    """``|actual - expected| <= tolerance * max(1, max |expected|)`` element-wise."""
    expected = np.asarray(expected, dtype=float)
    scale = max(1.0, float(np.max(np.abs(expected)))) if expected.size else 1.0
    assert_close(actual, expected, atol=tolerance * scale, what=what)


@lru_cache(maxsize=None)
def poe_psm(model: str, tool: str) -> PoeModel:
    """A cached PoeModel of a PSM variant (do not mutate)."""
    return PoeModel.from_variant(model, tool=tool, params="rbe501")


def random_state(model, rng: np.random.Generator, count: int):
    """q within the limits, v and a standard normal: three (count, nq) arrays."""
    q = model.random_configuration(rng, count)
    v = rng.normal(size=q.shape)
    a = rng.normal(size=q.shape)
    return q, v, a
