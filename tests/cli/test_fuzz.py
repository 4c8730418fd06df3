"""A seeded, time-bounded fuzz test: malformed CSV and YAML inputs to every command
(psm-id, psm-ik, psm-urdf, psm-mjcf, psm-view --html, psm-identify check and export, psm-log,
psm-wrench estimate).

Each case starts from a valid input (a joints CSV, a targets CSV or the rbe501 parameter set),
breaks it with one or two mutations that always make it invalid (a cell that is not a finite
number, a value past the physical bounds, a short or long row, bytes that are not UTF-8, a
missing, unknown or duplicate column, time running backwards, no data, garbage; for YAML also a
broken syntax, an alias bomb, deep nesting, a non-text, duplicate or misspelt key, a control
character (raw, or made by a YAML escape in the name), a missing link, an unphysical inertia, a
mass or length past its bound, a YAML 1.1 number that reads as another value), and runs a
command on it in-process. Every case must exit 2 with one line on stderr, no traceback,
nothing on stdout, and no file created or changed in its folder.

The seed is fixed; a failure message names the case (command, mutations) to replay it.
At most ``CASES`` cases run, and no new case starts after ``BUDGET_S`` seconds.
"""

from __future__ import annotations

import os
import time

import numpy as np
import pytest
import yaml

from psm_model.cli.id import main as psm_id
from psm_model.cli.identify import main as psm_identify
from psm_model.cli.ik import main as psm_ik
from psm_model.cli.log import main as psm_log
from psm_model.cli.mjcf import main as psm_mjcf
from psm_model.cli.urdf import main as psm_urdf
from psm_model.cli.view import main as psm_view
from psm_model.cli.wrench import main as psm_wrench
from psm_model.description import urdf_directory
from psm_model.constants import PSM_JOINTS
from psm_model.io import format_rows

SEED = 20261215
CASES = 420
BUDGET_S = 40.0
RBE501 = (urdf_directory() / "params" / "rbe501.yaml").read_text()

#: Cell texts that are never a finite number for ``float()`` (after stripping).
NOT_NUMBERS = ["abc", "1_0", "nan", "inf", "-inf", "1e999", "0x10", "", " ", "\x00", "1.2.3", "--1", "1e", "e5",
               "9" * 400 + "e999", "\x1b[31m", "\u2028", "'1'", "\"2\"", "1 2"]


def _joints_csv(rng) -> str:
    n = int(rng.integers(2, 30))
    t = np.cumsum(rng.uniform(0.01, 0.2, n))
    q = np.zeros((n, 7))
    q[:, 2] = 0.12
    q[:, 0] = 0.3 * np.sin(t)
    return format_rows(("t",) + PSM_JOINTS, np.column_stack([t, q]))


def _log_csv(rng) -> str:
    """A joint log as psm-identify reads it: uniform t at 200 Hz, joints, rates and efforts."""
    n = int(rng.integers(650, 700))
    t = np.arange(n) * 0.005
    q = np.zeros((n, 7))
    q[:, 2] = 0.12
    q[:, 0] = 0.3 * np.sin(t)
    v = np.zeros_like(q)
    v[:, 0] = 0.3 * np.cos(t)
    effort = rng.normal(scale=0.1, size=q.shape)
    header = ("t",) + PSM_JOINTS + tuple(f"{j}_vel" for j in PSM_JOINTS) + tuple(f"{j}_effort" for j in PSM_JOINTS)
    return format_rows(header, np.column_stack([t, q, v, effort]))


def _targets_csv(rng) -> str:
    n = int(rng.integers(2, 30))
    t = np.cumsum(rng.uniform(0.01, 0.2, n))
    p = np.column_stack([0.01 * np.sin(t), 0.01 * np.cos(t), np.full(n, -0.12)])
    if rng.random() < 0.5:
        return format_rows(("t", "x", "y", "z"), np.column_stack([t, p]))
    return format_rows(("t", "x", "y", "z", "qx", "qy", "qz", "qw"),
                       np.column_stack([t, p, np.zeros((n, 3)), np.ones(n)]))


