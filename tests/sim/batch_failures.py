#!/usr/bin/env python3
"""What the failures of a batch look like: one line per run that did not cross.

  batch_failures.py DIR [DIR ...]      (the per-seed reports that run_batch wrote)

For each run: its ending and time; the last touchdown before the end (foot, time before the
fall, sole frame height, vertical / horizontal speed at contact) and its foothold: the share of
that sole's rectangle (10 x 8 cm, turned by the trunk's yaw at the end of the run: an
approximation) that lies over a raised terrain box (top >= 3 mm; ramps left out), from the
report's terrain and the sole position at the contact; how many touchdowns of the run landed
across a block edge (foothold 10-90 %); and the number of
touchdowns with more horizontal than vertical speed at contact (the sole hit something while
moving forward: a toe or heel stub, or a slide). The node's own last touchdown message before
the end (from its log: "touched down early, X s into the swing: higher ground" / "late ...
lower ground"), with X against the earliest the node accepts a touchdown
(contact.min_swing_fraction x Ts): an early touchdown reported exactly at that minimum means
the swing sole was already in contact before it (a toe or heel on a block's face or corner, or
dragging), which the node then took as higher ground. Pushes: support state and node phase at
the push. Heuristics for reading a batch, not ground truth: the report's "truth" is that.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

SOLE = (0.10, 0.08)


def _inside(px, py, box):
    cx, cy, _ = box["pos"]
    c, s = math.cos(-box["yaw_rad"]), math.sin(-box["yaw_rad"])
    dx, dy = px - cx, py - cy
    u, v = c * dx - s * dy, s * dx + c * dy
    if abs(box.get("pitch_rad", 0.0)) > 1e-9:
        return np.zeros_like(px, bool)
    return (np.abs(u) <= box["size"][0] / 2) & (np.abs(v) <= box["size"][1] / 2)


def foothold(xy, yaw, terrain) -> float | None:
    """Share of the sole rectangle at xy (yaw) over raised boxes (top >= 3 mm)."""
    if not terrain:
        return None
    n = 21
    a = np.linspace(-SOLE[0] / 2, SOLE[0] / 2, n)
    b = np.linspace(-SOLE[1] / 2, SOLE[1] / 2, n)
    A, B = np.meshgrid(a, b)
    c, s = math.cos(yaw), math.sin(yaw)
    px, py = xy[0] + c * A - s * B, xy[1] + s * A + c * B
    height = np.zeros_like(px)
    for box in terrain:
        if abs(box.get("pitch_rad", 0.0)) > 1e-9:
            continue
        top = box.get("top_z_m", box["pos"][2] + box["size"][2] / 2)
        height = np.where(_inside(px, py, box), np.maximum(height, top), height)
    return float(np.mean(height >= 0.003 - 1e-9))


def node_touchdowns(rep: dict) -> list[dict]:
    """The node's touchdown messages (sim time, foot, early/late, seconds into the swing)."""
    path = (rep.get("run_info") or {}).get("node_stderr")
    if not path or not Path(path).exists():
        return []
    out = []
    for line in Path(path).read_text().splitlines():
        if "touched down" not in line or "[pta_walker]" not in line:
            continue
        try:
            t = float(line.split("] [", 1)[1].split("]", 1)[0])
            msg = line.split("[pta_walker]: ", 1)[1]
            foot = msg.split(" ", 1)[0]
            kind = "early" if "early" in msg else ("late" if "late" in msg else "?")
            into = float(msg.split(", ", 1)[1].split(" s into", 1)[0])
        except (IndexError, ValueError):
            continue
        out.append({"t": t, "foot": foot, "kind": kind, "into_swing_s": into})
    return out


