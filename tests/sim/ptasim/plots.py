"""Matplotlib figures of a recorded run (a trace .npz from run_open_loop.py --trace, or the
dict of Recorder.arrays()): the measured ZMP over the support polygons (as the paper's Fig. 10
and 12), time series of the joints, the feet and the ZMP, and the Cartesian trajectories (Fig. 8
and 11)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402

FOOT_COLOURS = {"left": "tab:blue", "right": "tab:red"}


def _sides(tr):
    return [str(s) for s in tr["sides"]]


def footprints(tr, min_gap_s=0.1):
    """(side, rectangle) for the middle sample of every loaded interval of every foot; intervals
    separated by less than `min_gap_s` (contact flicker) count as one."""
    out = []
    loaded = tr["loaded_sensor_t"]
    rects = tr["sole_rects"]
    st = tr["sensor_t"]
    ft = _fall_time(tr)
    if np.isfinite(ft):
        keep = st <= ft
        loaded, rects, st = loaded[keep], rects[keep], st[keep]
    for k, s in enumerate(_sides(tr)):
        on = loaded[:, k].astype(bool)
        intervals = []
        i, n = 0, len(on)
        while i < n:
            if on[i]:
                j = i
                while j < n and on[j]:
                    j += 1
                if intervals and st[i] - st[intervals[-1][1] - 1] < min_gap_s:
                    intervals[-1][1] = j
                else:
                    intervals.append([i, j])
                i = j
            else:
                i += 1
        for i, j in intervals:
            out.append((s, rects[(i + j - 1) // 2, k]))
    return out


def _terrain_boxes(tr) -> list[dict]:
    """The scenario's terrain boxes stored in the trace (none if absent or unreadable)."""
    import json
    try:
        return json.loads(str(tr["terrain"])) if "terrain" in tr else []
    except ValueError:
        return []


def _fall_time(tr) -> float:
    return float(tr["fall_time"]) if "fall_time" in tr else np.nan


def _terrain_outlines(ax, tr):
    """Terrain boxes (top view), clipped to the walked area so a long raised floor stays readable."""
    for k, b in enumerate(_terrain_boxes(tr)):
        cx, cy, cz = b["pos"]
        sx, sy, sz = b["size"]
        yaw = b.get("yaw_rad", 0.0)
        c, s_ = np.cos(yaw), np.sin(yaw)
        corners = np.array([[cx + c * u - s_ * v, cy + s_ * u + c * v]
                            for u, v in ((sx / 2, sy / 2), (-sx / 2, sy / 2), (-sx / 2, -sy / 2), (sx / 2, -sy / 2))])
        ax.add_patch(Polygon(corners, closed=True, fill=True, facecolor="peru", alpha=0.18,
                             edgecolor="saddlebrown", lw=1.0, ls="--",
                             label=f"terrain (top {cz + sz / 2:.3f} m)" if k == 0 else None))


