"""A meshcat scene as one self-contained HTML file.

A :class:`RecordingWindow` stands in for meshcat's server connection: a ``meshcat.Visualizer``
built on it records each command exactly as meshcat would send it over its websocket (msgpack
bytes). :func:`html_document` writes them, in order, into a page with meshcat's viewer script
inlined; the page opens from disk with no server and fetches nothing.

The page honours a URL fragment ``#t=<seconds>``: it pauses the animation and shows the
trajectory time ``t`` (seconds on the joints CSV's clock), e.g. ``arm.html#t=2.5``.
"""

from __future__ import annotations

import base64
import json
import os
from importlib import resources
from pathlib import Path

import meshcat
import umsgpack

from psm_model.io import write_text_atomically


class RecordingWindow:
    """A meshcat window that keeps the commands instead of sending them.

    Attributes:
        messages: each command, msgpack-encoded as meshcat's server forwards it to a browser.
    """

    def __init__(self):
        self.messages: list[bytes] = []

    def send(self, command) -> None:
        """Record one meshcat command (``SetObject``, ``SetTransform``, ...)."""
        self.messages.append(umsgpack.packb(command.lower()))

    def visualizer(self) -> meshcat.Visualizer:
        """A visualizer whose commands this window records."""
        return meshcat.Visualizer(window=self)


def viewer_script() -> str:
    """meshcat's bundled viewer (``main.min.js``), as text."""
    return resources.files("meshcat").joinpath("viewer", "dist", "main.min.js").read_text(encoding="utf-8")


_PAGE = """<!DOCTYPE html>
<html>
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
body {{ margin: 0; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
{extra_style}</style>
</head>
<body>
<div id="meshcat-pane"></div>
<script>
{viewer}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
(function () {{
  var commands = {commands};
  for (var i = 0; i < commands.length; i++) {{
    var text = atob(commands[i]);
    var bytes = new Uint8Array(text.length);
    for (var j = 0; j < text.length; j++) {{ bytes[j] = text.charCodeAt(j); }}
    viewer.handle_command_bytearray(bytes);
  }}
  var clock = {clock};
  function seekToFragment() {{
    var match = /(?:^#|&)t=([-+0-9.eE]+)/.exec(window.location.hash);
    if (!match || viewer.animator.actions.length === 0) {{ return; }}
    var t = parseFloat(match[1]);
    if (!isFinite(t)) {{ return; }}
    var playback = Math.max(0, Math.min(clock.duration, (t - clock.t0) / clock.speed));
    viewer.animator.pause();
    viewer.animator.seek(playback);
    viewer.animator.display_progress(playback);
  }}
  seekToFragment();
  window.addEventListener("hashchange", seekToFragment);
}})();
</script>
</body>
</html>
"""


def html_document(messages, *, title: str = "psm-model", t0: float = 0.0, speed: float = 1.0,
                  duration: float = 0.0, controls: bool = True) -> str:
    """An HTML page that replays meshcat messages into meshcat's viewer.

    Args:
        messages: msgpack-encoded meshcat commands (:attr:`RecordingWindow.messages`), in order.
        title: the page title.
        t0: trajectory time of the animation's start [s] (for the ``#t=`` fragment).
        speed: playback speed of the animation (trajectory seconds per playback second).
        duration: playback duration of the animation [s].
        controls: show meshcat's control panel ("Open Controls"); off for still pictures.

    Returns:
        The page's text.
    """
    script = viewer_script().replace("</script", "<\\/script")
    encoded = json.dumps([base64.b64encode(m).decode("ascii") for m in messages])
    clock = json.dumps({"t0": float(t0), "speed": float(speed), "duration": float(duration)})
    safe_title = title.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
    extra_style = "" if controls else ".dg.main { display: none; }\n"
    return _PAGE.format(title=safe_title, viewer=script, commands=encoded, clock=clock, extra_style=extra_style)


def write_html(path: str | os.PathLike, window: RecordingWindow, **document_options) -> Path:
    """Write :func:`html_document` of a window's messages atomically to ``path``."""
    return write_text_atomically(path, html_document(window.messages, **document_options))


def write_replay_html(path: str | os.PathLike, replay, *, loop: bool = False, title: str = "psm-model",
                      floor: bool = True, controls: bool = True) -> Path:
    """Write a replay (:func:`psm_model.viewer.scene.prepare_replay`) as one HTML animation.

    Args:
        path: the HTML file to write (atomically: a failed run leaves no file).
        replay: the prepared replay.
        loop: repeat the animation forever (else play once and hold the last pose).
        title: the page title.
        floor: show a floor grid under the arm.
        controls: show meshcat's control panel.

    Returns:
        The path written.
    """
    from psm_model.viewer.scene import build_scene  # scene imports nothing from here

    window = RecordingWindow()
    build_scene(window.visualizer(), replay, animate=True, loop=loop, floor=floor)
    return write_html(path, window, title=title, t0=float(replay.trajectory_times[0]), speed=replay.speed,
                      duration=replay.duration, controls=controls)
