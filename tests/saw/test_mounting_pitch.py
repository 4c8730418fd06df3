"""--mounting-pitch RAD on psm-id, psm-identify and psm-mjcf: gravity -9.81 (0, sin p, cos p)."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from psm_model.cli.id import main as psm_id
from psm_model.cli.identify import get_argument_parser as identify_parser
from psm_model.cli.mjcf import main as psm_mjcf
from tests.cli.test_psm_id import read_efforts, write_joints
from tests.helpers import assert_close

PITCH = -math.pi / 12


def _tilted(pitch: float) -> list[str]:
    """The gravity vector written out from the README's formula, as --gravity arguments."""
    return [repr(0.0), repr(-9.81 * math.sin(pitch)), repr(-9.81 * math.cos(pitch))]


def test_psm_id_mounting_pitch_is_that_gravity(tmp_path, capsys):
    joints = write_joints(tmp_path / "j.csv", rates=True)
    assert psm_id([str(joints), "--gravity-only", "--mounting-pitch", repr(PITCH), "-o", str(tmp_path / "p.csv")]) == 0
    assert psm_id([str(joints), "--gravity-only", "--gravity", *_tilted(PITCH), "-o", str(tmp_path / "g.csv")]) == 0
    capsys.readouterr()
    tilted, explicit = read_efforts(tmp_path / "p.csv")[2], read_efforts(tmp_path / "g.csv")[2]
    assert_close(tilted, explicit, atol=1e-12, what="gravity efforts, --mounting-pitch vs --gravity")
    upright = psm_id([str(joints), "--gravity-only", "-o", str(tmp_path / "u.csv")])
    assert upright == 0 and np.abs(read_efforts(tmp_path / "u.csv")[2] - tilted).max() > 1e-3


def test_psm_mjcf_mounting_pitch(tmp_path, capsys):
    output = tmp_path / "psm.xml"
    assert psm_mjcf(["--mounting-pitch", repr(PITCH), "-o", str(output)]) == 0
    capsys.readouterr()
    written = re.search(r'gravity="([^"]+)"', output.read_text()).group(1).split()
    assert_close(np.array(written, dtype=float), np.array(_tilted(PITCH), dtype=float), atol=1e-15,
                 what="MJCF gravity")


def test_psm_identify_takes_the_pitch():
    for command in ("fit", "check"):
        args = identify_parser().parse_args([command, "x.csv", *(["-o", "s.yaml"] if command == "fit" else ["y.csv"]),
                                             "--mounting-pitch", "-0.7854"])
        assert_close(args.gravity, np.array(_tilted(-0.7854), dtype=float), atol=1e-15, what=f"{command} gravity")


@pytest.mark.parametrize("argv, fragment", [
    (["--mounting-pitch", "0.1", "--gravity", "0", "0", "-9.81"], "not allowed with argument"),
    (["--mounting-pitch", "inf"], "not finite"),
    (["--mounting-pitch", "-45"], "if -45 is in degrees, give -0.785398"),
    (["--mounting-pitch=1e300"], "beyond a half turn"),
    (["--mounting-pitch", "3.1416"], "beyond a half turn"),
])
def test_bad_mounting_pitch(argv, fragment, tmp_path, capsys):
    output = tmp_path / "psm.xml"
    with pytest.raises(SystemExit) as exit_:
        psm_mjcf([*argv, "-o", str(output)])
    err = capsys.readouterr().err
    assert exit_.value.code == 2 and fragment in err and not output.exists()
    assert len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("pitch", [-45, 90.0, 1e300, -3.1416])
def test_the_library_refuses_a_pitch_beyond_a_half_turn(pitch):
    from psm_model import load_model
    from psm_model.errors import InvalidValueError

    with pytest.raises(InvalidValueError, match="beyond a half turn"):
        load_model("simplified", mounting_pitch=pitch)
    assert load_model("simplified", mounting_pitch=-math.pi).gravity[2] == pytest.approx(9.81)
