"""The rerun sink: the one module that makes rerun calls (rerun-sdk 0.41, pinned).

Entity tree (world = the scene's local NED, declared RIGHT_HAND_Z_DOWN so up is up):
    world                      ViewCoordinates (static)
    world/scene                scene axes: yaw by the scene heading (static)
    world/scene/<mesh>         ground or sea plane, runway, course markers (static, logged once)
    world/scene/labels         course marker labels (static)
    world/ship, world/ship/model, world/ship/labels   ship pose per frame; its mesh (static)
    world/aircraft             aircraft pose per frame (Transform3D: NED position, 3-2-1 attitude)
    world/aircraft/model       aircraft mesh in body axes (static)
    world/trail                the last TRAIL_S seconds of the flight path (LineStrips3D)
    plots/<group>/<name_unit>  Scalars on the `sim_time` timeline (SERIES below)
    log/segments, log/events   TextLog: segment transitions (from the frames), sink events

Always saves `recording.rrd` into RunInfo.out_dir; `live` adds a viewer: "spawn" (start a native
viewer), "connect" (stream to a running one at `connect_url`) or "web" (serve the web viewer on
127.0.0.1 and print its URL). The file is written even when the RERUN environment variable says
"off": recording.rrd is part of every run folder.
"""

from __future__ import annotations

import math
import os
import time
import uuid
from collections import deque
from pathlib import Path
from typing import Any, Sequence

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from ..sinks.base import Frame, RunInfo
from .scene_geometry import Label, Mesh, SceneGeometry, quaternion_xyzw, scene_geometry

APP_ID = "tpvrt"
TIMELINE = "sim_time"
RECORDING_NAME = "recording.rrd"
TRAIL_S = 20.0
TRAIL_SAMPLE_S = 0.25
LIVE_MODES = (None, "spawn", "connect", "web")

WORLD = "world"
SCENE = "world/scene"
SHIP = "world/ship"
AIRCRAFT = "world/aircraft"
TRAIL = "world/trail"
SEGMENTS_LOG = "log/segments"
EVENTS_LOG = "log/events"

DEG = 180.0 / math.pi
# plots/<group>/<name>: (Frame field, scale to the named unit)
SERIES: dict[str, tuple[tuple[str, str, float], ...]] = {
    "position": (("x_m", "x_m", 1.0), ("y_m", "y_m", 1.0), ("h_m", "h_m", 1.0)),
    "velocity": (("u_mps", "u_mps", 1.0), ("v_mps", "v_mps", 1.0), ("w_mps", "w_mps", 1.0),
                 ("groundspeed_mps", "groundspeed_mps", 1.0), ("airspeed_mps", "airspeed_mps", 1.0),
                 ("climb_rate_mps", "climb_rate_mps", 1.0)),
    "attitude": (("phi_deg", "phi_rad", DEG), ("theta_deg", "theta_rad", DEG), ("psi_deg", "psi_rad", DEG)),
    "rates": (("p_degps", "p_radps", DEG), ("q_degps", "q_radps", DEG), ("r_degps", "r_radps", DEG)),
    "controls": (("lon_norm", "lon_norm", 1.0), ("lat_norm", "lat_norm", 1.0), ("col_norm", "col_norm", 1.0),
                 ("ped_norm", "ped_norm", 1.0)),
    "commands": (("cmd_lon_si", "cmd_lon_si", 1.0), ("cmd_lat_si", "cmd_lat_si", 1.0),
                 ("cmd_vert_si", "cmd_vert_si", 1.0), ("cmd_dir_si", "cmd_dir_si", 1.0)),
    "pilot_accel": (("ax_pilot_mps2", "ax_pilot_mps2", 1.0), ("ay_pilot_mps2", "ay_pilot_mps2", 1.0),
                    ("az_pilot_mps2", "az_pilot_mps2", 1.0)),
    "segment": (("index", "segment_index", 1.0),),
}
SERIES_PATHS = {f"plots/{g}/{name}": (field, scale) for g, items in SERIES.items() for name, field, scale in items}


# ---------------------------------------------------------------- stream and layout

def new_stream(recording_id: str | None = None) -> rr.RecordingStream:
    """A RecordingStream that is enabled whatever RERUN says (we always want recording.rrd)."""
    saved = os.environ.pop("RERUN", None)
    try:
        return rr.RecordingStream(APP_ID, recording_id=recording_id or str(uuid.uuid4()))
    finally:
        if saved is not None:
            os.environ["RERUN"] = saved