def describe(rep: dict) -> dict:
    t = rep["truth"]
    end = rep["fall_time_s"] if rep["fell"] else rep["sim_time_s"]
    yaw = t.get("yaw_drift_rad") or 0.0
    tds = rep["touchdown_events"]
    before = [e for e in tds if e["t_contact_s"] <= end]
    last = before[-1] if before else None
    out = {"seed": rep["seed"], "ending": t["ending"], "end_s": end, "steps": t["steps"],
           "touchdowns": len(tds)}
    holds = [foothold(e["sole_xy_m"], yaw, rep["terrain"]) for e in tds]
    if rep["terrain"]:
        out["edge_footholds"] = sum(1 for h in holds if h is not None and 0.1 <= h <= 0.9)
    out["stubs"] = sum(1 for e in tds if e["speed_mps"] and e["vz_mps"] is not None
                       and math.sqrt(max(e["speed_mps"] ** 2 - e["vz_mps"] ** 2, 0)) > abs(e["vz_mps"])
                       and e["speed_mps"] > 0.03)
    if last:
        h = math.sqrt(max(last["speed_mps"] ** 2 - last["vz_mps"] ** 2, 0))
        out["last"] = {"foot": last["foot"], "before_end_s": end - last["t_contact_s"],
                       "z_mm": last["sole_z_m"] * 1000, "vz_cms": -last["vz_mps"] * 100,
                       "vh_cms": h * 100, "foothold": holds[tds.index(last)]}
    params = rep.get("node_parameters", {})
    ts = params.get("gait.single_support_duration", 2.0)
    frac = params.get("contact.min_swing_fraction", 0.6)
    node_td = [x for x in node_touchdowns(rep) if x["t"] <= end]
    if node_td:
        x = node_td[-1]
        out["node_last"] = dict(x, before_end_s=end - x["t"],
                                at_min_fraction=abs(x["into_swing_s"] - frac * ts) < 0.006)
    if rep.get("pushes"):
        out["pushes"] = [{k: p.get(k) for k in ("impulse_ns", "direction", "support", "node_phase",
                                               "lateral_toward", "single_support_elapsed_s",
                                               "fell_after_s")} for p in rep["pushes"]]
    return out


def main(argv=None) -> int:
    dirs = [Path(a) for a in (sys.argv[1:] if argv is None else argv)]
    if not dirs or any(a in ("-h", "--help") for a in map(str, dirs)):
        print(__doc__)
        return 0 if dirs else 2
    for d in dirs:
        files = sorted(d.glob("*-s*.json"), key=lambda p: int(p.stem.rsplit("-s", 1)[1]))
        if not files:
            print(f"error: no per-seed reports in {d}", file=sys.stderr)
            return 2
        print(f"== {d}")
        for f in files:
            rep = json.loads(f.read_text())
            x = describe(rep)
            line = f"seed {x['seed']:>3} {x['ending']:<13} t={x['end_s']:6.2f} steps {x['steps']:>2}"
            if "edge_footholds" in x:
                line += f" edge-footholds {x['edge_footholds']}/{x['touchdowns']}"
            line += f" stubs {x['stubs']}"
            if "last" in x and x["ending"] != "crossed":
                L = x["last"]
                fh = "-" if L["foothold"] is None else f"{L['foothold'] * 100:.0f}%"
                line += (f" | last touchdown {L['foot']} {L['before_end_s']:.2f} s before, z "
                         f"{L['z_mm']:.1f} mm, v_z {L['vz_cms']:.1f} / v_h {L['vh_cms']:.1f} cm/s, "
                         f"on a block {fh}")
            if "node_last" in x and x["ending"] != "crossed":
                L = x["node_last"]
                line += (f" | node: {L['foot']} {L['kind']} {L['into_swing_s']:.3f} s into the swing"
                         + (" (= the minimum: in contact before)" if L["at_min_fraction"] and L["kind"] == "early" else "")
                         + f", {L['before_end_s']:.2f} s before the end")
            for p in x.get("pushes", []):
                line += (f" | push {p['impulse_ns']} {p['direction']} in {p['support']} "
                         f"(node {p['node_phase']}"
                         + (f", {p['lateral_toward']}" if p.get("lateral_toward") else "")
                         + (f", {p['single_support_elapsed_s']:.2f} s into single"
                            if p.get("single_support_elapsed_s") is not None else "") + ")"
                         + (f" fell {p['fell_after_s']:.2f} s later" if p.get("fell_after_s") else ""))
            print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
