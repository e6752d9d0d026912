"""Benchmark: microseconds per closed-loop step (task + pilot + vehicle) and the real-time factor
of an unpaced depart/abort.

For scale: JSBSim (C++) steps its c172x model in about 11 us on this kind of machine (about 740x
real time at 120 Hz); the issue's aim is a closed-loop step within 3x of that.
Usage: python tools/bench_loop.py [--scene depart-abort] [--vehicle NAME] [--pilot NAME] [--repeat 3]
(the A109: --vehicle a109 --pilot a109-nominal)
"""

from __future__ import annotations

import argparse
import tempfile
import time

from tpvrt.pilot.params import load_pilot
from tpvrt.run import RunOptions, fly, prepare
from tpvrt.recorder import Recorder
from tpvrt.sim import Simulation
from tpvrt.task.scene import load_scene
from tpvrt.vehicle.vehicle import load_vehicle


def closed_loop_us(scene_name: str, vehicle: str | None, pilot: str | None, repeat: int) -> dict:
    scene = load_scene(scene_name)
    best = {}
    for _ in range(repeat):
        sim = Simulation(scene, load_vehicle(vehicle or scene.vehicle), load_pilot(pilot or scene.pilot))
        t_pilot = t_vehicle = 0.0
        n_pilot = 0
        pc = time.perf_counter
        t0 = pc()
        while not sim.done:
            if sim.step_count % sim.pilot_divider == 0:
                a = pc()
                sim._task_and_pilot()
                t_pilot += pc() - a
                n_pilot += 1
                if sim.done:
                    break
            a = pc()
            sim.vehicle.step(sim.controls, sim.dt)
            t_vehicle += pc() - a
            sim.step_count += 1
            sim.time_s = sim.step_count * sim.dt
            sim._check_limits()
        total = pc() - t0
        n = sim.step_count
        r = {"steps": n, "us_per_step": total / n * 1e6, "vehicle_us_per_step": t_vehicle / n * 1e6,
             "task_pilot_us_per_call": t_pilot / max(n_pilot, 1) * 1e6, "sim_time_s": sim.time_s}
        if not best or r["us_per_step"] < best["us_per_step"]:
            best = r
    return best


def whole_run(scene_name: str, vehicle: str | None, pilot: str | None) -> dict:
    with tempfile.TemporaryDirectory() as d:
        opts = RunOptions(scene_name, vehicle, pilot, out=d, plots=False, echo=None)
        sim, info = prepare(opts)
        t0 = time.perf_counter()
        res = fly(sim, info, [Recorder(sim.scene.record_rate_hz)], opts)
        wall = time.perf_counter() - t0
    return {"sim_time_s": res.summary["end_time_s"], "wall_s": wall,
            "real_time_factor": res.summary["end_time_s"] / wall}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default="depart-abort")
    ap.add_argument("--vehicle")
    ap.add_argument("--pilot")
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    cl = closed_loop_us(a.scene, a.vehicle, a.pilot, a.repeat)
    wr = whole_run(a.scene, a.vehicle, a.pilot)
    print(f"scene {a.scene}, vehicle {a.vehicle or load_scene(a.scene).vehicle}")
    print(f"closed-loop step (physics 100 Hz, task+pilot 50 Hz): {cl['us_per_step']:.1f} us/step "
          f"(best of {a.repeat}, {cl['steps']} steps)")
    print(f"  vehicle step (FCS + forces + RK4 + outputs): {cl['vehicle_us_per_step']:.1f} us/step")
    print(f"  task + pilot (cues, decision, controller):   {cl['task_pilot_us_per_call']:.1f} us/call")
    print(f"  JSBSim c172x reference: ~11 us/step; ratio {cl['us_per_step'] / 11.0:.1f}x")
    print(f"tpvrt run {a.scene} unpaced with recorder: {wr['sim_time_s']:.1f} s simulated in "
          f"{wr['wall_s']:.2f} s wall = {wr['real_time_factor']:.0f}x real time")


if __name__ == "__main__":
    main()
