"""Every float option of psm-wrench, psm-mjcf, psm-identify excite and psm-view is bounded before any work.

The policy: a value outside its documented range is refused by the real command with one line
naming the option, the value and the bound, exit 2, no traceback and nothing written; a value
inside it is accepted by the same parser. The ranges are the ones the commands' help names.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

from helpers import assert_close
from psm_model.cli import identify, mjcf, view, wrench
from psm_model.cli._recording_options import RESAMPLE_RATE_RANGE
from psm_model.cli.mjcf import TIMESTEP_RANGE
from psm_model.cli.view import FPS_RANGE, SPEED_RANGE
from psm_model.constants import MAX_GRAVITY
from psm_model.identification import excite
from psm_model.wrench.bounds import CUTOFF_RANGE, GAIN_RANGE, POINT_LIMIT

#: (command main, parser, argv before the option, the option, its nargs, (low, high)); the
#: positional files need not exist: nothing is read before the options are checked.
OPTIONS = [
    (wrench.main, wrench.get_argument_parser, ["estimate", "rec.csv", "-o", "w.csv"], "--gain", 1, GAIN_RANGE),
    (wrench.main, wrench.get_argument_parser, ["calibrate", "rec.csv", "-o", "b.yaml"], "--cutoff", 1, CUTOFF_RANGE),
    (wrench.main, wrench.get_argument_parser, ["estimate", "rec.csv", "-o", "w.csv"], "--gravity", 3,
     (-MAX_GRAVITY, MAX_GRAVITY)),
    (wrench.main, wrench.get_argument_parser, ["payload", "rec.csv", "--link", "pitch_link", "--json", "p.json"],
     "--at", 3, (-POINT_LIMIT, POINT_LIMIT)),
    (mjcf.main, mjcf.get_argument_parser, ["-o", "m.xml"], "--timestep", 1, TIMESTEP_RANGE),
    (mjcf.main, mjcf.get_argument_parser, ["-o", "m.xml"], "--gravity", 3, (-MAX_GRAVITY, MAX_GRAVITY)),
    (identify.main, identify.get_argument_parser, ["excite", "-o", "e.csv"], "--duration", 1, excite.DURATION_RANGE),
    (identify.main, identify.get_argument_parser, ["excite", "-o", "e.csv"], "--rate", 1, excite.RATE_RANGE),
    (identify.main, identify.get_argument_parser, ["excite", "-o", "e.csv"], "--base-frequency", 1,
     excite.BASE_FREQUENCY_RANGE),
    (identify.main, identify.get_argument_parser, ["excite", "-o", "e.csv"], "--min-insertion", 1,
     excite.MIN_INSERTION_RANGE),
    (view.main, view.get_argument_parser, ["j.csv", "--html", "v.html"], "--speed", 1, SPEED_RANGE),
    (view.main, view.get_argument_parser, ["j.csv", "--html", "v.html"], "--fps", 1, FPS_RANGE),
    (view.main, view.get_argument_parser, ["j.csv", "--html", "v.html"], "--rate", 1, RESAMPLE_RATE_RANGE),
]
IDS = [f"{row[2][0]}{row[3]}" for row in OPTIONS]


def _outside(rng, low: float, high: float) -> list[str]:
    """Seeded values outside [low, high]: just beyond each end, far beyond, and the non-finite ones."""
    span = high - low
    values = [high + span * 1e-6, high * (1 + 1e-9) + 1e-12, high + 10 ** rng.uniform(0, 300),
              low - span * 1e-6, low - 10 ** rng.uniform(-3, 300)]
    if low > 0:
        values += [low * rng.uniform(0.0, 0.999), 0.0, -low]
    return [repr(float(v)) for v in values] + ["nan", "inf", "-inf", "1e999"]


def _argv(prefix, option, nargs, value, inside) -> list[str]:
    return [*prefix, option, *([inside] * (nargs - 1)), value]


@pytest.mark.parametrize("main, parser, prefix, option, nargs, bounds", OPTIONS, ids=IDS)
def test_a_value_outside_the_range_is_one_line_exit_2_nothing_written(tmp_path, monkeypatch, capsys, rng, main,
                                                                      parser, prefix, option, nargs, bounds):
    monkeypatch.chdir(tmp_path)
    low, high = bounds
    inside = repr((low + high) / 2)
    for value in _outside(rng, low, high):
        with pytest.raises(SystemExit) as stop:
            main(_argv(prefix, option, nargs, value, inside))
        assert stop.value.code == 2, value
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "Traceback" not in err, err
        assert f"argument {option}:" in err and value in err, err
        if math.isfinite(float(value)):
            assert f"[{low:g}, {high:g}]" in err, err
        assert os.listdir(tmp_path) == [], value


@pytest.mark.parametrize("main, parser, prefix, option, nargs, bounds", OPTIONS, ids=IDS)
def test_a_value_inside_the_range_is_parsed_as_given(rng, main, parser, prefix, option, nargs, bounds):
    low, high = bounds
    values = [low, high, *rng.uniform(low, high, 5)]
    for value in values:
        args = parser().parse_args(_argv(prefix, option, nargs, repr(float(value)), repr(float(value))))
        parsed = getattr(args, option.lstrip("-").replace("-", "_"))
        assert (parsed if nargs == 1 else parsed[-1]) == float(value)  # exact: float(repr(x)) == x


@pytest.mark.parametrize("main, parser, prefix, option, nargs, bounds", OPTIONS, ids=IDS)
def test_the_help_names_the_range(capsys, main, parser, prefix, option, nargs, bounds):
    command = [prefix[0]] if prefix[0] in ("estimate", "calibrate", "payload", "excite") else []
    with pytest.raises(SystemExit) as stop:
        main([*command, "--help"])
    assert stop.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    entry = text[text.rindex(f" {option} "):]  # its entry, after the usage line
    assert f"{bounds[0]:g} to {bounds[1]:g}" in entry[:400], entry[:400]


def _samples(duration: float, rate: float) -> int:
    """The rows psm-identify excite would write: the trajectory sampled by the library itself."""
    trajectory = excite.FourierTrajectory(0.1, np.zeros(7), np.zeros((7, 1)), np.zeros((7, 1)))
    return len(excite.sample(trajectory, duration, rate)[0])


def test_the_sample_count_is_bounded_before_any_work():
    # 100 s at 999.99 Hz is exactly MAX_SAMPLES rows; at 1000 Hz one more
    assert _samples(100.0, 999.99) == excite.MAX_SAMPLES
    assert excite.check_design_options(100.0, 5, 0.1, 999.99) == 10
    assert _samples(100.0, 1000.0) == excite.MAX_SAMPLES + 1
    with pytest.raises(excite.InvalidValueError, match="100,001 samples, more than the 100,000 allowed"):
        excite.check_design_options(100.0, 5, 0.1, 1000.0)
    assert excite.MAX_SAMPLES <= __import__("psm_model.io").io.MAX_ROWS


def test_a_duration_and_rate_each_in_range_but_too_many_samples_is_refused_by_the_command(tmp_path, monkeypatch,
                                                                                          capsys):
    monkeypatch.chdir(tmp_path)
    assert identify.main(["excite", "-o", "e.csv", "--duration", "3600", "--rate", "1000"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "3,600,001 samples" in err and "100,000" in err, err
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("timestep", TIMESTEP_RANGE)
def test_a_model_at_either_timestep_bound_steps_finitely(tmp_path, capsys, timestep):
    """Forward simulation, 2 s (at most 2000 steps) from the home keyframe with zero controls."""
    mujoco = pytest.importorskip("mujoco")
    path = tmp_path / "m.xml"
    assert mjcf.main(["-o", str(path), "--timestep", repr(timestep)]) == 0
    model = mujoco.MjModel.from_xml_path(str(path))
    assert_close(model.opt.timestep, timestep, atol=0.0, rtol=1e-12, what="the written timestep")
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    for _ in range(min(2000, round(2.0 / timestep))):
        mujoco.mj_step(model, data)
    assert np.all(np.isfinite(data.qpos)) and np.all(np.isfinite(data.qvel))
    assert np.max(np.abs(data.qpos)) < 10.0  # inside the joints' range, not diverging


def _long_joints(path, seconds: float = 200.0):
    from psm_model.constants import PSM_JOINTS
    from psm_model.io import write_csv

    t = np.linspace(0.0, seconds, 41)
    q = np.zeros((len(t), 7))
    q[:, 2] = 0.12
    q[:, 0] = 0.2 * np.sin(0.05 * t)
    write_csv(path, ["t", *PSM_JOINTS], np.column_stack([t, q]))
    return path


def test_a_resampling_rate_past_the_row_limit_is_refused_before_resampling(tmp_path, monkeypatch, capsys):
    from psm_model.io import MAX_ROWS

    monkeypatch.chdir(tmp_path)
    _long_joints(tmp_path / "long.csv", seconds=1000.0)
    # 1000 s at 2e4 Hz: 2e7 + 1 grid samples, twice the row limit; the rate itself is in range
    assert view.main(["long.csv", "--rate", "20000", "--html", "v.html"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "20000 Hz over 1000 s makes 20,000,001 rows" in err, err
    assert f"more than {MAX_ROWS:,}" in err, err
    assert sorted(os.listdir(tmp_path)) == ["long.csv"]
    assert view.main(["long.csv", "--rate", "2", "--fps", "1", "--speed", "10", "--html", "v.html"]) == 0
    assert (tmp_path / "v.html").stat().st_size > 0
