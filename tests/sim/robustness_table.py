#!/usr/bin/env python3
"""Markdown tables of run_batch summaries (the README's "Robustness batches" figures):

  robustness_table.py docs/robustness/before/*.json [--plot push_survival.png]
  robustness_table.py docs/robustness/push_catch/push-*.json --plot after.png \
      --before docs/robustness/before/push-*.json     (before dashed, after solid)

Terrain / model-error summaries give one row each (success rate with n, endings, medians and
maxima of the ground truth); push summaries (label push-DIRECTION-IMPULSE) give the survival
table per direction and level, split by the support state at the push. --plot draws survival
against impulse per direction (matplotlib)."""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from pathlib import Path


def fmt(x, f=".2f"):
    return "-" if x is None else format(x, f)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("summaries", nargs="+")
    ap.add_argument("--plot")
    ap.add_argument("--before", nargs="+", default=[],
                    help="push summaries of an earlier walker, drawn dashed in --plot")
    args = ap.parse_args(argv)
    fams, pushes = [], {}
    for p in args.summaries:
        d = json.loads(Path(p).read_text())
        lab = d["label"]
        if lab.startswith("push-"):
            _, direction, level = lab.split("-")
            pushes.setdefault(direction, {})[float(level)] = d
        else:
            fams.append(d)
    before = {}
    for p in args.before:
        d = json.loads(Path(p).read_text())
        _, direction, level = d["label"].split("-")
        before.setdefault(direction, {})[float(level)] = d
    if fams:
        print("| family | n | crossed | fell | stalled | stopped short | true steps: median (min) | "
              "fall time: median (min), s | crossed runs: peak tilt median (max), deg | "
              "crossed runs: abs yaw drift median (max), rad | crossed runs: abs lateral drift median (max), cm | "
              "single-support edge-loaded share: median (max), % | touchdown speed, run median: median (max), cm/s | "
              "wall (2 jobs) |")
        print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for d in fams:
            rows = [r for r in d["rows"] if r["ending"] != "node_failed"]
            e = {k: sum(1 for r in d["rows"] if r["ending"] == k)
                 for k in ("crossed", "fell", "stalled", "stopped_short", "node_failed")}
            n = len(rows)
            crossed = [r for r in rows if r["ending"] == "crossed"]
            fell = [r for r in rows if r["ending"] == "fell"]

            def mm(rs, k, absval=False, scale=1.0, f1=".1f", lo=False):
                v = [r[k] for r in rs if r.get(k) is not None]
                if absval:
                    v = [abs(x) for x in v]
                if not v:
                    return "-"
                v = [x * scale for x in v]
                return f"{statistics.median(v):{f1}} ({(min(v) if lo else max(v)):{f1}})"
            print(f"| `{d['label']}` | {n} | **{e['crossed']} ({100 * e['crossed'] / n:.0f} %)** | "
                  f"{e['fell']} | {e['stalled']} | {e['stopped_short']} | {mm(rows, 'steps', f1='.0f', lo=True)} | "
                  f"{mm(fell, 'fall_time_s', lo=True)} | {mm(crossed, 'peak_tilt_deg')} | "
                  f"{mm(crossed, 'yaw_drift_rad', True, f1='.2f')} | "
                  f"{mm(crossed, 'lateral_drift_m', True, 100.0)} | {mm(rows, 'ss_edge_loaded_pct', f1='.0f')} | "
                  f"{mm(rows, 'touchdown_speed_median_cms', f1='.2f')} | {d['wall_s'] / 60:.1f} min |"
                  + (f" node_failed {e['node_failed']} |" if e["node_failed"] else ""))
    if pushes:
        levels = sorted({lv for v in pushes.values() for lv in v})
        print()
        print("| direction | " + " | ".join(f"{lv:.1f} N s" for lv in levels) + " |")
        print("|---" * (len(levels) + 1) + "|")
        for direction in ("forward", "backward", "left", "right"):
            if direction not in pushes:
                continue
            cells = []
            for lv in levels:
                d = pushes[direction].get(lv)
                if d is None:
                    cells.append("-")
                    continue
                ps = d["summary"].get("push_survival", {})
                a = ps.get("all", {"n": 0, "survived": 0})
                sg = ps.get("single support", {"n": 0, "survived": 0})
                db = ps.get("double support", {"n": 0, "survived": 0})
                cells.append(f"**{a['survived']}/{a['n']}** (single {sg['survived']}/{sg['n']}, "
                             f"double {db['survived']}/{db['n']})")
            print(f"| {direction} | " + " | ".join(cells) + " |")
        if args.plot:
            import matplotlib
            matplotlib.use("Agg")
            import matplotlib.pyplot as plt
            fig, ax = plt.subplots(figsize=(5.5, 3.6), dpi=110)

            def curve(v):
                xs = sorted(v)
                ys = [100 * v[x]["summary"]["push_survival"]["all"]["rate"] for x in xs]
                ns = [v[x]["summary"]["push_survival"]["all"]["n"] for x in xs]
                return xs, ys, ns
            for i, (direction, v) in enumerate(sorted(pushes.items())):
                xs, ys, ns = curve(v)
                color = f"C{i}"
                ax.plot(xs, ys, marker="o", color=color,
                        label=f"{direction} (n = {min(ns)}-{max(ns)} per point)")
                if direction in before:
                    bx, by, _ = curve(before[direction])
                    ax.plot(bx, by, marker="x", linestyle="--", color=color, alpha=0.6,
                            label=f"{direction}, before")
            ax.set_xlabel("impulse on base_link over 0.1 s, N s")
            ax.set_ylabel("survived (no fall), %")
            ax.set_ylim(-5, 105)
            ax.grid(alpha=0.3)
            ax.set_title("flat, a push at a uniformly random time over steps 2-3"
                         + ("\nafter (solid), before (dashed)" if before else ", before"), fontsize=8)
            ax.legend(fontsize=7)
            fig.tight_layout()
            fig.savefig(args.plot)
            print(f"\nplot: {args.plot}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
