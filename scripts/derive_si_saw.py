#!/usr/bin/env python
"""Derive the ``si-saw`` parameter set (urdf/params/si-saw.yaml) from a controller gravity file.

Usage::

    python scripts/derive_si_saw.py PATH/TO/PSM_Si_physical.json [--check]

Prints the three arm links' entries of the set for the PSM Si full model (``model:=full
arm:=si``, tool 400006) and the largest yaw / pitch / insertion gravity residual against the
controller's efforts; ``--check`` also compares them with the shipped set (exit 1 when they
differ by more than 1e-9). The derivation is :func:`psm_model.identification.si_saw.derive`.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np


def get_argument_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("gravity_file", help="the controller's PSM_Si_physical.json")
    parser.add_argument("--check", action="store_true", help="compare with the shipped si-saw set (exit 1 if not)")
    return parser


def main(argv=None) -> int:
    from psm_model.description.params import load_yaml_parameter_set
    from psm_model.description.saw_gc import read_gravity_file
    from psm_model.errors import PsmModelError
    from psm_model.identification.si_saw import FREE, derive

    args = get_argument_parser().parse_args(argv)
    try:
        gc = read_gravity_file(args.gravity_file)
    except PsmModelError as exc:
        print(f"derive_si_saw: {exc}", file=sys.stderr)
        return 1
    masses, centres, residual = derive(gc)
    for link in FREE:
        print(f"{link}: mass {masses[link]!r} com [{', '.join(repr(float(c)) for c in centres[link])}]")
    print(f"largest residual {residual:.3g} N m / N")
    if args.check:
        shipped = load_yaml_parameter_set("si-saw").links
        worst = max(max(abs(shipped[link].mass - masses[link]), float(np.abs(shipped[link].com - centres[link]).max()))
                    for link in FREE)
        print(f"against the shipped si-saw: {worst:.3g}")
        return 0 if worst <= 1e-9 else 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
