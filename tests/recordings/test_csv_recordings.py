"""CSV recordings: ROS joint names, nanosecond stamps, degrees and millimetres, the dVRK's CSV
exports, gaps in psm-log, and the fast parser against the line-by-line one."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import assert_close, one_line

from psm_model.cli.id import main as psm_id
from psm_model.identification import check_parameter_set
from psm_model.cli.log import main as psm_log
from psm_model.io import _parse_table, read_joint_trajectory, read_table, write_csv
from psm_model.recordings.names import canonical_joint
from psm_model.cli._recording_options import RecordingOptions, load_logs
from recordings.bag_writer import JOINTS, TOPICS, log_slice
from recordings.log_files import HEADER, write_dvrk_export, write_log_csv

@pytest.fixture(scope="module")
def data():
    return log_slice(4.0)


def _tau(path):
    table = read_table(path, ("t",), allow_extra=True)
    return table.stack(table.header)


def test_ros_joint_names_give_the_same_efforts(data, tmp_path, capsys):
    plain = write_log_csv(tmp_path / "plain.csv", data)
    ros = write_log_csv(tmp_path / "ros.csv", data, names=[f"PSM1_outer_{j}" for j in JOINTS[:6]] + ["PSM1_jaw"])
    assert psm_id([str(ros), "-o", str(tmp_path / "tau_ros.csv")]) == 0, capsys.readouterr().err
    assert psm_id([str(plain), "-o", str(tmp_path / "tau.csv")]) == 0
    assert_close(_tau(tmp_path / "tau_ros.csv"), _tau(tmp_path / "tau.csv"), atol=0, what="efforts, ROS names")


@pytest.mark.parametrize("name, expected", [
    ("PSM1_outer_yaw", "yaw"), ("outer_wrist_pitch", "wrist_pitch"), ("/PSM2/insertion", "insertion"),
    ("one_outer_roll_joint", "roll"), ("outer_wrist_open_angle", "jaw"), ("psm3:wrist_yaw", "wrist_yaw"),
    ("PSM1_jaw", "jaw"), ("Pitch", "pitch"), ("PSM1_outer_pitch_2", None), ("effort", None),
])
def test_the_documented_joint_names(name, expected):
    assert canonical_joint(name) == expected


def test_a_nanosecond_t_is_read_as_nanoseconds_and_says_so(data, tmp_path, capsys, caplog):
    seconds = write_log_csv(tmp_path / "s.csv", data)
    ns = write_log_csv(tmp_path / "ns.csv", data, t=1.53e18 + np.round(data["t"] * 1e9))
    assert psm_id([str(ns), "-o", str(tmp_path / "tau_ns.csv")]) == 0
    assert f"{ns}: t read in nanoseconds: its median step 4.99" in caplog.text and "is 200 Hz" in caplog.text
    assert psm_id([str(seconds), "-o", str(tmp_path / "tau_s.csv")]) == 0
    ns_tau, s_tau = _tau(tmp_path / "tau_ns.csv"), _tau(tmp_path / "tau_s.csv")
    # t of 1.53e18 ns holds 256 ns steps as a double: the samples' times carry that error
    assert_close(ns_tau[:, 0] - ns_tau[0, 0], s_tau[:, 0], atol=1e-6, what="t in s")
    # (the accelerations differentiate the velocities over those times: 3e-3 relative at the edge)
    assert_close(ns_tau[:, 1:], s_tau[:, 1:], rtol=1e-2, atol=1e-3, what="efforts from ns stamps")
    # psm-identify reads the same log from both: the same metric within the 256 ns of the stamps
    (from_ns,), (from_s,) = load_logs(ns, RecordingOptions()), load_logs(seconds, RecordingOptions())
    assert_close(from_ns.t, from_s.t, atol=1e-6, what="log times [s]")
    assert_close(check_parameter_set("wpi2018", from_ns).table.relative,
                 check_parameter_set("wpi2018", from_s).table.relative, atol=1e-3, what="metric, ns vs s")


def test_degrees_are_refused_and_converted_with_degrees(data, tmp_path, capsys):
    q = data["q"].copy()
    revolute = [0, 1, 3, 4, 5, 6]
    q[:, revolute] = np.degrees(q[:, revolute])
    velocity = data["velocity"].copy()
    velocity[:, revolute] = np.degrees(velocity[:, revolute])
    path = write_log_csv(tmp_path / "deg.csv", dict(data, velocity=velocity), q=q)
    assert psm_id([str(path), "-o", str(tmp_path / "tau.csv")]) == 2
    line = one_line(capsys.readouterr().err)
    assert "look like degrees" in line and "give --degrees" in line, line
    assert not (tmp_path / "tau.csv").exists()
    assert psm_id([str(path), "-o", str(tmp_path / "tau.csv"), "--degrees"]) == 0
    assert psm_id([str(write_log_csv(tmp_path / "rad.csv", data)), "-o", str(tmp_path / "tau_rad.csv")]) == 0
    assert_close(_tau(tmp_path / "tau.csv"), _tau(tmp_path / "tau_rad.csv"), atol=1e-9, rtol=1e-9,
                 what="efforts from degrees, converted")


def test_small_degrees_far_outside_the_ranges_are_refused(tmp_path, capsys):
    t = np.arange(200) * 0.01
    q = np.zeros((200, 7))
    q[:, 1] = 5.0 * np.sin(t)  # pitch: +-5 (degrees): 5 times its 0.95 rad range, 0.087 rad when converted
    q[:, 2] = 0.1
    path = write_csv(tmp_path / "small.csv", ["t", *JOINTS], np.column_stack([t, q]))
    assert psm_id([str(path), "-o", str(tmp_path / "tau.csv")]) == 2
    assert "pitch lies 5 times beyond its range" in one_line(capsys.readouterr().err)


def test_millimetres_are_refused(data, tmp_path, capsys):
    q = data["q"].copy()
    q[:, 2] *= 1000
    path = write_log_csv(tmp_path / "mm.csv", data, q=q)
    assert psm_log([str(path), "-o", str(tmp_path / "o.csv")]) == 2
    line = one_line(capsys.readouterr().err)
    assert f"insertion reaches {q[:, 2].max():.4g} m, beyond 1 m" in line and "millimetres" in line, line


def test_ambiguous_time_unit_names_the_choices_and_time_unit_decides(data, tmp_path, capsys):
    n = 300
    t = np.arange(n) * 60.0  # 60 ms (16.7 Hz) or 60 us (16.7 kHz)
    path = write_csv(tmp_path / "amb.csv", ["timestamp", *JOINTS],
                     np.column_stack([t, np.tile(data["q"][:1], (n, 1))]))
    assert psm_log([str(path), "-o", str(tmp_path / "o.csv")]) == 2
    assert "give --time-unit ms|us" in one_line(capsys.readouterr().err)
    assert psm_log([str(path), "-o", str(tmp_path / "o.csv"), "--time-unit", "ms"]) == 0
    assert_close(_tau(tmp_path / "o.csv")[:, 0], np.arange(n) * 0.06, atol=1e-12, what="t in s")


def test_gaps_split_into_files_or_are_refused(data, tmp_path, capsys):
    t = data["t"].copy()
    t[400:] += 1.0  # a 1 s pause after 2 s
    path = write_log_csv(tmp_path / "gap.csv", data, t=t)
    out = tmp_path / "j.csv"
    assert psm_log([str(path), "-o", str(out)]) == 0, capsys.readouterr().err
    first, second = _tau(tmp_path / "j-1.csv"), _tau(tmp_path / "j-2.csv")
    assert len(first) == 400 and len(second) == 401 and not out.exists()
    assert_close(second[:, 1:8], data["q"][400:], atol=0, what="the second segment's positions")
    assert psm_log([str(path), "-o", str(tmp_path / "r.csv"), "--gaps", "refuse"]) == 2
    assert "a gap of 1.005 s (201 steps) at t = 1.995 s" in one_line(capsys.readouterr().err)
    assert psm_id([str(path), "--rate", "200", "-o", str(tmp_path / "tau.csv")]) == 2
    assert "choose one with --start/--end" in one_line(capsys.readouterr().err)
    assert psm_id([str(path), "--rate", "200", "--end", "1.9", "-o", str(tmp_path / "tau.csv")]) == 0


def test_a_dvrk_csv_export_gives_the_csv_it_came_from(data, tmp_path, capsys):
    export = write_dvrk_export(tmp_path / "export.csv", data)
    assert psm_log([str(export), "-o", str(tmp_path / "o.csv")]) == 0, capsys.readouterr().err
    assert "/PSM1/measured_js + /PSM1/jaw/measured_js" in capsys.readouterr().out
    table = read_table(tmp_path / "o.csv", ("t",), allow_extra=True)
    assert table.header == HEADER
    expected = np.column_stack([data["t"], data["q"], data["velocity"], data["effort"]])
    assert_close(table.stack(HEADER), expected, atol=1e-12, what="export -> CSV")


def test_a_wrong_topic_in_an_export_lists_the_topics(data, tmp_path, capsys):
    export = write_dvrk_export(tmp_path / "export.csv", data, names=False)
    assert psm_log([str(export), "--info", "--topic", "/PSM2/measured_js"]) == 2
    assert "topics: /PSM1/jaw/measured_js" in one_line(capsys.readouterr().err)


# --------------------------------------------------------------------------- the fast parser
def test_the_fast_parser_reads_what_the_line_parser_reads(tmp_path, rng):
    values = np.column_stack([np.arange(500) * 0.005, rng.normal(size=(500, 3)) * 10.0 ** rng.integers(-8, 8, (500, 3)),
                              np.round(rng.normal(size=(500, 2)), 3)])
    path = write_csv(tmp_path / "r.csv", ["t", "a", "b", "c", "d", "e"], values)
    text = path.read_text().replace(",", " , ", 50)  # spaces around some cells
    path.write_text(text)
    fast = read_table(path, ("t",), allow_extra=True)
    with open(path, "rb") as stream:
        slow = _parse_table(stream, str(path), path, ("t",), (), True, 10 ** 6)
    assert fast.header == slow.header and np.array_equal(fast.lines, slow.lines)
    for name in fast.header:
        assert np.array_equal(fast.columns[name], slow.columns[name]), name  # exact: both correctly rounded


@pytest.mark.parametrize("row, message", [
    ("0.02,0,0,0.1,0,0", "short row: 6 values, the header has 7"),
    ("0.02,0,0,0.1,0,0,0,0", "long row: 8 values, the header has 7"),
    ("0.02,0,0,nan,0,0,0", "column 'insertion': not finite: 'nan'"),
    ("0.02,0,0,1_0,0,0,0", "column 'insertion': not a number: '1_0'"),
    ("0.02,0,0,x,0,0,0", "column 'insertion': not a number: 'x'"),
])
def test_bad_rows_name_their_line_as_before(tmp_path, row, message):
    path = tmp_path / "bad.csv"
    path.write_text("t,yaw,pitch,insertion,roll,wrist_pitch,wrist_yaw\n0,0,0,0.1,0,0,0\n0.01,0,0,0.1,0,0,0\n"
                    f"{row}\n0.03,0,0,0.1,0,0,0\n")
    with pytest.raises(Exception) as caught:
        read_joint_trajectory(path)
    assert str(caught.value).startswith(f"{path}:4:") and message in str(caught.value), str(caught.value)


def test_rostopic_echo_p_output_reads_the_arm(data, tmp_path, capsys):
    """``rostopic echo -p /PSM1/measured_js``: %time and field.header.stamp in ns, field.nameK ..."""
    stamps = 1_530_000_000_000_000_000 + np.round(data["t"] * 1e9).astype(np.int64)
    names = TOPICS[1][2]  # dVRK 1.x names
    header = ["%time", "field.header.seq", "field.header.stamp", "field.header.frame_id"]
    header += [f"field.name{k}" for k in range(6)]
    header += [f"field.{kind}{k}" for kind in ("position", "velocity", "effort") for k in range(6)]
    rows = [",".join(header)]
    for k, stamp in enumerate(stamps):
        cells = [str(stamp + 700_000), str(k), str(stamp), "", *names]
        cells += ["%.17g" % v for kind in ("q", "velocity", "effort") for v in data[kind][k, :6]]
        rows.append(",".join(cells))
    path = tmp_path / "echo.csv"
    path.write_text("\n".join(rows) + "\n")
    assert psm_log([str(path), "-o", str(tmp_path / "o.csv")]) == 0, capsys.readouterr().err
    table = read_table(tmp_path / "o.csv", ("t",), allow_extra=True)
    arm = ["t", *JOINTS[:6], *(f"{j}_vel" for j in JOINTS[:6]), *(f"{j}_effort" for j in JOINTS[:6])]
    assert table.header == arm  # one topic: no jaw
    expected = np.column_stack([data["t"], data["q"][:, :6], data["velocity"][:, :6], data["effort"][:, :6]])
    assert_close(table.stack(arm), expected, atol=1e-12, what="rostopic -p -> CSV (header stamps)")


def test_a_gap_gives_identification_two_logs_and_check_refuses_it(tmp_path, capsys):
    data = log_slice(8.0)
    t = data["t"].copy()
    t[800:] += 2.0  # a 2 s pause after 4 s: two stretches of 800 and 801 samples
    path = write_log_csv(tmp_path / "gap.csv", data, t=t)
    first, second = load_logs(path, RecordingOptions())
    assert (len(first), len(second)) == (800, 801)
    assert_close(second.q, data["q"][800:], atol=0, what="the second log's positions")
    assert_close(second.t - second.t[0], data["t"][800:] - data["t"][800], atol=1e-12, what="its times")
    assert psm_log([str(path), "--info"]) == 0
    assert "segment 2: t = 6 .. 10 s, 801 samples at 200 Hz" in capsys.readouterr().out
    from psm_model.cli.identify import main as psm_identify

    assert psm_identify(["check", "wpi2018", str(path)]) == 2
    assert "psm-identify check takes one stretch of samples, and the recording has 2 (a gap of 2.005 s at t = 3.995 s)" \
        in capsys.readouterr().err


def test_a_resampled_velocity_beyond_the_bound_is_refused(tmp_path):
    """Every recorded velocity is within recordings.bounds.MAX_VELOCITY (1e3), but a four-point
    Lagrange midpoint between two samples at 999 with zeros either side is 999 * 18 / 16 = 1124
    (the weights -1/16, 9/16, 9/16, -1/16): the grid is checked after resampling."""
    from psm_model.cli._recording_options import load_trajectory
    from psm_model.errors import InputFileError

    n = 40
    t = np.arange(n) * 0.01
    velocity = np.zeros((n, 7))
    velocity[5:7, 0] = 999.0
    path = write_csv(tmp_path / "fast.csv", HEADER, np.column_stack([t, np.zeros((n, 7)), velocity, np.zeros((n, 7))]))
    recorded = load_trajectory(path, RecordingOptions(start=0.0))
    assert_close(np.abs(recorded.velocity).max(), 999.0, atol=0, what="the recorded peak, kept as it is")
    with pytest.raises(InputFileError, match=r"the velocity of yaw is 1\.12e\+03, beyond 1000"):
        load_trajectory(path, RecordingOptions(rate=200.0))
