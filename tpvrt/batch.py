"""Monte Carlo: the same task flown with many seeds (cue noise), faster than real time (seed
section VI: "a Monte Carlo type of analysis performed much faster than real time").

`tpvrt batch SCENE --seeds 1-20 [--jobs 2]` flies each seed headless and unpaced into
OUT/seed-N/ (timeseries.csv, summary.json), then writes OUT/batch.csv (one row per seed: outcome,
end time, each standards check's value and verdict) and OUT/batch.json (pass rates, and min /
mean / max of every check), and prints the table.
"""

from __future__ import annotations

import csv
import json
import re
import statistics
from concurrent.futures import ProcessPoolExecutor
from datetime import datetime
from pathlib import Path

from .errors import ConfigError


def parse_seeds(text: str) -> list[int]:
    """'1-20', '3,5,8' or '1-5,9' -> seeds."""
    seeds: list[int] = []
    try:
        for part in text.split(","):
            if "-" in part.strip()[1:]:
                a, b = part.split("-", 1)
                lo, hi = int(a), int(b)
                if hi < lo:
                    raise ValueError
                seeds += range(lo, hi + 1)
            else:
                seeds.append(int(part))
    except ValueError:
        raise ConfigError("--seeds", None, None, f"expected seeds like 1-20 or 1,4,7, got {text!r}") from None
    return seeds


UNIT_SLUGS = {"m/s": "mps", "-": "", "rad": "rad", "m": "m", "s": "s"}


def _slug(name: str) -> str:
    return re.sub(r"[^a-z0-9]+", "_", name.lower()).strip("_")


def fly_seed(scene: str, vehicle: str | None, pilot: str | None, duration_s: float | None,
             seed: int, out_dir: str) -> dict:
    """One headless run (also the worker of a process pool): its summary."""
    from .recorder import Recorder
    from .run import RunOptions, fly, prepare
    opts = RunOptions(scene, vehicle, pilot, Path(out_dir), duration_s, seed, plots=False, echo=None)
    sim, info = prepare(opts)
    return fly(sim, info, [Recorder(sim.scene.record_rate_hz)], opts).summary


def run_batch(scene: str, seeds: list[int], out: Path, vehicle: str | None = None,
              pilot: str | None = None, duration_s: float | None = None, jobs: int = 1,
              echo=print) -> dict:
    from .run import prepare, RunOptions
    prepare(RunOptions(scene, vehicle, pilot, out, duration_s))      # bad input fails here, once
    out.mkdir(parents=True, exist_ok=True)
    args = [(scene, vehicle, pilot, duration_s, s, str(out / f"seed-{s}")) for s in seeds]
    if jobs > 1:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            summaries = list(pool.map(fly_seed, *zip(*args)))
    else:
        summaries = [fly_seed(*a) for a in args]
    rows = []
    value_columns: dict[str, str] = {}          # check stem -> its value column
    for seed, s in zip(seeds, summaries):
        row = {"seed": seed, "outcome": s["outcome"], "end_time_s": s["end_time_s"],
               "standards_passed": bool(s.get("standards", {}).get("passed", False))}
        for c in s.get("standards", {}).get("checks", []):
            stem = _slug(c["name"])
            unit = UNIT_SLUGS.get(c["unit"], _slug(c["unit"]))
            value_key = f"{stem}_{unit}" if unit else stem
            value_columns[stem] = value_key
            row[value_key] = c["value"]
            row[f"{stem}_passed"] = c["passed"]
        rows.append(row)
        echo(f"seed {seed:4d}: {s['outcome']:10s} t = {s['end_time_s']:6.1f} s  standards "
             f"{'passed' if row['standards_passed'] else 'FAILED: ' + ', '.join(c['name'] for c in s.get('standards', {}).get('checks', []) if not c['passed'])}")
    columns = list(dict.fromkeys(k for r in rows for k in r))
    with open(out / "batch.csv", "w", newline="") as f:
        w = csv.DictWriter(f, columns)
        w.writeheader()
        w.writerows(rows)
    stats = {"scene": scene, "vehicle": summaries[0]["vehicle"], "pilot": summaries[0]["pilot"],
             "runs": len(rows), "completed": sum(r["outcome"] == "completed" for r in rows),
             "standards_pass_rate": sum(r["standards_passed"] for r in rows) / len(rows),
             "checks": {}}
    for stem, value_key in value_columns.items():
        vals = [r[value_key] for r in rows if value_key in r]
        stats["checks"][value_key] = {
            "pass_rate": sum(bool(r.get(f"{stem}_passed")) for r in rows) / len(rows),
            "min": min(vals), "mean": statistics.fmean(vals), "max": max(vals)}
    (out / "batch.json").write_text(json.dumps(stats, indent=2))
    echo(f"{stats['runs']} runs, {stats['completed']} completed, standards passed in "
         f"{100 * stats['standards_pass_rate']:.0f}%  -> {out}")
    return stats


def register(sub) -> None:
    p = sub.add_parser("batch", help="Monte Carlo: fly a scene with many seeds, tabulate its standards")
    p.add_argument("scene", help="scene name or path (cue noise makes seeds differ)")
    p.add_argument("--seeds", default="1-10", help="seeds, e.g. 1-20 or 1,4,7 (default 1-10)")
    p.add_argument("--vehicle")
    p.add_argument("--pilot")
    p.add_argument("--duration", type=float, help="time limit per run, s")
    p.add_argument("--jobs", type=int, default=1, help="runs in parallel (processes; default 1)")
    p.add_argument("--out", type=Path, help="folder (default: runs/batch-SCENE-TIMESTAMP)")
    p.set_defaults(func=cmd_batch)


def cmd_batch(args) -> int:
    seeds = parse_seeds(args.seeds)
    if args.jobs < 1:
        raise ConfigError("--jobs", None, None, "must be at least 1")
    out = args.out or Path("runs") / f"batch-{Path(args.scene).stem}-{datetime.now():%Y%m%d-%H%M%S}"
    run_batch(args.scene, seeds, out, args.vehicle, args.pilot, args.duration, args.jobs)
    return 0
