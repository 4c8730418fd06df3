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


def root_mean_square(values, axis=0) -> np.ndarray:
    """sqrt(mean(values^2)) along ``axis``, scaled by the largest magnitude so it cannot overflow."""
    values = np.asarray(values, dtype=float)
    scale = np.max(np.abs(values), axis=axis, keepdims=True)
    safe = np.where(scale > 0, scale, 1.0)
    return (np.squeeze(safe, axis=axis) * np.sqrt(np.mean((values / safe) ** 2, axis=axis)))
