"""psm_model.cli._common: error reporting, output checks, the limits warning and progress."""

from __future__ import annotations

import io
import os
import re
import warnings

import numpy as np
import pytest

from psm_model.cli._common import Progress, check_outputs, limits_warning, report_errors
from psm_model.errors import InputFileError


def test_memory_error_is_one_line_and_exit_2(capsys):
    @report_errors("psm-x")
    def main(argv=None):
        raise MemoryError

    assert main([]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("psm-x: error: out of memory") and "Traceback" not in err


def test_numpy_floating_point_warnings_are_silenced_inside_a_command(capsys):
    @report_errors("psm-x")
    def main(argv=None):
        big = np.array([1e300])
        return int(np.isinf(big * big)[0] and np.isnan(np.array([0.0]) / 0.0)[0])

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a RuntimeWarning would turn into an exception
        assert main([]) == 1
    assert capsys.readouterr().err == ""
    with pytest.warns(RuntimeWarning):  # outside a command numpy's settings are untouched
        np.array([1e300]) * 1e300


def test_os_errors_name_the_file_first(capsys):
    @report_errors("psm-x")
    def main(argv=None):
        open("/no/such/folder/x.csv")

    assert main([]) == 2
    assert capsys.readouterr().err == "psm-x: error: /no/such/folder/x.csv: No such file or directory\n"


def test_check_outputs_compares_resolved_paths(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "in.csv").write_text("t\n")
    (tmp_path / "sub").mkdir()
    check_outputs([("-o", tmp_path / "a.csv"), ("--plot", tmp_path / "a.png"), ("--x", None)],
                  [("the input", tmp_path / "in.csv"), ("the other input", None)])
    with pytest.raises(InputFileError, match="--plot names the same file as -o"):
        check_outputs([("-o", tmp_path / "a.csv"), ("--plot", "./sub/../a.csv")])
    with pytest.raises(InputFileError, match="-o names the same file as the input"):
        check_outputs([("-o", "in.csv")], [("the input", tmp_path / "in.csv")])
    (tmp_path / "link.csv").symlink_to(tmp_path / "in.csv")
    with pytest.raises(InputFileError, match="^link.csv: -o names the same file as the input$"):
        check_outputs([("-o", "link.csv")], [("the input", "in.csv")])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.csv", "link.csv", "sub"]


class _Model:
    """The two attributes limits_warning reads, with made-up limits."""

    joint_names = ("a", "b", "c")
    lower_limits = np.array([-1.0, -2.0, 0.0])
    upper_limits = np.array([1.0, 2.0, 0.5])


def test_limits_warning_names_the_first_sample_outside():
    q = np.zeros((6, 3))
    assert limits_warning(_Model(), q, np.arange(6.0), np.arange(2, 8), "j.csv", "shown") is None
    q[5, 0] = 1.0 + 5e-10  # within the 1e-9 tolerance
    q[4, 0] = -1.0 - 5e-10
    assert limits_warning(_Model(), q, np.arange(6.0), np.arange(2, 8), "j.csv", "shown") is None
    q[3, 2] = 0.75
    q[4, 1] = -2.5
    q[5, 2] = np.nan
    assert limits_warning(_Model(), q, 0.5 * np.arange(6), np.arange(2, 8), "j.csv", "shown as given") == (
        "j.csv:5: 3 of 6 samples are outside the joint limits, the first at t = 1.5 s (c = 0.75, limits 0 .. 0.5); "
        "shown as given")
    assert limits_warning(_Model(), q, np.arange(6.0), None, "j.csv", "x").startswith("j.csv: 3 of 6 samples")


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_updates_a_line_on_a_terminal_and_writes_stage_lines_when_piped():
    terminal, pipe = _Terminal(), io.StringIO()
    for stream in (terminal, pipe):
        progress = Progress("psm-x", stream=stream, piped_delay=0.0)
        progress.update("1/3 samples")
        progress.update("1/3 samples")  # unchanged: not written again
        progress.update("2/3 samples")
        progress.keep()
        progress.update("3/3 samples")
        progress.line("stage")
        progress.update("done")
        progress.close()
    # piped: one line per stage (numbers aside), never a carriage return or an escape
    assert pipe.getvalue() == "psm-x: progress: 1/3 samples\npsm-x: progress: stage\npsm-x: progress: done\n"
    assert terminal.getvalue() == ("\rpsm-x: 1/3 samples\033[K\rpsm-x: 2/3 samples\033[K\n"
                                   "\rpsm-x: 3/3 samples\033[K\npsm-x: stage\n\rpsm-x: done\033[K\r\033[K")
    disabled = _Terminal()
    Progress("psm-x", enabled=False, stream=disabled).update("x")
    assert disabled.getvalue() == ""
    throttled = _Terminal()
    progress = Progress(None, stream=throttled, min_interval=3600.0)
    progress.update("first")
    progress.update("second")  # within the interval: skipped
    progress.update("last", force=True)
    assert throttled.getvalue() == "\rfirst\033[K\rlast\033[K"
    long_stage = io.StringIO()
    progress = Progress(None, stream=long_stage, piped_interval=0.0, piped_delay=0.0)
    progress.update("fit: 10%")
    progress.update("fit: 20%")  # the same stage, but the interval (0 s) has passed
    assert long_stage.getvalue() == "progress: fit: 10%\nprogress: fit: 20%\n"
    quick = io.StringIO()
    progress = Progress("psm-x", stream=quick, piped_delay=3600.0)
    progress.update("reading logs")  # within the first hour: a quick run stays quiet when piped
    progress.line("done")
    assert quick.getvalue() == ""


def test_bounded_number_types_say_the_range():
    import argparse

    from psm_model.cli._common import bounded_float, bounded_int

    count = bounded_int(1, 64)
    assert count("1") == 1 and count(" 64 ") == 64 and count("+7") == 7
    for text, message in (("0", "must be an integer from 1 to 64: '0'"), ("65", "from 1 to 64: '65'"),
                          ("1.5", "not an integer: '1.5'"), ("1" * 21, "not an integer"), ("١", "not an integer"),
                          ("1e3", "not an integer")):
        with pytest.raises(argparse.ArgumentTypeError, match=re.escape(message)):
            count(text)
    duration = bounded_float(1e-3, 1e6, unit=" s")
    assert duration("0.001") == 1e-3 and duration("1e6") == 1e6
    for text in ("1e-320", "1e308", "-1", "nan", "inf", "x"):
        with pytest.raises(argparse.ArgumentTypeError):
            duration(text)
    with pytest.raises(argparse.ArgumentTypeError, match=re.escape("must lie in (0, 1]: '0'")):
        bounded_float(0, 1, low_inclusive=False)("0")


def test_messages_escape_control_characters_and_cut_long_text():
    from psm_model._files import display_path, escape_text, shorten

    assert escape_text("a\nb\rc\x1b[0m\u2028d\x85") == "a\\nb\\rc\\x1b[0m\\u2028d\\x85"
    assert escape_text("café ü") == "café ü"
    assert display_path(os.fsdecode(b"/x/caf\xe9")) == "/x/caf\\udce9"
    assert shorten("abc") == "'abc'"
    long = shorten("9" * 10_000, 20)
    assert long == "'" + "9" * 20 + "'... (10,000 characters)"


@report_errors("psm-x")
def _raise(error):
    raise error


def test_every_error_message_is_one_escaped_line(capsys):
    assert _raise(InputFileError("a\nb.csv", 3, "bad \x1b[31m cell")) == 2
    assert capsys.readouterr().err == "psm-x: error: a\\nb.csv:3: bad \\x1b[31m cell\n"
    assert _raise(FileNotFoundError(2, "No such file or directory", "x\ry")) == 2
    assert capsys.readouterr().err == "psm-x: error: x\\ry: No such file or directory\n"
    assert _raise(RecursionError()) == 2
    assert capsys.readouterr().err == "psm-x: error: input nested too deeply\n"
