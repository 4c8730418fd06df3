"""psm-view live mode, end to end: the console script in a subprocess, its page fetched over
HTTP, a websocket client (as a browser would connect) receiving the playback, and Ctrl-C
(SIGINT) shutting down both psm-view and its meshcat server child."""

from __future__ import annotations

import asyncio
import os
import re
import signal
import subprocess
import sys
import threading
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest
import tornado.websocket
import umsgpack
from helpers import assert_close

from psm_model.viewer import ArmGeometry
from psm_model.viewer.scene import ARM_PATH
from psm_model.viewer.timeline import interpolate_joints

from .support import sinusoidal_joints, write_joints

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc to find the server child")


class LiveView:
    """``psm-view JOINTS.csv`` running in a subprocess."""

    def __init__(self, joints: Path, *options: str):
        script = Path(sys.executable).with_name("psm-view")
        self.process = subprocess.Popen([str(script), str(joints), *options], stdout=subprocess.PIPE,
                                        stderr=subprocess.PIPE, text=True)
        self.url = self._first_line(timeout=60)

    def _first_line(self, timeout: float) -> str:
        lines: list[str] = []
        reader = threading.Thread(target=lambda: lines.append(self.process.stdout.readline()), daemon=True)
        reader.start()
        reader.join(timeout)
        if not lines or not lines[0]:
            self.process.kill()
            raise AssertionError(f"psm-view printed no URL: {self.process.communicate()[1][-2000:]}")
        return lines[0].strip()

    def children(self) -> list[int]:
        found = []
        for entry in os.listdir("/proc"):
            if entry.isdigit():
                try:
                    stat = Path(f"/proc/{entry}/stat").read_text()
                except OSError:
                    continue
                if int(stat.rsplit(")", 1)[1].split()[1]) == self.process.pid:
                    found.append(int(entry))
        return found

    def interrupt(self, timeout: float = 20.0) -> tuple[int, str, str]:
        self.process.send_signal(signal.SIGINT)
        out, err = self.process.communicate(timeout=timeout)
        return self.process.returncode, out, err


