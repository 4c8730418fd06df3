"""Shape and value checks shared by the numerical API."""

from __future__ import annotations

import numpy as np

from psm_model.errors import DimensionError


def as_vector(value, size: int, name: str) -> np.ndarray:
    """Return ``value`` as a finite float vector of length ``size``.

    Raises:
        DimensionError: wrong shape or a NaN / inf entry (the message names ``name``).
    """
    array = np.asarray(value, dtype=float)
    if array.shape != (size,):
        raise DimensionError(f"{name} must have shape ({size},), got {array.shape}")
    if not np.isfinite(array).all():
        raise DimensionError(f"{name} has non-finite entries: {array.tolist()}")
    return array


def as_batch(value, size: int, name: str) -> tuple[np.ndarray, bool]:
    """Return ``value`` as a finite (N, size) array and whether it was a single (size,) vector.

    Raises:
        DimensionError: wrong shape or a NaN / inf entry.
    """
    array = np.asarray(value, dtype=float)
    single = array.ndim == 1
    if single:
        array = array[None, :]
    if array.ndim != 2 or array.shape[1] != size:
        raise DimensionError(f"{name} must have shape ({size},) or (N, {size}), got {np.shape(value)}")
    if not np.isfinite(array).all():
        bad = int(np.argwhere(~np.isfinite(array))[0, 0])
        raise DimensionError(f"{name} has non-finite entries (sample {bad})")
    return array, single