def blueprint() -> rrb.Blueprint:
    """3D view with a chase camera tracking the aircraft; main time series; the text log."""
    chase = rrb.EyeControls3D(kind=rrb.Eye3DKind.Orbital, tracking_entity=AIRCRAFT,
                              position=(-45.0, -25.0, -25.0), look_target=(0.0, 0.0, 0.0),
                              eye_up=(0.0, 0.0, -1.0))
    view3d = rrb.Spatial3DView(origin=WORLD, name="scene (NED)", eye_controls=chase)
    plots = rrb.Vertical(
        rrb.Tabs(rrb.TimeSeriesView(origin="plots/position", name="position (task axes) m"),
                 rrb.TimeSeriesView(origin="plots/velocity", name="velocity m/s")),
        rrb.Tabs(rrb.TimeSeriesView(origin="plots/attitude", name="attitude deg"),
                 rrb.TimeSeriesView(origin="plots/rates", name="rates deg/s")),
        rrb.Tabs(rrb.TimeSeriesView(origin="plots/controls", name="controls"),
                 rrb.TimeSeriesView(origin="plots/commands", name="commands (SI of mode)"),
                 rrb.TimeSeriesView(origin="plots/pilot_accel", name="pilot accel m/s2")),
        rrb.TextLogView(origin="log", name="segments and events"),
        row_shares=[3, 3, 3, 2],
    )
    return rrb.Blueprint(rrb.Horizontal(view3d, plots, column_shares=[3, 2]), collapse_panels=True)


def attach_sinks(rec: rr.RecordingStream, rrd_path: Path | None, live: str | None = None,
                 connect_url: str | None = None, grpc_port: int = 9876, web_port: int = 9090) -> str | None:
    """File sink plus the chosen live sink; returns the viewer URL to print (web), else None."""
    if live not in LIVE_MODES:
        raise ValueError(f"live must be one of {LIVE_MODES}, got {live!r}")
    sinks: list[Any] = []
    url = None
    if rrd_path is not None:
        sinks.append(rr.FileSink(str(rrd_path)))
    if live == "spawn":
        rr.spawn(port=grpc_port, connect=False)
        sinks.append(rr.GrpcSink(f"rerun+http://127.0.0.1:{grpc_port}/proxy"))
    elif live == "connect":
        sinks.append(rr.GrpcSink(connect_url))
    elif live == "web":
        server = rr.GrpcServerSink(bind_ip="127.0.0.1", port=grpc_port)
        sinks.append(server)
        rr.serve_web_viewer(web_port=web_port, open_browser=False, connect_to=server.uri)
        from urllib.parse import quote
        url = f"http://127.0.0.1:{web_port}/?url={quote(server.uri, safe='')}"
    if sinks:
        rec.set_sinks(*sinks, default_blueprint=blueprint())
    return url


# ---------------------------------------------------------------- static scene

def _log_mesh(rec: rr.RecordingStream, path: str, mesh: Mesh) -> None:
    rec.log(path, rr.Mesh3D(vertex_positions=mesh.vertices_m, triangle_indices=mesh.faces,
                            vertex_normals=mesh.vertex_normals, vertex_colors=mesh.vertex_colors), static=True)


def _log_labels(rec: rr.RecordingStream, path: str, labels: Sequence[Label]) -> None:
    if labels:
        rec.log(path, rr.Points3D([lb.position_m for lb in labels], labels=[lb.text for lb in labels],
                                  colors=[lb.color for lb in labels], radii=1.0, show_labels=True), static=True)


def log_static_scene(rec: rr.RecordingStream, geometry: SceneGeometry) -> None:
    """Everything that never changes, once, with static=True."""
    rec.log(WORLD, rr.ViewCoordinates.RIGHT_HAND_Z_DOWN, static=True)
    rec.log(SCENE, rr.Transform3D(rotation=rr.RotationAxisAngle(axis=(0, 0, 1), radians=geometry.heading_rad)),
            static=True)
    for mesh in geometry.fixed:
        _log_mesh(rec, f"{SCENE}/{mesh.name}", mesh)
    _log_labels(rec, f"{SCENE}/labels", geometry.fixed_labels)
    if geometry.ship is not None:
        _log_mesh(rec, f"{SHIP}/model", geometry.ship)
        _log_labels(rec, f"{SHIP}/labels", geometry.ship_labels)
    _log_mesh(rec, f"{AIRCRAFT}/model", geometry.aircraft)
    rec.log(TRAIL, rr.LineStrips3D.from_fields(colors=(255, 210, 60, 255), radii=0.25), static=True)
    for path in SERIES_PATHS:
        rec.log(path, rr.SeriesLines(names=path.rsplit("/", 1)[1], widths=1.5), static=True)


