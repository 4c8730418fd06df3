"""Hostile and careless parameter files, prefixes and paths: bounded, verbatim, one clear line.

Parameter files are written in ``tmp_path``; the URDF cache of the tests that damage it is a
folder of their own.
"""

from __future__ import annotations

import logging
import os
import re
import threading
import xml.etree.ElementTree as ET

import pytest
import yaml

from helpers import assert_close
from psm_model import ParameterSetError, load_model, load_parameter_set, render_urdf, urdf_path
from psm_model.cli.urdf import main as psm_urdf
from psm_model.description import urdf_directory

RBE501 = urdf_directory() / "params" / "rbe501.yaml"


def _rbe501() -> dict:
    return yaml.safe_load(RBE501.read_text())


def _write(tmp_path, text, name="p.yaml"):
    path = tmp_path / name
    path.write_text(text) if isinstance(text, str) else path.write_bytes(text)
    return path


def _error(path) -> str:
    with pytest.raises(ParameterSetError) as caught:
        load_parameter_set(path)
    message = str(caught.value)
    assert "\n" not in message, message
    return message


# --------------------------------------------------------------------------- bounded YAML
def _bomb(levels: int, width: int, use: str) -> str:
    lines = ["a0: &a0 [x" + ", x" * (width - 1) + "]"]
    for k in range(1, levels):
        lines.append(f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * width) + "]")
    lines.append(use.replace("LAST", f"*a{levels - 1}"))
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("use", ["name: LAST", "links: {yaw_link: {mass: 1.0, com: LAST}}"])
def test_an_alias_bomb_is_refused_while_it_is_composed(tmp_path, use):
    text = _bomb(9, 9, use)  # 9^9 = 387 million items from about 300 bytes
    assert len(text) < 3000
    message = _error(_write(tmp_path, text))
    assert re.fullmatch(rf"{re.escape(str(tmp_path / 'p.yaml'))}:\d+:\d+: more than 10,000 YAML nodes \(aliases "
                        r"counted as the nodes they repeat\), the limit for a parameter set", message), message


def test_a_small_alias_bomb_past_the_node_bound_is_refused(tmp_path):
    message = _error(_write(tmp_path, _bomb(4, 11, "name: LAST")))  # 11^4 = 14,641 scalars
    assert "more than 10,000 YAML nodes" in message


def test_a_few_aliases_as_yaml_dump_writes_them_are_accepted(tmp_path):
    data = _rbe501()
    shared = data["links"]["roll_link"]["inertia"]
    data["links"]["wrist_pitch_link"]["inertia"] = shared  # safe_dump writes an anchor and an alias
    text = yaml.safe_dump(data)
    assert "&id001" in text and "*id001" in text
    parameter_set = load_parameter_set(_write(tmp_path, text))
    assert_close(parameter_set.links["wrist_pitch_link"].inertia, parameter_set.links["roll_link"].inertia, atol=0,
                 what="aliased inertia")


def test_deep_nesting_is_refused(tmp_path):
    message = _error(_write(tmp_path, "name: " + "[" * 5000 + "]" * 5000 + "\n"))
    assert message.startswith(f"{tmp_path / 'p.yaml'}:1:") and "YAML nested more than 16 levels deep" in message


def test_a_long_scalar_is_refused_and_not_echoed_whole(tmp_path):
    message = _error(_write(tmp_path, "name: " + "9" * 100_000 + "\n"))
    assert message.startswith(f"{tmp_path / 'p.yaml'}:1:7: a value of 100,000 characters, more than 1,000: '999")
    assert len(message) < 300


def test_a_file_past_the_byte_limit_is_refused(tmp_path, monkeypatch):
    path = _write(tmp_path, RBE501.read_text())
    monkeypatch.setattr("psm_model.description.params.MAX_PARAMS_BYTES", 1000)
    size = path.stat().st_size
    assert _error(path) == f"{path}: {size:,} bytes, larger than 1,000, the limit for a parameter set"


def test_a_device_is_refused_without_reading_it():
    assert _error("/dev/zero") == ("/dev/zero: a character device, not a parameter set: give a file, a pipe or - "
                                   "for stdin")


# --------------------------------------------------------------------------- one line, file:line:col
def test_a_400_digit_integer_names_its_place(tmp_path):
    text = RBE501.read_text().replace("mass: 2.0", "mass: " + "9" * 400, 1)
    line = next(i for i, row in enumerate(text.splitlines(), 1) if "9" * 400 in row)
    message = _error(_write(tmp_path, text))
    assert message == f"{tmp_path / 'p.yaml'}:{line}:11: link 'insertion_link': mass is too large (400 digits)"


def test_a_non_utf8_file_names_the_byte(tmp_path):
    text = RBE501.read_bytes().replace(b"source: RBE501", b"source: RBE\xe9501", 1)
    line = text[:text.index(b"\xe9")].count(b"\n") + 1
    assert _error(_write(tmp_path, text)) == f"{tmp_path / 'p.yaml'}:{line}:12: not UTF-8 text (byte 0xe9)"


def test_mixed_int_and_text_keys_name_the_key(tmp_path):
    data = _rbe501()
    text = yaml.safe_dump(data).replace("  yaw_link:", "  1:\n    mass: 1.0\n  yaw_link:", 1)
    line = next(i for i, row in enumerate(text.splitlines(), 1) if row == "  1:")
    assert _error(_write(tmp_path, text)) == f"{tmp_path / 'p.yaml'}:{line}:3: a key must be text, got int '1'"


