"""``psm-ik``: placeholder until its issue lands."""

import sys


def main(argv=None) -> int:
    print("psm-ik: not implemented yet", file=sys.stderr)
    return 1
