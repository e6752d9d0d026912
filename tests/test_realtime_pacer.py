"""Pacer: absolute deadlines, catch-up bound, pause/resume, figures. Fake clock unless named _wall."""

from __future__ import annotations

import json
import random
import time

import pytest

from tpvrt.errors import ConfigError
from tpvrt.realtime import Pacer, parse_pace

TICK_S = 1e-6        # the fake clock advances this much per read, so the pacer's spin terminates


class FakeClock:
    """Deterministic monotonic clock: reads advance by TICK_S, sleep(s) advances by s plus a
    (seeded, random) oversleep like a real OS, `work(s)` stands for the step's computing time."""

    def __init__(self, oversleep_max_s: float = 0.0, seed: int = 1):
        self.now_s = 1000.0
        self.oversleep_max_s = oversleep_max_s
        self.sleeps = 0
        self._rng = random.Random(seed)

    def clock(self) -> float:
        self.now_s += TICK_S
        return self.now_s

    def sleep(self, seconds: float) -> None:
        assert seconds >= 0.0
        self.sleeps += 1
        self.now_s += seconds + self._rng.uniform(0.0, self.oversleep_max_s)

    def work(self, seconds: float) -> None:
        self.now_s += seconds


def make(pace, dt_s, fake, **kw):
    return Pacer(pace, dt_s, clock=fake.clock, sleep=fake.sleep, **kw)


@pytest.mark.parametrize("pace", [1.0, 0.5, 4.0])
def test_deadlines_are_absolute_no_drift_over_10000_frames(pace):
    dt_s = 0.01
    wall_dt_s = dt_s / pace
    fake = FakeClock(oversleep_max_s=0.0008)         # less than the 1 ms spin
    rng = random.Random(7)
    pacer = make(pace, dt_s, fake)
    pacer.start()
    t0 = fake.now_s
    for n in range(1, 10_001):
        fake.work(rng.uniform(0.0, 0.6) * wall_dt_s)
        pacer.wait()
        # every frame wakes at its own absolute deadline, to within the spin's clock read
        assert abs(fake.now_s - (t0 + n * wall_dt_s)) < 3 * TICK_S
    stats = pacer.stats()
    assert stats["frames"] == stats["paced_frames"] == 10_000
    assert stats["overruns"] == 0 and stats["reanchors"] == 0
    assert abs(stats["drift_ms"]) < 0.01
    assert stats["achieved_pace"] == pytest.approx(pace, rel=1e-6)
    assert stats["lateness_max_ms"] < 0.01


def test_summed_sleeps_would_drift_on_the_same_fake_clock():
    """The fake clock is not too kind: a loop of sleep(dt) after the step drifts by its work."""
    dt_s, fake = 0.01, FakeClock(oversleep_max_s=0.0008)
    t0 = fake.now_s
    for _ in range(10_000):
        fake.work(0.003)
        fake.sleep(dt_s)
    assert fake.now_s - (t0 + 10_000 * dt_s) > 30.0


@pytest.mark.parametrize("max_catchup_frames", [0, 2, 5])
def test_overrun_bound_holds_after_one_slow_step(max_catchup_frames):
    dt_s, fake = 0.01, FakeClock()
    pacer = make(1.0, dt_s, fake, max_catchup_frames=max_catchup_frames)
    pacer.start()
    for _ in range(200):
        fake.work(0.002)
        pacer.wait()
    fake.work(0.2)                                    # one step takes 20 frame periods
    pacer.wait()
    t_end_slow, n_end_slow = fake.now_s, pacer.frames
    max_gain_s = 0.0
    for _ in range(300):
        fake.work(0.002)
        pacer.wait()
        sim_since_s = (pacer.frames - n_end_slow) * dt_s
        max_gain_s = max(max_gain_s, sim_since_s - (fake.now_s - t_end_slow))
    # re-anchored instead of bursting: simulated time never ran ahead of the wall after the stall
    assert pacer.reanchors == 1
    assert max_gain_s <= dt_s + 3 * TICK_S
    stats = pacer.stats()
    assert stats["slip_ms"] == pytest.approx(190.0, abs=0.1)
    assert stats["drift_ms"] == pytest.approx(190.0, abs=0.1)


def test_a_short_stall_inside_the_bound_is_caught_up_by_at_most_the_bound():
    dt_s, k, fake = 0.01, 5, FakeClock()
    pacer = make(1.0, dt_s, fake, max_catchup_frames=k)
    pacer.start()
    t0 = fake.now_s
    for _ in range(100):
        fake.work(0.002)
        pacer.wait()
    fake.work(0.04)                                   # 3 periods late after this frame
    pacer.wait()
    t_end_slow, n_end_slow = fake.now_s, pacer.frames
    max_gain_s, back_to_back = 0.0, 0
    for _ in range(100):
        sleeps_before = fake.sleeps
        fake.work(0.002)
        pacer.wait()
        back_to_back += fake.sleeps == sleeps_before and pacer.last_lateness_s > 0
        sim_since_s = (pacer.frames - n_end_slow) * dt_s
        max_gain_s = max(max_gain_s, sim_since_s - (fake.now_s - t_end_slow))
    assert pacer.reanchors == 0 and pacer.slip_s == 0.0
    assert 0 < back_to_back <= k
    assert max_gain_s <= k * dt_s
    # the schedule was met again: the last frame woke at its original absolute deadline
    assert abs(fake.now_s - (t0 + pacer.frames * dt_s)) < 3 * TICK_S


