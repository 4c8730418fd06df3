"""Inertial parameter sets: validation errors, the rbe501 conversion, the link-2 split.

The rbe501 figures below are typed from the RBE501 report, section 3.2 (masses, the diagonal
of G1..G7 in the report's x10-scaled units, the frames M01..M67 with the report's length
symbols). The conversion is done here independently of the xacro and compared with
urdf/params/rbe501.yaml and with the inertias Pinocchio reads from the rendered URDFs.
Tolerances: 1e-12 (the conversion is exact arithmetic on the typed figures).
"""

import copy
import re
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yaml

from dh_reference import dh_frames
from helpers import assert_close
from psm_model.constants import DEFAULT_PARAMETER_SET
from psm_model import InvalidChoiceError, ParameterSetError, available_parameter_sets, load_model, load_parameter_set
from psm_model.description import PARAMETER_LINKS, urdf_directory
from psm_model.lie import make_transform

RBE501_YAML = urdf_directory() / "params" / "rbe501.yaml"

# --------------------------------------------------------------------------- the report's figures
L_RCC, L_TOOL, L_PITCH2YAW, L_YAW2CTRLPNT = 0.4318, 0.4162, 0.0091, 0.0102
MASSES = [5.0, 5.0, 2.0, 1.0, 1.0, 1.0, 2.0]
G_DIAGONALS_SCALED = [  # x10 model units: divide by 10^2 for SI at real scale
    (0.2458, 0.2458, 0.0150),
    (13.7647, 0.7060, 13.870),
    (0.09508, 0.2877, 0.2418),
    (1.1920, 1.1920, 0.0009),
    (0.0008, 0.0028, 0.0028),
    (0.0002, 0.0002, 0.0002),
    (0.0009, 0.0005, 0.0008),
]


def _report_frames(m67_as_printed=False):
    """M01 .. M67 of section 3.2; M67's y entry corrected unless ``m67_as_printed``."""
    m67_y = (-(L_PITCH2YAW / 2) + L_YAW2CTRLPNT) if m67_as_printed else -(L_PITCH2YAW / 2 + L_YAW2CTRLPNT)
    return [
        make_transform([[1, 0, 0], [0, 0, -1], [0, 1, 0]], [0, 0, 0]),
        make_transform([[0, 0, -1], [0, 1, 0], [1, 0, 0]], [0, 0, 0]),
        make_transform([[1, 0, 0], [0, 0, -1], [0, 1, 0]], [0, L_RCC / 2, 0]),
        make_transform(np.eye(3), [0, 0, (L_TOOL - L_RCC) / 2]),
        make_transform([[1, 0, 0], [0, 0, 1], [0, -1, 0]], [0, 0, 0]),
        make_transform([[0, 0, 1], [0, 1, 0], [-1, 0, 0]], [0, -(L_TOOL + L_PITCH2YAW) / 2, 0]),
        make_transform([[0, 1, 0], [0, 0, -1], [-1, 0, 0]], [0, m67_y, 0]),
    ]


def _report_com_frames(m67_as_printed=False):
    """M_i = M01 M12 ... M(i-1)i: the centre-of-mass frames in rcm_link at zero joints."""
    frames, pose = [], np.eye(4)
    for step in _report_frames(m67_as_printed):
        pose = pose @ step
        frames.append(pose)
    return frames


def _converted_rbe501():
    """link -> (mass, com in the link frame, inertia about the com in link axes), SI."""
    link_frames = dh_frames(np.zeros(7))[:6]
    link_frames.append(link_frames[5])  # the jaw link coincides with wrist_yaw_link at zero jaw
    out = {}
    for name, mass, diagonal, link, com_frame in zip(PARAMETER_LINKS, MASSES, G_DIAGONALS_SCALED, link_frames,
                                                     _report_com_frames()):
        in_link = np.linalg.inv(link) @ com_frame
        R = in_link[:3, :3]
        out[name] = (mass, in_link[:3, 3], R @ np.diag(diagonal) @ R.T / 100.0)
    return out


def test_report_frames_reach_the_tip_only_with_the_corrected_m67():
    tip = dh_frames(np.zeros(7))[-1]
    assert_close(_report_com_frames()[-1], tip, atol=1e-15, what="M7 (corrected M67) vs the tip home pose")
    printed = _report_com_frames(m67_as_printed=True)[-1]
    miss = np.linalg.norm(printed[:3, 3] - tip[:3, 3])
    assert_close(miss, 2 * L_YAW2CTRLPNT, atol=1e-15, what="the printed M67 misses M by 20.4 mm")


