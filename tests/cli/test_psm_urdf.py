"""psm-urdf: in-process through main(argv) (capsys), and once as the installed console script."""

import subprocess
import sys
from pathlib import Path

import pinocchio as pin
import pytest

from dh_reference import dh_tip
from helpers import assert_close
from psm_model import render_urdf
from psm_model.cli.urdf import get_argument_parser, main

VARIANTS = [(model, tool) for model in ("full", "simplified") for tool in ("400006", "420006")]
RBE501_LIMITS = ([-1.588, -0.925025, 0.0, -4.53786, -1.39626, -1.39626, -0.698132],
                 [1.588, 0.925025, 0.24, 4.53786, 1.39626, 1.39626, 1.39626])

#: What psm-urdf says on stderr about the default set.
SET_LINE = "psm-urdf: parameter set wpi2018 (identified for the simplified variant, with actuation terms); model simplified\n"


def _check_loads_with_dh_fk(path: Path, tool: str, rng, prefix=""):
    model = pin.buildModelFromUrdf(str(path), mimic=True)
    assert model.nq == model.nv == 7
    data = model.createData()
    rcm = model.getFrameId(prefix + "rcm_link")
    tip = model.getFrameId(prefix + "tool_tip_link")
    assert rcm < model.nframes and tip < model.nframes
    for q in rng.uniform(*RBE501_LIMITS, size=(100, 7)):
        pin.framesForwardKinematics(model, data, q)
        rcm_to_tip = data.oMf[rcm].actInv(data.oMf[tip]).homogeneous
        assert_close(rcm_to_tip, dh_tip(q, tool), atol=1e-9, what=f"{path.name}: rcm -> tip vs DH")


def _one_error_line(err: str, program="psm-urdf"):
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(f"{program}: error: "), err
    assert "Traceback" not in err
    return lines[0]


@pytest.mark.parametrize("model, tool", VARIANTS)
def test_every_variant_writes_a_loadable_dh_equal_urdf(model, tool, tmp_path, capsys, rng):
    out = tmp_path / f"{model}_{tool}.urdf"
    assert main(["--model", model, "--tool", tool, "-o", str(out)]) == 0
    captured = capsys.readouterr()
    assert captured.out == ""
    assert str(out) in captured.err
    assert out.read_text() == render_urdf(model, tool=tool)
    _check_loads_with_dh_fk(out, tool, rng)
    assert sorted(p.name for p in tmp_path.iterdir()) == [out.name]  # no temporary file left


def test_stdout_without_output_option(capsys, rng, tmp_path):
    assert main(["--model", "simplified", "--prefix", "PSM3_"]) == 0
    captured = capsys.readouterr()
    assert captured.out == render_urdf("simplified", prefix="PSM3_")
    assert captured.err == SET_LINE  # the one line saying which set it used
    path = tmp_path / "from_stdout.urdf"
    path.write_text(captured.out)
    _check_loads_with_dh_fk(path, "400006", rng, prefix="PSM3_")


def test_defaults_are_the_identified_arm_in_its_variant(capsys):
    assert main([]) == 0
    assert capsys.readouterr().out == render_urdf("simplified", tool="400006", params="wpi2018")
    assert main(["--params", "rbe501"]) == 0  # the report's set: identified for no variant, so full
    assert capsys.readouterr().out == render_urdf("full", tool="400006", params="rbe501")


def test_params_by_path(tmp_path, capsys):
    from psm_model.description import urdf_directory

    params = tmp_path / "mine.yaml"
    params.write_text((urdf_directory() / "params" / "rbe501.yaml").read_text().replace("mass: 2.0", "mass: 2.5"))
    assert main(["--params", str(params)]) == 0
    assert 'value="2.5"' in capsys.readouterr().out


@pytest.mark.parametrize("argv, fragment", [
    (["--params", "no_such_set"], "parameter set 'no_such_set'"),
    (["--params", "/no/such/file.yaml"], "/no/such/file.yaml"),
    (["--tool", "400008"], "--tool"),
    (["--model", "half"], "--model"),
    (["--prefix", "PSM 1"], "prefix"),
    (["--unknown"], "unrecognized arguments"),
])
def test_bad_options_exit_2_with_one_line(argv, fragment, tmp_path, capsys):
    out = tmp_path / "psm.urdf"
    try:
        code = main(argv + ["-o", str(out)])
    except SystemExit as exit_:  # argparse usage errors exit from parse_args
        code = exit_.code
    assert code == 2
    captured = capsys.readouterr()
    assert fragment in _one_error_line(captured.err)
    assert captured.out == ""
    assert list(tmp_path.iterdir()) == [], "an output file was written despite the error"


