"""The wrench library's bounds: the observer gain against the sample rate, the payload's point, and
no estimate that is not finite (NaN or infinity is refused with one line, never returned)."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

import psm_model
from psm_model.cli.wrench import main
from psm_model.errors import InvalidValueError
from psm_model.wrench import WrenchEstimator, estimate_payload, fit_free_location
from psm_model.wrench.bounds import POINT_LIMIT, check_point

LOG = Path(__file__).resolve().parents[2].parent / "shared" / "reference" / "dvrk_logs" / \
    "wpi_psm_excitation1_2018.csv"


@pytest.fixture(scope="module")
def arm():
    return psm_model.load_model("simplified", params="wpi2018")


@pytest.fixture
def poses(arm, rng):
    low, high = np.asarray(arm.lower_limits), np.asarray(arm.upper_limits)
    q = low + (high - low) * rng.uniform(0.2, 0.8, (40, arm.nq))
    return q


@pytest.mark.parametrize("rate", [200.0, 1000.0])
def test_an_observer_gain_past_the_nyquist_frequency_is_refused(arm, rate):
    # a = exp(-K dt): at K = pi rate less than exp(-pi) = 4 % of the last estimate is kept, i.e. no filter
    below, above = math.pi * rate * (1 - 1e-9), math.pi * rate * (1 + 1e-9)
    WrenchEstimator(arm, arm.variant.parameter_set.actuation, gain=below, sample_rate=rate)
    with pytest.raises(InvalidValueError, match="must lie below pi x the sample rate") as error:
        WrenchEstimator(arm, arm.variant.parameter_set.actuation, gain=above, sample_rate=rate)
    assert "\n" not in str(error.value)
    WrenchEstimator(arm, None, method="residual", gain=above, sample_rate=rate)  # the gain is the observer's only


@pytest.mark.parametrize("point", [[0.0, 0.0, 1e300], [0.0, 0.0, POINT_LIMIT * (1 + 1e-12)], [np.nan, 0.0, 0.0],
                                   [0.0, 0.0]])
def test_a_point_beyond_the_instrument_reach_is_refused(arm, poses, point):
    with pytest.raises(InvalidValueError, match="within \\+-2 m of the RCM"):
        estimate_payload(arm, poses, np.zeros_like(poses), "pitch_link", point)


def test_a_point_at_the_limit_is_taken_as_given():
    point = [-POINT_LIMIT, 0.5, POINT_LIMIT]
    assert check_point(point).tolist() == point


@pytest.mark.parametrize("residual", [1e308, np.inf, np.nan])
def test_a_non_finite_payload_estimate_is_refused(arm, poses, residual):
    efforts = np.full_like(poses, residual)
    with pytest.raises(InvalidValueError, match="payload estimate is not finite") as error:
        estimate_payload(arm, poses, efforts, "pitch_link", [0.0, 0.0, 0.5])
    assert "\n" not in str(error.value)
    if not np.isfinite(residual):  # 1e308 itself: a least-squares fit of finite (huge) moments
        with pytest.raises(InvalidValueError, match="free-location fit is not finite"):
            fit_free_location(arm, poses, efforts, "insertion_link")


@pytest.fixture(scope="module")
def short_log(tmp_path_factory):
    """The first 1000 samples (5 s at 200 Hz) of the real 2018 free-space log, in a scratch folder."""
    if not LOG.is_file():
        pytest.skip(f"no reference log {LOG}")
    with LOG.open() as source:
        head = [next(source) for _ in range(1001)]
    path = tmp_path_factory.mktemp("log") / "short.csv"
    path.write_text("".join(head))
    return path


def test_the_real_log_at_a_gain_past_nyquist_is_one_line_and_writes_nothing(short_log, tmp_path, capsys):
    out = tmp_path / "w.csv"
    assert main(["estimate", str(short_log), "--gain", "1000", "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "observer gain 1000 1/s" in err and "628.3 1/s at 200 Hz" in err, err
    assert not out.exists()


def test_the_real_log_with_a_point_at_the_reach_gives_a_finite_mass(short_log, tmp_path, capsys):
    out = tmp_path / "p.json"
    assert main(["payload", str(short_log), "--link", "insertion_link", "--at", "0", "0", "2", "--json",
                 str(out)]) == 0
    import json

    report = json.loads(out.read_text())  # allow_nan=False wrote it: finite by construction of the check
    assert math.isfinite(report["mass_kg"]) and math.isfinite(report["uncertainty_kg"])
    assert abs(report["mass_kg"]) < 0.05  # free space: no load (a few grams of model error, 2 m out)


@pytest.mark.parametrize("bad", [np.inf, np.nan])
def test_a_non_finite_wrench_series_is_refused_naming_its_first_time(arm, rng, bad):
    """The model's own efforts along a seeded path, one effort made non-finite at sample k."""
    t = np.arange(200) / 200.0
    low, high = np.asarray(arm.lower_limits), np.asarray(arm.upper_limits)
    q = low + (high - low) * (0.5 + 0.2 * np.sin(2 * np.pi * rng.uniform(0.2, 0.6, arm.nq) * t[:, None]))
    v = np.gradient(q, t, axis=0)
    tau = np.asarray(arm.rnea(q, v, np.gradient(v, t, axis=0)))
    estimator = WrenchEstimator(arm, None, sample_rate=200.0)
    series = estimator.run(t, q, v, tau)
    assert np.all(np.isfinite(series.wrench))  # the same run without the bad value
    k = int(rng.integers(20, 180))
    tau[k, 1] = bad
    with pytest.raises(InvalidValueError, match=re.escape(f"not finite from t = {float(t[k])!r} s")) as error:
        estimator.run(t, q, v, tau)
    assert "\n" not in str(error.value)
