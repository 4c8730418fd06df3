"""Shared test helpers.

`assert_close` is the one approximate-equality check used across the test
suite. On failure it prints both values, the worst absolute difference, and
where it occurs, so a failing numerical test says what went wrong.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

__all__ = ["assert_close"]


def assert_close(actual, expected, atol=1e-12, rtol=0.0, what="value"):
    """Assert that ``actual`` equals ``expected`` element-wise within tolerance.

    The check is ``|actual - expected| <= atol + rtol * |expected|`` for every
    element (the same rule as ``numpy.isclose``), after broadcasting the two to
    a common shape. Shapes that do not broadcast fail. NaN never equals
    anything, including NaN.

    Args:
        actual: The computed value (scalar or array-like).
        expected: The reference value (scalar or array-like).
        atol: Absolute tolerance, in the units of the values.
        rtol: Relative tolerance (dimensionless), applied to ``|expected|``.
        what: A short description of the quantity, shown in the failure message.

    Raises:
        AssertionError: If any element differs by more than the tolerance; the
            message holds both values, the worst difference and its index.
    """
    a = np.asarray(actual, dtype=float)
    e = np.asarray(expected, dtype=float)
    try:
        a_b, e_b = np.broadcast_arrays(a, e)
    except ValueError:
        raise AssertionError(
            f"{what}: shapes differ: actual {a.shape}, expected {e.shape}\n"
            f"actual:\n{_fmt(a)}\nexpected:\n{_fmt(e)}"
        ) from None
    diff = np.abs(a_b - e_b)
    bound = atol + rtol * np.abs(e_b)
    bad = ~(diff <= bound)  # NaN counts as bad
    if not bad.any():
        return
    excess = np.where(np.isnan(diff), np.inf, diff - bound)
    worst = np.unravel_index(int(np.argmax(excess)), excess.shape) if excess.ndim else ()
    worst_diff = diff[worst] if diff.ndim else diff
    raise AssertionError(
        f"{what}: {int(bad.sum())} of {bad.size} elements differ beyond "
        f"atol={atol:g}, rtol={rtol:g}; worst |difference| = {float(worst_diff):.3e} "
        f"at index {tuple(int(i) for i in worst)} "
        f"(actual {float(a_b[worst]):.17g}, expected {float(e_b[worst]):.17g})\n"
        f"actual:\n{_fmt(a)}\nexpected:\n{_fmt(e)}"
    )


def _fmt(x: np.ndarray) -> str:
    with np.printoptions(precision=17, threshold=200, edgeitems=4, linewidth=120):
        return np.array2string(np.asarray(x))


def assert_progress_only(stderr: str, prefix: str) -> None:
    """A piped stderr holds progress lines only: each ``<prefix>progress: ...`` (or ``progress: ...``)."""
    for line in stderr.splitlines():
        assert line.startswith(prefix) and "progress: " in line, f"not a progress line of {prefix!r}: {line!r}\n{stderr}"
    assert "\r" not in stderr and "\033" not in stderr, "terminal control characters on a piped stderr"


def one_line(err: str) -> str:
    """A command's stderr that is one line and no traceback (asserted): that line."""
    assert err.count("\n") == 1 and "Traceback" not in err, err
    return err.rstrip("\n")


def messages(stderr: str) -> str:
    """A command's stderr without its piped progress lines (``<program>: progress: ...``)."""
    return "".join(line for line in stderr.splitlines(keepends=True) if ": progress: " not in line
                   and not line.startswith("progress: "))


_PYTHON_BLOCK = re.compile(r"^(?:(<!-- not run: (.*?) -->)\n)?( *)```python\n(.*?)^\3```", flags=re.S | re.M)


def python_blocks(page) -> list[tuple[str | None, str]]:
    """(the reason it is not run, or None; its source) of each fenced python block of a docs page;
    a block is not run when the line before it is ``<!-- not run: REASON -->``."""
    text = Path(page).read_text()
    return [(match.group(2), re.sub(rf"^{match.group(3)}", "", match.group(4), flags=re.M))
            for match in _PYTHON_BLOCK.finditer(text)]
