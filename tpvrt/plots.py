"""Run plots (PNG): time histories with segment boundaries, and phase planes (seed IX.C, Fig. 14)."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

FT = 0.3048
KT = 0.514444


def _segments(ax, cols):
    t, idx = cols["time_s"], cols["segment_index"]
    for i in range(1, len(t)):
        if idx[i] != idx[i - 1]:
            ax.axvline(t[i], color="0.6", lw=0.8, ls="--")
    ax.grid(True, lw=0.3)


def time_histories(cols: dict, out: Path, title: str) -> Path:
    t = cols["time_s"]
    deg = 180 / math.pi
    panels = [
        ("position (ft)", [("x", [x / FT for x in cols["x_m"]]), ("y", [y / FT for y in cols["y_m"]]),
                           ("wheel height", [h / FT for h in cols["altitude_m"]])]),
        ("speed (kt)", [("groundspeed", [v / KT for v in cols["groundspeed_mps"]]),
                        ("airspeed", [v / KT for v in cols["airspeed_mps"]])]),
        ("attitude (deg)", [("pitch", [v * deg for v in cols["theta_rad"]]),
                            ("pitch cmd", [v * deg for v in cols["theta_cmd_rad"]]),
                            ("roll", [v * deg for v in cols["phi_rad"]]),
                            ("heading", [v * deg for v in cols["heading_task_rad"]])]),
        ("controls (norm)", [("lon", cols["lon_norm"]), ("lat", cols["lat_norm"]),
                             ("col", cols["col_norm"]), ("ped", cols["ped_norm"])]),
        ("control activity (norm/s)", [("activity", cols["control_activity_norm_per_s"])]),
    ]
    if "model_power_total_w" in cols:     # a rotor model's power through the maneuver
        panels.append(("rotor power (kW)", [("total", [p / 1e3 for p in cols["model_power_total_w"]])]))
    fig, axes = plt.subplots(len(panels), 1, figsize=(10, 2.2 * len(panels)), sharex=True)
    for ax, (label, series) in zip(axes, panels):
        for name, ys in series:
            ax.plot(t, ys, lw=1.2, label=name, ls="--" if "cmd" in name else "-")
        ax.set_ylabel(label)
        ax.legend(loc="upper right", fontsize=7, ncol=4)
        _segments(ax, cols)
    axes[-1].set_xlabel("time (s)")
    fig.suptitle(title)
    fig.tight_layout()
    path = out / "time_histories.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def phase_plane(cols: dict, out: Path, title: str) -> Path:
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.5))
    a1.plot([x / FT for x in cols["x_m"]], [v / FT for v in cols["vx_task_mps"]], lw=1.2)
    a1.set_xlabel("x (ft)")
    a1.set_ylabel("x velocity (ft/s)")
    a1.grid(True, lw=0.3)
    a2.plot([h / FT for h in cols["altitude_m"]], [v / FT for v in cols["climb_rate_mps"]], lw=1.2)
    a2.set_xlabel("wheel height (ft)")
    a2.set_ylabel("climb rate (ft/s)")
    a2.grid(True, lw=0.3)
    fig.suptitle(title + ": phase planes")
    fig.tight_layout()
    path = out / "phase_plane.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path