def test_rbe501_yaml_is_the_converted_report():
    parameter_set = load_parameter_set("rbe501")
    assert parameter_set.path == RBE501_YAML.resolve()
    for name, (mass, com, inertia) in _converted_rbe501().items():
        entry = parameter_set.links[name]
        assert_close(entry.mass, mass, atol=0, what=f"{name} mass")
        assert_close(entry.com, com, atol=1e-12, what=f"{name} centre of mass")
        assert_close(entry.inertia, inertia, atol=1e-12, what=f"{name} inertia")


def test_g4_scaling_matches_a_rod_of_the_real_length():
    """G4/100 = 0.01192 is about a 1 kg rod of the real shaft length (m L^2 / 12 = 0.0144):
    the report's G are in x10 units."""
    rod = MASSES[3] * L_TOOL**2 / 12
    ratio = (G_DIAGONALS_SCALED[3][0] / 100) / rod
    assert 0.7 < ratio < 1.0, ratio


@pytest.mark.parametrize("tool", ["400006", "420006"])
def test_simplified_urdf_carries_the_set(psm_loader, tool):
    """Pinocchio's inertias of the simplified model = the converted figures (the joint-i body)."""
    psm = psm_loader("simplified", tool)
    converted = _converted_rbe501()
    for name, (mass, com, inertia) in converted.items():
        joint = psm.model.frames[psm.frame_id(name)].parentJoint
        body = psm.model.inertias[joint]
        assert_close(body.mass, mass, atol=1e-12, what=f"{name} mass in the URDF")
        assert_close(body.lever, com, atol=1e-12, what=f"{name} com in the URDF")
        assert_close(body.inertia, inertia, atol=1e-12, what=f"{name} inertia in the URDF")


# --------------------------------------------------------------------------- the link-2 split
PARALLELOGRAM_JOINTS = ("pitch", "pitch_front_bar", "pitch_bottom_bar", "pitch_top_bar", "pitch_carrier")


def _spatial_inertia_in_world(psm, q, joints):
    data = psm.model.createData()
    pin.forwardKinematics(psm.model, data, q)
    total = pin.Inertia.Zero()
    for name in joints:
        index = psm.model.getJointId(name)
        total += data.oMi[index].act(psm.model.inertias[index])
    return total


def test_parallelogram_split_preserves_link_two_at_zero_pitch(full_psm, simplified_psm, rng):
    """The five bodies together = the report's link 2 (mass, centre of mass, rotational
    inertia) whenever pitch = 0, whatever the other joints."""
    for k in range(6):
        q = np.zeros(7) if k == 0 else full_psm.random_configuration(rng)
        q[1] = 0.0
        bars = _spatial_inertia_in_world(full_psm, q, PARALLELOGRAM_JOINTS)
        link2 = _spatial_inertia_in_world(simplified_psm, q, ("pitch",))
        assert_close(bars.mass, 5.0, atol=1e-12, what="parallelogram mass")
        assert_close(bars.lever, link2.lever, atol=1e-12, what="parallelogram centre of mass")
        assert_close(bars.inertia, link2.inertia, atol=1e-12, what="parallelogram inertia about its com")


def test_parallelogram_split_is_by_bar_length(full_psm):
    """Each body's share of link 2's mass is its bar length over the sum (0.19, 0.19, 0.52,
    0.52, 0.43 m, urdf/psm_dimensions.xacro)."""
    lengths = {"pitch": 0.19, "pitch_front_bar": 0.19, "pitch_bottom_bar": 0.52, "pitch_top_bar": 0.52,
               "pitch_carrier": 0.43}
    total = sum(lengths.values())
    for name, length in lengths.items():
        mass = full_psm.model.inertias[full_psm.model.getJointId(name)].mass
        assert_close(mass, 5.0 * length / total, atol=1e-12, what=f"{name} body mass")


def test_whole_arm_mass_and_centre_of_mass(full_psm, simplified_psm, rng):
    """17 kg in both; the whole-arm com (pin.centerOfMass, exact on mimic models) equal between
    the variants at zero pitch, and different away from it (the bars do not turn as one body)."""
    for psm in (full_psm, simplified_psm):
        assert_close(pin.computeTotalMass(psm.model), 17.0, atol=1e-12, what="total mass")
    for k in range(6):
        q = np.zeros(7) if k == 0 else full_psm.random_configuration(rng)
        q[1] = 0.0
        com_full = pin.centerOfMass(full_psm.model, full_psm.model.createData(), q)
        com_simple = pin.centerOfMass(simplified_psm.model, simplified_psm.model.createData(), q)
        assert_close(com_full, com_simple, atol=1e-12, what="whole-arm com at zero pitch")
    q = np.zeros(7)
    q[1] = 0.5
    com_full = pin.centerOfMass(full_psm.model, full_psm.model.createData(), q)
    com_simple = pin.centerOfMass(simplified_psm.model, simplified_psm.model.createData(), q)
    assert np.linalg.norm(com_full - com_simple) > 1e-4