def test_a_duplicate_key_is_refused(tmp_path):
    text = RBE501.read_text().replace("    mass: 2.0", "    mass: 2.0\n    mass: 3.0", 1)
    assert re.fullmatch(rf"{re.escape(str(tmp_path / 'p.yaml'))}:\d+:5: duplicate key 'mass'",
                        _error(_write(tmp_path, text)))


@pytest.mark.parametrize("written,hint", [("1e300", "1.0e+300"), ("1e-5", "1.0e-5"), ("2.5e3", "2500.0")])
def test_the_exponent_hint_is_a_number_yaml_reads(tmp_path, written, hint):
    text = RBE501.read_text().replace("mass: 2.0", f"mass: {written}", 1)
    message = _error(_write(tmp_path, text))
    assert message.endswith(f"write e.g. {hint})"), message
    assert yaml.safe_load(f"x: {hint}")["x"] == float(written)  # the hint itself is read as a number


def test_bytes_for_params_say_what_to_pass():
    for call in (lambda: load_parameter_set(b"rbe501"), lambda: load_model(params=b"rbe501")):
        with pytest.raises(ParameterSetError) as caught:
            call()
        assert str(caught.value) == ("params must be a parameter-set name or the path of a YAML file (a str or a "
                                     "path), got bytes b'rbe501'")


def test_psm_urdf_reports_a_bomb_in_one_line(tmp_path, capsys):
    path = _write(tmp_path, _bomb(9, 9, "name: LAST"))
    assert psm_urdf(["--params", str(path), "-o", str(tmp_path / "psm.urdf")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"psm-urdf: error: {path}:") and "Traceback" not in err
    assert sorted(os.listdir(tmp_path)) == ["p.yaml"]


# --------------------------------------------------------------------------- xacro sees nothing of the caller's
def _names(text):
    root = ET.fromstring(text)
    return [e.get("name") for e in root.iter() if e.tag in ("link", "joint")]


@pytest.mark.parametrize("prefix", ["1e5", "true", "01", "+5", "1.50", "$(cwd)", "$(find_psm)", "${1+1}", "$$x"])
def test_the_prefix_comes_through_verbatim(prefix):
    plain = _names(render_urdf("full", params="rbe501"))
    assert _names(render_urdf("full", prefix=prefix, params="rbe501")) == [prefix + name for name in plain]


def test_a_numeric_looking_prefix_loads_and_moves_like_none(rng):
    plain = load_model("simplified", params="rbe501")
    prefixed = load_model("simplified", prefix="1e5", params="rbe501")
    assert list(prefixed.joint_names) == ["1e5" + name for name in plain.joint_names]
    q = plain.random_configuration(rng, size=5)
    assert_close(prefixed.forward_kinematics(q), plain.forward_kinematics(q), atol=1e-15, what="FK with prefix 1e5")


@pytest.mark.parametrize("folder", ["$(cwd)", "$(find psm_model)", "${1+1}"])
def test_a_params_path_with_substitutions_is_read_as_written(tmp_path, folder):
    (tmp_path / folder).mkdir()
    path = tmp_path / folder / "mine.yaml"
    path.write_bytes(RBE501.read_bytes())
    assert render_urdf("simplified", params=path) == render_urdf("simplified", params="rbe501")


def test_the_params_file_is_read_once(tmp_path, capsys):
    """A FIFO can be read once only: rendering from it works only if it is not read again."""
    fifo = tmp_path / "params.fifo"
    os.mkfifo(fifo)
    payload = RBE501.read_text().replace("mass: 2.0", "mass: 2.25", 1).encode()

    def feed():
        with open(fifo, "wb") as handle:
            handle.write(payload)

    writer = threading.Thread(target=feed, daemon=True)
    writer.start()
    out = tmp_path / "psm.urdf"
    assert psm_urdf(["--model", "simplified", "--params", str(fifo), "-o", str(out)]) == 0, capsys.readouterr().err
    writer.join(10)
    assert 'value="2.25"' in out.read_text()


# --------------------------------------------------------------------------- the cache is verified
@pytest.fixture
def own_cache(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv("PSM_MODEL_CACHE", str(folder))
    return folder


def test_a_truncated_cache_entry_is_rendered_anew(own_cache, caplog):
    good = render_urdf("simplified", tool="420006", params="rbe501")
    (entry,) = own_cache.iterdir()
    entry.write_text(good[: len(good) // 2])
    with caplog.at_level(logging.WARNING, logger="psm_model.description.render"):
        assert render_urdf("simplified", tool="420006", params="rbe501") == good
    assert any("does not match the content hash" in r.getMessage() for r in caplog.records)
    assert urdf_path("simplified", tool="420006", params="rbe501").read_text() == good
    assert len(list(own_cache.iterdir())) == 1


def test_an_edited_cache_entry_does_not_change_the_model(own_cache):
    good = render_urdf("simplified", params="rbe501")
    (entry,) = own_cache.iterdir()
    edited = good.replace('<mass value="2.0"/>', '<mass value="20.0"/>', 1)
    assert edited != good
    entry.write_text(edited)
    psm = load_model("simplified", params="rbe501")
    masses = [inertia.mass for inertia in psm.model.inertias]
    assert 20.0 not in masses and 2.0 in masses
    assert urdf_path("simplified", params="rbe501").read_text() == good


def test_a_temporary_folder_with_substitutions_does_not_reach_xacro(own_cache, tmp_path, monkeypatch):
    import tempfile

    odd = tmp_path / "$(cwd)"
    odd.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(odd))
    text = render_urdf("simplified", tool="420006", prefix="P_", params="rbe501")
    assert 'name="P_yaw_link"' in text and os.listdir(odd) == []
