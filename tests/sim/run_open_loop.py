#!/usr/bin/env python3
"""Play a walk plan CSV open loop in the MuJoCo simulation and write a JSON report.

  run_open_loop.py walk.csv --scenario flat --report out.json [--trace out.npz]
  run_open_loop.py --plan --scenario paper-exp1 --report out.json [--steps N] [--binary PATH]

With --plan the plan is made here by the node's own planner: the scenario's node_parameters are
written as a ROS 2 parameter file and `pta_walker plan --params F --steps N --rate R --out CSV`
runs (N: --steps, else the scenario's command.steps; R: the scenario's control.rate_hz); the
parameter file and the CSV are kept next to the report (<report stem>.params.yaml/.plan.csv) and
the planner's summary goes into the report under "plan_summary".

The CSV is what `pta_walker plan --out walk.csv` writes: a header with `t` and one column per
URDF joint (rad), one row per control tick. The robot starts in the plan's first pose, stands
for the scenario's run.settle_s, then every tick receives a window of the next --window-points
rows, as the node would publish them.

Exit status: 0 run done (the report says whether the robot fell), 1 the robot fell and
--fail-on-fall was given, 2 bad input (scenario, CSV, arguments).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from ptasim import csvplan, model, openloop, plan, scenario  # noqa: E402
from ptasim.follower import TrajectoryError  # noqa: E402
from ptasim.model import ModelError  # noqa: E402
from ptasim.urdf_info import UrdfError  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv", nargs="?", help="plan CSV (or --plan)")
    ap.add_argument("--plan", action="store_true",
                    help="make the plan with `pta_walker plan` from the scenario's node_parameters")
    ap.add_argument("--steps", type=int, help="with --plan: steps (default: the scenario's command.steps)")
    ap.add_argument("--binary", help="with --plan: the pta_walker binary "
                                     "(default: $PTA_WALKER_BIN or target/release/pta_walker)")
    ap.add_argument("--scenario", default="flat", help="scenario name (tests/sim/scenarios) or .yaml path")
    ap.add_argument("--report", required=True, help="JSON report to write")
    ap.add_argument("--trace", help="also write the recorded run (npz) for render.py / plots.py")
    ap.add_argument("--duration", type=float, help="s after settling (default: min(scenario, plan + 1 s))")
    ap.add_argument("--window-points", type=int,
                    help="points per window (default: the scenario's control.window_points)")
    ap.add_argument("--accelerations", action="store_true",
                    help="send the CSV's <joint>.acc columns (quintic interpolation)")
    ap.add_argument("--fixed-base", type=float, metavar="HEIGHT",
                    help="weld the base to the world at HEIGHT m (servo tests in the air)")
    ap.add_argument("--urdf", default=str(model.DEFAULT_URDF))
    ap.add_argument("--fail-on-fall", action="store_true", help="exit 1 if the robot fell")
    ap.add_argument("--max-wall", type=float, default=600.0, help="wall-clock limit, s (default 600)")
    args = ap.parse_args(argv)
    if args.duration is not None and args.duration <= 0:
        print("error: --duration must be > 0", file=sys.stderr)
        return 2
    if bool(args.csv) == bool(args.plan):
        print("error: give either a plan CSV or --plan", file=sys.stderr)
        return 2
    if not args.plan and (args.steps is not None or args.binary):
        print("error: --steps and --binary go with --plan", file=sys.stderr)
        return 2
    if args.steps is not None and args.steps < 1:
        print("error: --steps must be >= 1", file=sys.stderr)
        return 2
    plan_extra = {}
    try:
        sc = scenario.load(args.scenario)
        csv_path = args.csv
        if args.plan:
            rep_path = Path(args.report)
            # named after the report (several runs may share a directory)
            csv_path, params_path, summary = plan.make(
                sc, rep_path.parent, binary=args.binary, steps=args.steps,
                urdf=args.urdf if args.urdf != str(model.DEFAULT_URDF) else None,
                stem=rep_path.with_suffix("").name)
            plan_extra = {"plan_summary": summary, "plan_params_file": str(params_path)}
        window_points = args.window_points or int(sc.node_parameter("control.window_points"))
        sim, extra = openloop.run(csv_path, sc, duration_s=args.duration,
                                  window_points=window_points,
                                  with_accelerations=args.accelerations,
                                  fixed_base_height=args.fixed_base, max_wall_s=args.max_wall,
                                  urdf_path=args.urdf)
    except (scenario.ScenarioError, csvplan.PlanError, plan.PlanCommandError, ModelError, UrdfError,
            TrajectoryError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    extra.update(plan_extra)
    rep = sim.report(extra)
    Path(args.report).write_text(json.dumps(rep, indent=2) + "\n")
    if args.trace:
        openloop.save_trace(sim, args.trace)
    tr = rep["tracking_error"]
    print(f"{rep['scenario']}: {rep['sim_time_s']:.2f} s simulated in {rep['wall_time_s']:.2f} s "
          f"({rep['realtime_factor']:.1f}x real time); fell={rep['fell']}"
          + (f" at {rep['fall_time_s']:.3f} s ({rep['fall_reason']})" if rep["fell"] else "")
          + f"; steps={rep['steps_completed']}; tracking rms={tr['rms_rad']:.4f} rad "
          f"max={tr['max_abs_rad']:.4f} rad; zmp inside={rep['zmp_inside_fraction']} "
          f"min margin={rep['zmp_min_margin_m']}")
    print(f"report: {args.report}" + (f", trace: {args.trace}" if args.trace else ""))
    return 1 if (args.fail_on_fall and rep["fell"]) else 0


if __name__ == "__main__":
    sys.exit(main())
