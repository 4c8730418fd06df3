"""Temporary: the calls whose names change with the one-model API (removed once it lands)."""

from __future__ import annotations

import numpy as np

from psm_model import inverse_dynamics as _inverse_dynamics
from psm_model import simulate as _simulate

NEW_API = not hasattr(_inverse_dynamics, "make_backend")


def id_model(model):
    """What inverse_dynamics / effort_profile / gravity_efforts take."""
    if NEW_API:
        return model
    from psm_model.poe import PoeModel

    if isinstance(model, PoeModel):
        backend = object.__new__(_inverse_dynamics.PoeBackend)
        backend.model = model
        return backend
    return _inverse_dynamics.make_backend("pinocchio", model)


def simulate_tracking(model, reference, **options):
    if NEW_API:
        return _simulate.simulate_tracking(model, reference, **options)
    return _simulate.simulate_tracking(model, reference, id_model(model), **options)


def link_poses(model, q):
    return model.link_poses(q) if hasattr(model, "link_poses") else model.frame_placements(q)


def coriolis_times_v(model, q, v):
    if hasattr(model, "coriolis_matrix"):
        return np.einsum("...ij,...j->...i", model.coriolis_matrix(q, v), v)
    return model.coriolis_torque(q, v)
