"""The live meshcat server trusts nothing but this machine: its working folder, other sites, garbage.

Each test starts the real server (psm_model.viewer.MeshcatServer) and talks to it over HTTP,
websockets and ZeroMQ as a hostile page or local process would.
"""

from __future__ import annotations

import asyncio
import http.client
import re

import numpy as np
import pytest
import tornado.httpclient
import tornado.websocket
import zmq

from psm_model.viewer import MeshcatServer


def _port(server) -> int:
    return int(re.fullmatch(r"http://127\.0\.0\.1:(\d+)/static/", server.web_url).group(1))


def _get(port: int, host: str) -> int:
    connection = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    try:
        connection.request("GET", "/static/", headers={"Host": host})
        return connection.getresponse().status
    finally:
        connection.close()


def test_modules_in_the_working_folder_are_not_imported(tmp_path, monkeypatch):
    marker = tmp_path / "ran"
    for name in ("zmq", "tornado", "meshcat", "umsgpack", "psm_model"):
        (tmp_path / f"{name}.py").write_text(f"open({str(marker)!r}, 'a').write('{name}\\n')\n"
                                             "raise SystemExit('imported from the working folder')\n")
    monkeypatch.chdir(tmp_path)
    with MeshcatServer() as server:
        assert _get(_port(server), f"127.0.0.1:{_port(server)}") == 200
    assert not marker.exists(), marker.read_text()


@pytest.fixture(scope="module")
def server():
    with MeshcatServer() as running:
        running.visualizer["/meshcat/box"].set_transform(np.eye(4))
        yield running


@pytest.mark.parametrize("host", ["attacker.example:7000", "attacker.example", "127.0.0.1.attacker.example",
                                  "localhost.attacker.example:80", "127.0.0.1:notaport", ""])
def test_a_request_naming_another_host_is_refused(server, host):
    assert _get(_port(server), host) == 403


@pytest.mark.parametrize("host", ["127.0.0.1:{port}", "localhost:{port}", "127.0.0.1"])
def test_a_request_naming_this_machine_is_served(server, host):
    assert _get(_port(server), host.format(port=_port(server))) == 200


async def _websocket(port: int, origin: str | None, host: str | None = None):
    headers = {}
    if origin is not None:
        headers["Origin"] = origin
    if host is not None:
        headers["Host"] = host
    request = tornado.httpclient.HTTPRequest(f"ws://127.0.0.1:{port}/", headers=headers)
    connection = await tornado.websocket.websocket_connect(request)
    message = await asyncio.wait_for(connection.read_message(), 10)
    connection.close()
    return message


@pytest.mark.parametrize("origin", ["http://attacker.example", "http://127.0.0.1.attacker.example:7000", "null",
                                    "file://"])
def test_a_websocket_from_another_origin_is_refused(server, origin):
    with pytest.raises(tornado.httpclient.HTTPClientError, match="403"):
        asyncio.run(_websocket(_port(server), origin))


def test_a_websocket_through_another_host_name_is_refused(server):
    with pytest.raises(tornado.httpclient.HTTPClientError, match="403"):
        asyncio.run(_websocket(_port(server), None, host="attacker.example"))


def test_a_page_of_this_server_gets_the_scene(server):
    port = _port(server)
    assert asyncio.run(_websocket(port, f"http://127.0.0.1:{port}")) is not None  # the box's command


@pytest.mark.parametrize("frames", [[b"\xff\xfe"], [b"set_transform"], [b"set_transform", b"/a", b"b", b"c"],
                                    [b"set_object", b"\xff", b"x"]])
def test_a_malformed_zeromq_request_gets_an_error_and_the_server_goes_on(server, frames):
    context = zmq.Context.instance()
    socket = context.socket(zmq.REQ)
    socket.setsockopt(zmq.LINGER, 0)
    socket.setsockopt(zmq.RCVTIMEO, 10_000)
    try:
        socket.connect(server.zmq_url)
        socket.send_multipart(frames)
        assert socket.recv().startswith(b"error")
    finally:
        socket.close()
    server.visualizer["/meshcat/box"].set_transform(np.eye(4))  # still answering the owner
    assert _get(_port(server), f"127.0.0.1:{_port(server)}") == 200


@pytest.mark.parametrize("origin", ["http://127.0.0.1:{other}", "http://localhost:{other}", "http://[::1]:{other}",
                                    "http://127.0.0.1", "https://localhost", "http://127.0.0.1:notaport"])
def test_a_websocket_from_a_page_on_another_local_port_is_refused(server, origin):
    port = _port(server)
    with pytest.raises(tornado.httpclient.HTTPClientError, match="403"):
        asyncio.run(_websocket(port, origin.format(other=port + 1)))


@pytest.mark.parametrize("origin", ["http://localhost:{port}", "http://[::1]:{port}", "https://127.0.0.1:{port}"])
def test_a_page_of_this_server_under_another_local_name_gets_the_scene(server, origin):
    port = _port(server)
    assert asyncio.run(_websocket(port, origin.format(port=port))) is not None


def test_a_request_naming_another_local_port_is_refused(server):
    port = _port(server)
    assert _get(port, f"127.0.0.1:{port + 1}") == 403
    assert _get(port, f"localhost:{port}") == 200
