"""Shape and value checks shared by the numerical API."""

from __future__ import annotations

import math

import numpy as np

from psm_model.errors import DimensionError, InvalidValueError

_FLOAT = np.dtype(float)  # a singleton: builtin dtypes compare by identity
_ZEROS: dict[int, np.ndarray] = {}
_isfinite = math.isfinite
_sum = sum
#: Vectors up to this size are checked by the cheap tests (a dot product, a sum of floats).
_SMALL = 64
_ndarray = np.ndarray


def _all_finite(flat: np.ndarray) -> bool:
    """Whether a 1-D float array is all finite.

    Small arrays (the single-sample calls) by one dot product with zeros: 0 * x is 0 for finite
    x and NaN for inf or NaN, it cannot overflow (no warning, unlike x . x) and it costs a third
    of ``np.isfinite(x).all()``. Large ones by ``np.isfinite``, which starts no BLAS threads
    (a long dot product would wake OpenBLAS workers, which stall ``rneaInParallel``).
    """
    if flat.size > _SMALL:
        return bool(np.isfinite(flat).all())
    zeros = _ZEROS.get(flat.size)
    if zeros is None:
        zeros = _ZEROS[flat.size] = np.zeros(flat.size)
    return math.isfinite(flat.dot(zeros))


def is_sample(value, size: int) -> bool:
    """Whether ``value`` is already a finite float64 ndarray of shape (size,): the fast path.

    A cheap test (no copy) for the single-sample calls of the models; anything else (lists,
    batches, other dtypes, non-finite entries) takes the checked path of :func:`as_batch`.
    """
    if type(value) is not _ndarray or value.shape != (size,) or value.dtype is not _FLOAT:
        return False
    if size > _SMALL:
        return _all_finite(value)
    # The sum of finite floats is finite unless it overflows; an overflow (entries near 1e308)
    # only sends the sample to the checked path, which accepts it. Cheaper than a dot product.
    return _isfinite(_sum(value.tolist()))


def as_batches(size: int, *values_and_names) -> tuple[list[np.ndarray], bool]:
    """Several arguments as (N, size) batches by :func:`as_batch`, checked to agree.

    Returns:
        The batches and whether the arguments were single (size,) vectors.
    Raises:
        DimensionError: a wrong shape, a mix of single and batched arguments, or batch sizes
            that differ.
    """
    batches, singles = [], []
    for value, name in values_and_names:
        batch, single = as_batch(value, size, name)
        batches.append(batch)
        singles.append(single)
    if len(set(singles)) > 1 or len({len(b) for b in batches}) > 1:
        shapes = ", ".join(f"{name} {np.shape(value)}" for value, name in values_and_names)
        raise DimensionError(f"the arguments must all be single samples or batches of one size, got {shapes}")
    return batches, singles[0]


def is_float_vector(value, size: int) -> bool:
    """Whether ``value`` is a float64 ndarray of shape (size,), its entries unchecked.

    For the fast paths whose result is checked instead (:func:`finite_vector`): a NaN or
    infinite input makes every effort that depends on it non-finite (IEEE arithmetic carries
    it through each product, ``0 * nan`` included), so such a result sends the call to the
    checked path, which names the offending input.
    """
    return type(value) is _ndarray and value.shape == (size,) and value.dtype is _FLOAT


def finite_vector(values: np.ndarray) -> bool:
    """Whether a short 1-D float array is all finite: the cheap float sum first (see
    :func:`is_sample`), an overflowing sum of finite entries rechecked by ``np.isfinite``."""
    return _isfinite(_sum(values.tolist())) or bool(np.isfinite(values).all())


def finite_result(values: np.ndarray, what: str) -> np.ndarray:
    """Return ``values`` after checking that every entry is finite.

    Raises:
        InvalidValueError: an entry overflowed (the inputs were finite but too large to be
            physical, e.g. velocities of 1e308).
    """
    if values.ndim == 1 and values.size <= _SMALL:
        if finite_vector(values):
            return values
    elif _all_finite(values.ravel()):
        return values
    bad = tuple(int(i) for i in np.argwhere(~np.isfinite(values))[0])
    where = f" (sample {bad[0]})" if values.ndim > 1 else ""
    raise InvalidValueError(f"{what} are not finite{where}: the inputs are too large to be physical", bad)


def as_vector(value, size: int, name: str) -> np.ndarray:
    """Return ``value`` as a finite float vector of length ``size``.

    Raises:
        DimensionError: wrong shape (the message names ``name``).
        InvalidValueError: a NaN / inf entry.
    """
    array = np.asarray(value, dtype=float)
    if array.shape != (size,):
        raise DimensionError(f"{name} must have shape ({size},), got {array.shape}")
    if not np.isfinite(array).all():
        raise InvalidValueError(f"{name} has non-finite entries: {array.tolist()}")
    return array


def as_batch(value, size: int, name: str) -> tuple[np.ndarray, bool]:
    """Return ``value`` as a finite (N, size) array and whether it was a single (size,) vector.

    Raises:
        DimensionError: wrong shape.
        InvalidValueError: a NaN / inf entry.
    """
    array = np.asarray(value, dtype=float)
    single = array.ndim == 1
    if single:
        array = array[None, :]
    if array.ndim != 2 or array.shape[1] != size:
        raise DimensionError(f"{name} must have shape ({size},) or (N, {size}), got {np.shape(value)}")
    if not np.isfinite(array).all():
        bad = int(np.argwhere(~np.isfinite(array))[0, 0])
        raise InvalidValueError(f"{name} has non-finite entries (sample {bad})")
    return array, single


def root_mean_square(values, axis=0) -> np.ndarray:
    """sqrt(mean(values^2)) along ``axis``, scaled by the largest magnitude so it cannot overflow."""
    values = np.asarray(values, dtype=float)
    scale = np.max(np.abs(values), axis=axis, keepdims=True)
    safe = np.where(scale > 0, scale, 1.0)
    return (np.squeeze(safe, axis=axis) * np.sqrt(np.mean((values / safe) ** 2, axis=axis)))