# --------------------------------------------------------------------------- CSV mutations
def _rows(text):
    return [line.split(",") for line in text.splitlines()]


def _join(rows):
    return "\n".join(",".join(r) for r in rows) + "\n"


def csv_bad_cell(text, rng):
    rows = _rows(text)
    r, c = int(rng.integers(1, len(rows))), int(rng.integers(0, len(rows[0])))
    rows[r][c] = str(rng.choice(NOT_NUMBERS)).replace(",", ";").replace("\n", "")
    return _join(rows)


def csv_huge_value(text, rng):
    """A cell past the physical bound of every joint log (a position or effort of 1e300, or 1e5)."""
    rows = _rows(text)
    r, c = int(rng.integers(1, len(rows))), int(rng.integers(1, len(rows[0])))
    rows[r][c] = str(rng.choice(["1e300", "-1e300", "1e5"]))
    return _join(rows)


def csv_short_row(text, rng):
    rows = _rows(text)
    r = int(rng.integers(1, len(rows)))
    del rows[r][int(rng.integers(0, len(rows[r])))]
    return _join(rows)


def csv_long_row(text, rng):
    rows = _rows(text)
    rows[int(rng.integers(1, len(rows)))].append("0")
    return _join(rows)


def csv_not_utf8(text, rng):
    data = text.encode()
    k = int(rng.integers(0, len(data)))
    return data[:k] + bytes(rng.choice([b"\xff", b"\xc3", b"\xe9", b"\x80\x80", b"\xed\xa0\x80"])) + data[k:]


def csv_bad_header(text, rng):
    rows = _rows(text)
    c = int(rng.integers(0, 4))  # t or a position/joint column, always required
    original = rows[0][c]
    rows[0][c] = str(rng.choice(["T", "time", "", "x y", "q1", "yaw ", "\u00e9", "t" * 5000]))
    if rows[0][c].strip() == original:  # the reader strips names: " yaw" is still yaw
        rows[0][c] = "bogus"
    return _join(rows)


def csv_duplicate_column(text, rng):
    rows = _rows(text)
    c = int(rng.integers(1, len(rows[0])))
    rows[0][c] = rows[0][0]
    return _join(rows)


def csv_time_backwards(text, rng):
    rows = _rows(text)
    r = int(rng.integers(2, len(rows)))
    rows[r][0], rows[r - 1][0] = rows[r - 1][0], rows[r][0]
    return _join(rows)


def csv_no_data(text, rng):
    return rng.choice([text.splitlines()[0] + "\n", "", "\n\n# only a comment\n"])


def csv_garbage(text, rng):
    return bytes(rng.integers(0, 256, int(rng.integers(1, 400)), dtype=np.uint8)) + b"\xff\n"


def csv_wrong_separator(text, rng):
    return text.replace(",", rng.choice([";", "\t", " "]))


TERMINAL = {csv_not_utf8, csv_no_data, csv_garbage, csv_wrong_separator}
CSV_MUTATIONS = [csv_bad_cell, csv_short_row, csv_long_row, csv_not_utf8, csv_bad_header, csv_duplicate_column,
                 csv_time_backwards, csv_no_data, csv_garbage, csv_wrong_separator, csv_huge_value]


# --------------------------------------------------------------------------- YAML mutations
def yaml_bad_number(text, rng):
    fields = ["mass: 5.0", "mass: 2.0", "ixx: 0.002458", "izz: 0.00015", "mass: 1.0"]
    field = str(rng.choice([f for f in fields if f in text]))
    key = field.split(":")[0]
    bad = str(rng.choice(["abc", "1e5", ".nan", ".inf", "-.inf", "[1.0]", "{a: 1}", "true", "null", "'3.0'",
                          "9" * 400, "0x1p3", "!!binary aGk="]))
    if key == "mass":
        bad = str(rng.choice([bad, "-1.0", "0.0"]))
    return text.replace(field, f"{key}: {bad}", 1)


