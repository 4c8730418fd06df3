"""scripts/validation_report.py as a command: thin over psm_model.validation.

The checks themselves run in tests/validation/; here the script is run in a subprocess: a
subset of checks prints its section and rows with figures within their bounds, ``--check``
accepts the committed page and names the row of a stale one, ``--write`` refuses a partial
report or a page without its markers, and bad options are one line with exit code 2.
"""

from __future__ import annotations

import subprocess
import sys

import pytest

from conftest import REPO_ROOT
from helpers import assert_progress_only
from psm_model import validation
from psm_model.validation import report

SCRIPT = REPO_ROOT / "scripts" / "validation_report.py"
pytestmark = pytest.mark.skipif(not SCRIPT.is_file(), reason="scripts/validation_report.py not present")


def _run(*args, timeout=300):
    return subprocess.run([sys.executable, str(SCRIPT), *args], capture_output=True, text=True, timeout=timeout,
                          cwd=REPO_ROOT)


def test_a_subset_prints_its_rows_within_their_bounds():
    done = _run("--only", "report.*", "--samples", "3", "--seed", "1")
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    assert_progress_only(done.stderr, "validation_report.py: ")  # piped: stage lines only
    assert done.stdout.startswith("Command: `python scripts/validation_report.py --samples 3 --seed 1 --only")
    assert done.stdout.rstrip().endswith("Every figure is within its bound.")
    tables = report.parse_tables(done.stdout)
    expected = validation.checks("report.*")
    assert list(tables) == ["The report's own models"]
    rows = tables["The report's own models"]
    assert [row[4].strip("`") for row in rows] == [item.id for item in expected]
    for row, item in zip(rows, expected):
        assert row[2] == str(item.tolerance) and item.tolerance.accepts(float(row[3])), row


def test_check_accepts_the_committed_page_and_names_a_stale_row(tmp_path):
    done = _run("--check")
    assert done.returncode == 0, done.stderr
    assert f"lists the {len(validation.checks())} checks" in done.stdout
    stale = tmp_path / "validation.md"
    first = validation.checks()[0]
    stale.write_text((REPO_ROOT / "docs" / "validation.md").read_text().replace(f"`{first.id}`", "`urdf.renamed`"))
    done = _run("--check", str(stale))
    assert done.returncode == 1 and done.stdout == ""
    assert done.stderr.count("\n") == 1 and "row 1" in done.stderr and "--write" in done.stderr, done.stderr


def test_write_refuses_a_partial_report_and_a_page_without_markers(tmp_path):
    page = tmp_path / "page.md"
    page.write_text(f"before\n{report.BEGIN}\nold\n{report.END}\nafter\n")
    done = _run("--write", str(page), "--only", "report.*")
    assert done.returncode == 2 and "--write needs every check" in done.stderr  # a partial page is refused
    assert page.read_text().count("old") == 1
    (tmp_path / "nomarkers.md").write_text("no block here\n")
    done = _run("--write", str(tmp_path / "nomarkers.md"))
    assert done.returncode == 2 and done.stderr.count("\n") == 1 and "markers" in done.stderr, done.stderr


def test_bad_option_is_one_line_and_exit_2():
    for args, message in ((("--samples", "0"), "--samples must be >= 1"), (("--only", "nothing.*"), "matches no check"),
                          (("--samples", "x"), "invalid int value"), (("--check", "/no/such/file.md"), "no/such")):
        done = _run(*args, timeout=120)
        assert done.returncode == 2, (args, done)
        assert done.stdout == ""
        assert done.stderr.count("\n") == 1 and message in done.stderr and "Traceback" not in done.stderr, done.stderr
