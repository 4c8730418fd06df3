"""scripts/validation_report.py in a subprocess, with few samples.

Checked independently of the script's own verdict: every section and row is printed, every
figure parses and lies on the right side of its stated bound, every test the table names
exists, and docs/validation.md holds the same rows (quantity, reference, test, tolerance).
"""

from __future__ import annotations

import math
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "scripts" / "validation_report.py"
SECTIONS = [
    "URDF kinematics",
    "Pinocchio with mimic joints",
    "Hand-written PoE / RNE against Pinocchio",
    "Hand-written PoE / RNE: identities without Pinocchio",
    "The report's own models",
    "Inverse kinematics",
    "Inverse dynamics and simulation",
]
#: Rows per section (a new check must be added to the doc as well).
ROW_COUNTS = [8, 21, 15, 10, 7, 12, 17]
TOLERANCE = re.compile(r"^(<=|>) ([0-9.e+-]+)( \(.*\))?$")


def _cells(line: str) -> list[str]:
    """Cells of a markdown table row, splitting on unescaped pipes."""
    return [cell.strip().replace("\\|", "|") for cell in re.split(r"(?<!\\)\|", line.strip())[1:-1]]


def _tables(text: str) -> dict[str, list[list[str]]]:
    """Section title -> data rows (header and separator dropped), in order."""
    tables: dict[str, list[list[str]]] = {}
    current = None
    for line in text.splitlines():
        if line.startswith("#"):
            current = line[4:].strip() if line.startswith("### ") else None
            if current is not None:
                tables.setdefault(current, [])
        elif current is not None and line.startswith("| ") and not line.startswith("| quantity "):
            tables[current].append(_cells(line))
    return tables


@pytest.fixture(scope="module")
def run():
    done = subprocess.run([sys.executable, str(SCRIPT), "--samples", "12", "--seed", "3"], capture_output=True,
                          text=True, timeout=900, cwd=ROOT)
    return done


def test_runs_and_every_row_is_printed(run):
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    assert run.stdout.startswith("Command: `python scripts/validation_report.py --samples 12 --seed 3`")
    assert run.stdout.rstrip().splitlines()[-1].startswith("Every figure is within its bound")
    tables = _tables(run.stdout)
    assert list(tables) == SECTIONS
    assert [len(rows) for rows in tables.values()] == ROW_COUNTS
    for rows in tables.values():
        assert all(len(row) == 5 for row in rows), [row for row in rows if len(row) != 5]


def test_every_figure_is_within_its_stated_bound(run):
    checked = 0
    for title, rows in _tables(run.stdout).items():
        for quantity, _, _, tolerance, figure in rows:
            match = TOLERANCE.match(tolerance)
            assert match, f"{title}: {quantity}: tolerance {tolerance!r}"
            if figure.startswith("skipped: "):
                assert "official" in quantity, f"only the official-URDF rows may skip: {quantity}"
                continue
            sign, bound, value = match.group(1), float(match.group(2)), float(figure)
            assert math.isfinite(value), f"{title}: {quantity}: {figure}"
            if sign == "<=":
                assert value <= bound, f"{title}: {quantity}: {value:g} above its tolerance {bound:g}"
            else:
                assert value > bound, f"{title}: {quantity}: {value:g}, the gap should exceed {bound:g}"
            checked += 1
    assert checked >= sum(ROW_COUNTS) - 3


def test_every_named_test_exists(run):
    for rows in _tables(run.stdout).values():
        for row in rows:
            for reference in row[2].strip("`").split("; "):
                path, name = reference.split("::")
                name = name.split(" ")[0]
                source = (ROOT / "tests" / path).read_text()
                assert re.search(rf"^def {re.escape(name)}\(", source, flags=re.M), f"no {name} in tests/{path}"


def test_the_docs_hold_the_same_rows(run):
    documented = _tables((ROOT / "docs" / "validation.md").read_text())
    for title, rows in _tables(run.stdout).items():
        assert title in documented, f"docs/validation.md has no section '### {title}'"
        assert [row[:4] for row in documented[title]] == [row[:4] for row in rows], \
            f"docs/validation.md, '{title}': rows differ from the script's; paste its output again"


def test_bad_option_is_one_line_and_exit_2():
    done = subprocess.run([sys.executable, str(SCRIPT), "--samples", "0"], capture_output=True, text=True,
                          timeout=120, cwd=ROOT)
    assert done.returncode == 2
    assert done.stdout == ""
    assert done.stderr.count("\n") == 1 and "--samples must be >= 1" in done.stderr, done.stderr
