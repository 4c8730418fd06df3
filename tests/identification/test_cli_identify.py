"""psm-identify end to end on a synthetic log: fit, check, psm-id with the set, bad input."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
from helpers import assert_close, messages

from identification.synthetic_arm import make_arm, write_log
from psm_model import load_model
from psm_model.cli.id import main as psm_id
from psm_model.cli.identify import get_argument_parser, main
from psm_model.constants import PSM_JOINTS
from psm_model.description.parameter_files import load_parameter_set
from psm_model.identification import check_parameter_set, read_log
from psm_model.io import read_table

DOCS = Path(__file__).resolve().parents[2] / "docs" / "cli.md"


def _log(path: Path, seed=3, periods=1.5):
    psm, actuation = make_arm(path.parent)
    return write_log(path, psm, actuation, periods, seed, noise=0.01)


@pytest.fixture(scope="module")
def fitted(tmp_path_factory):
    folder = tmp_path_factory.mktemp("identify")
    log = _log(folder / "log.csv")
    other = _log(folder / "other.csv", seed=4)
    out = folder / "set.yaml"
    return folder, log, other, out


@pytest.mark.slow  # about a minute or more on 2 cores: pytest -m 'not slow' skips it
def test_fit_writes_a_loadable_consistent_set_and_check_agrees(fitted, capsys):
    folder, log, other, out = fitted
    report, plot = folder / "r.json", folder / "p.png"
    code = main(["fit", str(log), "-o", str(out), "--validate", str(other), "--report", str(report),
                 "--plot", str(plot)])
    text = capsys.readouterr().out
    assert code == 0, text
    assert "train log.csv" in text and "validation other.csv" in text and "wrist_motor_3" in text
    parameter_set = load_parameter_set(out)
    assert parameter_set.identified_for == "simplified" and parameter_set.actuation is not None
    assert json.loads(report.read_text())["document"]["identification"]["solver_status"] == "optimal"
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # the check goes through rnea + the set's actuation section, not the regressor
    code = main(["check", str(out), str(other)])
    checked = capsys.readouterr().out
    assert code == 0
    validation = re.search(r"validation other.csv.*?(?=\Z)", text, flags=re.DOTALL).group(0)
    yaw_fit = float(re.search(r"^yaw\s+(\S+)", validation, flags=re.MULTILINE).group(1))
    yaw_check = float(re.search(r"^yaw\s+(\S+)", checked, flags=re.MULTILINE).group(1))
    assert_close(yaw_check, yaw_fit, atol=1e-4, what="check vs fit table")
    assert yaw_check < 0.05


def test_psm_id_adds_the_actuation_efforts(fitted, tmp_path, capsys):
    _, log, other, out = fitted
    if not out.exists():
        assert main(["fit", str(log), "-o", str(out)]) == 0
    joints = tmp_path / "pp.csv"
    assert main(["check", str(out), str(other), "--preprocessed", str(joints)]) == 0
    with_act, rigid = tmp_path / "e.csv", tmp_path / "rigid.csv"
    assert psm_id([str(joints), "--params", str(out), "-o", str(with_act)]) == 0
    assert psm_id([str(joints), "--params", str(out), "-o", str(rigid), "--rigid-only"]) == 0
    capsys.readouterr()
    result = check_parameter_set(out, read_log(other))
    effort = read_table(with_act, ["t", *PSM_JOINTS]).stack(PSM_JOINTS)
    assert_close(effort, result.predicted, atol=1e-12, what="psm-id vs the check's prediction")
    parameter_set = load_parameter_set(out)
    psm = load_model("simplified", params=out)
    p = result.processed
    expected_rigid = np.asarray(psm.rnea(p.q, p.velocity, p.acceleration))
    assert_close(read_table(rigid, ["t", *PSM_JOINTS]).stack(PSM_JOINTS), expected_rigid, atol=1e-12,
                 what="--rigid-only")
    assert np.max(np.abs(effort - expected_rigid)) > 1e-4, "the actuation efforts are not zero"
    assert parameter_set.actuation is not None


def _bad(tmp_path, name, mutate):
    good = _log(tmp_path / "good.csv")
    lines = good.read_text().splitlines()
    path = tmp_path / name
    path.write_text("\n".join(mutate(lines)) + "\n")
    return path


@pytest.mark.parametrize("case, mutate, message", [
    ("no_effort", lambda ls: [",".join(line.split(",")[:8]) for line in ls], "missing column 'yaw_effort'"),
    ("short", lambda ls: ls[:500], "too short"),
    ("non_increasing", lambda ls: ls[:100] + [ls[99]] + ls[101:], "t must increase strictly"),
    ("nan", lambda ls: ls[:50] + [ls[50].replace(ls[50].split(",")[3], "nan", 1)] + ls[51:], "not finite"),
])
def test_bad_logs_exit_2_with_one_line_and_write_nothing(tmp_path, capsys, case, mutate, message):
    path = _bad(tmp_path, f"{case}.csv", mutate)
    out = tmp_path / "set.yaml"
    code = main(["fit", str(path), "-o", str(out), "--report", str(tmp_path / "r.json")])
    err = messages(capsys.readouterr().err)
    assert code == 2
    assert message in err and str(path) in err
    assert len(err.strip().splitlines()) == 1, err
    assert not out.exists() and not (tmp_path / "r.json").exists()
    code = main(["check", "rbe501", str(path), "--plot", str(tmp_path / "p.png")])
    err = messages(capsys.readouterr().err)
    assert code == 2 and message in err and not (tmp_path / "p.png").exists()


def test_docs_cli_lists_every_option():
    text = DOCS.read_text()
    section = re.search(r"^## psm-identify\n(.*?)(?=^## |\Z)", text, flags=re.DOTALL | re.MULTILINE)
    assert section, "docs/cli.md has no '## psm-identify' section"
    parser = get_argument_parser()
    commands = parser._subparsers._group_actions[0].choices
    for name, sub in commands.items():
        for action in sub._actions:
            for option in action.option_strings:
                if option.startswith("--") and option != "--help":
                    assert f"`{option}" in section.group(1), f"psm-identify {name} {option} is not documented"


def test_the_identification_page_examples_run(capsys):
    page = DOCS.parent / "identification.md"
    blocks = re.findall(r"^( *)```python\n(.*?)^\1```", page.read_text(), flags=re.DOTALL | re.MULTILINE)
    assert blocks, "docs/identification.md has no python example"
    for number, (indent, body) in enumerate(blocks, start=1):
        source = re.sub(rf"^{indent}", "", body, flags=re.MULTILINE)
        exec(compile(source, f"docs/identification.md (python block {number})", "exec"), {"__name__": "example"})  # noqa: S102
    assert "actuation share" in capsys.readouterr().out


def test_psm_id_reads_a_measured_log_with_effort_columns(fitted, tmp_path, capsys):
    _, log, _, out = fitted
    if not out.exists():
        assert main(["fit", str(log), "-o", str(out)]) == 0
    efforts = tmp_path / "e.csv"
    assert psm_id([str(log), "--params", str(out), "-o", str(efforts)]) == 0, capsys.readouterr().err
    assert read_table(efforts, ["t", *PSM_JOINTS]).header == ["t", *PSM_JOINTS]


def test_unconstrained_fit_writes_a_set_only_if_it_is_physical(fitted, tmp_path, capsys):
    _, log, _, _ = fitted
    out = tmp_path / "wls.yaml"
    code = main(["fit", str(log), "-o", str(out), "--unconstrained", "--smoothing", "default"])
    captured = capsys.readouterr()
    if code == 0:
        load_parameter_set(out)  # physical, so it loads
    else:
        assert code == 1 and "nothing written" in captured.err and not out.exists()
    assert "train log.csv" in captured.out


def test_a_set_used_with_another_variant_draws_a_warning(fitted, tmp_path, capsys):
    _, log, other, out = fitted
    if not out.exists():
        assert main(["fit", str(log), "-o", str(out)]) == 0
    capsys.readouterr()
    assert main(["check", str(out), str(other), "--model", "full"]) == 0
    assert "was identified for the simplified variant" in capsys.readouterr().err
    joints = tmp_path / "pp.csv"
    assert main(["check", str(out), str(other), "--preprocessed", str(joints)]) == 0
    assert "warning" not in capsys.readouterr().err
    assert psm_id([str(joints), "--params", str(out), "--model", "full", "-o", str(tmp_path / "e.csv")]) == 0
    assert "was identified for the simplified variant" in capsys.readouterr().err