@pytest.mark.parametrize("max_catchup_frames", [0, 5])
def test_persistent_overrun_is_bounded_and_reported(max_catchup_frames):
    dt_s, fake, warnings = 0.01, FakeClock(), []
    pacer = make(1.0, dt_s, fake, max_catchup_frames=max_catchup_frames, on_warning=warnings.append,
                 warn_interval_s=5.0)
    pacer.start()
    worst_lateness_s = 0.0
    for _ in range(1000):                             # every step takes 1.5 frame periods
        fake.work(0.015)
        worst_lateness_s = max(worst_lateness_s, pacer.wait())
    assert worst_lateness_s <= (max_catchup_frames + 1) * dt_s
    assert pacer.reanchors > 0
    stats = pacer.stats()
    assert stats["overruns"] == 1000
    assert stats["achieved_pace"] == pytest.approx(1 / 1.5, rel=0.01)
    # reported, but not every frame: 15 s of wall time, a full 1 s window, one warning per 5 s
    assert len(warnings) == stats["overrun_warnings"] == 3
    assert "overran" in warnings[0] and "0.67" in warnings[0]


def test_pause_resume_keeps_simulated_time_continuous():
    dt_s, fake = 0.01, FakeClock()
    pacer = make(1.0, dt_s, fake)
    pacer.start()
    for _ in range(100):
        fake.work(0.002)
        pacer.wait()
    pacer.pause()
    fake.sleep(5.0)                                   # the user looks for 5 s
    for _ in range(3):                                # and single-steps 3 frames
        fake.work(0.002)
        assert pacer.wait() == 0.0
        fake.sleep(0.5)
    assert pacer.sim_time_s == pytest.approx(1.03)
    pacer.resume()
    t_resume = fake.now_s
    for i in range(1, 101):
        fake.work(0.002)
        pacer.wait()
        # no burst to "catch up" the pause: frame i after resume is due i periods after it
        assert abs(fake.now_s - (t_resume + i * dt_s)) < 3 * TICK_S
    assert pacer.sim_time_s == pytest.approx(2.03)
    stats = pacer.stats()
    assert stats["overruns"] == 0
    assert stats["frames"] == 203 and stats["paced_frames"] == 200
    assert stats["paused_s"] == pytest.approx(5.0 + 3 * (0.002 + 0.5), abs=1e-4)
    assert abs(stats["drift_ms"]) < 0.01
    assert stats["achieved_pace"] == pytest.approx(1.0, rel=1e-5)


def test_unpaced_never_sleeps_and_reports_achieved_pace():
    fake = FakeClock()
    pacer = make(None, 0.01, fake)
    pacer.start()
    for _ in range(500):
        fake.work(0.001)
        assert pacer.wait() == 0.0
    stats = pacer.stats()
    assert fake.sleeps == 0
    assert stats["pace"] == "max" and stats["lateness_p99_ms"] is None and stats["drift_ms"] is None
    assert stats["achieved_pace"] == pytest.approx(10.0, rel=1e-3)


def test_stats_are_summary_ready():
    fake = FakeClock(oversleep_max_s=0.0005)
    pacer = make(2.0, 0.005, fake)
    pacer.start()
    for _ in range(50):
        fake.work(0.0005)
        pacer.wait()
    stats = json.loads(json.dumps(pacer.stats()))
    for key in ("frames", "overruns", "lateness_p50_ms", "lateness_p99_ms", "lateness_max_ms",
                "drift_ms", "achieved_pace"):
        assert stats[key] is not None, key
    assert stats["pace"] == 2.0


@pytest.mark.parametrize("pace, dt_s", [(0.0, 0.01), (-1.0, 0.01), (1.0, 0.0)])
def test_bad_arguments_are_refused(pace, dt_s):
    with pytest.raises(ValueError):
        Pacer(pace, dt_s)


def test_paced_3_s_loop_takes_3_s_of_wall_time():
    """Real clock, loosely (shared machine): 300 frames at 100 Hz with a small step."""
    pacer = Pacer(1.0, 0.01)
    t_start = time.monotonic()
    pacer.start()
    for _ in range(300):
        sum(i * i for i in range(500))
        pacer.wait()
    wall_s = time.monotonic() - t_start
    assert 2.99 <= wall_s <= 6.0
    stats = pacer.stats()
    assert stats["frames"] == 300 and stats["sim_s"] == pytest.approx(3.0)
    assert 0.5 <= stats["achieved_pace"] <= 1.01
    assert stats["lateness_p99_ms"] is not None and stats["drift_ms"] is not None
    json.dumps(stats)


@pytest.mark.parametrize("text, pace", [("1", 1.0), ("0.5", 0.5), ("4", 4.0), ("max", None), ("MAX", None)])
def test_parse_pace(text, pace):
    assert parse_pace(text) == pace


@pytest.mark.parametrize("text", ["0", "-1", "fast", "inf", "nan", ""])
def test_parse_pace_refuses_with_a_config_error(text):
    with pytest.raises(ConfigError, match="--pace"):
        parse_pace(text)


def test_wait_next_is_wait_for_loops_that_wait_before_the_step():
    fake = FakeClock()
    pacer = make(1.0, 0.01, fake)
    pacer.start()
    t0 = fake.now_s
    for n in range(1, 11):
        pacer.wait_next()
        assert abs(fake.now_s - (t0 + n * 0.01)) < 3 * TICK_S
        fake.work(0.003)


def test_pause_before_the_first_frame_counts_from_start():
    fake = FakeClock()
    pacer = make(1.0, 0.01, fake)
    pacer.pause()                                     # e.g. a run that opens paused
    fake.sleep(2.0)
    pacer.resume()
    for _ in range(100):
        fake.work(0.002)
        pacer.wait()
    stats = pacer.stats()
    assert stats["paused_s"] == pytest.approx(2.0, abs=1e-4)
    assert stats["achieved_pace"] == pytest.approx(1.0, rel=1e-5) and abs(stats["drift_ms"]) < 0.01
