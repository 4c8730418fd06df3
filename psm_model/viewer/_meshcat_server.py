"""meshcat's websocket server bound to one host (default 127.0.0.1); a program of its own.

meshcat's own ``meshcat-server`` binds its ZeroMQ socket to 127.0.0.1 but its web server to
every interface. This program runs the same bridge with the web server bound to ``--host`` too,
prints ``zmq_url=...`` and ``web_url=...`` on stdout (its interface: that is why it prints), and
exits when its standard input closes (so the server never outlives the process that started
it) or on SIGTERM / SIGINT.

:class:`psm_model.viewer.server.MeshcatServer` runs it as
``python -u -m psm_model.viewer._meshcat_server --host 127.0.0.1``.
"""

import argparse
import signal
import sys
import threading
from urllib.parse import urlsplit

import tornado.ioloop
import tornado.web
import tornado.websocket
import zmq
from meshcat.servers import zmqserver
from meshcat.servers.zmqserver import ZMQWebSocketBridge

#: The host names a request may name (its Host header) and a websocket page may come from (its
#: Origin): this machine only, and on this server's own port. Anything else is a page of another
#: site reaching the server through the browser (DNS rebinding), or of another local server (a
#: page on 127.0.0.1:7001 while this one serves 7000), refused with 403.
LOCAL_HOSTS = frozenset({"127.0.0.1", "localhost", "::1", "[::1]"})
#: A websocket client that lets this much of the scene pile up unread [bytes] is dropped.
MAX_UNREAD_BYTES = 64 * 1024 * 1024


def is_local_host(host_header: str | None, port: int | None = None) -> bool:
    """Whether a ``Host`` header (``name[:port]``) names this machine (on ``port``, if it names one)."""
    if not host_header:
        return False
    parsed = urlsplit(f"//{host_header}")
    try:
        named = parsed.port  # a malformed port is not local
    except ValueError:
        return False
    if port is not None and named is not None and named != port:
        return False
    return (parsed.hostname or "") in LOCAL_HOSTS


def is_local_origin(origin: str | None, port: int | None = None) -> bool:
    """Whether a websocket ``Origin`` (``http://name[:port]``) is a page served from this machine,
    by the server on ``port`` when given (an Origin without a port: 80 for http, 443 for https)."""
    if not origin:
        return False
    parsed = urlsplit(origin)
    try:
        named = parsed.port
    except ValueError:
        return False
    if parsed.scheme not in ("http", "https") or (parsed.hostname or "") not in LOCAL_HOSTS:
        return False
    return port is None or (named if named is not None else {"http": 80, "https": 443}[parsed.scheme]) == port


class _LocalOnly:
    """Mixed into both handlers: a request whose Host is not this machine gets 403 and no data."""

    def prepare(self):
        if not is_local_host(self.request.host, self.application.settings.get("own_port")):
            raise tornado.web.HTTPError(403)


class LocalStaticHandler(_LocalOnly, zmqserver.StaticFileHandlerNoCache):
    pass


class LocalWebSocketHandler(_LocalOnly, zmqserver.WebSocketHandler):
    def check_origin(self, origin: str) -> bool:
        return is_local_origin(origin, self.application.settings.get("own_port"))

    def on_message(self, message):  # a page's message other than a captured image: ignored
        try:
            super().on_message(message)
        except Exception:  # a client's garbage must not stop the server
            pass


class LocalBridge(ZMQWebSocketBridge):
    """meshcat's bridge on ``host`` only, refusing other sites, garbage and clients that never read."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.app.settings["own_port"] = self.fileserver_port  # the one port its pages come from

    def make_app(self):
        app = tornado.web.Application([
            (r"/static/(.*)", LocalStaticHandler, {"path": zmqserver.VIEWER_ROOT,
                                                   "default_filename": zmqserver.VIEWER_HTML}),
            (r"/", LocalWebSocketHandler, {"bridge": self}),
        ])
        listen = app.listen
        host = self.host

        def listen_on_host(port, **options):
            options.setdefault("address", host)
            return listen(port, **options)

        app.listen = listen_on_host
        return app

    def handle_zmq(self, frames):
        """meshcat's handling; a malformed request (any local process may send one) gets an error reply."""
        try:
            frames[0].decode("utf-8")
            super().handle_zmq(frames)
        except Exception:  # the REP socket must answer every request, or it stalls
            try:
                self.zmq_socket.send(b"error: malformed request", zmq.NOBLOCK)
            except zmq.ZMQError:
                pass

    def forward_to_websockets(self, frames):
        for websocket in list(self.websocket_pool):
            connection = getattr(websocket, "ws_connection", None)
            stream = getattr(connection, "stream", None)
            unread = len(getattr(stream, "_write_buffer", b"") or b"")
            if unread > MAX_UNREAD_BYTES:  # a client that does not read: dropped, not buffered for
                websocket.close()
                self.websocket_pool.discard(websocket)
                continue
            try:
                websocket.write_message(frames[-1], binary=True)
            except tornado.websocket.WebSocketClosedError:
                self.websocket_pool.discard(websocket)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--host", default="127.0.0.1")
    args = parser.parse_args()
    bridge = LocalBridge(host=args.host)
    loop = tornado.ioloop.IOLoop.current()

    def stop(*_):
        loop.add_callback_from_signal(loop.stop)

    def stop_at_end_of_input():
        sys.stdin.buffer.read()
        loop.add_callback(loop.stop)

    signal.signal(signal.SIGTERM, stop)
    signal.signal(signal.SIGINT, stop)
    threading.Thread(target=stop_at_end_of_input, daemon=True).start()
    # the two lines the parent process reads (psm_model.viewer.server): this program's protocol, not logging
    sys.stdout.write(f"zmq_url={bridge.zmq_url}\nweb_url={bridge.web_url}\n")
    sys.stdout.flush()
    bridge.run()
    return 0


if __name__ == "__main__":
    sys.exit(main())
