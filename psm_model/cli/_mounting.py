"""``--mounting-pitch RAD``: gravity as the dVRK controller sets it from the arm's mounting pitch.

:func:`gravity_options` gives a command a mutually exclusive group holding ``--mounting-pitch``,
to which the command adds its ``--gravity``: the pitch sets ``args.gravity`` to
``-9.81 (0, sin p, cos p)`` m/s^2 in rcm_link (:func:`psm_model.description.mounting.mounting_gravity`)
and records ``args.mounting_pitch``; ``--gravity`` stays for any other direction.
"""

from __future__ import annotations

import argparse

from psm_model.cli._common import finite_float


class _MountingPitch(argparse.Action):
    def __call__(self, parser, namespace, values, option_string=None):
        from psm_model.description.mounting import mounting_gravity
        from psm_model.errors import InvalidValueError

        try:
            gravity = mounting_gravity(values)
        except InvalidValueError as exc:
            raise argparse.ArgumentError(self, str(exc)) from None
        namespace.mounting_pitch = values
        namespace.gravity = [float(g) for g in gravity]


def gravity_options(parser: argparse.ArgumentParser):
    """A mutually exclusive group with ``--mounting-pitch`` in it; add ``--gravity`` to it."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--mounting-pitch", type=finite_float, action=_MountingPitch, default=None, metavar="RAD",
                       help="the arm's mounting pitch [rad] (the controller's mounting_pitch; -0.7854 for PSM1/2 "
                            "on a Si patient cart): gravity -9.81 (0, sin p, cos p) m/s^2 in rcm_link")
    return group