def _segment_text(index: int, name: str) -> str:
    return f"segment {index}: {name}"


# ---------------------------------------------------------------- the live sink

class RerunSink:
    """Sink (tpvrt/sinks/base.py) logging each frame to rerun; see the module docstring."""

    name = "rerun"

    def __init__(self, rate_hz: float | None = 30.0, live: str | None = None, connect_url: str | None = None,
                 grpc_port: int = 9876, web_port: int = 9090, trail_s: float = TRAIL_S):
        if live not in LIVE_MODES:
            raise ValueError(f"live must be one of {LIVE_MODES}, got {live!r}")
        self.rate_hz = rate_hz
        self.live, self.connect_url = live, connect_url
        self.grpc_port, self.web_port = grpc_port, web_port
        self.trail_s = trail_s
        self.rec: rr.RecordingStream | None = None
        self.rrd_path: Path | None = None
        self.viewer_url: str | None = None
        self._ship = False
        self._trail: deque[tuple[float, float, float, float]] = deque()
        self._segment: tuple[int, str] | None = None
        self._frames = 0
        self._write_s = 0.0
        self._write_max_s = 0.0

    def open(self, info: RunInfo) -> None:
        geometry = scene_geometry(info)
        self._ship = geometry.ship is not None
        self.rec = new_stream()
        if info.out_dir is not None:
            Path(info.out_dir).mkdir(parents=True, exist_ok=True)
            self.rrd_path = Path(info.out_dir) / RECORDING_NAME
        self.viewer_url = attach_sinks(self.rec, self.rrd_path, self.live, self.connect_url,
                                       self.grpc_port, self.web_port)
        if self.viewer_url:
            print(f"rerun web viewer: {self.viewer_url}", flush=True)
        self.rec.send_property("run", rr.AnyValues(scene=info.scene_name, vehicle=info.vehicle_name,
                                                   pilot=info.pilot_name))
        log_static_scene(self.rec, geometry)

    def write(self, frame: Frame) -> None:
        t0 = time.perf_counter()
        rec = self.rec
        rec.set_time(TIMELINE, duration=frame.time_s)
        rec.log(AIRCRAFT, rr.Transform3D(
            translation=(frame.north_m, frame.east_m, frame.down_m),
            quaternion=rr.Quaternion(xyzw=quaternion_xyzw(frame.phi_rad, frame.theta_rad, frame.psi_rad))))
        if self._ship:
            rec.log(SHIP, rr.Transform3D(
                translation=(frame.ship_north_m, frame.ship_east_m, frame.ship_down_m),
                quaternion=rr.Quaternion(xyzw=quaternion_xyzw(0.0, 0.0, frame.ship_heading_rad))))
        self._log_trail(frame)
        for path, (field, scale) in SERIES_PATHS.items():
            rec.log(path, rr.Scalars(getattr(frame, field) * scale))
        segment = (frame.segment_index, frame.segment)
        if segment != self._segment:
            rec.log(SEGMENTS_LOG, rr.TextLog(_segment_text(*segment), level=rr.TextLogLevel.INFO))
            self._segment = segment
        self._frames += 1
        dt = time.perf_counter() - t0
        self._write_s += dt
        self._write_max_s = max(self._write_max_s, dt)

    def _log_trail(self, frame: Frame) -> None:
        trail = self._trail
        if not trail or frame.time_s - trail[-1][0] >= TRAIL_SAMPLE_S:
            trail.append((frame.time_s, frame.north_m, frame.east_m, frame.down_m))
        while trail and frame.time_s - trail[0][0] > self.trail_s:
            trail.popleft()
        points = [p[1:] for p in trail]
        points.append((frame.north_m, frame.east_m, frame.down_m))
        self.rec.log(TRAIL, rr.LineStrips3D([points]))

    def event(self, time_s: float, text: str) -> None:
        if self.rec is None:
            return
        self.rec.set_time(TIMELINE, duration=time_s)
        self.rec.log(EVENTS_LOG, rr.TextLog(text, level=rr.TextLogLevel.INFO))

    def close(self) -> dict[str, Any]:
        if self.rec is not None:
            self.rec.flush()
            self.rec.disconnect()   # writes the rrd footer
            self.rec = None
        figures: dict[str, Any] = {"rerun_frames": self._frames}
        if self._frames:
            figures["rerun_write_mean_us"] = round(1e6 * self._write_s / self._frames, 1)
            figures["rerun_write_max_us"] = round(1e6 * self._write_max_s, 1)
        if self.rrd_path is not None:
            figures["rerun_recording"] = str(self.rrd_path)
        return figures


