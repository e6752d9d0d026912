"""Stop signals: a flag at frame boundaries, exit codes 130/143, handlers restored."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from tpvrt.realtime import StopSignals


@pytest.mark.parametrize("signum, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signal_sets_the_flag_and_the_exit_code(signum, code):
    before = signal.getsignal(signum)
    with StopSignals() as stop:
        assert not stop.requested and stop.exit_code == 0
        os.kill(os.getpid(), signum)
        time.sleep(0.01)                           # the handler runs in the main thread
        assert stop.requested and stop.interrupted
        assert stop.signal_number == signum and stop.exit_code == code
    assert signal.getsignal(signum) is before


def test_quit_key_is_a_clean_stop_with_exit_code_0():
    stop = StopSignals()
    stop.request("quit key")
    assert stop.requested and not stop.interrupted and stop.exit_code == 0 and stop.reason == "quit key"


def test_second_ctrl_c_forces_keyboard_interrupt():
    with StopSignals() as stop:
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.01)
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.01)
    assert stop.exit_code == 130


LOOP = textwrap.dedent("""
    import sys
    from tpvrt.realtime import Pacer, StopSignals
    pacer = Pacer(1.0, 0.01)
    with StopSignals() as stop:
        pacer.start()
        print("ready", flush=True)
        while not stop.requested and pacer.frames < 6000:
            sum(range(1000))
            pacer.wait()
    print("closed at frame", pacer.frames, flush=True)
    sys.exit(stop.exit_code)
""")


@pytest.mark.parametrize("signum, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_paced_loop_stops_at_a_frame_boundary(signum, code):
    proc = subprocess.Popen([sys.executable, "-c", LOOP], stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline() == "ready\n"
    time.sleep(0.3)
    proc.send_signal(signum)
    out, _ = proc.communicate(timeout=30)
    assert proc.returncode == code
    frames = int(out.split()[-1])
    assert 0 < frames < 6000                       # left early, through the normal exit path
