"""``psm-view``: placeholder until its issue lands."""

import sys


def main(argv=None) -> int:
    print("psm-view: not implemented yet", file=sys.stderr)
    return 1