def test_bad_params_file_leaves_an_existing_output_untouched(tmp_path, capsys):
    params = tmp_path / "bad.yaml"
    params.write_text("name: bad\nlinks:\n  yaw_link: {mass: -1}\n")
    out = tmp_path / "psm.urdf"
    out.write_text("previous contents")
    assert main(["--params", str(params), "-o", str(out)]) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert str(params) in line
    assert out.read_text() == "previous contents"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.yaml", "psm.urdf"]


def test_output_into_a_directory_is_an_error_without_leftovers(tmp_path, capsys):
    target = tmp_path / "a_folder"
    target.mkdir()
    assert main(["-o", str(target)]) == 2
    _one_error_line(capsys.readouterr().err)
    assert list(target.iterdir()) == []
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_folder"]


def test_help_mentions_every_option(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["--help"])
    assert exit_.value.code == 0
    text = capsys.readouterr().out
    for option in ("--model", "--tool", "--params", "--prefix", "-o", "--output", "--verbose",
                   "full", "simplified", "400006", "420006", "rbe501", "stdout"):
        assert option in text, option
    parser_options = {s for action in get_argument_parser()._actions for s in action.option_strings}
    assert all(option in text for option in parser_options)


def _console_script() -> Path:
    script = Path(sys.executable).parent / "psm-urdf"
    if not script.is_file():
        pytest.skip(f"console script not installed beside {sys.executable}")
    return script


def test_console_script(tmp_path, rng):
    script = _console_script()
    done = subprocess.run([str(script), "--model", "simplified", "--tool", "420006"],
                          capture_output=True, text=True, timeout=120, check=False)
    assert done.returncode == 0, done.stderr
    path = tmp_path / "psm.urdf"
    path.write_text(done.stdout)
    _check_loads_with_dh_fk(path, "420006", rng)
    bad = subprocess.run([str(script), "--tool", "999"], capture_output=True, text=True, timeout=120, check=False)
    assert bad.returncode == 2
    assert "--tool" in _one_error_line(bad.stderr)
    assert bad.stdout == ""


@pytest.mark.parametrize("prefix", ["a b", "PSM<1", "x&y", "tab\there"])
def test_an_invalid_prefix_is_called_invalid(prefix, tmp_path, capsys):
    assert main(["--prefix", prefix, "-o", str(tmp_path / "psm.urdf")]) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert line.startswith(f"psm-urdf: error: invalid prefix {prefix!r}: ") and "unknown" not in line, line
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("output, fragment", [
    ("no/psm.urdf", "no such folder 'no'"), (".", "is a directory"), ("params.yaml", "same file as the --params"),
    ("params.yaml/x.urdf", "is not a folder"), ("-", "leave -o out to write to stdout"),
])
def test_bad_output_paths_are_refused(output, fragment, tmp_path, capsys, monkeypatch):
    from psm_model.description.params import available_parameter_sets
    from psm_model.description.parameter_files import load_parameter_set

    monkeypatch.chdir(tmp_path)
    shipped = load_parameter_set(available_parameter_sets()[0]).path
    (tmp_path / "params.yaml").write_bytes(Path(shipped).read_bytes())
    assert main(["--params", "params.yaml", "-o", output]) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert line.startswith(f"psm-urdf: error: {output}: ") and fragment in line, line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["params.yaml"]
    assert (tmp_path / "params.yaml").read_bytes() == Path(shipped).read_bytes()


def test_the_urdf_cache_creates_its_own_folder(tmp_path, capsys, monkeypatch):
    cache = tmp_path / "new" / "cache"
    monkeypatch.setenv("PSM_MODEL_CACHE", str(cache))
    out = tmp_path / "psm.urdf"
    assert main(["-o", str(out)]) == 0, capsys.readouterr().err
    (cached,) = cache.iterdir()
    assert cached.read_text() == out.read_text() and "<robot" in cached.read_text()
    # the default set, wpi2018, and the variant it was identified for
    assert capsys.readouterr().err == f"{SET_LINE}psm-urdf: wrote {out} (model=simplified, tool=400006, params=wpi2018)\n"


def test_the_set_picks_the_variant_and_another_draws_the_warning(tmp_path, capsys):
    out = tmp_path / "psm.urdf"
    assert main(["--params", "rbe501", "-o", str(out)]) == 0
    err = capsys.readouterr().err
    assert "parameter set rbe501 (not identified from measurements" in err and "model=full" in err
    assert out.read_text() == render_urdf("full", params="rbe501")
    assert main(["--model", "full", "-o", str(out)]) == 0  # wpi2018 was identified for simplified
    err = capsys.readouterr().err
    assert "warning: the parameter set 'wpi2018' was identified for the simplified variant" in err, err
    assert out.read_text() == render_urdf("full", params="wpi2018")
