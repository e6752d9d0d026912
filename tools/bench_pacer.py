"""Benchmark: the tpvrt Pacer against naive and pygame frame limiters, side by side in one run.

Each method runs a 100 Hz loop (rate and duration are flags) doing the same realistic step (an RK4
step of a 12-state model in numpy plus a few hundred lines' worth of plain Python, a few hundred
microseconds). For every frame the wake time is compared with the ideal absolute schedule
t0 + n / rate:

  late p50/p99/max  lateness of the wake against the ideal schedule (ms)
  drift             lateness of the last frame: how far wall time ran ahead of simulated time (ms)
  jit p99           99th percentile of |frame interval - period| (ms), a drift-blind jitter figure
  cpu               process CPU time / wall time of the loop (time.process_time)
  pacing cpu        cpu minus the step's own cost measured alone: what waiting costs
  overruns          (Pacer only) frames whose step ended after the deadline: no limiter can help
                    (a stall longer than the catch-up bound re-anchors the Pacer: the slip stays
                    in its lateness against the ideal schedule; the notes give both)
  load              1-minute load average when the method started (the machine may be shared)

Run:  SDL_VIDEODRIVER=dummy SDL_AUDIODRIVER=dummy /work/venv/bin/python tools/bench_pacer.py [--duration 20]
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
from tpvrt.realtime import Pacer  # noqa: E402

RNG = np.random.default_rng(3)
A = RNG.normal(size=(12, 12)) * 0.1 - np.eye(12)
B = RNG.normal(size=(12, 4))


def make_step(dt_s: float):
    """A step like the closed loop's: RK4 of a small model (numpy) plus pilot-like scalar Python."""
    state = {"x": np.zeros(12), "u": np.zeros(4), "t": 0.0}

    def deriv(x, u):
        return A @ x + B @ u + 0.01 * np.sin(x)

    def step() -> None:
        x, u = state["x"], state["u"]
        k1 = deriv(x, u)
        k2 = deriv(x + 0.5 * dt_s * k1, u)
        k3 = deriv(x + 0.5 * dt_s * k2, u)
        k4 = deriv(x + dt_s * k3, u)
        x = x + dt_s / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        cmd = []
        for axis in range(4):                          # four nested pilot loops, scalar Python
            err = math.sin(state["t"] + axis) - float(x[axis])
            integ = 0.0
            for _ in range(600):
                integ += 0.001 * err
                err = err * 0.999 - 0.0001 * integ
            cmd.append(max(-1.0, min(1.0, 2.0 * err + 0.5 * integ)))
        state["x"], state["u"], state["t"] = x, np.asarray(cmd), state["t"] + dt_s

    return step


def loop_pacer(step, rate_hz, frames, spin_s):
    pacer = Pacer(1.0, 1.0 / rate_hz, spin_s=spin_s)
    wakes = np.empty(frames)
    pacer.start()
    t0 = time.monotonic()
    for n in range(frames):
        step()
        pacer.wait()
        wakes[n] = time.monotonic()
    return t0, wakes, pacer.stats()


def loop_naive(step, rate_hz, frames):
    wakes = np.empty(frames)
    t0 = time.monotonic()
    for n in range(frames):
        step()
        time.sleep(1.0 / rate_hz)
        wakes[n] = time.monotonic()
    return t0, wakes, None


def loop_pygame(step, rate_hz, frames, busy):
    import pygame
    clock = pygame.time.Clock()
    tick = clock.tick_busy_loop if busy else clock.tick
    wakes = np.empty(frames)
    tick(rate_hz)
    t0 = time.monotonic()
    for n in range(frames):
        step()
        tick(rate_hz)
        wakes[n] = time.monotonic()
    return t0, wakes, None


