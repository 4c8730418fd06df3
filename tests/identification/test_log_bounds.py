"""Absurd numbers in a log or a parameter file are one clear line, never a traceback or a fit."""

from __future__ import annotations

import re

import numpy as np
import pytest

from psm_model.errors import InputFileError, ParameterSetError
from psm_model.identification.logs import JointLog, check_log
from psm_model.recordings.bounds import MAX_EFFORT


def _log(effort_value: float) -> JointLog:
    t = np.arange(0.0, 8.0, 0.005)
    q = np.zeros((len(t), 7))
    q[:, 0] = 0.3 * np.sin(t)
    effort = np.zeros((len(t), 7))
    effort[123, 2] = effort_value
    return JointLog(t=t, q=q, effort=effort, path="log.csv")


@pytest.mark.parametrize("value", [1e300, -1e300, 10 * MAX_EFFORT])
def test_efforts_no_psm_makes_are_refused_naming_the_sample(value):
    with pytest.raises(InputFileError, match=r"log.csv: sample 123: the effort of insertion is .* beyond 10000 N m"):
        check_log(_log(value))


def test_large_but_physical_efforts_pass():
    check_log(_log(0.5 * MAX_EFFORT))  # no error


def test_an_integer_past_any_float_in_an_actuation_section_is_one_line(tmp_path):
    from psm_model.description.params import resolve_parameter_set
    from psm_model.description.parameter_files import load_parameter_set

    text = resolve_parameter_set("wpi2018").read_text()
    text = re.sub(r"(coulomb: )[-0-9.e]+", r"\g<1>" + "9" * 400, text, count=1)
    path = tmp_path / "big.yaml"
    path.write_text(text)
    with pytest.raises(ParameterSetError, match=r"coulomb: must be a finite number, got 9{40}\.\.\. \(400 characters\)"):
        load_parameter_set(path)