def yaml_missing_link(text, rng):
    data = yaml.safe_load(text)
    del data["links"][str(rng.choice(list(data["links"])))]
    return yaml.safe_dump(data)


def yaml_bomb(text, rng):
    width = int(rng.integers(8, 12))
    lines = ["a0: &a0 [" + ", ".join(["lol"] * width) + "]"]
    for k in range(1, 9):
        lines.append(f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * width) + "]")
    use = str(rng.choice(["name: *a8", "source: *a8"]))
    return "\n".join(lines) + "\n" + use + "\n" + text.replace("name: rbe501", "", 1).replace("source:", "src:", 1)


def yaml_not_utf8(text, rng):
    data = text.encode()
    k = int(rng.integers(0, len(data)))
    return data[:k] + b"\xff\xfe" + data[k:]


def yaml_syntax(text, rng):
    broken = str(rng.choice(["links: {", "\tmass: 1.0", "links:\n  - [", "  yaw_link: : :", "%YAML 9.9\n---",
                             "!!python/object:os.system {}", "*undefined", "key: 'unterminated"]))
    lines = text.splitlines()
    k = int(rng.integers(0, len(lines)))
    return "\n".join(lines[:k] + [broken] + lines[k:]) + "\n"


def yaml_non_text_key(text, rng):
    key = str(rng.choice(["1", "2.5", "true", "null", "[a, b]"]))
    return text.replace("links:\n", f"links:\n  {key}: {{mass: 1.0}}\n", 1)


def yaml_duplicate_key(text, rng):
    return text.replace("    mass: 2.0", "    mass: 2.0\n    mass: 2.0", 1)


def yaml_deep(text, rng):
    depth = int(rng.integers(20, 3000))
    return "name: " + "[" * depth + "]" * depth + "\n" + text.replace("name: rbe501", "", 1)


def yaml_top_level(text, rng):
    return str(rng.choice(["- a\n- b\n", "just text\n", "42\n", "", "~\n", "links: [1, 2]\n"]))


def yaml_unphysical(text, rng):
    return text.replace("ixx: 0.002458", str(rng.choice(["ixx: -1.0", "ixx: 0.0", "ixx: 100.0"])), 1)


def yaml_misspelt_key(text, rng):
    """A top-level or provenance key misspelt (``linkz``, ``actuations``, ``identification.modle``)."""
    choice = str(rng.choice(["linkz", "Links", "actuations", "identification", "sorce"]))
    if choice == "identification":
        return text + "identification: {modle: simplified}\n"
    if choice in ("linkz", "Links"):
        return text.replace("links:", f"{choice}:", 1)
    return text + f"{choice}: {{}}\n"


def yaml_control_character(text, rng):
    k = int(rng.integers(0, len(text)))
    characters = ["\x00", "\x07", "\x1b", "\x7f", "\x0b"]  # indexed: numpy's choice would drop a NUL
    return text[:k] + characters[int(rng.integers(0, len(characters)))] + text[k:]


def yaml_out_of_bounds(text, rng):
    """A value past the physical bounds a parameter file shares with the gravity files (grams, millimetres)."""
    old, new = [("mass: 5.0", "mass: 5000.0"), ("com: [0.0, 0.0, 0.0]", "com: [0.0, 0.0, 215.9]"),
                ("ixx: 0.002458, iyy: 0.002458, izz: 0.00015", "ixx: 2458.0, iyy: 2458.0, izz: 150.0")][
        int(rng.integers(0, 3))]
    return text.replace(old, new, 1)


def yaml_yaml11_number(text, rng):
    """A number YAML 1.1 reads as another value than it shows (base 60, octal, hexadecimal, grouped)."""
    return text.replace("mass: 5.0", "mass: " + str(rng.choice(["1:30", "010", "0x10", "0b11", "1_000"])), 1)


def yaml_escaped_control_name(text, rng):
    """A name whose YAML escapes make control characters (they would reach the terminal)."""
    escape = str(rng.choice(["\\e[31m", "\\x00", "\\a", "\\x1b]0;title\\x07"]))
    return text.replace("name: rbe501", f'name: "rb{escape}501"', 1)


