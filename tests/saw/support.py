"""Shared pieces of the controller-file tests: where the reference files are, seeded samples."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

_ROOT = Path(__file__).resolve().parents[2]
#: ../shared/reference beside the repository (CI's layout), else beside its parent (a worktree's).
CANDIDATES = (_ROOT / ".." / "shared" / "reference", _ROOT / ".." / ".." / "shared" / "reference")
#: The three mounting pitches every check runs at [rad]: 0, -45 and -15 degrees.
PITCHES = (0.0, -math.pi / 4, -math.pi / 12)


def saw_file(name: str) -> Path:
    """A controller file of ../shared/reference/saw, or skip saying where it was looked for."""
    for folder in CANDIDATES:
        path = folder / "saw" / name
        if path.is_file():
            return path.resolve()
    pytest.skip(f"controller file {name} not available under {', '.join(str(c) for c in CANDIDATES)}")


def arm_samples(count: int, seed: int, lower=(-2.964, -1.265, 0.0), upper=(2.964, 1.301, 0.29)) -> np.ndarray:
    """``count`` seeded (yaw, pitch, insertion) inside the limits (default: the Si's) and zeros for
    the instrument, (count, 7)."""
    rng = np.random.default_rng(seed)
    q = np.zeros((count, 7))
    q[:, :3] = np.asarray(lower) + rng.random((count, 3)) * (np.asarray(upper) - np.asarray(lower))
    return q


def closed_copy(source: Path, folder: Path) -> Path:
    """``source`` with its rounding repaired: every 1.570796327 the double nearest pi/2 and the
    third pitch angle making the three sum to zero, so its axes are psm-model's exactly."""
    text = source.read_text()
    text = text.replace("1.570796327", repr(math.pi / 2))
    text = text.replace('"theta": 0.207187', f'"theta": {2.04193 - 1.83474!r}')
    path = folder / "PSM_Si_closed.json"
    path.write_text(text)
    return path
