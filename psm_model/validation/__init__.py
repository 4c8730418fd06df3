"""The project's cross-checks: every figure against an independent reference, one tolerance each.

Each :class:`Check` names a quantity, the independent reference it is compared with, its
:class:`Tolerance` (typed once, here) and a function measuring the worst error over seeded
random states. The test suite runs every check (``tests/validation/``);
``scripts/validation_report.py`` prints the same rows as markdown and writes them into
docs/validation.md, whose rows a test keeps in step with these.

The independent references the checks use are public modules of this package, usable by any
test:

- :mod:`psm_model.validation.dh_table`: the dVRK modified-DH table, typed in again (numpy only,
  nothing from psm_model);
- :mod:`psm_model.validation.reduced_tree`: the mimic-free tree reduced by a G parsed from the
  URDF's XML (Pinocchio's mimic-free algorithms, nothing from psm_model);
- :mod:`psm_model.validation.example_robots`: example-robot-data robots in Pinocchio.

Use::

    from psm_model import validation

    context = validation.Context(samples=20, seed=0)
    results = [check.run(context) for check in validation.checks()]
    page = validation.markdown_report(results)  # docs/validation.md's text

The sections, in report order, are the modules :mod:`~psm_model.validation.urdf_kinematics`,
:mod:`~psm_model.validation.mimic_model`, :mod:`~psm_model.validation.poe_backend`,
:mod:`~psm_model.validation.report_models`, :mod:`~psm_model.validation.inverse_kinematics` and
:mod:`~psm_model.validation.dynamics`; a new section is a new module imported below.
"""

from __future__ import annotations

from fnmatch import fnmatchcase

from psm_model.validation import (  # noqa: F401  (importing a section registers its checks)
    urdf_kinematics,
    mimic_model,
    poe_backend,
    report_models,
    inverse_kinematics,
    dynamics,
)
from psm_model.validation.checks import (
    REGISTRY,
    SECTION_KEYS,
    Check,
    CheckSkipped,
    Context,
    Result,
    Tolerance,
    above,
    at_most,
    check,
    format_number,
    register,
    section,
    worst_difference,
    worst_relative_one,
    worst_scaled,
)
from psm_model.validation.report import document_problems, markdown_report, update_document


def checks(pattern: str = "*") -> list[Check]:
    """The registered checks in report order (sections as declared), filtered by id pattern.

    Args:
        pattern: a shell-style pattern on :attr:`Check.id` (``"mimic.*"``, ``"*official*"``).
    """
    order = {title: k for k, title in enumerate(SECTION_KEYS)}
    ordered = sorted(REGISTRY, key=lambda item: order[item.section])  # stable: declaration order within
    return [item for item in ordered if fnmatchcase(item.id, pattern)]


def sections() -> list[str]:
    """The section titles, in report order."""
    return list(SECTION_KEYS)


__all__ = [
    "Check",
    "CheckSkipped",
    "Context",
    "Result",
    "Tolerance",
    "above",
    "at_most",
    "check",
    "checks",
    "document_problems",
    "format_number",
    "markdown_report",
    "register",
    "section",
    "sections",
    "update_document",
    "worst_difference",
    "worst_relative_one",
    "worst_scaled",
]
