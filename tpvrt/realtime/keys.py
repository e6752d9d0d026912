"""Pause / step / resume / quit from the keyboard, without blocking the loop.

`KeyInput` puts a terminal in cbreak mode (keys arrive one at a time, not echoed; Ctrl-C still
raises SIGINT) and `poll()` returns the commands typed since the last call. When stdin is not a
TTY (a pipe, a CI log, a test) or the terminal cannot be switched, it is disabled: `poll()`
returns nothing (after waiting its timeout, so a paused loop does not spin) and the terminal is
never touched. The terminal settings are restored on `close()` / leaving the `with` block.

Keys: space or p = pause/resume, s or . = step one frame (pauses first when running),
r = resume, q = quit (not Esc: arrow keys start with it). A pygame window can reuse the same
map: `command_for_key(event.unicode)`.
"""

from __future__ import annotations

import enum
import os
import select
import sys
from typing import IO

try:
    import termios
    import tty
except ImportError:                      # not a POSIX terminal API: keys stay disabled
    termios = tty = None


class KeyCommand(enum.Enum):
    TOGGLE_PAUSE = "toggle_pause"
    STEP = "step"
    RESUME = "resume"
    QUIT = "quit"


KEY_MAP: dict[str, KeyCommand] = {
    " ": KeyCommand.TOGGLE_PAUSE,
    "p": KeyCommand.TOGGLE_PAUSE,
    "s": KeyCommand.STEP,
    ".": KeyCommand.STEP,
    "r": KeyCommand.RESUME,
    "q": KeyCommand.QUIT,
}

HELP_TEXT = "keys: space/p pause, s step, r resume, q quit"


def _is_background_job(fd: int) -> bool:
    try:
        return os.tcgetpgrp(fd) != os.getpgrp()
    except OSError:                      # not our controlling terminal: no job control on it
        return False


def command_for_key(text: str) -> KeyCommand | None:
    """The command for one typed character (case-insensitive), or None."""
    return KEY_MAP.get(text.lower()) if len(text) == 1 else None


class KeyInput:
    """Non-blocking key commands from a terminal; disabled (and harmless) when not a TTY."""

    def __init__(self, stream: IO | int | None = None):
        self._fd: int | None = None
        self._saved_attrs = None
        self.enabled = False
        stream = sys.stdin if stream is None else stream
        try:
            fd = stream if isinstance(stream, int) else stream.fileno()
        except (AttributeError, ValueError, OSError):
            return                       # no real file behind it (pytest's captured stdin)
        if termios is None or not os.isatty(fd):
            return
        if _is_background_job(fd):
            return                       # touching the terminal would stop the process (SIGTTOU)
        try:
            self._saved_attrs = termios.tcgetattr(fd)
            tty.setcbreak(fd, termios.TCSANOW)
        except (OSError, termios.error):
            self._saved_attrs = None
            return                       # e.g. a background job may not change the terminal
        self._fd = fd
        self.enabled = True

    def poll(self, timeout_s: float = 0.0) -> list[KeyCommand]:
        """Commands typed since the last call; waits up to `timeout_s` for the first key."""
        if not self.enabled:
            if timeout_s > 0.0:
                select.select([], [], [], timeout_s)
            return []
        commands: list[KeyCommand] = []
        wait_s = timeout_s
        while True:
            ready, _, _ = select.select([self._fd], [], [], wait_s)
            if not ready:
                return commands
            try:
                data = os.read(self._fd, 64)
            except OSError:
                return commands
            if not data:                 # terminal hung up
                return commands
            for ch in data.decode("utf-8", errors="ignore"):
                cmd = command_for_key(ch)
                if cmd is not None:
                    commands.append(cmd)
            wait_s = 0.0

    def close(self) -> None:
        """Give the terminal its settings back (safe to call twice)."""
        if self._fd is not None and self._saved_attrs is not None:
            try:
                termios.tcsetattr(self._fd, termios.TCSADRAIN, self._saved_attrs)
            except termios.error:
                pass
        self._fd, self._saved_attrs, self.enabled = None, None, False

    def __enter__(self) -> "KeyInput":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