YAML_MUTATIONS = [yaml_out_of_bounds, yaml_yaml11_number, yaml_escaped_control_name,
                  yaml_bad_number, yaml_missing_link, yaml_bomb, yaml_not_utf8, yaml_syntax, yaml_non_text_key,
                  yaml_duplicate_key, yaml_deep, yaml_top_level, yaml_unphysical, yaml_misspelt_key,
                  yaml_control_character]


# --------------------------------------------------------------------------- the commands
def _case_csv(kind, rng):
    text = {"joints": _joints_csv, "targets": _targets_csv, "log": _log_csv}[kind](rng)
    # a target 1e5 m away is a valid (unreachable) request, not a malformed file
    pool = [m for m in CSV_MUTATIONS if not (kind == "targets" and m is csv_huge_value)]
    chosen = [pool[i] for i in rng.choice(len(pool), size=int(rng.integers(1, 3)), replace=False)]
    if csv_short_row in chosen and csv_long_row in chosen:  # on one row they would cancel out
        chosen.remove(csv_long_row)
    chosen.sort(key=lambda m: m in TERMINAL)  # a mutation after which rows are gone comes last
    data = text
    applied = []
    for mutation in chosen:
        data = mutation(data, rng)
        applied.append(mutation.__name__)
        if mutation in TERMINAL:
            break
    return data, applied


def _case_yaml(rng):
    mutation = YAML_MUTATIONS[int(rng.integers(0, len(YAML_MUTATIONS)))]
    return mutation(RBE501, rng), [mutation.__name__]


def _commands(folder, rng):
    """One (name, main, argv, input name, input bytes/text, mutation names) case for each command kind."""
    cases = []
    data, names = _case_csv("joints", rng)
    cases.append(("psm-id", psm_id, ["in.csv", "-o", "tau.csv", "--plot", "tau.png"], "in.csv", data, names))
    data, names = _case_yaml(rng)
    good = _joints_csv(rng)
    cases.append(("psm-id --params", psm_id, ["good.csv", "--params", "p.yaml", "-o", "tau.csv"], "p.yaml", data,
                  names + [("good.csv", good)]))
    data, names = _case_csv("targets", rng)
    cases.append(("psm-ik", psm_ik, ["./in.csv", "-o", "j.csv", "--plot", "j.png"], "in.csv", data, names))
    data, names = _case_yaml(rng)
    cases.append(("psm-urdf", psm_urdf, ["--params", "p.yaml", "-o", "psm.urdf"], "p.yaml", data, names))
    data, names = _case_yaml(rng)
    cases.append(("psm-mjcf", psm_mjcf, ["--params", "p.yaml", "-o", "psm.xml"], "p.yaml", data, names))
    data, names = _case_csv("joints", rng)
    cases.append(("psm-view --html", psm_view, ["in.csv", "--html", "a.html"], "in.csv", data, names))
    data, names = _case_csv("log", rng)
    cases.append(("psm-identify check", psm_identify, ["check", "rbe501", "in.csv", "--plot", "p.png"], "in.csv",
                  data, names))
    data, names = _case_yaml(rng)
    cases.append(("psm-identify check --params", psm_identify, ["check", "p.yaml", "good.csv"], "p.yaml", data,
                  names + [("good.csv", _log_csv(rng))]))
    data, names = _case_csv("joints", rng)
    cases.append(("psm-log", psm_log, ["in.csv", "-o", "out.csv"], "in.csv", data, names))
    data, names = _case_csv("log", rng)
    cases.append(("psm-wrench estimate", psm_wrench, ["estimate", "in.csv", "-o", "w.csv"], "in.csv", data, names))
    data, names = _case_yaml(rng)
    cases.append(("psm-identify export", psm_identify, ["export", "p.yaml", "--saw-gc", "-o", "gc.json"], "p.yaml",
                  data, names))
    data, names = _case_csv("targets", rng)
    cases.append(("psm-view --targets", psm_view, ["good.csv", "--targets", "in.csv", "--html", "a.html"], "in.csv",
                  data, names + [("good.csv", _joints_csv(rng))]))
    return cases


