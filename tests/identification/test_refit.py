"""Refitting a set's actuation terms (psm_model.identification.refit, psm-identify refit): on a
synthetic arm whose truth is known (tests/identification/synthetic_arm.py), and on the shared
2019 log against Wang et al.'s figures."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from identification.synthetic_arm import PERIOD, RATE, make_arm, write_true_set
from identification.synthetic_arm import excitation as _excitation
from identification.synthetic_arm import true_efforts as _true_efforts
from psm_model.cli.identify import main
from psm_model.description.parameter_files import load_parameter_set
from psm_model.identification import WANG_2019, ProcessedLog, check_parameter_set, read_log
from psm_model.identification.metric import METRIC_ROWS, to_metric_space
from psm_model.identification.pipelines import PIPELINES
from psm_model.identification.refit import refit
from psm_model.identification.regressor import parameter_set_vector
from psm_model.identification.split import time_split

SHARED_REFERENCE = Path(__file__).resolve().parents[2].parent / "shared" / "reference"
if not SHARED_REFERENCE.is_dir():  # a git worktree under <checkout>/wt/<name>: beside the checkout
    SHARED_REFERENCE = Path(__file__).resolve().parents[2] / ".." / ".." / "shared" / "reference"
DRIFT = SHARED_REFERENCE / "dvrk_logs" / "wpi_psm_excitation1_2019.csv"
#: Seconds of the 2019 recording refitted on (the rest is held out).
FIRST_SECONDS = 10.0


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    """(model, true actuation, a base set with the true links and a wrong actuation section)."""
    folder = tmp_path_factory.mktemp("refit")
    psm, truth = make_arm(folder)
    document = yaml.safe_load(write_true_set(folder / "true.yaml").read_text())
    wrong = truth.with_vector(0.3 * truth.vector)  # same structure, every coefficient off
    document["actuation"] = wrong.to_dict()
    document["name"] = "wrong_actuation"
    (folder / "base.yaml").write_text(yaml.safe_dump(document))
    return psm, truth, load_parameter_set(folder / "base.yaml")


def _log(psm, actuation, seed, periods=2.0):
    t = np.arange(0, periods * PERIOD, 1 / RATE)
    q, v, a = _excitation(psm, t, np.random.default_rng(seed))
    return ProcessedLog(t, q, v, a, _true_efforts(psm, actuation, t, q, v, a), f"synthetic {seed}")


def test_refit_recovers_the_true_actuation_on_a_fresh_trajectory(synthetic):
    psm, truth, base = synthetic
    result = refit(base, [_log(psm, truth, 1)], model="simplified")
    fresh = _log(psm, truth, 2)
    predicted = to_metric_space(result.predict(fresh))
    measured = to_metric_space(fresh.effort)
    error = np.sqrt(np.mean((predicted - measured) ** 2, axis=0)) / np.sqrt(np.mean(measured**2, axis=0))
    # the ridge toward the (wrong) base values costs little where the data see the terms
    assert np.all(error < 2e-3), error
    assert result.base is base  # the rigid bodies are the base set's
    labels = [t.label for t in truth.terms]
    springs = [i for i, label in enumerate(labels) if label.endswith(".spring")]
    assert np.all(result.actuation.vector[springs] >= 0)


def test_refit_closes_the_2019_drift_against_wang_et_al():
    if not DRIFT.is_file():
        pytest.skip(f"the dVRK logs are not available: {DRIFT} (needs ../shared/reference beside the repo)")
    log = read_log(DRIFT)
    fraction = FIRST_SECONDS / ((len(log) - 400) / log.sample_rate)
    result = refit(load_parameter_set("wpi2018"), [time_split(log, fraction)[0]])
    wang = np.array([WANG_2019[r] for r in METRIC_ROWS])
    for metric in PIPELINES:
        table = result.evaluate(time_split(log, fraction, metric)[1])
        assert np.all(table.window_relative < wang), table.format()
        assert np.all(table.relative < wang), table.format()
    # the shipped set, not refitted, does not on this day (the drift the refit is for)
    drifted = check_parameter_set("wpi2018", time_split(log, fraction)[1]).table
    assert not np.all(drifted.window_relative < wang), drifted.format()


def test_the_command_writes_a_set_with_the_base_links(synthetic, tmp_path, capsys):
    psm, truth, base = synthetic
    from identification.synthetic_arm import write_log

    log = write_log(tmp_path / "rec.csv", psm, truth, periods=3.0, seed=3)
    out = tmp_path / "new.yaml"
    assert main(["refit", str(base.path), str(log), "-o", str(out), "--first", "6"]) == 0
    captured = capsys.readouterr()
    assert "validation rec.csv [" in captured.out and "(4hz metric)" in captured.out
    written = load_parameter_set(out)
    assert written.name == "new"
    assert np.array_equal(parameter_set_vector(written), parameter_set_vector(base))  # the links, as they were
    assert np.any(np.abs(written.actuation.vector - base.actuation.vector) > 1e-6), "the coefficients were refitted"
    document = yaml.safe_load(out.read_text())
    assert document["identification"]["refit"]["base"] == "wrong_actuation"


def test_a_base_without_actuation_is_one_error_line(tmp_path, capsys, synthetic):
    psm, truth, _ = synthetic
    from identification.synthetic_arm import write_log

    log = write_log(tmp_path / "rec.csv", psm, truth, periods=1.0, seed=4)
    out = tmp_path / "new.yaml"
    code = main(["refit", "rbe501", str(log), "-o", str(out)])
    err = capsys.readouterr().err
    assert code != 0 and "no actuation section" in err and len(err.strip().splitlines()) == 1, err
    assert not out.exists()
    code = main(["refit", "wpi2018", str(log), "-o", str(out), "--first", "100"])
    err = capsys.readouterr().err
    assert code == 2 and "--first 100 s leaves nothing" in err and not out.exists(), err
