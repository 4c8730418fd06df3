"""``psm-mjcf --scene DIR``: the MuJoCo Menagerie-style folder (:mod:`psm_model.mjcf_scene`)."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from psm_model._files import OutputSet, display_path
from psm_model.cli._outputs import warn_not_written


def _scene_folder(text: str) -> Path:
    """A ``--scene`` folder: a path, not '' (which would be the working folder) nor '-' (no stream holds a folder)."""
    if text.strip() == "":
        raise argparse.ArgumentTypeError("an empty path (give a folder name; '.' for the working folder)")
    if text == "-":
        raise argparse.ArgumentTypeError("'-': a scene is a folder, it cannot go to stdout; give a folder name")
    return Path(text)


def add_scene_option(parser: argparse.ArgumentParser) -> None:
    """Add ``--scene DIR`` to ``psm-mjcf``."""
    parser.add_argument("--scene", type=_scene_folder, metavar="DIR",
                        help="write a MuJoCo Menagerie-style folder instead: psm.xml, scene.xml (floor, lights, a "
                             "camera framing the arm, offscreen size), README.md (and the meshes' licence with "
                             "--meshes); DIR is created if missing (its parent must exist); needs mujoco")


def check_scene(parser: argparse.ArgumentParser, args) -> None:
    """Refuse ``--scene`` with ``-o``, a DIR that is not a folder, or one whose parent is missing."""
    if args.scene is None:
        return
    if args.output is not None:
        parser.error("--scene writes psm.xml into its folder: leave -o out")
    if os.path.lexists(args.scene) and not args.scene.is_dir():
        parser.error(f"--scene {display_path(args.scene)}: exists and is not a folder")
    if not args.scene.exists() and not args.scene.absolute().parent.is_dir():
        parser.error(f"--scene {display_path(args.scene)}: its parent folder does not exist (none is created)")


def write_scene(args, psm_xml: str, meshes, program: str) -> int:
    """Write the folder all together or not at all; returns the exit code."""
    from psm_model.mjcf_scene import scene_files

    folder = None if meshes is None else meshes.folder
    description = (f"model={args.model}, tool={args.tool}, arm={args.arm}, params={args.params}, "
                   f"gravity {' '.join(f'{g:g}' for g in args.gravity)} m/s^2")
    files = scene_files(psm_xml, args.gravity, description, folder)
    created = not args.scene.exists()
    if created:
        args.scene.mkdir()
    try:
        with OutputSet() as outputs:
            for name, payload in files.items():
                outputs.add(args.scene / name, payload, "--scene")
            outputs.commit()
    except BaseException:
        if created and not any(args.scene.iterdir()):
            args.scene.rmdir()
        raise
    print(f"{program}: wrote {display_path(args.scene)}: {', '.join(files)}", file=sys.stderr)
    stale = sorted(entry.name for entry in args.scene.iterdir() if entry.name not in files)
    # an earlier scene's (e.g. the meshes' licence without --meshes now): named, not deleted
    warn_not_written(program, stale, f"{display_path(args.scene)} also holds ", ", not written by this run")
    return 0
