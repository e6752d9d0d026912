"""The task's own performance standards, checked from a run's recorded time series.

Standards are data in the scene file (`[standards]`); this module only evaluates them:
- depart_abort (ADS-33E): peak groundspeed within [min, max]; the cockpit ends within
  `cockpit_within` of the endpoint and never passes it; altitude, heading and lateral position held.
- stationkeeping: every segment's commanded position/altitude/heading reached and held within
  tolerance, settled no later than `settle_within` after the segment began.
Each check is {name, value, limit, passed}, in SI, for summary.json.
"""

from __future__ import annotations

import math

from ..units import wrap_pi


def _check(name, value, limit, passed, unit):
    return {"name": name, "value": float(value), "limit": float(limit) if not isinstance(limit, (list, tuple)) else [float(x) for x in limit],
            "unit": unit, "passed": bool(passed)}


def cockpit_x(cols, station_m) -> list[float]:
    px, py, _ = station_m
    return [x + px * math.cos(th) * math.cos(ps) - py * math.sin(ps)
            for x, th, ps in zip(cols["x_m"], cols["theta_rad"], cols["heading_task_rad"])]


def evaluate(standards: dict, cols: dict, station_m, segments_expected: list[str],
             outcome: str) -> dict:
    if not standards or not cols.get("time_s"):
        return {}
    kind = standards["kind"]
    checks = [_check("outcome completed", 1.0 if outcome == "completed" else 0.0, 1.0,
                     outcome == "completed", "-")]
    if kind == "depart_abort":
        checks += _depart_abort(standards, cols, station_m)
    else:
        checks += _stationkeeping(standards, cols)
    return {"kind": kind, "passed": all(c["passed"] for c in checks), "checks": checks}


def _depart_abort(st, cols, station_m):
    out = []
    gs_max = max(cols["groundspeed_mps"])
    lo, hi = st.get("groundspeed_min", 0.0), st.get("groundspeed_max", math.inf)
    out.append(_check("peak groundspeed", gs_max, [lo, hi], lo <= gs_max <= hi, "m/s"))
    xc = cockpit_x(cols, station_m)
    end = st["endpoint_x"]
    out.append(_check("cockpit distance to endpoint at the end", abs(end - xc[-1]),
                      st["cockpit_within"], abs(end - xc[-1]) <= st["cockpit_within"], "m"))
    out.append(_check("cockpit overshoot past endpoint", max(xc) - end, 0.0, max(xc) <= end, "m"))
    alt0 = cols["altitude_m"][0]
    dalt = max(abs(a - alt0) for a in cols["altitude_m"])
    if "altitude_tolerance" in st:
        out.append(_check("altitude deviation", dalt, st["altitude_tolerance"],
                          dalt <= st["altitude_tolerance"], "m"))
    dpsi = max(abs(wrap_pi(h)) for h in cols["heading_task_rad"])
    if "heading_tolerance" in st:
        out.append(_check("heading deviation", dpsi, st["heading_tolerance"],
                          dpsi <= st["heading_tolerance"], "rad"))
    dy = max(abs(y) for y in cols["y_m"])
    if "lateral_tolerance" in st:
        out.append(_check("lateral deviation", dy, st["lateral_tolerance"],
                          dy <= st["lateral_tolerance"], "m"))
    return out


def _stationkeeping(st, cols):
    out = []
    t = cols["time_s"]
    seg = cols["segment_index"]
    tol = {"x_position": st.get("position_tolerance", 1.0), "y_position": st.get("position_tolerance", 1.0),
           "altitude": st.get("altitude_tolerance", 1.0), "heading": st.get("heading_tolerance", 0.1)}
    actual = {"x_position": cols["x_m"], "y_position": cols["y_m"], "altitude": cols["altitude_m"],
              "heading": cols["heading_task_rad"]}
    settle_limit = st.get("settle_within", math.inf)
    idx_all = sorted(set(int(s) for s in seg))
    for k in idx_all:
        rows = [i for i, s in enumerate(seg) if int(s) == k]
        name = cols["segment"][rows[0]]
        for axis, mode_col, cmd_col in (("lon", "mode_lon", "cmd_lon_si"), ("lat", "mode_lat", "cmd_lat_si"),
                                        ("vert", "mode_vert", "cmd_vert_si"), ("dir", "mode_dir", "cmd_dir_si")):
            mode = cols[mode_col][rows[0]]
            if mode not in actual:
                continue
            err = [actual[mode][i] - cols[cmd_col][i] for i in rows]
            if mode == "heading":
                err = [wrap_pi(e) for e in err]
            # settle time: from the segment start until the error stays inside the tolerance
            last_out = None
            for j, e in enumerate(err):
                if abs(e) > tol[mode]:
                    last_out = j
            if last_out is None:
                settle = 0.0
            elif last_out == len(err) - 1:
                settle = math.inf
            else:
                settle = t[rows[last_out + 1]] - t[rows[0]]
            unit = "rad" if mode == "heading" else "m"
            out.append(_check(f"segment '{name}' {mode} final error", abs(err[-1]), tol[mode],
                              abs(err[-1]) <= tol[mode], unit))
            out.append(_check(f"segment '{name}' {mode} settle time", settle if math.isfinite(settle) else 1e9,
                              settle_limit, settle <= settle_limit, "s"))
    return out