def _snapshot(folder):
    result = {}
    for name in sorted(os.listdir(folder)):
        with open(os.path.join(folder, name), "rb") as handle:
            result[name] = handle.read()
    return result


def test_malformed_inputs_exit_2_with_one_line_and_change_nothing(tmp_path, capsys, monkeypatch):
    rng = np.random.default_rng(SEED)
    started = time.monotonic()
    done = 0
    seen = set()
    while done < CASES and time.monotonic() - started < BUDGET_S:
        for label, main, argv, input_name, data, names in _commands(tmp_path, rng):
            folder = tmp_path / f"case{done:03d}"
            folder.mkdir()
            extra = [n for n in names if isinstance(n, tuple)]
            names = [n for n in names if not isinstance(n, tuple)]
            for name, text in extra:
                (folder / name).write_text(text)
            payload = data if isinstance(data, bytes) else data.encode("utf-8", "surrogateescape")
            (folder / input_name).write_bytes(payload)
            before = _snapshot(folder)
            monkeypatch.chdir(folder)
            try:
                code = main(argv)
            except SystemExit as stop:
                code = stop.code
            out, err = capsys.readouterr()
            case = f"case {done} ({label}, {'+'.join(names)}): input {payload[:200]!r}"
            assert code == 2, f"{case}: exit {code}, stderr {err!r}"
            assert err.count("\n") == 1 and err.endswith("\n"), f"{case}: stderr {err!r}"
            assert err.startswith(label.split()[0] + ": error: "), f"{case}: stderr {err!r}"
            assert "Traceback" not in err and "\x1b" not in err and "\r" not in err, f"{case}: stderr {err!r}"
            assert len(err) < 1000, f"{case}: stderr of {len(err)} characters"
            assert out == "", f"{case}: stdout {out[:200]!r}"
            assert _snapshot(folder) == before, f"{case}: files changed"
            seen.update(names)
            done += 1
    assert done >= 30, f"only {done} cases ran in {BUDGET_S} s"
    every = {m.__name__ for m in CSV_MUTATIONS + YAML_MUTATIONS}
    if done >= CASES:
        assert seen == every, f"mutations never tried: {sorted(every - seen)}"


@pytest.mark.parametrize("mutation", CSV_MUTATIONS, ids=lambda m: m.__name__)
def test_every_csv_mutation_is_refused_by_the_reader(tmp_path, mutation):
    """Each mutation alone breaks a joints CSV (so the fuzz cases are malformed by design)."""
    from psm_model.errors import InputFileError
    from psm_model.io import read_joint_trajectory

    from psm_model.recordings import read_recording

    # the physical bounds are the recordings layer's (every command reads through it), the rest the parser's
    read = read_recording if mutation is csv_huge_value else read_joint_trajectory
    rng = np.random.default_rng(SEED)
    for k in range(20):
        data = mutation(_joints_csv(rng), rng)
        path = tmp_path / f"in{k}.csv"
        path.write_bytes(data if isinstance(data, bytes) else data.encode("utf-8", "surrogateescape"))
        with pytest.raises(InputFileError):
            read(path)


@pytest.mark.parametrize("mutation", YAML_MUTATIONS, ids=lambda m: m.__name__)
def test_every_yaml_mutation_is_refused_by_the_loader(tmp_path, mutation):
    """Each YAML mutation breaks the rbe501 set (so the fuzz cases are malformed by design)."""
    from psm_model import ParameterSetError, load_parameter_set

    rng = np.random.default_rng(SEED)
    for k in range(6):
        data = mutation(RBE501, rng)
        path = tmp_path / f"p{k}.yaml"
        path.write_bytes(data if isinstance(data, bytes) else data.encode())
        with pytest.raises(ParameterSetError):
            load_parameter_set(path)
