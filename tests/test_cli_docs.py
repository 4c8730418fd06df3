"""docs/cli.md keeps step with the commands' argument parsers."""

from __future__ import annotations

import importlib
import re
from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parents[1] / "docs" / "cli.md"
COMMANDS = {"psm-urdf": "urdf", "psm-ik": "ik", "psm-id": "id", "psm-view": "view", "psm-mjcf": "mjcf",
            "psm-log": "log"}


def _section(program: str) -> str:
    text = DOCS.read_text()
    match = re.search(rf"^## {re.escape(program)}\n(.*?)(?=^## |\Z)", text, flags=re.S | re.M)
    assert match, f"docs/cli.md has no '## {program}' section"
    return match.group(1)


def _parser_options(program: str) -> set[str]:
    module = importlib.import_module(f"psm_model.cli.{COMMANDS[program]}")
    parser = module.get_argument_parser()
    assert parser.prog == program
    return {o for action in parser._actions for o in action.option_strings if o.startswith("--")} - {"--help"}


@pytest.mark.parametrize("program", sorted(COMMANDS))
def test_every_option_is_documented(program):
    section = _section(program)
    missing = sorted(o for o in _parser_options(program) if not re.search(rf"`{re.escape(o)}[`,\s]", section)
                     and f"{o} " not in section)
    assert not missing, f"{program}: options in --help but not in docs/cli.md: {missing}"


@pytest.mark.parametrize("program", sorted(COMMANDS))
def test_every_documented_option_exists(program):
    documented = set(re.findall(r"(?<![\w-])(--[a-z][a-z-]*)", _section(program)))
    unknown = sorted(documented - _parser_options(program))
    assert not unknown, f"{program}: docs/cli.md documents options the command does not have: {unknown}"


@pytest.mark.parametrize("program", sorted(COMMANDS))
def test_help_names_the_program_and_the_options(program, capsys):
    module = importlib.import_module(f"psm_model.cli.{COMMANDS[program]}")
    with pytest.raises(SystemExit) as exit_info:
        module.main(["--help"])
    assert exit_info.value.code == 0
    text = capsys.readouterr().out
    assert text.startswith(f"usage: {program}")
    for option in _parser_options(program):
        assert option in text
