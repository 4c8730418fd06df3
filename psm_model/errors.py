"""Exceptions raised by psm-model.

Every error the package raises on purpose derives from :class:`PsmModelError`, so a caller
(and the command-line tools) can catch one class. Messages are one line and name the
offending file, line, link, joint or value, and where there is a fixed set of valid
choices, list them.
"""

from __future__ import annotations

from collections.abc import Iterable


class PsmModelError(Exception):
    """Root of every exception raised on purpose by psm-model."""


class InvalidChoiceError(PsmModelError, ValueError):
    """A named option (model variant, tool, parameter set, frame, joint, method) is unknown.

    Attributes:
        what: what was being chosen, e.g. ``"model"``.
        value: the value given.
        choices: the valid choices.
    """

    def __init__(self, what: str, value: object, choices: Iterable[object]):
        self.what = what
        self.value = value
        self.choices = [str(c) for c in choices]
        super().__init__(
            f"unknown {what} {value!r}; valid choices: {', '.join(self.choices)}"
        )


class UnknownFrameError(InvalidChoiceError):
    """A frame (link) name is not in the model."""

    def __init__(self, value: object, choices: Iterable[object]):
        super().__init__("frame", value, choices)


class UnknownJointError(InvalidChoiceError):
    """A joint name is not in the model."""

    def __init__(self, value: object, choices: Iterable[object]):
        super().__init__("joint", value, choices)


class ParameterSetError(PsmModelError, ValueError):
    """An inertial parameter set is unreadable or not physical (names the file and link)."""


class DescriptionError(PsmModelError, ValueError):
    """A robot description (xacro or URDF) cannot be rendered, parsed or loaded."""


class DimensionError(PsmModelError, ValueError):
    """An array argument has the wrong shape, or batch sizes that disagree."""


class InvalidValueError(PsmModelError, ValueError):
    """A value has the right shape but is out of its domain (non-finite, negative, too large).

    Attributes:
        index: where in an array argument or result the offending entry is (a tuple of
            indices, sample first), or None.
    """

    def __init__(self, message: str, index: tuple[int, ...] | None = None):
        super().__init__(message)
        self.index = index


class InputFileError(PsmModelError, ValueError):
    """An input file (e.g. a CSV trajectory) is unreadable or malformed.

    Attributes:
        path: the file.
        line: the 1-based line number, or None when the problem is the whole file.
    """

    def __init__(self, path: object, line: int | None, message: str, column: int | None = None):
        self.path = str(path)
        self.line = line
        self.column = column
        where = self.path
        if line is not None:
            where += f":{line}"
            if column is not None:
                where += f":{column}"
        super().__init__(f"{where}: {message}")


class UnreachableError(PsmModelError):
    """One or more targets cannot be reached within the joint limits.

    Attributes:
        rows: indices (0-based) of the samples that failed.
        reasons: one reason per failing sample, in the same order.
    """

    def __init__(self, rows: list[int], reasons: list[str], total: int | None = None):
        self.rows = list(rows)
        self.reasons = list(reasons)
        shown = "; ".join(f"sample {r}: {why}" for r, why in zip(self.rows[:5], self.reasons[:5]))
        more = f" (and {len(self.rows) - 5} more)" if len(self.rows) > 5 else ""
        of = f" of {total}" if total is not None else ""
        super().__init__(f"{len(self.rows)}{of} targets unreachable: {shown}{more}")


class ViewerServerError(PsmModelError):
    """The meshcat server of the live viewer could not start or stopped answering."""