# ---------------------------------------------------------------- a finished run, in bulk

def log_finished_run(frames: Sequence[Frame], info: RunInfo, rrd_path: Path | str | None = None,
                     events: Sequence[tuple[float, str]] = (), live: str | None = None,
                     connect_url: str | None = None, grpc_port: int = 9876, web_port: int = 9090) -> Path | None:
    """Log a whole finished run with send_columns (every frame; trail at 10 Hz).

    Writes `rrd_path` (default: RunInfo.out_dir/recording.rrd) and returns it; `live` as for
    RerunSink, e.g. to replay a run folder into a viewer."""
    if rrd_path is None and info.out_dir is not None:
        rrd_path = Path(info.out_dir) / RECORDING_NAME
    rrd_path = Path(rrd_path) if rrd_path is not None else None
    geometry = scene_geometry(info)
    rec = new_stream()
    url = attach_sinks(rec, rrd_path, live, connect_url, grpc_port, web_port)
    if url:
        print(f"rerun web viewer: {url}", flush=True)
    log_static_scene(rec, geometry)
    if frames:
        _send_frames(rec, frames, geometry.ship is not None)
    for time_s, text in events:
        rec.set_time(TIMELINE, duration=time_s)
        rec.log(EVENTS_LOG, rr.TextLog(text, level=rr.TextLogLevel.INFO))
    rec.flush()
    rec.disconnect()
    return rrd_path


def _column(frames: Sequence[Frame], field: str) -> np.ndarray:
    return np.fromiter((getattr(f, field) for f in frames), dtype=np.float64, count=len(frames))


def _send_frames(rec: rr.RecordingStream, frames: Sequence[Frame], ship: bool) -> None:
    t = _column(frames, "time_s")
    times = [rr.TimeColumn(TIMELINE, duration=t)]
    pos = np.column_stack([_column(frames, f) for f in ("north_m", "east_m", "down_m")])
    quat = quaternion_xyzw(_column(frames, "phi_rad"), _column(frames, "theta_rad"), _column(frames, "psi_rad"))
    rec.send_columns(AIRCRAFT, indexes=times, columns=rr.Transform3D.columns(translation=pos, quaternion=quat))
    if ship:
        spos = np.column_stack([_column(frames, f) for f in ("ship_north_m", "ship_east_m", "ship_down_m")])
        zeros = np.zeros(len(frames))
        squat = quaternion_xyzw(zeros, zeros, _column(frames, "ship_heading_rad"))
        rec.send_columns(SHIP, indexes=times, columns=rr.Transform3D.columns(translation=spos, quaternion=squat))
    for path, (field, scale) in SERIES_PATHS.items():
        rec.send_columns(path, indexes=times, columns=rr.Scalars.columns(scalars=_column(frames, field) * scale))
    # trail: at 10 Hz, each row the sampled history of the last TRAIL_S seconds plus the head
    dt_s = float(np.median(np.diff(t))) if len(t) > 1 else 0.1
    step = max(1, int(round(0.1 / dt_s)))
    sample = max(1, int(round(TRAIL_SAMPLE_S / dt_s)))
    rows = np.arange(0, len(frames), step)
    strips = []
    for i in rows:
        first = int(np.searchsorted(t, t[i] - TRAIL_S))
        hist = np.arange(first - first % sample, i, sample)
        hist = hist[hist >= first]
        strips.append(np.vstack([pos[hist], pos[i:i + 1]]).astype(np.float32))
    rec.send_columns(TRAIL, indexes=[rr.TimeColumn(TIMELINE, duration=t[rows])],
                     columns=rr.LineStrips3D.columns(strips=strips).partition(np.ones(len(rows), dtype=int)))
    # segment transitions
    idx = _column(frames, "segment_index")
    starts = [0] + [i for i in range(1, len(frames)) if idx[i] != idx[i - 1] or frames[i].segment != frames[i - 1].segment]
    rec.send_columns(SEGMENTS_LOG, indexes=[rr.TimeColumn(TIMELINE, duration=t[starts])],
                     columns=rr.TextLog.columns(text=[_segment_text(frames[i].segment_index, frames[i].segment)
                                                      for i in starts],
                                                level=[rr.TextLogLevel.INFO] * len(starts)))
