"""Forward simulation of the PSM: tracking a joint reference under feedforward and computed torque.

- :mod:`~psm_model.simulation.common`: defaults, the step grid, gains, :class:`SimulationResult`;
- :mod:`~psm_model.simulation.rk4`: the model's own forward dynamics by Runge-Kutta 4, with the
  parameter set's actuation (friction, Dahl, armature, springs, the wrist coupling);
- :mod:`~psm_model.simulation.mujoco_plant`: MuJoCo stepping the MJCF (needs ``mujoco``);
- :mod:`~psm_model.simulation.tracking`: :func:`simulate_tracking`, which runs either.
"""

from psm_model.simulation.common import (COMPUTED_TORQUE_LAW, CONTROLLERS, DEFAULT_KD, DEFAULT_KP, DEFAULT_MAX_STEP,
                                         DIVERGENCE_BOUND, ENGINES, FROM_SET, MAX_STEPS, STIFF_STEP_FACTOR,
                                         SimulationResult, model_actuation, stage_times, step_count, step_grid,
                                         validate_gains)
from psm_model.simulation.rk4 import ActuatedPlant, actuation_feedforward, integrate, reference_dahl
from psm_model.simulation.tracking import simulate_tracking

__all__ = [
    "COMPUTED_TORQUE_LAW",
    "CONTROLLERS",
    "DEFAULT_KD",
    "DEFAULT_KP",
    "DEFAULT_MAX_STEP",
    "DIVERGENCE_BOUND",
    "ENGINES",
    "FROM_SET",
    "MAX_STEPS",
    "STIFF_STEP_FACTOR",
    "ActuatedPlant",
    "SimulationResult",
    "actuation_feedforward",
    "integrate",
    "model_actuation",
    "reference_dahl",
    "simulate_tracking",
    "stage_times",
    "step_count",
    "step_grid",
    "validate_gains",
]
