#!/usr/bin/env python3
"""Open-loop parameter sweep: the node's own plan (`pta_walker plan`) for every combination of
node-parameter values, played in the simulation of one scenario; one line per combination.

  sweep.py flat --set gait.swing_height=0.02,0.03,0.04 --set gait.double_support_duration=0.5,1 \
      --out /tmp/sweep [--steps 6] [--jobs 2]

Each combination is the scenario with those node_parameters overridden (its file written to
--out/<combo>/<scenario>.yaml, reports next to it). Used to back the gait-default suggestions in
tests/sim/README.md with numbers; not part of the test suite.
"""

from __future__ import annotations

import argparse
import itertools
import json
import statistics
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import yaml

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from ptasim import scenario  # noqa: E402


def parse_set(text: str):
    name, _, values = text.partition("=")
    if not name or not values:
        raise argparse.ArgumentTypeError(f"--set NAME=V1,V2,...: got {text!r}")
    return name, [yaml.safe_load(v) for v in values.split(",")]


def line(rep: dict) -> str:
    v = [x for x in rep["touchdown_velocity_mps"] if x is not None]
    r = [x for x in rep["touchdown_peak_force_ratio"] if x is not None]
    apex = [e["apex_z_m"] for e in rep["touchdown_events"] if e.get("apex_z_m") is not None]

    def pct(x):
        return "  -  " if x is None else f"{x * 100:5.1f}"

    def mm(x):
        return "  -  " if x is None else f"{x * 1000:5.1f}"
    return (f"steps {rep['steps_completed']:2d}/{rep['plan_summary']['steps']:<2d} "
            + (f"FELL {rep['fall_time_s']:6.2f}s " if rep["fell"] else "no fall     ")
            + f"vz med {statistics.median(v) * 100 if v else float('nan'):5.2f} max "
              f"{max(v) * 100 if v else float('nan'):5.2f} cm/s  F/W max {max(r) if r else float('nan'):4.2f}  "
            + f"apex med {statistics.median(apex) * 1000 if apex else float('nan'):5.1f} mm  "
            + f"CoP in(ss) {pct(rep['contact_cop_inside_fraction_single_support'])} % "
              f"min {mm(rep['contact_cop_min_margin_m'])} mm  "
            + f"sensZMP in(ss) {pct(rep['zmp_inside_fraction_single_support'])} % "
              f"min {mm(rep['zmp_min_margin_m'])} mm  "
            + f"track max {rep['tracking_error']['max_abs_rad']:.3f}  "
              f"qd max {rep['max_joint_speed_radps']:.2f}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scenario")
    ap.add_argument("--set", dest="sets", type=parse_set, action="append", default=[],
                    metavar="NAME=V1,V2")
    ap.add_argument("--out", required=True)
    ap.add_argument("--steps", type=int)
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args(argv)
    base = scenario.load(args.scenario)
    raw = yaml.safe_load(base.path.read_text())
    names = [n for n, _ in args.sets]
    combos = list(itertools.product(*[vals for _, vals in args.sets])) or [()]
    out = Path(args.out)

    def run(combo):
        tag = "_".join(f"{n.split('.')[-1]}={v}" for n, v in zip(names, combo)) or "base"
        d = out / tag
        d.mkdir(parents=True, exist_ok=True)
        sc = dict(raw)
        sc["node_parameters"] = dict(raw.get("node_parameters") or {}, **dict(zip(names, combo)))
        path = d / f"{base.name}.yaml"
        path.write_text(yaml.safe_dump(sc, sort_keys=False))
        cmd = [sys.executable, str(HERE / "run_open_loop.py"), "--plan", "--scenario", str(path),
               "--report", str(d / "report.json"), "--trace", str(d / "trace.npz")]
        if args.steps:
            cmd += ["--steps", str(args.steps)]
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=1800)
        if r.returncode != 0:
            return tag, f"error: {(r.stderr.strip().splitlines() or ['?'])[-1]}"
        return tag, line(json.loads((d / "report.json").read_text()))

    with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as ex:
        for tag, text in ex.map(run, combos):
            print(f"{tag:48s} {text}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