def zmp_figure(tr, path, title=None):
    fig, ax = plt.subplots(figsize=(10, 5.0))
    _terrain_outlines(ax, tr)
    for s, rect in footprints(tr):
        ax.add_patch(Polygon(rect, closed=True, fill=True, alpha=0.07, color=FOOT_COLOURS.get(s, "grey")))
        ax.add_patch(Polygon(rect, closed=True, fill=False, lw=1.0, color=FOOT_COLOURS.get(s, "grey")))
    z = tr["zmp"].copy()
    m = tr["zmp_margin"].copy()
    ft = _fall_time(tr)
    if np.isfinite(ft):                      # as in the report: up to the fall
        after = tr["sensor_t"] > ft
        z[after] = np.nan
        m[after] = np.nan
    ok = np.isfinite(z[:, 0])
    # NaN samples (no support / unloaded) break the line instead of being bridged
    ax.plot(z[:, 0], z[:, 1], "-", color="black", lw=1.0, label="measured ZMP (sensors)")
    out = ok & np.isfinite(m) & (m < 0)
    if out.any():
        ax.plot(z[out, 0], z[out, 1], "x", color="crimson", ms=4, label="ZMP outside support")
    com = tr["com_sensor_t"].copy()
    if np.isfinite(ft):
        com[tr["sensor_t"] > ft] = np.nan
    ax.plot(com[:, 0], com[:, 1], "--", color="tab:green", lw=0.9, label="CoM ground projection")
    for s in _sides(tr):
        ax.plot([], [], color=FOOT_COLOURS.get(s, "grey"), lw=6, alpha=0.3, label=f"{s} sole (loaded)")
    if np.isfinite(m).any():
        ax.text(0.01, 0.99, f"ZMP inside support: {np.mean(m[np.isfinite(m)] >= 0) * 100:.1f} % of samples, "
                f"min margin {np.nanmin(m) * 1000:.1f} mm"
                + (f"; fell at {ft:.2f} s (not shown after)" if np.isfinite(ft) else ""),
                transform=ax.transAxes, va="top", fontsize=8)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.grid(True, lw=0.3)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), fontsize=8, ncol=3, frameon=False)
    # frame the walk (footprints, ZMP, CoM), not the whole terrain
    pts = [r for _, r in footprints(tr)]
    pts = np.vstack(pts + [z[ok], com[np.isfinite(com[:, 0])]])
    lo, hi = np.nanmin(pts, axis=0), np.nanmax(pts, axis=0)
    pad = 0.02
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_title(title or f"ZMP over the support polygons: {tr['scenario']}")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def timeseries_figure(tr, path, joints=None, title=None):
    t = tr["t"]
    names = [str(n) for n in tr["joint_names"]]
    joints = joints or [n for n in names if n.startswith("l_")]
    fig, axes = plt.subplots(4, 1, figsize=(10, 10), sharex=True)
    ax = axes[0]
    for n in joints:
        i = names.index(n)
        line, = ax.plot(t, tr["q"][:, i], lw=1.0, label=n)
        ax.plot(t, tr["qref"][:, i], "--", lw=0.8, color=line.get_color())
    ax.set_ylabel("joint (rad)\nsolid: measured\ndashed: reference")
    ax.legend(fontsize=7, ncol=5, loc="upper right")
    ax = axes[1]
    for s in _sides(tr):
        ax.plot(t, tr[f"sole_{s}"][:, 2] * 100, color=FOOT_COLOURS.get(s), lw=1.0, label=f"{s} sole z")
    ax.set_ylabel("sole height (cm)")
    ax.legend(fontsize=8)
    ax = axes[2]
    for s in _sides(tr):
        ax.plot(t, tr[f"fn_{s}"], color=FOOT_COLOURS.get(s), lw=1.0, label=f"{s} normal force")
    if "weight_n" in tr:
        ax.axhline(float(tr["weight_n"]), color="grey", lw=0.7, ls=":", label="weight")
    ax.set_ylabel("force (N)")
    ax.legend(fontsize=8)
    ax = axes[3]
    st = tr["sensor_t"]
    ax.plot(st, tr["zmp"][:, 0], lw=1.0, label="ZMP x")
    ax.plot(st, tr["zmp"][:, 1], lw=1.0, label="ZMP y")
    ax.plot(st, tr["com_sensor_t"][:, 0], ":", lw=0.9, label="CoM x")
    ax.plot(st, tr["com_sensor_t"][:, 1], ":", lw=0.9, label="CoM y")
    ax.plot(st, tr["zmp_margin"], lw=1.0, color="black", label="ZMP margin")
    ax.set_ylabel("m")
    ax.set_xlabel("sim time (s)")
    ax.legend(fontsize=8, ncol=5)
    ft = _fall_time(tr)
    for a in axes:
        a.grid(True, lw=0.3)
        if np.isfinite(ft):
            a.axvline(ft, color="crimson", lw=1.0)
    axes[0].set_title(title or f"run: {tr['scenario']}")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def trajectories_figure(tr, path, title=None):
    """Cartesian trajectories as simulated (the paper's Fig. 8: x, y, z over time; Fig. 11: the
    sagittal plane): base_link origin (the hip), the whole-body CoM and both sole frames, with
    the terrain's side profile under the sagittal paths."""
    t = tr["t"]
    tracks = [("hip (base_link)", tr["base_pos"], "black", "-"),
              ("CoM", tr["com"], "tab:green", ":")]
    tracks += [(f"{s} sole", tr[f"sole_{s}"], FOOT_COLOURS.get(s), "-") for s in _sides(tr)]
    fig = plt.figure(figsize=(10, 10))
    grid = fig.add_gridspec(4, 1, height_ratios=[1, 1, 1, 1.3])
    axes = [fig.add_subplot(grid[i]) for i in range(3)]
    for a in axes[1:]:
        a.sharex(axes[0])
    for k, (ax, label) in enumerate(zip(axes, ("x (m)", "y (m)", "z (m)"))):
        for name, p, colour, ls in tracks:
            ax.plot(t, p[:, k], ls, color=colour, lw=1.0, label=name)
        ax.set_ylabel(label)
        ax.grid(True, lw=0.3)
    axes[0].legend(fontsize=8, ncol=4, loc="upper left")
    axes[2].set_xlabel("sim time (s)")
    ax = fig.add_subplot(grid[3])
    for name, p, colour, ls in tracks:
        ax.plot(p[:, 0], p[:, 2], ls, color=colour, lw=1.0, label=name)
    # the terrain under the soles' paths (half a sole width either side); boxes beside them
    # would only clutter the side view
    ys = np.concatenate([tr[f"sole_{s}"][:, 1] for s in _sides(tr)])
    y_lo, y_hi = np.nanmin(ys) - 0.04, np.nanmax(ys) + 0.04
    shown = [b for b in _terrain_boxes(tr)
             if b["pos"][1] - b["size"][1] / 2 < y_hi and b["pos"][1] + b["size"][1] / 2 > y_lo]
    for k, b in enumerate(shown):
        (cx, _, cz), (sx, _, sz) = b["pos"], b["size"]
        ax.fill_between([cx - sx / 2, cx + sx / 2], cz - sz / 2, cz + sz / 2, color="peru",
                        alpha=0.3, lw=0, label="terrain under the feet (side view)" if k == 0 else None)
    xs = np.concatenate([p[:, 0] for _, p, _, _ in tracks])
    zs = np.concatenate([p[:, 2] for _, p, _, _ in tracks])
    ax.set_xlim(np.nanmin(xs) - 0.05, np.nanmax(xs) + 0.05)
    ax.set_ylim(min(0.0, np.nanmin(zs)) - 0.01, np.nanmax(zs) + 0.06)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.set_title("sagittal plane", fontsize=10)
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=8, ncol=5, loc="upper left")
    ft = _fall_time(tr)
    if np.isfinite(ft):
        for a in axes:
            a.axvline(ft, color="crimson", lw=1.0)
    axes[0].set_title(title or f"trajectories: {tr['scenario']}")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
