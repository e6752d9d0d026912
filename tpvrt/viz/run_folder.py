"""A finished run folder as the viewers need it: RunInfo (with the Scene when it still loads) and
the Frames of timeseries.csv (tpvrt/recorder.py's reader).

summary.json keys read: scene_file, scene, vehicle, pilot (tpvrt/run.py writes them).
"""

from __future__ import annotations

import json
from pathlib import Path

from ..errors import ConfigError
from ..frames import SceneReference
from ..recorder import read_frames
from ..sinks.base import Frame, RunInfo


def read_run(run_dir: Path | str) -> tuple[RunInfo, list[Frame]]:
    run_dir = Path(run_dir)
    csv_path = run_dir / "timeseries.csv"
    if not csv_path.exists():
        raise ConfigError(run_dir, None, None, "not a run folder: no timeseries.csv")
    frames = read_frames(csv_path)
    if not frames:
        raise ConfigError(csv_path, None, None, "no frames recorded")
    summary: dict = {}
    summary_path = run_dir / "summary.json"
    if summary_path.exists():
        try:
            summary = json.loads(summary_path.read_text())
        except (OSError, ValueError) as exc:
            raise ConfigError(summary_path, None, None, f"unreadable: {exc}") from None
    scene = _load_scene(summary)
    if scene is not None:
        kind, reference, name = scene.kind, scene.reference, scene.name
    else:       # the scene file is gone: enough to draw the run over a plain plane (or the sea)
        kind = "ship" if any(f.ship_north_m or f.ship_east_m for f in frames[:: max(1, len(frames) // 50)]) else "open"
        reference, name = SceneReference(0.0, 0.0, 0.0, 0.0), summary.get("scene", run_dir.name)
    info = RunInfo(scene_name=name, scene_kind=kind, reference=reference,
                   vehicle_name=summary.get("vehicle", ""), pilot_name=summary.get("pilot", ""),
                   out_dir=run_dir, scene=scene)
    return info, frames


def _load_scene(summary: dict):
    from ..task.scene import load_scene
    for key in ("scene_file", "scene"):
        name = summary.get(key)
        if name:
            try:
                return load_scene(name)
            except ConfigError:
                continue
    return None
