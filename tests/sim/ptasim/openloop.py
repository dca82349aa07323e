"""Open-loop driver: plays a plan CSV into the simulation as trajectory windows, the way the
pta_walker node publishes them (one window per control tick, `window_points` points ahead)."""

from __future__ import annotations

import json
import math

import numpy as np

from . import csvplan, model, urdf_info
from .scenario import Scenario
from .sim import Simulation


def run(plan_path, scenario: Scenario, duration_s: float | None = None, window_points: int = 10,
        with_accelerations: bool = False, fixed_base_height: float | None = None,
        max_wall_s: float = 600.0, urdf_path=model.DEFAULT_URDF) -> tuple[Simulation, dict]:
    """Simulate: settle for scenario.settle_s in the plan's first pose, then play the plan.
    Duration (after settling) defaults to min(scenario run.duration_s, plan length + 1 s)."""
    if window_points < 1:
        raise ValueError("window_points must be >= 1")
    names = [j.name for j in urdf_info.load(urdf_path).actuated]
    plan = csvplan.load(plan_path, names)
    if duration_s is None:
        duration_s = min(scenario.duration_s, plan.duration + 1.0)
    sim = Simulation(scenario, initial_joints=plan.initial_positions(), duration_s=duration_s,
                     fixed_base_height=fixed_base_height, urdf_path=urdf_path)
    t_start = scenario.settle_s
    ticks = t_start + (plan.t - plan.t[0])
    nxt = 0
    n_steps_max = int(math.ceil((t_start + duration_s) / sim.m.opt.timestep)) + 10
    for _ in range(n_steps_max):
        if sim.done():
            break
        while nxt < len(ticks) and ticks[nxt] <= sim.t + 1e-9:
            sim.submit(plan.window(nxt, window_points, float(ticks[nxt]), with_accelerations))
            nxt += 1
        if nxt >= len(ticks) and not sim.walk_finished:     # the plan has been played
            sim.walk_finished = True
            sim.walk_finished_reason = f"the plan ended at t={float(ticks[-1]):.3f} s"
        sim.step()
        if sim.wall_time_s > max_wall_s:
            sim.stopped_reason = f"wall-clock limit {max_wall_s} s"
            break
    extra = {"driver": "open_loop", "plan_csv": str(plan.path), "plan_rows": int(len(plan.t)),
             "plan_duration_s": plan.duration, "window_points": window_points,
             "windows_sent": nxt, "settle_s": t_start,
             "plan_velocities": "from file" if plan.velocities_from_file else "finite differences",
             "interpolation": "quintic" if (with_accelerations and plan.qdd is not None) else "cubic Hermite"}
    return sim, extra


def save_trace(sim: Simulation, path, extra: dict | None = None):
    """Everything needed to render and plot a run without re-simulating."""
    a = sim.rec.arrays()
    a["qpos"] = np.array(sim.rec.qpos_trace)
    a["joint_names"] = np.array(sim.sm.joint_names)
    a["terrain"] = np.array(json.dumps(sim.sm.terrain))
    a["scenario"] = np.array(sim.scenario.name)
    a["fall_time"] = np.array(sim.fall_time if sim.fell else np.nan)
    a["fixed_base_height"] = np.array(np.nan if sim.fixed_base_height is None else sim.fixed_base_height)
    a["scenario_path"] = np.array(str(sim.scenario.path) if sim.scenario.path else "")
    a["weight_n"] = np.array(sim.sm.weight_n)
    for s in sim.sides:
        f = sim.sm.feet[s]
        a[f"box_half_{s}"] = f.box_half
    # support polygons are ragged: store as padded (n, 8, 2) with nan
    polys = np.full((len(sim.rec.support), 8, 2), np.nan)
    for i, p in enumerate(sim.rec.support):
        if p is not None and len(p):
            polys[i, :len(p)] = p[:8]
    a["support"] = polys
    np.savez_compressed(path, **a)
