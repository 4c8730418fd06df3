"""A meshcat server on 127.0.0.1, owned by this process, and a window that talks to it.

:class:`MeshcatServer` starts :mod:`psm_model.viewer._meshcat_server` (meshcat's ZeroMQ-to-websocket bridge,
with both its sockets bound to 127.0.0.1, refusing requests that name another host and pages of
another origin) in a child Python whose working folder is not on its module path, as a child process and stops it on
:meth:`~MeshcatServer.close` or when leaving a ``with`` block, Ctrl-C included. The child also
exits by itself when its standard input closes, so it cannot outlive this process even if this
one is killed. Nothing is printed: the server's output goes to the ``psm_model.viewer.server``
logger at debug level.

Its :attr:`~MeshcatServer.visualizer` is a plain ``meshcat.Visualizer`` whose window sends each
command over ZeroMQ, like meshcat's own, but with a timeout instead of waiting forever for a
server that has died.
"""

from __future__ import annotations

import logging
import subprocess
import sys
from pathlib import Path
import threading
import time

import meshcat
import umsgpack
import zmq

from psm_model.errors import ViewerServerError

logger = logging.getLogger(__name__)

#: The server program (a module of its own: it prints its URLs on stdout).
SERVER_MODULE = "psm_model.viewer._meshcat_server"
#: The folder that holds this psm_model package: the one place the child imports psm_model from.
_PACKAGE_ROOT = Path(__file__).resolve().parents[2]
#: How the child starts: the working folder taken off its module path (``python -m`` and ``-c``
#: put it first, so a ``zmq.py`` or ``tornado.py`` there would run), this package's folder put on,
#: then the server module's main.
_BOOT = ("import sys; sys.path[:] = [p for p in sys.path if p not in ('', '.')]; "
         "sys.path.insert(0, {root!r}); "
         f"from {SERVER_MODULE} import main; raise SystemExit(main())")


class ServerWindow:
    """A meshcat window (the object a ``meshcat.Visualizer`` sends commands through) for a
    server at ``zmq_url``.

    Attributes:
        zmq_url: the server's ZeroMQ address.
        web_url: the page to open in a browser.
    """

    def __init__(self, zmq_url: str, web_url: str, process: subprocess.Popen, timeout: float = 10.0):
        self.zmq_url = zmq_url
        self.web_url = web_url
        self._process = process
        self._timeout = timeout
        self._context = zmq.Context()
        self._connect()

    def _connect(self) -> None:
        self._socket = self._context.socket(zmq.REQ)
        self._socket.setsockopt(zmq.LINGER, 0)
        self._socket.connect(self.zmq_url)

    def send(self, command) -> None:
        """Send one meshcat command and wait for the server's acknowledgement."""
        data = command.lower()
        self._socket.send_multipart([data["type"].encode("utf-8"), data["path"].encode("utf-8"),
                                     umsgpack.packb(data)])
        self._reply(self._timeout)

    def wait_for_browser(self, poll_interval: float = 0.2) -> None:
        """Block until a browser has the page open (its websocket connected).

        Interruptible with Ctrl-C (KeyboardInterrupt), like any Python loop.
        """
        self._socket.send(b"wait")
        self._reply(None, poll_interval)
        # meshcat's server answers "wait" outside its ZeroMQ stream, after which the stream
        # ignores this connection's requests; a new connection works (as meshcat's own
        # window does after asking for the URL)
        self._socket.close(linger=0)
        self._connect()

    def _reply(self, timeout: float | None, poll_interval: float = 0.2) -> bytes:
        start = time.monotonic()
        while not self._socket.poll(int(poll_interval * 1000)):
            if self._process.poll() is not None:
                raise ViewerServerError(f"the meshcat server exited (code {self._process.returncode})")
            if timeout is not None and time.monotonic() - start > timeout:
                raise ViewerServerError(f"the meshcat server at {self.zmq_url} did not answer within {timeout:g} s")
        return self._socket.recv()

    def close(self) -> None:
        """Close the ZeroMQ socket."""
        self._socket.close(linger=0)
        self._context.term()


class MeshcatServer:
    """A meshcat server child process on ``host`` (127.0.0.1), for a ``with`` block.

    Attributes:
        web_url: the page to open, e.g. ``http://127.0.0.1:7000/static/``.
        zmq_url: the ZeroMQ address commands go to.
        process: the child process.
        window: the :class:`ServerWindow` to it.
    """

    def __init__(self, host: str = "127.0.0.1", start_timeout: float = 20.0):
        command = [sys.executable, "-u", "-c", _BOOT.format(root=str(_PACKAGE_ROOT)), "--host", host]
        logger.debug("starting the meshcat server: %s", " ".join(command))
        # own session: a Ctrl-C in the terminal reaches this process only, which then stops the
        # server after its last command
        self.process = subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                        stderr=subprocess.PIPE, start_new_session=True)
        try:
            urls = self._read_urls(start_timeout)
        except BaseException:
            self._stop_process()
            raise
        self.zmq_url, self.web_url = urls["zmq_url"], urls["web_url"]
        threading.Thread(target=self._log_lines, args=(self.process.stdout, "stdout"), daemon=True).start()
        self.window = ServerWindow(self.zmq_url, self.web_url, self.process)
        logger.info("meshcat server (pid %d) at %s", self.process.pid, self.web_url)

    def _read_urls(self, timeout: float) -> dict[str, str]:
        urls: dict[str, str] = {}
        errors: list[str] = []
        threading.Thread(target=self._log_lines, args=(self.process.stderr, "stderr", errors), daemon=True).start()
        found = threading.Event()

        def read():
            for raw in self.process.stdout:
                line = raw.decode("utf-8", "replace").strip()
                key, _, value = line.partition("=")
                if key in ("zmq_url", "web_url"):
                    urls[key] = value
                    if len(urls) == 2:
                        break
            found.set()

        reader = threading.Thread(target=read, daemon=True)
        reader.start()
        if not found.wait(timeout) or len(urls) != 2:
            detail = f": {errors[-1]}" if errors else ""
            if self.process.poll() is not None:
                raise ViewerServerError(f"the meshcat server exited at start (code {self.process.returncode}){detail}")
            raise ViewerServerError(f"the meshcat server did not start within {timeout:g} s{detail}")
        reader.join()
        return urls

    @staticmethod
    def _log_lines(stream, name: str, keep: list | None = None) -> None:
        for raw in stream:
            line = raw.decode("utf-8", "replace").rstrip()
            if line:
                logger.debug("meshcat server %s: %s", name, line)
                if keep is not None:
                    keep.append(line)
                    del keep[:-5]

    @property
    def visualizer(self) -> meshcat.Visualizer:
        """A ``meshcat.Visualizer`` sending to this server."""
        return meshcat.Visualizer(window=self.window)

    def close(self, timeout: float = 5.0) -> None:
        """Stop the server process and wait for it (idempotent)."""
        if getattr(self, "window", None) is not None:
            self.window.close()
            self.window = None
        self._stop_process(timeout)

    def _stop_process(self, timeout: float = 5.0) -> None:
        process = self.process
        if process.poll() is None:
            try:
                process.stdin.close()  # the server stops at the end of its input
            except OSError:
                pass
            try:
                process.wait(timeout)
            except subprocess.TimeoutExpired:
                process.terminate()
                try:
                    process.wait(timeout)
                except subprocess.TimeoutExpired:
                    process.kill()
                    process.wait()
        logger.debug("meshcat server (pid %d) stopped with code %s", process.pid, process.returncode)

    def __enter__(self) -> "MeshcatServer":
        return self

    def __exit__(self, *exc_info) -> None:
        self.close()
