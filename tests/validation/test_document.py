"""docs/validation.md in step with psm_model.validation, and the report machinery itself.

The page's tables must list exactly the registered checks (every column but the measured
figure); the unit tests a check names must exist; the references called independent must
import nothing from psm_model; a tolerance accepts and refuses what it says.
"""

from __future__ import annotations

import ast
import math
import re
from pathlib import Path

import pytest

from conftest import REPO_ROOT
from psm_model import validation
from psm_model.validation import report

DOCUMENT = REPO_ROOT / "docs" / "validation.md"


def test_the_page_lists_exactly_the_checks():
    problems = validation.document_problems(DOCUMENT.read_text(), validation.checks())
    assert not problems, ("docs/validation.md is out of step with psm_model.validation; regenerate it with "
                          "`python scripts/validation_report.py --write docs/validation.md`:\n" + "\n".join(problems))


def test_every_figure_on_the_page_is_within_its_bound():
    """The committed figures were measured within the tolerances they are printed beside."""
    figures = {}
    for rows in report.parse_tables(report.document_block(DOCUMENT.read_text())).values():
        for row in rows:
            figures[row[4].strip("`")] = row[report.MEASURED_COLUMN]
    for item in validation.checks():
        figure = figures[item.id]
        if figure.startswith("skipped: "):
            assert "official" in item.id, f"only the official-URDF checks may skip: {item.id}"
            continue
        assert item.tolerance.accepts(float(figure)), f"{item.id}: {figure} against {item.tolerance}"


def test_changes_to_a_row_are_found():
    text = DOCUMENT.read_text()
    first = validation.checks()[0]
    changed = text.replace(f"| {first.tolerance} |", "| <= 1 |", 1)
    assert changed != text
    assert any("row 1" in p for p in validation.document_problems(changed, validation.checks()))
    row = next(line for line in text.splitlines() if f"`{validation.checks()[-1].id}`" in line)
    assert validation.document_problems(text.replace(row + "\n", ""), validation.checks())
    assert validation.document_problems(text.replace(report.BEGIN, ""), validation.checks())


def test_a_report_round_trips_through_the_page():
    context = validation.Context(samples=2, seed=1)
    results = [item.run(context) for item in validation.checks("report.*")]
    text = validation.markdown_report(results, "header line")
    assert text.startswith("header line\n") and text.rstrip().endswith("Every figure is within its bound.")
    page = validation.update_document(f"intro\n{report.BEGIN}\nold\n{report.END}\nrest\n", text)
    assert page.startswith(f"intro\n{report.BEGIN}\nheader line\n") and page.endswith(f"{report.END}\nrest\n")
    assert "old" not in page
    assert validation.document_problems(page, validation.checks("report.*")) == []
    failing = [validation.Result(results[0].check, math.nan)] + results[1:]
    assert f"OUT OF BOUND: {results[0].check.id}." in validation.markdown_report(failing)


def test_every_named_unit_test_exists():
    for item in validation.checks():
        for reference in item.also:
            path, name = reference.split("::")
            source = (REPO_ROOT / "tests" / path).read_text()
            assert re.search(rf"^def {re.escape(name)}\(", source, flags=re.M), f"{item.id}: no {name} in tests/{path}"


def test_ids_are_unique_and_sections_in_order():
    ids = [item.id for item in validation.checks()]
    assert len(ids) == len(set(ids))
    titles = [item.section for item in validation.checks()]
    assert [t for k, t in enumerate(titles) if k == 0 or titles[k - 1] != t] == validation.sections()
    with pytest.raises(ValueError, match="two checks"):
        validation.register(validation.checks()[0])


@pytest.mark.parametrize("module", ["dh_table", "reduced_tree"])
def test_the_independent_references_import_nothing_from_psm_model(module):
    path = Path(validation.__file__).with_name(f"{module}.py")
    imported = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            imported |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom):
            imported.add(node.module or "")
    assert not [name for name in imported if name.split(".")[0] == "psm_model"], imported


def test_tolerances_accept_what_they_say():
    at_most, above = validation.at_most(1e-9), validation.above(1e-3)
    assert at_most.accepts(1e-9) and at_most.accepts(0.0) and not at_most.accepts(1.1e-9)
    assert above.accepts(2e-3) and not above.accepts(1e-3)
    for bad in (math.nan, math.inf, None):
        assert not at_most.accepts(bad) and not above.accepts(bad)
    assert str(validation.at_most(1e-12, "m")) == "<= 1e-12 (m)" and str(above) == "> 1e-3"
    with pytest.raises(ValueError):
        validation.Tolerance(1.0, ">=")
    with pytest.raises(ValueError):
        validation.Context(samples=0)


def test_a_missing_reference_skips_only_its_checks(tmp_path):
    context = validation.Context(samples=2, seed=0, shared_reference=tmp_path)
    results = {item.id: item.run(context) for item in validation.checks("*official*")}
    assert len(results) == 3 and all(r.skipped and str(tmp_path) in r.skipped and r.ok for r in results.values())
