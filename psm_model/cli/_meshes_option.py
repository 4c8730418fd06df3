"""``--meshes [DIR|package]``: the value is a folder (or ``package``), never a file.

The option's value is optional, so ``psm-view --meshes j.csv`` would take the joints file as the
meshes folder; a value that is an existing file is refused with the order that works.
"""

from __future__ import annotations

import argparse
import os


def meshes_value(text: str) -> str:
    """argparse type of ``--meshes``: refuse an existing file (a CSV or URDF put after the option)."""
    if text and os.path.isfile(text):
        raise argparse.ArgumentTypeError(
            f"{text!r:.80} is a file, not a meshes folder; put the file before the option "
            f"(e.g. psm-view {text!r:.60} --meshes) or give the folder: --meshes DIR")
    return text