def measure(name, run, step, rate_hz, frames, step_cpu_fraction):
    load = os.getloadavg()[0]
    cpu0, wall0 = time.process_time(), time.monotonic()
    t0, wakes, pacer_stats = run()
    cpu_fraction = (time.process_time() - cpu0) / (time.monotonic() - wall0)
    period_s = 1.0 / rate_hz
    ideal = t0 + period_s * np.arange(1, frames + 1)
    late_ms = (wakes - ideal) * 1e3
    intervals = np.diff(np.concatenate(([t0], wakes)))
    jitter_ms = np.abs(intervals - period_s) * 1e3
    return {
        "method": name, "frames": frames,
        "late_p50_ms": float(np.percentile(late_ms, 50)), "late_p99_ms": float(np.percentile(late_ms, 99)),
        "late_max_ms": float(late_ms.max()), "drift_ms": float(late_ms[-1]),
        "jitter_p99_ms": float(np.percentile(jitter_ms, 99)),
        "cpu_pct": 100 * cpu_fraction, "pacing_cpu_pct": 100 * (cpu_fraction - step_cpu_fraction),
        "overruns": pacer_stats["overruns"] if pacer_stats else None, "load": load,
        "pacer_stats": pacer_stats,
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=20.0, help="seconds per method (default 20)")
    ap.add_argument("--rate", type=float, default=100.0, help="loop rate in Hz (default 100)")
    ap.add_argument("--spin-ms", type=float, default=1.0, help="Pacer spin margin (default 1.0)")
    ap.add_argument("--methods", default="pacer,pacer-nospin,naive,tick,tick_busy_loop",
                    help="comma-separated subset to run")
    args = ap.parse_args(argv)
    frames = max(1, round(args.duration * args.rate))
    step = make_step(1.0 / args.rate)

    for _ in range(200):                              # warm up, then the step's own cost
        step()
    cpu0 = time.process_time()
    for _ in range(2000):
        step()
    step_cpu_s = (time.process_time() - cpu0) / 2000
    step_cpu_fraction = step_cpu_s * args.rate

    os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
    os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    runs = {
        "pacer": lambda: loop_pacer(step, args.rate, frames, args.spin_ms / 1e3),
        "pacer-nospin": lambda: loop_pacer(step, args.rate, frames, 0.0),
        "naive": lambda: loop_naive(step, args.rate, frames),
        "tick": lambda: loop_pygame(step, args.rate, frames, busy=False),
        "tick_busy_loop": lambda: loop_pygame(step, args.rate, frames, busy=True),
    }
    names = [m.strip() for m in args.methods.split(",") if m.strip()]
    unknown = set(names) - set(runs)
    if unknown:
        ap.error(f"unknown methods: {sorted(unknown)}")
    if any(n.startswith("tick") for n in names):
        import pygame
        pygame.init()

    print(f"{args.rate:g} Hz for {args.duration:g} s per method ({frames} frames), "
          f"step {step_cpu_s * 1e6:.0f} us CPU ({100 * step_cpu_fraction:.1f} % of a core), "
          f"pacer spin {args.spin_ms:g} ms, load average {os.getloadavg()[0]:.2f}, {os.cpu_count()} cores")
    header = (f"{'method':<15}{'late p50':>10}{'p99':>9}{'max':>9}{'drift':>11}{'jit p99':>9}"
              f"{'cpu':>8}{'pacing cpu':>12}{'overruns':>10}{'load':>6}")
    print(header)
    print(" " * 15 + f"{'ms':>10}{'ms':>9}{'ms':>9}{'ms':>11}{'ms':>9}{'%':>8}{'%':>12}")
    notes = []
    for name in names:
        r = measure(name, runs[name], step, args.rate, frames, step_cpu_fraction)
        if r["pacer_stats"]:
            st = r["pacer_stats"]
            notes.append(f"{name}: on its own schedule late p50 {st['lateness_p50_ms']:.3f} / p99 "
                         f"{st['lateness_p99_ms']:.3f} / max {st['lateness_max_ms']:.3f} ms; "
                         f"{st['reanchors']} re-anchors gave up {st['slip_ms']:.1f} ms (catch-up bound "
                         f"{st['max_catchup_frames']} frames)")
        print(f"{r['method']:<15}{r['late_p50_ms']:>10.3f}{r['late_p99_ms']:>9.3f}{r['late_max_ms']:>9.3f}"
              f"{r['drift_ms']:>11.3f}{r['jitter_p99_ms']:>9.3f}{r['cpu_pct']:>8.1f}{r['pacing_cpu_pct']:>12.1f}"
              f"{'-' if r['overruns'] is None else r['overruns']:>10}{r['load']:>6.2f}",
              flush=True)
    for note in notes:
        print(note)
    return 0


if __name__ == "__main__":
    sys.exit(main())
