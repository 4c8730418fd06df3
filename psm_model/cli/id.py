"""``psm-id``: placeholder until its issue lands."""

import sys


def main(argv=None) -> int:
    print("psm-id: not implemented yet", file=sys.stderr)
    return 1
