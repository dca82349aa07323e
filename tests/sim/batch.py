#!/usr/bin/env python3
"""Run one scenario family over a range of seeds in lockstep with the node, in parallel, and
summarise the ground truth (the reports' "truth", report.py): one table, per-seed reports and
a summary JSON.

  tests/sim/run_batch FAMILY --seeds 1-40 --out DIR [--jobs 2] [--node-arg ARG ...]
      [--set KEY=VALUE ...] [--binary PATH] [--label TEXT]

FAMILY: a scenario name (tests/sim/scenarios) or .yaml path. Each seed N runs
`run_scenario FAMILY --seed N --report DIR/FAMILY-sN.json [--set ...] [--node-arg ...]` as its
own process (each leases its own ROS_DOMAIN_ID), at most --jobs at a time. Seeds: `1-40`,
`1,3,7` or both (`1-5,9`).

Figures (over the seeds whose run completed; a run whose node failed is counted apart):
- success rate: share of seeds whose truth.ending is "crossed" (nothing else counts);
- endings: how many crossed / fell / stalled / stopped_short / node_failed;
- median and max over the seeds of: peak trunk tilt (deg), |yaw drift| (rad), |lateral
  drift| (m), the smallest single-support CoP margin to the supported region (mm; min over the
  run), the single-support edge-loaded share (%), true steps, and the median touchdown speed
  of the run (cm/s, the report's touchdown_velocity_mps over counted touchdowns);
- with pushes: survival (no fall) per push support state at its start (single / double) and,
  for lateral pushes in single support, toward the swing or the stance side.
- lean recognition, the node's log against the pushes applied: each push recognised as a
  push within 0.3 s of its start, as tipping only, or not at all; push recognitions at no
  push (terrain or a step's aftermath taken for a push) and tipping recognitions.

The summary JSON (DIR/summary.json, or --summary PATH) holds the command, the table's
figures, wall times and one compact row per seed; the full reports stay in DIR. Deterministic:
the same seed gives the same report except rosnode.NONDETERMINISTIC_KEYS.

Exit status: 0 all runs done (whatever their endings), 2 bad arguments, 3 a run failed to
start or its node failed (the table still shows the others).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from ptasim import scenario  # noqa: E402

RUN_SCENARIO = HERE / "run_scenario"
ENDINGS = ("crossed", "fell", "stalled", "stopped_short", "node_failed")


def parse_seeds(text: str) -> list[int]:
    out = []
    for part in text.split(","):
        part = part.strip()
        if not part:
            continue
        if "-" in part:
            a, b = part.split("-", 1)
            if not (a.isdigit() and b.isdigit()) or int(a) > int(b):
                raise ValueError(f"bad seed range {part!r} (expected e.g. 1-40)")
            out.extend(range(int(a), int(b) + 1))
        elif part.isdigit():
            out.append(int(part))
        else:
            raise ValueError(f"bad seed {part!r}")
    if not out:
        raise ValueError("no seeds")
    if len(set(out)) != len(out):
        raise ValueError("a seed is given twice")
    return out


def row(seed: int, rep: dict | None, code: int, wall: float, err: str | None) -> dict:
    if rep is None:
        return {"seed": seed, "ending": "node_failed", "exit": code, "error": err, "wall_s": wall}
    t = rep["truth"]
    v = [x for x in rep.get("touchdown_velocity_mps", []) if x is not None]
    ss = t["single_support_cop_margin_m"]
    r = {"seed": seed, "ending": t["ending"], "exit": code, "steps": t["steps"],
         "steps_required": t["steps_required"], "touchdowns": rep["steps_completed"],
         "fall_time_s": rep.get("fall_time_s"), "peak_tilt_deg": t.get("peak_tilt_deg"),
         "yaw_drift_rad": t.get("yaw_drift_rad"), "lateral_drift_m": t.get("lateral_drift_m"),
         "forward_progress_m": t.get("forward_progress_m"),
         "ss_cop_margin_min_mm": ss["min"] * 1000 if ss["min"] is not None else None,
         "ss_edge_loaded_pct": t["single_support_edge_loaded_fraction"] * 100
         if t["single_support_edge_loaded_fraction"] is not None else None,
         "touchdown_speed_median_cms": statistics.median(v) * 100 if v else None,
         "rejected_touchdowns": len(t["rejected_touchdowns"]),
         "zmp_inside_fraction": rep.get("zmp_inside_fraction"),
         "sim_time_s": rep.get("sim_time_s"), "wall_s": wall,
         "stopped_reason": rep.get("stopped_reason"), "error": rep.get("error"),
         "halted_at_s": (rep.get("node") or {}).get("halted_at_s"),
         "catch_at_s": (rep.get("node") or {}).get("catch_at_s") or [],
         "leans_recognised": [(x["t_s"], x["cause"])
                              for x in (rep.get("node") or {}).get("leans_recognised") or []]}
    if rep.get("pushes"):
        r["pushes"] = [{k: p.get(k) for k in ("impulse_ns", "direction", "direction_deg",
                                               "t_start_s", "t_after_settle_s", "support", "stance_side",
                                               "lateral_toward", "single_support_elapsed_s",
                                               "double_support_elapsed_s", "node_phase",
                                               "survived", "fell_after_s", "applied")}
                       for p in rep["pushes"]]
    if rep.get("model_error", {}).get("drawn"):
        d = rep["model_error"]["drawn"]
        r["model_error"] = {k: (statistics.mean(v.values()) if isinstance(v, dict) and v
                                and not isinstance(next(iter(v.values())), list) else v)
                            for k, v in d.items() if k != "link_com_offset_m"}
    if rep["terrain"]:
        r["terrain_boxes"] = len(rep["terrain"])
    return r


def _med_max(rows, key, absval=False):
    v = [r[key] for r in rows if r.get(key) is not None]
    if absval:
        v = [abs(x) for x in v]
    if not v:
        return None, None
    return statistics.median(v), max(v)


def _min(rows, key):
    v = [r[key] for r in rows if r.get(key) is not None]
    return min(v) if v else None


def summarise(rows: list[dict]) -> dict:
    done = [r for r in rows if r["ending"] != "node_failed"]
    counts = {e: sum(1 for r in rows if r["ending"] == e) for e in ENDINGS}
    s = {"runs": len(rows), "completed": len(done), "endings": counts,
         "success_rate": counts["crossed"] / len(done) if done else None}
    for key, absval in (("peak_tilt_deg", False), ("yaw_drift_rad", True),
                        ("lateral_drift_m", True), ("ss_cop_margin_min_mm", False),
                        ("ss_edge_loaded_pct", False), ("steps", False),
                        ("touchdown_speed_median_cms", False), ("forward_progress_m", False)):
        med, mx = _med_max(done, key, absval)
        s[key] = {"median": med, "max": mx, "min": _min(done, key) if not absval else None}
    crossed = [r for r in done if r["ending"] == "crossed"]
    s["crossed_runs"] = {}
    for key, absval in (("peak_tilt_deg", False), ("yaw_drift_rad", True), ("lateral_drift_m", True)):
        med, mx = _med_max(crossed, key, absval)
        s["crossed_runs"][key] = {"median": med, "max": mx}
    fell = [r for r in done if r["ending"] == "fell"]
    s["fall_time_s"] = {"median": _med_max(fell, "fall_time_s")[0], "min": _min(fell, "fall_time_s")}
    # The node's fall prediction against the truth: a halt before the fall (its lead time), a
    # fall it did not predict, a halt in a run that did not fall (a false alarm, or a fall the
    # halt prevented: the truth cannot tell those apart).
    halted = [r for r in done if r.get("halted_at_s") is not None]
    lead = [r["fall_time_s"] - r["halted_at_s"] for r in fell
            if r.get("halted_at_s") is not None and r.get("fall_time_s") is not None
            and r["halted_at_s"] <= r["fall_time_s"]]
    s["fall_prediction"] = {
        "falls": len(fell), "predicted": len(lead),
        "lead_time_s": {"median": statistics.median(lead) if lead else None,
                        "min": min(lead) if lead else None},
        "halts_without_fall": sum(1 for r in halted if r["ending"] != "fell")}
    caught = [r for r in done if r.get("catch_at_s")]
    s["catch_steps"] = {"runs": len(caught), "steps": sum(len(r["catch_at_s"]) for r in caught),
                        "runs_fell": sum(1 for r in caught if r["ending"] == "fell")}
    pushes = [(p, r) for r in done for p in r.get("pushes", []) if p.get("applied")]
    s["lean_recognition"] = lean_recognition(done)
    if pushes:
        by = {}
        for p, _r in pushes:
            sup = (p.get("support") or "none").split("_")[0]
            keys = [f"all", f"{sup} support"]
            if p.get("lateral_toward"):
                keys.append(f"single support, toward the {p['lateral_toward']}")
            for k in keys:
                a = by.setdefault(k, [0, 0])
                a[0] += 1
                a[1] += bool(p.get("survived"))
        s["push_survival"] = {k: {"n": n, "survived": ok, "rate": ok / n} for k, (n, ok) in by.items()}
    return s


# A recognition this long after a push's start is that push's.
PUSH_WINDOW_S = 0.3


def lean_recognition(done: list[dict]) -> dict:
    """The node's recognitions (its log: push or tipping) against the pushes the simulator
    applied: each push recognised as a push within PUSH_WINDOW_S of its start, as tipping only,
    or not at all; push recognitions at no push (terrain or a step's aftermath taken for one)."""
    out = {"pushes": 0, "as_push": 0, "as_tipping_only": 0, "missed": 0,
           "push_at_no_push": 0, "runs_push_at_no_push": 0, "tipping": 0}
    for r in done:
        starts = [p["t_start_s"] for p in r.get("pushes", [])
                  if p.get("applied") and p.get("t_start_s") is not None]
        leans = r.get("leans_recognised") or []
        out["tipping"] += sum(1 for _, c in leans if c == "tipping")
        for t0 in starts:
            near = [c for t, c in leans if t0 <= t <= t0 + PUSH_WINDOW_S]
            out["pushes"] += 1
            key = "as_push" if "push" in near else "as_tipping_only" if near else "missed"
            out[key] += 1
        false = sum(1 for t, c in leans
                    if c == "push" and not any(t0 <= t <= t0 + PUSH_WINDOW_S for t0 in starts))
        out["push_at_no_push"] += false
        out["runs_push_at_no_push"] += bool(false)
    return out


def table(family: str, s: dict, wall: float) -> str:
    def f(x, fmt):
        return "-" if x is None else format(x, fmt)
    e = s["endings"]
    lines = [f"{family}: {s['runs']} seeds, {s['completed']} completed, success (crossed) "
             f"{f(s['success_rate'] and s['success_rate'] * 100, '.0f')} %  "
             f"[crossed {e['crossed']}, fell {e['fell']}, stalled {e['stalled']}, "
             f"stopped_short {e['stopped_short']}, node_failed {e['node_failed']}]; "
             f"wall {wall:.0f} s",
             f"  {'figure':<42} {'median':>9} {'max':>9} {'min':>9}"]
    names = {"peak_tilt_deg": "peak trunk tilt, deg", "yaw_drift_rad": "|yaw drift|, rad",
             "lateral_drift_m": "|lateral drift|, m", "forward_progress_m": "forward progress, m",
             "ss_cop_margin_min_mm": "single-support CoP margin (run min), mm",
             "ss_edge_loaded_pct": "single-support edge-loaded share, %",
             "steps": "true steps", "touchdown_speed_median_cms": "touchdown speed (run median), cm/s"}
    for k, label in names.items():
        v = s[k]
        lines.append(f"  {label:<42} {f(v['median'], '9.3f')} {f(v['max'], '9.3f')} {f(v['min'], '9.3f')}")
    c = s["crossed_runs"]
    lines.append(f"  {'crossed runs only: peak trunk tilt, deg':<42} {f(c['peak_tilt_deg']['median'], '9.3f')} "
                 f"{f(c['peak_tilt_deg']['max'], '9.3f')}")
    lines.append(f"  {'crossed runs only: |yaw drift|, rad':<42} {f(c['yaw_drift_rad']['median'], '9.3f')} "
                 f"{f(c['yaw_drift_rad']['max'], '9.3f')}")
    lines.append(f"  {'crossed runs only: |lateral drift|, m':<42} {f(c['lateral_drift_m']['median'], '9.3f')} "
                 f"{f(c['lateral_drift_m']['max'], '9.3f')}")
    fp = s.get("fall_prediction")
    if fp:
        lt = fp["lead_time_s"]
        lines.append(f"  fall prediction: {fp['predicted']} of {fp['falls']} falls halted before "
                     f"(lead median {f(lt['median'], '.2f')} s, min {f(lt['min'], '.2f')} s); "
                     f"{fp['halts_without_fall']} halts in runs that did not fall")
    cs = s.get("catch_steps")
    if cs and cs["runs"]:
        lines.append(f"  catch steps (a push or tipping caught with a step): {cs['steps']} in {cs['runs']} runs, "
                     f"{cs['runs_fell']} of those runs fell")
    lr = s.get("lean_recognition")
    if lr and (lr["pushes"] or lr["push_at_no_push"] or lr["tipping"]):
        lines.append(f"  lean recognition (node log against the pushes applied): {lr['pushes']} pushes: "
                     f"{lr['as_push']} recognised as a push within {PUSH_WINDOW_S} s, "
                     f"{lr['as_tipping_only']} as tipping only, {lr['missed']} not at all; "
                     f"{lr['push_at_no_push']} push recognitions at no push (in "
                     f"{lr['runs_push_at_no_push']} runs), {lr['tipping']} tipping recognitions")
    if "push_survival" in s:
        lines.append("  push survival (no fall):")
        for k, v in sorted(s["push_survival"].items()):
            lines.append(f"    {k:<40} {v['survived']:>3} / {v['n']:<3} ({v['rate'] * 100:.0f} %)")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="run_batch", description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog=__doc__.split("\n\n", 1)[1])
    ap.add_argument("family")
    ap.add_argument("--seeds", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--node-arg", action="append", default=[], metavar="ARG")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="sets")
    ap.add_argument("--binary")
    ap.add_argument("--summary", help="summary JSON path (default DIR/summary.json)")
    ap.add_argument("--label", help="a name for the table and the report files (default FAMILY)")
    args = ap.parse_args(argv)
    try:
        seeds = parse_seeds(args.seeds)
    except ValueError as exc:
        print(f"run_batch: error: --seeds: {exc}", file=sys.stderr)
        return 2
    if not 1 <= args.jobs <= 8:
        print("run_batch: error: --jobs must be 1..8", file=sys.stderr)
        return 2
    try:                                   # bad input fails here, before anything runs
        for sd in seeds[:1]:
            scenario.load(args.family, seed=sd, sets=args.sets)
    except scenario.ScenarioError as exc:
        print(f"run_batch: error: {exc}", file=sys.stderr)
        return 2
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    label = args.label or Path(args.family).stem

    def one(seed):
        rp = out / f"{label}-s{seed}.json"
        cmd = [str(RUN_SCENARIO), args.family, "--seed", str(seed), "--report", str(rp)]
        for a in args.sets:
            cmd += ["--set", a]
        for a in args.node_arg:
            cmd.append(f"--node-arg={a}")
        if args.binary:
            cmd += ["--binary", args.binary]
        w = time.monotonic()
        if rp.exists():
            rp.unlink()
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        wall = time.monotonic() - w
        rep = json.loads(rp.read_text()) if rp.exists() else None
        err = p.stderr.strip().splitlines()[-1] if p.returncode and p.stderr.strip() else None
        rep_row = row(seed, rep, p.returncode, wall, err)
        print(f"  seed {seed}: {rep_row['ending']}" + (f" ({err})" if err else "")
              + f", {wall:.0f} s", flush=True)
        if rep_row["ending"] == "node_failed":
            # What run_scenario said (the node's log is in it): kept, and shown.
            log = out / f"{label}-s{seed}.stderr.txt"
            log.write_text(p.stderr)
            tail = "\n".join(p.stderr.strip().splitlines()[-40:])
            print(f"run_batch: seed {seed} failed (exit {p.returncode}); {log}:\n{tail}",
                  file=sys.stderr, flush=True)
        return rep_row, cmd

    w0 = time.monotonic()
    print(f"run_batch: {label}: {len(seeds)} seeds, {args.jobs} jobs -> {out}", flush=True)
    with ThreadPoolExecutor(max_workers=args.jobs) as ex:
        results = list(ex.map(one, seeds))
    wall = time.monotonic() - w0
    rows = [r for r, _ in results]
    s = summarise(rows)
    print(table(label, s, wall))
    summary = {"family": args.family, "label": label, "seeds": args.seeds, "sets": args.sets,
               "node_args": args.node_arg, "binary": args.binary, "jobs": args.jobs,
               "command": "tests/sim/run_batch " + " ".join(sys.argv[1:] if argv is None else argv),
               "example_run": results[0][1], "wall_s": wall, "load_average_end": os.getloadavg(),
               "summary": s, "rows": rows,
               "definitions": "tests/sim/batch.py docstring; report.py 'Ground truth'"}
    sp = Path(args.summary) if args.summary else out / "summary.json"
    sp.parent.mkdir(parents=True, exist_ok=True)
    sp.write_text(json.dumps(summary, indent=1) + "\n")
    print(f"summary: {sp}")
    return 3 if any(r["ending"] == "node_failed" for r in rows) else 0


if __name__ == "__main__":
    sys.exit(main())
