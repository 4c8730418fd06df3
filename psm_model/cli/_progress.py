"""Progress on stderr: a status line on a terminal, stage lines when piped."""

from __future__ import annotations

import re
import sys
import time


class Progress:
    """Progress on stderr: one ``\\r``-updated status line on a terminal, stage lines when piped.

    On a terminal every update replaces the status line. Piped (a log file, CI, ``2>&1 | tee``),
    each new stage gets one line of its own, a stage being the text before its first digit
    (``"simulating: 10%"`` and ``"simulating: 90%"`` are one stage), and a long stage one more
    line every ``piped_interval`` seconds, each marked ``<program>: progress: ...`` (as warnings
    are marked ``warning:``), so a reader or a script can tell them from messages; nothing is
    ever erased there. Piped, the updates of the
    first ``piped_delay`` seconds are not written: a quick run, or one that stops early on an
    error, leaves its one line alone.

    Args:
        program: prefix of every message (``"psm-ik"`` gives ``"psm-ik: ..."``), or None.
        enabled: False disables it (e.g. for short runs).
        stream: where to write (default ``sys.stderr``).
        min_interval: update the terminal line at most this often [s] (``force`` overrides).
        piped_interval: when piped, repeat a stage's line at most this often [s].
        piped_delay: when piped, write nothing for this long after the start [s].
    """

    def __init__(self, program: str | None = None, enabled: bool = True, stream=None, min_interval: float = 0.0,
                 piped_interval: float = 10.0, piped_delay: float = 1.0):
        self.stream = sys.stderr if stream is None else stream
        isatty = getattr(self.stream, "isatty", None)
        self.enabled = bool(enabled) and self.stream is not None
        self.terminal = self.enabled and callable(isatty) and bool(isatty())
        self.prefix = f"{program}: " if program else ""
        self.min_interval = min_interval
        self.piped_interval = piped_interval
        self._last_time = -float("inf")
        self._last_text: str | None = None
        self._last_stage: str | None = None
        self.piped_delay = piped_delay
        self._start = time.monotonic()

    def _write(self, text: str) -> None:
        try:
            self.stream.write(text)
            self.stream.flush()
        except (OSError, ValueError):  # stderr closed or full: progress is not worth failing for
            self.enabled = False

    def update(self, text: str, force: bool = False) -> None:
        """Show ``text`` on the status line (terminal) or as a stage line (piped)."""
        if not self.enabled or text == self._last_text:
            return
        now = time.monotonic()
        if not self.terminal:
            if now - self._start < self.piped_delay:  # a quick run (or an early error) stays quiet
                return
            stage = re.split(r"[0-9]", text, maxsplit=1)[0].rstrip()
            if stage == self._last_stage and now - self._last_time < self.piped_interval:
                return
            self._last_time, self._last_text, self._last_stage = now, text, stage
            self._write(f"{self.prefix}progress: {text}\n")
            return
        if not force and now - self._last_time < self.min_interval:
            return
        self._last_time, self._last_text = now, text
        self._write(f"\r{self.prefix}{text}\033[K")

    def line(self, text: str) -> None:
        """Write ``text`` as a line of its own (ending the status line first)."""
        if not self.enabled or (not self.terminal and time.monotonic() - self._start < self.piped_delay):
            return
        self.keep()
        self._last_stage = None
        self._write(f"{self.prefix}{text}\n" if self.terminal else f"{self.prefix}progress: {text}\n")

    def keep(self) -> None:
        """End the status line, leaving its text on the terminal."""
        if self.terminal and self._last_text is not None:
            self._write("\n")
            self._last_text = None

    def close(self) -> None:
        """Erase the status line (a terminal's; piped lines stay)."""
        if self.terminal and self._last_text is not None:
            self._write("\r\033[K")
            self._last_text = None
