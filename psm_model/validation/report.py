"""The validation report: the checks' tables as markdown, and docs/validation.md kept in step.

docs/validation.md holds the report between two marker lines (:data:`BEGIN`, :data:`END`).
:func:`update_document` replaces that block with a new report; :func:`document_problems`
lists where the block's rows differ from the registered checks (every column but the measured
figure, which changes from run to run), so a test can keep the page and the library in step.
"""

from __future__ import annotations

import re
from collections.abc import Iterable

from psm_model.validation.checks import Check, Result, format_number

BEGIN = "<!-- validation_report output: begin -->"
END = "<!-- validation_report output: end -->"
HEADER = ("quantity", "checked against", "tolerance", "worst measured", "check", "also asserted by (tests/...)")
#: The column holding the measured figure (the one column not compared with the checks).
MEASURED_COLUMN = 3


def _escape(cell: str) -> str:
    return cell.replace("|", "\\|")


def static_cells(item: Check) -> list[str]:
    """The cells of a check's row that do not depend on a run (the figure left empty)."""
    also = "; ".join(f"`{name}`" for name in item.also)
    return [item.quantity, item.against, str(item.tolerance), "", f"`{item.id}`", also]


def row_cells(result: Result) -> list[str]:
    """A result's table row: the check's cells with the figure (or the reason it was skipped)."""
    cells = static_cells(result.check)
    cells[MEASURED_COLUMN] = f"skipped: {result.skipped}" if result.skipped else format_number(result.value)
    return cells


def markdown_table(results: Iterable[Result]) -> str:
    """One section's table."""
    lines = ["| " + " | ".join(HEADER) + " |", "|" + "---|" * len(HEADER)]
    lines += ["| " + " | ".join(_escape(cell) for cell in row_cells(result)) + " |" for result in results]
    return "\n".join(lines)


def markdown_report(results: list[Result], header: str = "") -> str:
    """Every section's table under a ``###`` heading, then the verdict line."""
    out = [header] if header else []
    sections: dict[str, list[Result]] = {}
    for result in results:
        sections.setdefault(result.check.section, []).append(result)
    for title, rows in sections.items():
        out += ["", f"### {title}", "", markdown_table(rows)]
    failures = [f"{r.check.id}" for r in results if not r.ok]
    out += ["", "Every figure is within its bound." if not failures else "OUT OF BOUND: " + ", ".join(failures) + "."]
    return "\n".join(out).lstrip("\n") + "\n"


def parse_tables(text: str) -> dict[str, list[list[str]]]:
    """Section title -> table rows (cells unescaped; header and separator dropped), in order."""
    tables: dict[str, list[list[str]]] = {}
    current = None
    for line in text.splitlines():
        if line.startswith("#"):
            current = line[4:].strip() if line.startswith("### ") else None
            if current is not None:
                tables.setdefault(current, [])
        elif current is not None and line.startswith("| ") and not line.startswith(f"| {HEADER[0]} |"):
            cells = re.split(r"(?<!\\)\|", line.strip())[1:-1]
            tables[current].append([cell.strip().replace("\\|", "|") for cell in cells])
    return tables


def document_block(text: str) -> str:
    """The text between the markers (ValueError when they are missing or out of order)."""
    start, end = text.find(BEGIN), text.find(END)
    if start < 0 or end < start:
        raise ValueError(f"the markers {BEGIN!r} and {END!r} are missing or out of order")
    return text[start + len(BEGIN):end]


def update_document(text: str, report: str) -> str:
    """``text`` with the block between the markers replaced by ``report``."""
    document_block(text)  # the markers must be there
    start, end = text.find(BEGIN) + len(BEGIN), text.find(END)
    return text[:start] + "\n" + report.strip("\n") + "\n" + text[end:]


def document_problems(text: str, checks: Iterable[Check]) -> list[str]:
    """Where the document's block differs from the checks (empty when in step).

    Compared: the sections and their order, and in each row every cell but the measured figure.
    """
    try:
        documented = parse_tables(document_block(text))
    except ValueError as exc:
        return [str(exc)]
    expected: dict[str, list[list[str]]] = {}
    for item in checks:
        expected.setdefault(item.section, []).append(static_cells(item))
    problems = []
    if list(documented) != list(expected):
        problems.append(f"sections {list(documented)} differ from the checks' {list(expected)}")
    for title, rows in expected.items():
        have = [row[:MEASURED_COLUMN] + [""] + row[MEASURED_COLUMN + 1:] for row in documented.get(title, [])]
        for k in range(max(len(rows), len(have))):
            want = rows[k] if k < len(rows) else None
            got = have[k] if k < len(have) else None
            if want != got:
                problems.append(f"'{title}', row {k + 1}: documented {got}, the checks give {want}")
                break
    return problems
