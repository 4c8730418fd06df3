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
from psm_model.description.params import PARAMETER_LINKS, load_parameter_set
from psm_model.identification import (
    WANG_2019,
    check_parameter_set,
    identify,
    preprocess,
    read_log,
)
from psm_model.identification.metric import METRIC_ROWS, to_metric_space
from psm_model.identification.regressor import parameter_set_vector, pseudo_inertia

#: ``<repo>/../shared/reference`` (as ``SHARED_REFERENCE`` in tests/conftest.py).
SHARED_REFERENCE = Path(__file__).resolve().parents[2].parent / "shared" / "reference"
LOGS = SHARED_REFERENCE / "dvrk_logs"
TRAIN = LOGS / "wpi_psm_excitation1_2018.csv"
DRIFT = LOGS / "wpi_psm_excitation1_2019.csv"
#: Regenerated and shipped predictions may differ by this fraction of each row's rms effort
#: (solver tolerance and floating-point order; the set's figures are printed to 10 digits).
PREDICTION_TOLERANCE = 2e-3
#: Metric figures are stored to 4 decimals; regenerated ones may differ by this much.
METRIC_TOLERANCE = 2e-3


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
    for variant in ("full", "simplified"):  # loads everywhere --params does
        assert load_model(variant, params="wpi2018").nq == 7


def test_shipped_set_reproduces_its_recorded_figures_through_rnea():
    train, drift = _logs()
    document = yaml.safe_load(load_parameter_set("wpi2018").path.read_text())["identification"]["metric"]
    for log, recorded in ((train, document["train"][0]), (drift, document["validation"][0])):
        table = check_parameter_set("wpi2018", log).table
        assert_close(table.relative, [recorded["relative"][r] for r in METRIC_ROWS], atol=1e-4,
                     what=f"relative error on {log.name}")
        assert_close(table.window_relative, [recorded["window_relative"][r] for r in METRIC_ROWS], atol=1e-4,
                     what=f"window relative error on {log.name}")
    # on its training log it beats Wang et al.'s held-out figures on every row (Wang's window)
    table = check_parameter_set("wpi2018", train).table
    assert np.all(table.window_relative < [WANG_2019[r] for r in METRIC_ROWS]), table.format()


def test_regenerating_wpi2018_from_the_shared_log_gives_the_shipped_set():
    """The command the set came from (docs/identification.md), re-run through the library."""
    train, drift = _logs()
    fit = identify([train], model="simplified", tool="400006", smoothing="auto")
    shipped = load_parameter_set("wpi2018")
    assert fit.actuation.smoothing == shipped.actuation.smoothing
    processed = preprocess(train)
    check = check_parameter_set(shipped, processed)
    regenerated = to_metric_space(fit.predict(processed))
    recorded = to_metric_space(check.predicted)
    scale = np.sqrt(np.mean(to_metric_space(processed.effort) ** 2, axis=0))
    worst = np.max(np.abs(regenerated - recorded), axis=0) / scale
    assert np.all(worst < PREDICTION_TOLERANCE), f"regenerated vs shipped efforts differ by {worst} of the rms"
    assert_close(fit.evaluate(drift).relative, check_parameter_set(shipped, drift).table.relative,
                 atol=METRIC_TOLERANCE, what="drift-log metric, regenerated vs shipped")


def test_a_time_split_of_the_training_log_generalises():
    """Fitted on the first 60 % of the 2018 log, the model predicts the last 40 % (never seen)
    better than Wang et al.'s held-out figures on every row."""
    train, _ = _logs()
    processed = preprocess(train)
    cut = int(0.6 * len(processed))
    smoothing = load_parameter_set("wpi2018").actuation.smoothing  # chosen on the same 60 %: see the docs
    fit = identify([processed.select(slice(0, cut))], model="simplified", smoothing=smoothing)
    table = fit.evaluate(processed.select(slice(cut, len(processed))))
    assert np.all(table.relative < [WANG_2019[r] for r in METRIC_ROWS]), table.format()
