"""The shipped set wpi2018: physically consistent, regenerated from the shared logs, its figures.

The logs live beside the repository (``../shared/reference/dvrk_logs``, no license: never
copied here); the tests that need them skip, saying why, where that folder is absent.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from helpers import assert_close

from psm_model import load_model
from psm_model.description.params import PARAMETER_LINKS
from psm_model.description.parameter_files import load_parameter_set
from psm_model.identification import (
    WANG_2019,
    check_parameter_set,
    identify,
    read_log,
)
from psm_model.identification.metric import METRIC_ROWS, to_metric_space
from psm_model.identification.pipelines import PIPELINES, process
from psm_model.identification.split import time_split
from psm_model.identification.regressor import parameter_set_vector, pseudo_inertia

#: ``<repo>/../shared/reference`` (as ``SHARED_REFERENCE`` in tests/conftest.py).
SHARED_REFERENCE = Path(__file__).resolve().parents[2].parent / "shared" / "reference"
if not SHARED_REFERENCE.is_dir():  # a git worktree under <checkout>/wt/<name>: beside the checkout
    SHARED_REFERENCE = Path(__file__).resolve().parents[2] / ".." / ".." / "shared" / "reference"
LOGS = SHARED_REFERENCE / "dvrk_logs"
TRAIN = LOGS / "wpi_psm_excitation1_2018.csv"
DRIFT = LOGS / "wpi_psm_excitation1_2019.csv"
#: Regenerated and shipped predictions may differ by this fraction of each row's rms effort
#: (solver tolerance and floating-point order; the set's figures are printed to 10 digits).
PREDICTION_TOLERANCE = 2e-3
#: Metric figures are stored to 4 decimals; regenerated ones may differ by this much.
METRIC_TOLERANCE = 2e-3
#: The set was fitted on the first SPLIT of the 2018 log's processed samples.
SPLIT = 0.6


def _logs():
    if not TRAIN.is_file() or not DRIFT.is_file():
        pytest.skip(f"the dVRK logs are not available: {LOGS} (needs ../shared/reference beside the repo)")
    return read_log(TRAIN), read_log(DRIFT)


def test_shipped_set_is_physically_consistent():
    parameter_set = load_parameter_set("wpi2018")
    theta = parameter_set_vector(parameter_set)
    for index, link in enumerate(PARAMETER_LINKS):
        eigenvalues = np.linalg.eigvalsh(pseudo_inertia(theta[10 * index:10 * index + 10]))
        assert eigenvalues[0] > 0, f"{link}: pseudo-inertia eigenvalues {eigenvalues}"
        assert parameter_set.links[link].mass > 0
    actuation = parameter_set.actuation
    assert actuation is not None and parameter_set.identified_for == "simplified"
    for term, value in zip(actuation.terms, actuation.vector):
        if term.term in ("coulomb", "viscous", "armature", "counterbalance"):
            assert value >= 0, f"{term.label} = {value}"
    springs = [(t.label, v) for t, v in zip(actuation.terms, actuation.vector) if t.term == "spring"]
    assert springs and all(v >= 0 for _, v in springs), springs  # no negative stiffness
    for variant in ("full", "simplified"):  # loads everywhere --params does
        assert load_model(variant, params="wpi2018").nq == 7


def test_shipped_set_reproduces_its_recorded_figures_through_rnea():
    train, drift = _logs()
    document = yaml.safe_load(load_parameter_set("wpi2018").path.read_text())["identification"]["metric"]
    recorded = {(t["log"], t["metric"]): t for t in document["validation"]}
    cases = [(time_split(train, SPLIT, metric)[1], metric) for metric in PIPELINES]
    cases += [(process(drift, metric), metric) for metric in PIPELINES]
    for processed, metric in cases:
        table = check_parameter_set("wpi2018", processed).table
        figures = recorded[(processed.name, metric)]
        assert_close(table.relative, [figures["relative"][r] for r in METRIC_ROWS], atol=1e-4,
                     what=f"relative error on {processed.name} ({metric})")
        assert_close(table.window_relative, [figures["window_relative"][r] for r in METRIC_ROWS], atol=1e-4,
                     what=f"window relative error on {processed.name} ({metric})")


@pytest.mark.parametrize("metric", list(PIPELINES))
def test_held_out_tail_of_the_training_log_beats_wang_et_al(metric):
    """The set was fitted on the first 60 % of the 2018 log only: on the last 40 %, in both
    pipelines, it beats Wang et al.'s held-out figures on every row by 10 % or more."""
    train, _ = _logs()
    shipped = load_parameter_set("wpi2018")
    assert shipped.path.read_text().count(f"[:{100 * SPLIT:g} %]") >= 1  # fitted on the head only
    table = check_parameter_set(shipped, time_split(train, SPLIT, metric)[1]).table
    wang = np.array([WANG_2019[r] for r in METRIC_ROWS])
    assert np.all(table.window_relative < 0.9 * wang), table.format()
    assert np.all(table.relative < 0.9 * wang), table.format()


@pytest.mark.slow  # about a minute or more on 2 cores: pytest -m 'not slow' skips it
def test_regenerating_wpi2018_from_the_shared_log_gives_the_shipped_set():
    """The command the set came from (docs/identification.md, ``--split 0.6``), through the library."""
    train, drift = _logs()
    head, tail = time_split(train, SPLIT)
    fit = identify([head], model="simplified", tool="400006", smoothing="auto")
    shipped = load_parameter_set("wpi2018")
    assert fit.actuation.smoothing == shipped.actuation.smoothing
    check = check_parameter_set(shipped, tail)
    regenerated = to_metric_space(fit.predict(tail))
    recorded = to_metric_space(check.predicted)
    scale = np.sqrt(np.mean(to_metric_space(tail.effort) ** 2, axis=0))
    worst = np.max(np.abs(regenerated - recorded), axis=0) / scale
    assert np.all(worst < PREDICTION_TOLERANCE), f"regenerated vs shipped efforts differ by {worst} of the rms"
    assert_close(fit.evaluate(drift).relative, check_parameter_set(shipped, drift).table.relative,
                 atol=METRIC_TOLERANCE, what="drift-log metric, regenerated vs shipped")
