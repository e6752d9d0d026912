"""The recorder sink: timeseries.csv, one row per recorded frame, written as the run goes.

Rows are flushed about once a second, so a crash, a full disk or Ctrl-C loses at most that much;
the file is readable at every moment. Columns are the scalar fields of `Frame` with the same
names (units in the names), then `mode_*`, `auth_*`, `wow_count` and the frame's extras.
`read_frames` reads a file back into Frames (replay, viewers, tests).
"""

from __future__ import annotations

import csv
import dataclasses
import math
import time
from pathlib import Path

from .sinks.base import Frame, RunInfo

_SCALARS = [f.name for f in dataclasses.fields(Frame)
            if f.name not in ("modes", "wow", "authority", "extras")]
_AXES = ("lon", "lat", "vert", "dir")
_STR_FIELDS = {"segment"}
_INT_FIELDS = {"segment_index"}


class Recorder:
    name = "recorder"

    def __init__(self, rate_hz: float = 20.0, filename: str = "timeseries.csv"):
        self.rate_hz, self.filename = rate_hz, filename
        self.rows = 0
        self.errors = 0
        self._file = None
        self._writer = None
        self._columns: list[str] | None = None
        self._last_flush = 0.0
        self.path: Path | None = None

    def open(self, info: RunInfo) -> None:
        self.path = Path(info.out_dir) / self.filename
        self._file = open(self.path, "w", newline="")
        self._writer = csv.writer(self._file)

    def write(self, frame: Frame) -> None:
        if self._writer is None:
            return
        extras = sorted(frame.extras)
        if self._columns is None:
            self._columns = (_SCALARS + [f"mode_{a}" for a in _AXES] + [f"auth_{a}" for a in _AXES]
                             + ["wow_count"] + extras)
            self._extras = extras
            self._safe(self._writer.writerow, self._columns)
        row = [_fmt(getattr(frame, n)) for n in _SCALARS]
        row += list(frame.modes) + list(frame.authority) + [sum(frame.wow)]
        row += [_fmt(frame.extras.get(k, math.nan)) for k in self._extras]
        self._safe(self._writer.writerow, row)
        self.rows += 1
        now = time.monotonic()
        if now - self._last_flush > 1.0:
            self._last_flush = now
            self._safe(self._file.flush)

    def _safe(self, fn, *args) -> None:
        try:
            fn(*args)
        except OSError:
            self.errors += 1       # e.g. disk full: keep flying, report it in the summary

    def event(self, time_s: float, text: str) -> None:
        pass

    def close(self) -> dict:
        if self._file is not None:
            try:
                self._file.close()
            except OSError:
                self.errors += 1
            self._file = self._writer = None
        return {"rows": self.rows, "write_errors": self.errors, "file": self.filename}


def _fmt(v) -> str:
    if isinstance(v, (bool, str, int)):
        return str(v)
    if isinstance(v, (float, int)) or hasattr(v, "__float__"):   # numpy scalars too
        v = float(v)
        return repr(round(v, 9)) if math.isfinite(v) else "nan"
    return str(v)


def read_columns(path: Path | str) -> dict[str, list]:
    """timeseries.csv as columns: floats where they parse, strings otherwise."""
    if not Path(path).is_file():      # e.g. a device: never read an endless stream
        raise OSError(f"{path} is not a regular file")
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader, None)
        if header is None:            # an empty file: a run that stopped before its first row
            return {}
        cols: dict[str, list] = {h: [] for h in header}
        for row in reader:
            if len(row) != len(header):
                break                       # a torn last line of an interrupted run
            for h, v in zip(header, row):
                cols[h].append(v)
    for h, vals in cols.items():
        if h in _STR_FIELDS or h.startswith(("mode_", "auth_")):
            continue
        try:
            cols[h] = [float(v) for v in vals]
        except ValueError:
            pass
    return cols


def read_frames(path: Path | str) -> list[Frame]:
    """Read a timeseries.csv back into Frames (wow as that many loaded points)."""
    cols = read_columns(path)
    n = len(cols.get("time_s", []))
    names = set(cols)
    extra_names = [h for h in cols if h not in _SCALARS and not h.startswith(("mode_", "auth_"))
                   and h != "wow_count"]
    frames = []
    for i in range(n):
        kw = {}
        for name in _SCALARS:
            if name in names:
                v = cols[name][i]
                kw[name] = int(v) if name in _INT_FIELDS else v
        kw.setdefault("segment", "")
        frames.append(Frame(
            **kw,
            modes=tuple(cols.get(f"mode_{a}", [""] * n)[i] for a in _AXES),
            wow=(True,) * int(cols.get("wow_count", [0] * n)[i]),
            authority=tuple(cols.get(f"auth_{a}", ["pilot"] * n)[i] for a in _AXES),
            extras={k: cols[k][i] for k in extra_names}))
    return frames
