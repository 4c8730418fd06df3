"""Every cross-check of psm_model.validation within its tolerance, one pytest case per check.

The tolerance each case asserts is the check's own (typed once, in the library); the report
script prints the same rows. A few samples per check keep the run short; the report's figures
come from 200. The last tests show that the checks can fail: given a wrong model, the DH and
reduced-tree checks report errors far above their tolerances.
"""

from __future__ import annotations

import pytest

from conftest import SHARED_REFERENCE
from psm_model import validation

#: Random states per comparison, and the seed.
SAMPLES = 12
SEED = 3


@pytest.fixture(scope="module")
def context():
    return validation.Context(samples=SAMPLES, seed=SEED, shared_reference=SHARED_REFERENCE)


@pytest.mark.parametrize("check", validation.checks(), ids=lambda item: item.id)
def test_check_is_within_its_tolerance(check, context):
    result = check.run(context)
    if result.skipped:
        pytest.skip(result.skipped)
    assert check.tolerance.accepts(result.value), (
        f"{check.id}: {check.quantity}, against {check.against}: measured {result.value!r}, "
        f"tolerance {check.tolerance}")


class _WrongTool(validation.Context):
    """A context whose models have the other instrument (a 66 mm longer shaft) behind the same name."""

    def psm(self, model="full", tool="400006"):
        return super().psm(model, "420006" if str(tool) == "400006" else "400006")


class _HeavierInsertion(validation.Context):
    """A context whose Pinocchio models carry a heavier insertion link than their URDF says."""

    def psm(self, model="full", tool="400006"):
        psm = super().psm(model, tool)
        if not getattr(psm, "_made_heavier", False):
            body = psm.model.getJointId("insertion")
            psm.model.inertias[body].mass = psm.model.inertias[body].mass + 0.5
            psm._made_heavier = True
        return psm


def test_the_dh_check_fails_on_the_wrong_instrument():
    item, = validation.checks("urdf.tip_vs_dh_table")
    result = item.run(_WrongTool(samples=3, seed=SEED))
    assert not result.ok and result.value > 1e-3, result


def test_the_reduced_tree_checks_fail_on_a_model_unlike_its_urdf():
    context = _HeavierInsertion(samples=3, seed=SEED)
    for item in validation.checks("mimic.rnea") + validation.checks("dynamics.efforts_pinocchio"):
        result = item.run(context)
        assert not result.ok and result.value > 1e-3, (item.id, result)