def _gone(pid: int, timeout: float = 10.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            return True
        if state == "Z":
            return True
        time.sleep(0.05)
    return False


def _listening_sockets(pid: int | None = None) -> set[tuple[str, int]]:
    """(address, port) of the listening TCP sockets of process ``pid`` (all processes: None),
    from /proc/net/tcp and tcp6 (IPv6 addresses stay in hex)."""
    inodes = None
    if pid is not None:
        inodes = set()
        for fd in Path(f"/proc/{pid}/fd").iterdir():
            try:
                target = os.readlink(fd)
            except OSError:
                continue
            if target.startswith("socket:["):
                inodes.add(target[8:-1])
    found = set()
    for table in ("tcp", "tcp6"):
        for line in Path(f"/proc/net/{table}").read_text().splitlines()[1:]:
            fields = line.split()
            address, hex_port = fields[1].split(":")
            if fields[3] != "0A" or (inodes is not None and fields[9] not in inodes):  # 0A: LISTEN
                continue
            if table == "tcp":
                address = ".".join(str(int(address[i:i + 2], 16)) for i in (6, 4, 2, 0))
            found.add((address, int(hex_port, 16)))
    return found


async def _receive(url: str, quiet: float = 1.5, limit: float = 30.0) -> list[dict]:
    """Connect like a browser and collect the commands until none come for ``quiet`` seconds."""
    connection = await tornado.websocket.websocket_connect(url)
    messages = []
    deadline = time.monotonic() + limit
    try:
        while time.monotonic() < deadline:
            try:
                message = await asyncio.wait_for(connection.read_message(), quiet)
            except asyncio.TimeoutError:
                break
            if message is None:
                break
            messages.append(umsgpack.unpackb(message))
    finally:
        connection.close()
    return messages


@pytest.fixture(scope="module")
def joints(tmp_path_factory, full_psm):
    """1.2 s of motion with yaw rising linearly (so a pose tells its time) and pitch swinging."""
    t, q = sinusoidal_joints(duration=1.2, rate=25.0)
    q[:, 0] = 0.1 + 0.5 * t
    return write_joints(tmp_path_factory.mktemp("live") / "joints.csv", t, q), t, q


def test_live_playback_and_clean_shutdown(joints, full_psm):
    path, t, q = joints
    view = LiveView(path, "--speed", "1.5")
    try:
        match = re.fullmatch(r"http://127\.0\.0\.1:(\d+)/static/", view.url)
        assert match, f"not a 127.0.0.1 URL: {view.url!r}"
        port = int(match.group(1))
        with urllib.request.urlopen(view.url, timeout=10) as response:
            assert response.status == 200
            assert "MeshCat" in response.read().decode()
        (server,) = view.children()
        sockets = _listening_sockets(server)
        assert ("127.0.0.1", port) in sockets
        assert len(sockets) == 2 and {address for address, _ in sockets} == {"127.0.0.1"}, \
            f"the server should listen on 127.0.0.1 only (web and ZeroMQ): {sockets}"
        commands = asyncio.run(_receive(f"ws://127.0.0.1:{port}/"))
    except BaseException:
        view.process.kill()
        raise
    code, out, err = view.interrupt()
    assert code == 130, err  # stopped by Ctrl-C: the policy's exit code, as every command
    assert "Traceback" not in err and err.splitlines()[-1] == "psm-view: interrupted", err
    assert out == ""  # nothing on stdout but the URL, read above
    assert _gone(server), f"the meshcat server (pid {server}) survived psm-view"
    assert not sockets & _listening_sockets(), "the server's ports are still open"

    arm = ArmGeometry(full_psm)
    names = [f"{ARM_PATH}/{s.name}" for s in arm.shapes]
    created = {c["path"] for c in commands if c["type"] == "set_object"}
    assert set(names) <= created, "the page did not get every shape"
    # the player sends each tick as one pose per shape, in shape order
    poses = [(c["path"], np.array(c["matrix"]).reshape(4, 4).T) for c in commands if c["type"] == "set_transform"
             and c["path"].startswith(ARM_PATH + "/")]
    first = next(k for k, (p, _) in enumerate(poses) if p == names[0])
    poses = poses[first:]
    ticks = [poses[k:k + len(names)] for k in range(0, len(poses) - len(names) + 1, len(names))]
    assert len(ticks) >= 5, f"only {len(ticks)} playback updates"
    yaw_axis_shape = names.index(f"{ARM_PATH}/yaw_link_0")
    reference = arm.meshcat_transforms(np.zeros(7))[yaw_axis_shape][:3, :3]
    times = []
    for tick in ticks:
        assert [p for p, _ in tick] == names
        rotation = tick[yaw_axis_shape][1][:3, :3] @ reference.T
        yaw = np.arccos(np.clip((np.trace(rotation) - 1) / 2, -1, 1))  # yaw > 0 throughout
        shown = (yaw - 0.1) / 0.5
        times.append(shown)
        expected = arm.meshcat_transforms(interpolate_joints(t, q, [shown])[0])
        assert_close(np.array([m for _, m in tick]), expected, 1e-6,
                     what=f"the poses of a tick, against the trajectory at t = {shown:.4f} s")
    assert np.all(np.diff(times) > 0), f"the trajectory time does not advance: {np.round(times, 3)}"
    assert_close(times[-1], t[-1], 1e-6, what="the playback ends at the last sample")


def test_ctrl_c_while_waiting_for_a_browser(joints):
    path, _, _ = joints
    view = LiveView(path)
    try:
        (server,) = view.children()
    except BaseException:
        view.process.kill()
        raise
    code, _, err = view.interrupt()
    assert code == 130 and "Traceback" not in err, err
    assert _gone(server), f"the meshcat server (pid {server}) survived psm-view"


def test_server_library_is_quiet_and_reports_a_dead_server(capfd):
    from psm_model.viewer import MeshcatServer, ViewerServerError

    with MeshcatServer() as server:
        assert server.web_url.startswith("http://127.0.0.1:")
        server.visualizer["/meshcat/box"].set_transform(np.eye(4))
        process = server.process
        process.kill()
        process.wait(10)
        with pytest.raises(ViewerServerError, match="exited"):
            server.visualizer["/meshcat/box"].set_transform(np.eye(4))
    assert process.poll() is not None
    captured = capfd.readouterr()
    assert captured.out == "" and captured.err == "", "the library printed"


def test_live_view_sends_the_dvrk_meshes(joints, full_psm):
    """The meshes (about 62,000 vertices) reach a browser whole through the live server."""
    from psm_model.description.meshes import MeshSource
    from psm_model.viewer.models import with_dvrk_meshes

    from .support import shared_meshes_or_skip

    meshes = shared_meshes_or_skip()
    path, _, _ = joints
    view = LiveView(path, "--meshes", str(meshes))
    try:
        port = int(re.fullmatch(r"http://127\.0\.0\.1:(\d+)/static/", view.url).group(1))
        commands = asyncio.run(_receive(f"ws://127.0.0.1:{port}/"))
    except BaseException:
        view.process.kill()
        raise
    code, _, err = view.interrupt()
    assert code == 130 and "Traceback" not in err, err
    arm = ArmGeometry(with_dvrk_meshes(full_psm, MeshSource(meshes)))
    objects = {c["path"]: c["object"] for c in commands if c["type"] == "set_object"}
    shown = 0
    for shape in arm.shapes:
        if shape.kind != "mesh":
            continue
        geometry = objects[f"{ARM_PATH}/{shape.name}"]["geometries"][0]
        position = np.frombuffer(geometry["data"]["attributes"]["position"]["array"].data, dtype=np.float32)
        assert_close(position.reshape(-1, 3), shape.part.vertices, 0.0, what=f"{shape.name} vertices")
        shown += len(shape.part.vertices)
    assert shown > 50_000
