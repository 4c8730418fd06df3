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

import tornado.ioloop
from meshcat.servers.zmqserver import ZMQWebSocketBridge


class LocalBridge(ZMQWebSocketBridge):
    """meshcat's bridge with the web server listening on ``host`` only."""

    def make_app(self):
        app = super().make_app()
        listen = app.listen
        host = self.host

        def listen_on_host(port, **options):
            options.setdefault("address", host)
            return listen(port, **options)

        app.listen = listen_on_host
        return app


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