# --------------------------------------------------------------------------- validation
def _rbe501_data():
    return yaml.safe_load(RBE501_YAML.read_text())


def _write(tmp_path: Path, data, name="custom.yaml") -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data) if not isinstance(data, str) else data)
    return path


def _edited(change):
    data = copy.deepcopy(_rbe501_data())
    change(data["links"])
    return data


def _set(link, *keys_and_value):
    *keys, value = keys_and_value

    def change(links):
        target = links[link]
        for key in keys[:-1]:
            target = target[key]
        target[keys[-1]] = value

    return change


BAD_SETS = {
    "zero mass": (_set("roll_link", "mass", 0.0), "roll_link", "mass must be positive"),
    "negative mass": (_set("jaw_link", "mass", -1.0), "jaw_link", "mass must be positive"),
    "non-PD inertia": (_set("insertion_link", "inertia", "ixx", -0.001), "insertion_link", "not positive definite"),
    "singular inertia": (_set("yaw_link", "inertia", "izz", 0.0), "yaw_link", "not positive definite"),
    "triangle inequality": (
        _set("wrist_pitch_link", "inertia", {"ixx": 1.0, "iyy": 1.0, "izz": 3.0, "ixy": 0.0, "ixz": 0.0, "iyz": 0.0}),
        "wrist_pitch_link", "triangle inequality"),
    "triangle inequality, rotated": (
        _set("wrist_yaw_link", "inertia", {"ixx": 2.0, "iyy": 2.0, "izz": 0.1, "ixy": 1.9, "ixz": 0.0, "iyz": 0.0}),
        "wrist_yaw_link", "triangle inequality"),
    "non-numeric mass": (_set("pitch_link", "mass", "heavy"), "pitch_link", "must be a number"),
    "boolean mass": (_set("pitch_link", "mass", True), "pitch_link", "must be a number"),
    "exponent without a point": (_set("roll_link", "inertia", "izz", "1e-5"), "roll_link", "write e.g. 1.0e-5"),
    "non-numeric inertia": (_set("roll_link", "inertia", "iyy", "big"), "roll_link", "inertia.iyy must be a number"),
    "non-finite com": (_set("roll_link", "com", [0.0, float("nan"), 0.0]), "roll_link", "finite"),
    "short com": (_set("roll_link", "com", [0.0, 0.0]), "roll_link", "com must be a list of 3"),
    "missing inertia key": (lambda links: links["jaw_link"]["inertia"].pop("iyz"), "jaw_link", "inertia must have"),
    "missing mass": (lambda links: links["jaw_link"].pop("mass"), "jaw_link", "missing 'mass'"),
    "unknown key": (_set("jaw_link", "colour", "red"), "jaw_link", "unknown keys"),
    "unknown link": (lambda links: links.update(elbow_link=links["jaw_link"]), "elbow_link", "unknown link"),
    "missing link": (lambda links: links.pop("jaw_link"), "jaw_link", "missing link"),
    "link not a mapping": (lambda links: links.update(yaw_link=5.0), "yaw_link", "expected a mapping"),
}


@pytest.mark.parametrize("case", list(BAD_SETS))
def test_bad_parameter_sets_name_the_file_and_the_link(tmp_path, case):
    change, link, message = BAD_SETS[case]
    path = _write(tmp_path, _edited(change))
    with pytest.raises(ParameterSetError) as error:
        load_parameter_set(path)
    text = str(error.value)
    assert str(path) in text and repr(link) in text and message in text, text
    assert "\n" not in text
    with pytest.raises(ParameterSetError):  # and the model loaders refuse it too
        load_model("simplified", params=path)


def test_bad_yaml_gives_line_and_column(tmp_path):
    path = _write(tmp_path, "name: broken\nlinks:\n  yaw_link:\n\tmass: 1.0\n")
    with pytest.raises(ParameterSetError, match="not valid YAML") as error:
        load_parameter_set(path)
    assert f"{path}:4:1:" in str(error.value), str(error.value)


def test_not_a_parameter_set(tmp_path):
    for text in ("- just\n- a list\n", "name: x\nlinks: 3\n", ""):
        path = _write(tmp_path, text)
        with pytest.raises(ParameterSetError, match="'links' mapping") as error:
            load_parameter_set(path)
        assert str(path) in str(error.value)


def test_names_and_paths(tmp_path):
    assert "rbe501" in available_parameter_sets()
    assert load_parameter_set(None).path == load_parameter_set(DEFAULT_PARAMETER_SET).path
    with pytest.raises(InvalidChoiceError, match="rbe501"):
        load_parameter_set("no_such_set")
    missing = tmp_path / "absent.yaml"
    with pytest.raises(ParameterSetError, match="not found") as error:
        load_parameter_set(missing)
    assert str(missing) in str(error.value)


