"""Wang et al.'s signal pipeline (psm_model.identification.wang2019), against references
written here from its description: a plain difference equation for their filter, polynomials
for the 5-point difference, the Butterworth's half-power point for the cut-off."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import assert_close
from scipy.signal import filtfilt

from psm_model.errors import InputFileError, InvalidChoiceError
from psm_model.identification.logs import JointLog
from psm_model.identification.metric import DROP_SAMPLES
from psm_model.identification.pipelines import PIPELINES, pipeline, process
from psm_model.identification.wang2019 import (
    five_point_difference,
    preprocess_wang,
    wang_coefficients,
    wang_filtfilt,
)

H = 1.0 / 200.0


def _difference_equation(b, a, x):
    """y[n] = (sum_k b[k] x[n-k] - sum_{k>=1} a[k] y[n-k]) / a[0], from rest."""
    y = np.zeros(len(x))
    for n in range(len(x)):
        acc = sum(b[k] * x[n - k] for k in range(len(b)) if n - k >= 0)
        acc -= sum(a[k] * y[n - k] for k in range(1, len(a)) if n - k >= 0)
        y[n] = acc / a[0]
    return y


def _steady_start(b, a, x, lead=3000):
    """The filter as if x[0] had been applied for ever (what lfilter_zi * x[0] means)."""
    return _difference_equation(b, a, np.concatenate([np.full(lead, x[0]), x]))[lead:]


def _reference_filtfilt(b, a, x):
    padded = np.concatenate([2 * x[0] - x[21:1:-1], x, 2 * x[-1] - x[-1:-21:-1]])
    forward = _steady_start(b, a, padded)
    backward = _steady_start(b, a, forward[::-1])[::-1]
    return backward[20:-20]


def test_their_filtfilt_equals_the_difference_equation_with_their_padding(rng):
    b, a = wang_coefficients(H)
    x = np.cumsum(rng.normal(size=400))
    assert_close(wang_filtfilt(b, a, x), _reference_filtfilt(b, a, x), atol=1e-9 * np.max(np.abs(x)),
                 what="filtfilt vs the difference equation")


def test_their_filtfilt_is_scipys_away_from_the_ends(rng):
    b, a = wang_coefficients(H)
    x = np.cumsum(rng.normal(size=2000))
    inner = slice(300, -300)  # the padding differs, its transient has decayed by 1e-8 there
    assert_close(wang_filtfilt(b, a, x)[inner], filtfilt(b, a, x)[inner], atol=1e-7 * np.max(np.abs(x)),
                 what="interior vs scipy.signal.filtfilt")


def test_the_cutoff_is_2_pi_5_4_h():
    b, a = wang_coefficients(H)
    assert_close(b.size, 7, atol=0, what="order 6")
    t = np.arange(4000) * H
    inner = slice(500, -500)
    cutoff = 2 * np.pi * 5.4 * H / (2 * H)  # Wn times Nyquist [Hz]: 16.96 Hz
    for frequency, gain in ((2.0, 1.0), (cutoff, 0.5), (60.0, 0.0)):
        x = np.sin(2 * np.pi * frequency * t)
        y = wang_filtfilt(b, a, x)
        # forward-backward squares the magnitude: 1/2 at the Butterworth's cut-off
        amplitude = np.sqrt(2 * np.mean(y[inner] ** 2))
        assert_close(amplitude, gain, atol=5e-3, what=f"gain at {frequency:.2f} Hz")


def test_five_point_difference_is_exact_on_quartics(rng):
    t = np.arange(50) * H
    c = rng.normal(size=5)
    x = sum(c[k] * t**k for k in range(5))
    dx = sum(k * c[k] * t ** (k - 1) for k in range(1, 5))
    d = five_point_difference(x[:, None], H)[:, 0]
    assert_close(d[2:-2], dx[2:-2], atol=1e-8, what="interior (exact up to degree 4)")
    assert_close(d[[0, 1, -2, -1]], [(x[1] - x[0]) / H, (x[2] - x[0]) / (2 * H), (x[-1] - x[-3]) / (2 * H),
                                     (x[-1] - x[-2]) / H], atol=1e-9, what="one- and two-sided ends")


def _log(count=1000, velocity_scale=1.0):
    t = np.arange(count) * H
    w = 2 * np.pi * np.linspace(0.3, 1.0, 7)
    q = np.sin(w * t[:, None])
    return JointLog(t=t, q=q, effort=np.cos(w * t[:, None]), velocity=velocity_scale * w * np.cos(w * t[:, None])), w


def test_preprocess_uses_the_recorded_velocity_and_its_difference():
    log, w = _log(velocity_scale=2.0)  # a recorded velocity twice the true one: the pipeline must follow it
    out = preprocess_wang(log)
    assert len(out) == len(log) - 2 * DROP_SAMPLES
    tc = out.t[:, None]
    assert_close(out.q, np.sin(w * tc), atol=1e-5, what="q (passband)")
    assert_close(out.velocity, 2 * w * np.cos(w * tc), atol=1e-4, what="the recorded velocity")
    assert_close(out.acceleration, -2 * w**2 * np.sin(w * tc), atol=1e-3, what="its 5-point difference")
    assert_close(out.effort, np.cos(w * tc), atol=1e-5, what="effort")


def test_a_log_without_velocities_is_refused():
    log, _ = _log()
    log.velocity = None
    with pytest.raises(InputFileError, match="_vel"):
        preprocess_wang(log)


def test_pipelines_by_name():
    log, _ = _log()
    assert set(PIPELINES) == {"4hz", "wang2019"}
    assert_close(process(log, "wang2019").q, preprocess_wang(log).q, atol=0, what="by name")
    processed = process(log, "4hz")
    assert process(processed, "wang2019") is processed  # processed logs pass through
    with pytest.raises(InvalidChoiceError, match="wang2019"):
        pipeline("wang")


def test_the_table_names_units_wangs_column_and_ends_with_a_verdict(rng):
    from psm_model.identification.metric import METRIC_ROWS, REFERENCE_COLUMN, WANG_2019, evaluate

    tau = rng.normal(size=(300, 7))
    wang = np.array([WANG_2019[r] for r in METRIC_ROWS])
    close = evaluate(tau, tau * (1 - 0.5 * wang), metric="wang2019")  # relative error 0.5 x Wang's, every row
    text = close.format().splitlines()
    assert REFERENCE_COLUMN == "Wang et al. (RA-L 2019)" and REFERENCE_COLUMN in text[1]
    assert "[N m; N]" in text[1] and "[-]" in text[1] and "(wang2019 metric)" in text[0]
    assert text[-1] == "verdict: better than Wang et al. (RA-L 2019) on all 7 rows (window, wang2019 metric)"
    far = evaluate(tau, tau * (1 - 2 * wang))
    assert far.format().splitlines()[-1].endswith("behind on " + ", ".join(METRIC_ROWS))


def test_check_takes_the_metric_by_name_and_refuses_a_log_without_velocities(tmp_path, capsys):
    from psm_model.cli.identify import get_argument_parser, main
    from psm_model.io import write_csv

    check = get_argument_parser()._subparsers._group_actions[0].choices["check"]
    (metric,) = [a for a in check._actions if "--metric" in a.option_strings]
    assert tuple(metric.choices) == tuple(PIPELINES) and metric.default == "4hz"
    log, _ = _log()
    path = tmp_path / "log.csv"
    from psm_model.constants import PSM_JOINTS

    write_csv(path, ["t", *PSM_JOINTS, *(f"{j}_effort" for j in PSM_JOINTS)], np.column_stack([log.t, log.q, log.effort]))
    code = main(["check", "rbe501", str(path), "--metric", "wang2019", "--plot", str(tmp_path / "p.png")])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1 and str(path) in err and "_vel" in err, err
    assert not (tmp_path / "p.png").exists()
