"""psm-mjcf: in-process through main(argv) (capsys), and once as the installed console script."""

from __future__ import annotations

import shutil
import subprocess

import pytest

from psm_model.cli.mjcf import main
from psm_model.description import urdf_directory
from psm_model.mjcf import mjcf_text

#: What psm-mjcf says on stderr about the default set.
SET_LINE = "psm-mjcf: parameter set wpi2018 (identified for the simplified variant, with actuation terms); model simplified\n"


def _one_error_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("psm-mjcf: error: "), err
    assert "Traceback" not in err
    return lines[0]


def test_the_default_set_and_its_variant(tmp_path, capsys, mujoco):
    out = tmp_path / "psm.xml"
    assert main(["-o", str(out)]) == 0
    err = capsys.readouterr().err
    assert err.startswith(SET_LINE) and "model=simplified" in err and "params=wpi2018" in err, err
    assert out.read_text() == mjcf_text("simplified", params="wpi2018")


def test_writes_a_file_mujoco_loads_with_four_equalities(tmp_path, capsys, mujoco):
    out = tmp_path / "psm.xml"
    assert main(["--params", "rbe501", "-o", str(out)]) == 0  # rbe501: the full variant
    captured = capsys.readouterr()
    assert captured.out == "" and str(out) in captured.err
    assert out.read_text() == mjcf_text(params="rbe501")
    model = mujoco.MjModel.from_xml_path(str(out))
    assert model.neq == 4 and model.nu == 7
    assert sorted(p.name for p in tmp_path.iterdir()) == ["psm.xml"]  # no temporary file left


def test_stdout_options_gravity_timestep_prefix(capsys, mujoco):
    argv = ["--model", "simplified", "--tool", "420006", "--prefix", "PSM1_", "--gravity", "0", "9.81", "0",
            "--timestep", "0.0005"]
    assert main(argv) == 0
    captured = capsys.readouterr()
    assert captured.err == SET_LINE  # the one line saying which set it used
    assert captured.out == mjcf_text("simplified", tool="420006", prefix="PSM1_", gravity=(0, 9.81, 0),
                                     timestep=0.0005)
    model = mujoco.MjModel.from_xml_string(captured.out)
    assert model.opt.gravity.tolist() == [0.0, 9.81, 0.0] and model.opt.timestep == 0.0005
    assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "PSM1_tool_tip") >= 0


def _run(argv) -> int:
    """main(argv)'s exit code, whether it returns it or argparse exits with it."""
    try:
        return main(argv)
    except SystemExit as exit_info:
        return exit_info.code


@pytest.mark.parametrize("argv, fragment", [
    (["--model", "round"], "invalid choice: 'round'"),
    (["--gravity", "0", "nan", "1"], "not finite"),
    (["--timestep", "0"], "must lie in [1e-06, 0.1] s"),
    (["--timestep=-1e-3"], "must lie in [1e-06, 0.1] s"),
    (["--prefix", "a b"], "invalid prefix"),
    (["--params", "no_such_set"], "parameter set 'no_such_set'"),
])
def test_bad_options_are_one_line_and_exit_2(argv, fragment, tmp_path, capsys):
    out = tmp_path / "psm.xml"
    assert _run([*argv, "-o", str(out)]) == 2
    captured = capsys.readouterr()
    assert fragment in _one_error_line(captured.err)
    assert captured.out == "" and not out.exists()


def test_an_output_in_a_missing_folder_is_refused(tmp_path, capsys):
    out = tmp_path / "missing" / "psm.xml"
    assert main(["-o", str(out)]) == 2
    assert "no such folder" in _one_error_line(capsys.readouterr().err)


def test_a_parameter_set_with_an_inertia_mujoco_refuses(tmp_path, capsys):
    """The set's own validation and the writer's agree; either way one line naming the link."""
    text = (urdf_directory() / "params" / "rbe501.yaml").read_text()
    params = tmp_path / "bad.yaml"
    params.write_text(text.replace("inertia: {ixx: 0.002458, iyy: 0.002458, izz: 0.00015",
                                   "inertia: {ixx: 0.0001, iyy: 0.0001, izz: 0.00015", 1)
                      .replace("izz: 0.00015, ixy: 0.0, ixz: 0.0, iyz: 0.0}", "izz: 0.0003, ixy: 0.0, ixz: 0.0, iyz: 0.0}", 1))
    out = tmp_path / "psm.xml"
    assert main(["--params", str(params), "-o", str(out)]) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert "yaw_link" in line and "triangle inequality" in line
    assert not out.exists()


def test_the_console_script(tmp_path):
    program = shutil.which("psm-mjcf")
    if program is None:
        pytest.skip("psm-mjcf is not installed as a console script (pip install the package)")
    out = tmp_path / "psm.xml"
    result = subprocess.run([program, "-o", str(out)], capture_output=True, text=True, timeout=120, check=False)
    assert result.returncode == 0, result.stderr
    assert out.read_text() == mjcf_text("simplified")  # the default set's variant
    bad = subprocess.run([program, "--tool", "999"], capture_output=True, text=True, timeout=120, check=False)
    assert bad.returncode == 2 and "Traceback" not in bad.stderr and len(bad.stderr.strip().splitlines()) == 1
