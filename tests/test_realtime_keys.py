"""Key commands from a real pseudo-terminal, and the clean fallback when stdin is not a TTY."""

from __future__ import annotations

import io
import os
import pty
import termios
import time

import pytest

from tpvrt.realtime import KeyCommand, KeyInput, command_for_key

C = KeyCommand


@pytest.fixture
def pty_pair():
    master, slave = pty.openpty()
    yield master, slave
    os.close(master)
    os.close(slave)


def test_keys_typed_on_a_terminal_become_commands(pty_pair):
    master, slave = pty_pair
    before = termios.tcgetattr(slave)
    with KeyInput(slave) as keys:
        assert keys.enabled
        lflag = termios.tcgetattr(slave)[3]
        assert not lflag & termios.ICANON and not lflag & termios.ECHO   # cbreak, no echo
        assert lflag & termios.ISIG                                     # Ctrl-C still signals
        assert keys.poll() == []
        os.write(master, b"p sx.rQ")
        assert keys.poll(timeout_s=1.0) == [C.TOGGLE_PAUSE, C.TOGGLE_PAUSE, C.STEP, C.STEP,
                                            C.RESUME, C.QUIT]
        assert keys.poll() == []
        os.write(master, b"\x1b[A")                                     # an arrow key: ignored
        time.sleep(0.05)
        assert keys.poll() == []
    assert termios.tcgetattr(slave) == before                          # terminal given back
    assert not keys.enabled


def test_not_a_tty_is_disabled_and_harmless():
    read_fd, write_fd = os.pipe()
    try:
        os.write(write_fd, b"q")
        keys = KeyInput(read_fd)
        assert not keys.enabled
        assert keys.poll() == [] and keys.poll(timeout_s=0.01) == []
        keys.close()
        assert os.read(read_fd, 1) == b"q"                              # input left alone
    finally:
        os.close(read_fd)
        os.close(write_fd)
    assert not KeyInput(io.StringIO("q")).enabled                      # no file descriptor at all


@pytest.mark.parametrize("text, command", [(" ", C.TOGGLE_PAUSE), ("P", C.TOGGLE_PAUSE),
                                           ("s", C.STEP), ("r", C.RESUME), ("q", C.QUIT),
                                           ("x", None), ("\x1b", None), ("", None), ("pq", None)])
def test_one_key_map_for_terminal_and_pygame(text, command):
    assert command_for_key(text) is command