def test_a_valid_custom_set_changes_the_dynamics(tmp_path, rng):
    """Doubling every mass and inertia doubles M(q) and g(q) (both are linear in the inertials)."""
    def double(links):
        for entry in links.values():
            entry["mass"] *= 2
            entry["inertia"] = {k: 2 * v for k, v in entry["inertia"].items()}

    data = _edited(double)
    data["name"] = "doubled"
    path = _write(tmp_path, data)
    assert load_parameter_set(path).name == "doubled"
    for model in ("full", "simplified"):
        base, heavy = load_model(model, params="rbe501"), load_model(model, params=path)  # _edited doubles rbe501
        assert_close(heavy.total_mass(), 34.0, atol=1e-12, what="total mass of the doubled set")
        for q in base.random_configuration(rng, 5):
            assert_close(heavy.mass_matrix(q), 2 * base.mass_matrix(q), atol=1e-12, what="M doubled")
            assert_close(heavy.gravity_torque(q), 2 * base.gravity_torque(q), atol=1e-12, what="g doubled")


@pytest.mark.parametrize("misspelt, meant, section", [("linkz", "links", None), ("actuations", "actuation", None),
                                                     ("sourc", "source", None), ("modle", "model", "identification"),
                                                     ("metrics", "metric", "identification")])
def test_a_misspelt_key_is_refused_naming_its_line_and_the_key_meant(tmp_path, misspelt, meant, section):
    import yaml

    from psm_model.description.params import resolve_parameter_set
    from psm_model.description.parameter_files import load_parameter_set

    document = yaml.safe_load(resolve_parameter_set("wpi2018").read_text())
    target = document if section is None else document[section]
    target[misspelt] = target.pop(meant) if meant in target else {"x": 1}
    path = tmp_path / "set.yaml"
    path.write_text(yaml.safe_dump(document, sort_keys=False))
    with pytest.raises(ParameterSetError) as raised:
        load_parameter_set(path)
    message = str(raised.value)
    line = next(k + 1 for k, text in enumerate(path.read_text().splitlines()) if text.lstrip().startswith(misspelt + ":"))
    assert re.match(rf"{re.escape(str(path))}:(\d+):\d+: unknown ", message), message
    assert int(re.match(rf"{re.escape(str(path))}:(\d+)", message).group(1)) in (line, line + 1), (line, message)
    assert f"'{misspelt}'" in message and f"did you mean '{meant}'?" in message, message


@pytest.mark.parametrize("character", ["\x00", "\x07", "\x1b", "\x7f"])
def test_a_control_character_is_one_line_naming_its_place(tmp_path, character):
    from psm_model.description.parameter_files import load_parameter_set

    path = tmp_path / "set.yaml"
    path.write_text(f"name: ok\nlinks:\n  yaw_link: a{character}b\n", encoding="utf-8")
    with pytest.raises(ParameterSetError, match=rf"set.yaml:3:14: a control character \(U\+{ord(character):04X}\)"):
        load_parameter_set(path)


@pytest.mark.parametrize("old, new, fragment", [
    ("mass: 5.0", "mass: 5000.0", "mass 5000 kg is more than 100 kg"),
    ("com: [0.0, 0.0, 0.0]", "com: [0.0, 0.0, 215.9]", "com[2] = 215.9 m is farther than 2 m"),
    ("ixx: 0.002458, iyy: 0.002458, izz: 0.00015", "ixx: 2458.0, iyy: 2458.0, izz: 150.0", "principal moment"),
    ("mass: 5.0", "mass: 1:30", "'1:30' is a YAML 1.1 number"),
    ("mass: 5.0", "mass: 010", "'010' is a YAML 1.1 number"),
    ("mass: 5.0", "mass: 0x10", "'0x10' is a YAML 1.1 number"),
    ("mass: 5.0", "mass: 1_000.0", "'1_000.0' is a YAML 1.1 number"),
])
def test_a_value_out_of_bounds_or_read_as_another_number_is_refused_at_its_line(tmp_path, old, new, fragment):
    text = RBE501_YAML.read_text()
    assert old in text
    path = _write(tmp_path, text.replace(old, new, 1))
    with pytest.raises(ParameterSetError) as error:
        load_parameter_set(path)
    message = str(error.value)
    assert any(message.startswith(f"{path}:{line}:") for line in (22, 23, 24)), message  # the yaw_link lines
    assert fragment in message and "\n" not in message, message


def test_a_name_with_control_characters_is_refused_escaped(tmp_path):
    text = RBE501_YAML.read_text()
    path = _write(tmp_path, 'name: "rb\\e[31me\\x00501"\n' + text.replace("name:", "# name:", 1))
    with pytest.raises(ParameterSetError, match="name holds a control character") as error:
        load_parameter_set(path)
    assert "\x1b" not in str(error.value) and "\x00" not in str(error.value)
