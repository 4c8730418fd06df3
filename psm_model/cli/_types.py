"""The commands' argument types: numbers (finite, bounded, positive), integers, tool parts and
output file names; each refuses a bad value with a one-line ``argparse.ArgumentTypeError``."""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path

from psm_model._files import shorten
from psm_model.description.render import TOOLS


def finite_float(text: str) -> float:
    """argparse type: a finite number."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {shorten(text)}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"not finite: {shorten(text)}")
    return value


def bounded_float(low: float, high: float, unit: str = "", low_inclusive: bool = True):
    """argparse type: a finite number in ``[low, high]`` (``(low, high]`` with ``low_inclusive=False``)."""

    def parse(text: str) -> float:
        value = finite_float(text)
        below = value < low if low_inclusive else value <= low
        if below or value > high:
            left = "[" if low_inclusive else "("
            raise argparse.ArgumentTypeError(f"must lie in {left}{low:g}, {high:g}]{unit}: {shorten(text)}")
        return value

    parse.__name__ = "number"
    return parse


def span(bounds: tuple[float, float], unit: str = "") -> str:
    """The range ``(low, high)`` as a help text names it: ``"0.01 to 1000 1/s"``."""
    return f"{bounds[0]:g} to {bounds[1]:g}{' ' + unit if unit else ''}"


def bounded_int(low: int, high: int):
    """argparse type: an integer in ``[low, high]`` (digits only, at most 20 of them)."""

    def parse(text: str) -> int:
        stripped = text.strip()
        digits = stripped[1:] if stripped[:1] in "+-" else stripped
        if not digits.isdigit() or not digits.isascii() or len(digits) > 20:
            raise argparse.ArgumentTypeError(f"not an integer: {shorten(text)}")
        value = int(stripped)
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"must be an integer from {low:,} to {high:,}: {shorten(text)}")
        return value

    parse.__name__ = "integer"
    return parse


def non_negative_float(text: str) -> float:
    """argparse type: a finite number >= 0."""
    value = finite_float(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must not be negative: {text!r}")
    return value


def positive_float(text: str) -> float:
    """argparse type: a finite number > 0."""
    value = finite_float(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be positive: {text!r}")
    return value


def output_path(text: str) -> Path:
    """argparse type of an output file: a path, but never one that names a folder (``out/``).

    ``Path("out/")`` drops the slash, so the name would be written as a file ``out`` (or replace
    the file ``afile`` of ``afile/``): refused here, while the slash is still there.
    """
    if text.endswith(("/", os.sep)) or (os.path.basename(text) in (".", "..") and text not in (".", "..")):
        raise argparse.ArgumentTypeError(f"{shorten(text, 80)} names a folder, not a file (give a file name in it)")
    return Path(text)


def tool_part(text: str) -> str:
    """argparse type: a catalogued instrument part (the error lists the valid ones)."""
    if text not in TOOLS:
        import difflib

        close = difflib.get_close_matches(text, TOOLS, n=3, cutoff=0.6)
        hint = f"did you mean {' or '.join(close)}? " if close else ""
        raise argparse.ArgumentTypeError(f"unknown tool {shorten(text, 40)}; {hint}valid choices: {', '.join(TOOLS)} "
                                         "(psm-urdf --list-tools)")
    return text
