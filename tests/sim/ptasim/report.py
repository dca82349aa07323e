"""Recording during a run, and the JSON report built from it.

Definitions (also written into the report under "definitions"):
- Foot loaded: sole normal force above contact_state.on_fraction x weight, unloaded again below
  off_fraction x weight (hysteresis).
- Touchdown: a foot becomes loaded after having been unloaded for at least min_air_s, during
  which its sole frame was at least min_clearance_m higher than where it is loaded again. Its
  contact instant is the first physics step of the uninterrupted run of ground contacts that led
  to the loading. Touchdowns after a fall are not counted. steps_completed = all touchdowns.
- touchdown_velocity_mps: downward speed of the sole frame over the last physics step before the
  contact instant (positive = descending): the paper's m7 velocity (Table 2).
- touchdown_peak_force_ratio: the sole's largest normal force within impact_window_s after the
  contact instant, divided by the robot's static weight (total mass x 9.81).
- touchdown_events[].impact_force_n: the impact force F_R of the comparison tables: the sole's
  largest normal force within impact_transient_s (a few contact time constants) after the
  contact instant, before the node's weight transfer loads the foot.
- touchdown_events[].apex_z_m: the highest the sole frame got between the foot unloading and
  this touchdown (swing clearance as achieved; the plan's apex is swing_height above the ground).
- Single support (for the *_single_support fractions): exactly one foot loaded.
- Measured ZMP: the CoP of all six sensor readings (as published, noise included), world xy,
  sampled at the sensor rate while their sum is above on_fraction x weight. Support polygon:
  the sole rectangles (collision box bottom faces) of the loaded feet, their convex hull in
  double support. Margin: signed distance to its edge, positive inside.
- Tracking error: measured joint position minus the follower's reference, every physics step
  until the run ended (or until the fall).
- Ground truth ("truth"; the simulator's own state, never the node's view or the sensors; judge
  success on these only):
  - steps: true steps. A counted touchdown is a step when the sole then carries load
    (loaded, as above) for truth.step_hold_s without a break, and it then rests at least
    truth.step_min_travel_m (xy, sole frame origin) from where that foot last rested (its start
    position, or its previous step). A sole that unloads within the hold time bounced: if it
    loads again without a new touchdown (in the air < min_air_s) the hold starts over on the
    same touchdown (its "bounces" count goes up); if a new touchdown follows, the first is
    rejected as a bounce. A re-landing on the old place is rejected as "not a step". Each step
    gives its supported_fraction (below) at the moment it was confirmed and the largest and
    median supported_fraction from its loading until that foot lifted off again. (steps_completed above
    counts touchdowns, bounces included.)
  - cop margin of a loaded sole (per sensor sample, sole frame): the supported region is the
    convex hull of that sole's contact points with the ground (MuJoCo's contacts of the sole
    box: points where the sole touches or penetrates the true ground surface; with
    truth.cop_force_fraction > 0 only those carrying at least that share of the sole's normal
    force): the part of the sole that the ground is actually under (on a block edge only the
    part on the block; a sole rolled onto one edge, only that edge); margin = distance from the sole's true contact CoP (normal-
    force-weighted mean of its contact points) to that hull's boundary. It is >= 0 by
    construction (a CoP is inside the hull of the points it averages; a few micrometres below
    0 where a contact normal leans away from the sole's axis, e.g. on a block's rounded edge)
    and reaches 0 when the sole pivots about an edge of what supports it (or when fewer than 3 points carry load: a
    point or a line of support); edge_loaded_fraction = share of the loaded samples with margin
    < truth.edge_margin_m. rect_margin: the same CoP against the sole rectangle (may be < 0 by
    the contact skin). supported_fraction: hull area / sole rectangle area. Single support:
    exactly one foot loaded (that foot's samples).
  - peak_tilt_rad: largest angle between base_link's z axis and the vertical, until the run
    ended or the fall; yaw_drift_rad: base_link's heading at the end minus at the start
    (max_abs_yaw_rad: the largest deviation); lateral_drift_m / forward_progress_m:
    base_link's displacement from start to end in the start heading frame.
  - ending: "fell" (fall, as above); "crossed": no fall and at least steps_required true steps
    (the command's steps; run.stop_after_steps if smaller); "stalled": not crossed and no true
    step for run.stall_s while the walk was not finished (the run stops then), or the run's
    duration ran out while walking; "stopped_short": not crossed and the walk finished (the
    node stood after walking; open loop: the plan ended); "node_failed": the lockstep driver's
    run did not complete (the node failed).
"""

from __future__ import annotations

import math

import numpy as np

from . import geometry, settings


class Recorder:
    def __init__(self, sim):
        self.sim = sim
        self.dt = sim.m.opt.timestep
        self.sides = sim.sides
        # per physics step
        self.t, self.q, self.qd, self.qref, self.vref = [], [], [], [], []
        self.base_pos, self.cos_tilt, self.sat, self.nonfoot = [], [], [], []
        self.fn = {s: [] for s in self.sides}
        self.loaded = {s: [] for s in self.sides}
        self.sole_pos = {s: [] for s in self.sides}
        self.com = []
        # per sensor sample
        self.st, self.forces, self.clipped, self.zmp, self.zmp_margin = [], [], [], [], []
        self.cop, self.cop_margin, self.com_s, self.support = [], [], [], []
        self.qpos_trace = []            # full qpos at the sensor rate (for rendering)
        self.rects, self.loaded_s = [], []  # sole rectangles (world xy) and loaded flags
        # touchdown state
        cs = sim.cfg["contact_state"]
        self.min_air, self.window = cs["min_air_s"], cs["impact_window_s"]
        self.transient = cs["impact_transient_s"]
        self.min_clearance = cs["min_clearance_m"]
        self.events: list[dict] = []
        self._prev_loaded = dict(sim.loaded)
        self._off_since = {s: (None if sim.loaded[s] else 0.0) for s in self.sides}
        self._prev_touch = {s: sim.contacts[s].touching for s in self.sides}
        self._prev_z = {s: None for s in self.sides}
        self._prev_p = {s: None for s in self.sides}
        self._run = {s: None for s in self.sides}       # contact-run candidate
        self._apex = {s: None for s in self.sides}      # highest sole z since the foot unloaded
        self._open: list[dict] = []                     # events still collecting their peak
        self.first_nonfoot_contact_t = None
        # ground truth (TRUTH in the docstring)
        tr = sim.cfg["truth"]
        self.hold, self.min_travel = tr["step_hold_s"], tr["step_min_travel_m"]
        self.cop_frac, self.edge_m = tr["cop_force_fraction"], tr["edge_margin_m"]
        self.settle = sim.scenario.settle_s
        self.yaw = []
        self.liftoffs: list[dict] = []                  # after settling
        self.last_liftoff = {s: None for s in self.sides}
        self.steps: list[dict] = []                     # true steps
        self.rejected: list[dict] = []                  # touchdowns that were not steps
        self._pending = {s: None for s in self.sides}
        d0 = sim.d
        self._rest = {s: d0.site_xpos[sim.sm.feet[s].sole_site][:2].tolist() for s in self.sides}
        self.last_progress_t = self.settle
        self.sole_margin = {s: [] for s in self.sides}  # per sensor sample: (t, support margin,
        self.sole_rect_margin = {s: [] for s in self.sides}   # rectangle margin, area share)
        self.sole_area = {s: [] for s in self.sides}
        self.sole_loaded_t = {s: [] for s in self.sides}
        self.sole_single = {s: [] for s in self.sides}
        self._rect = {}
        for s in self.sides:
            f = sim.sm.feet[s]
            cx, cy = f.box_center_in_sole[:2].tolist()
            hx, hy = f.box_half[:2].tolist()
            self._rect[s] = geometry.convex_hull([(cx + a * hx, cy + b * hy) for a in (-1, 1) for b in (-1, 1)])
        self._rect_area = {s: 4 * sim.sm.feet[s].box_half[0] * sim.sm.feet[s].box_half[1]
                           for s in self.sides}

    def touchdown_count(self) -> int:
        return len(self.events)

    def log_step(self, t0, q, qd, qref, vref, base_z, cos_tilt, sat, nonfoot):
        sim = self.sim
        d = sim.d
        self.t.append(t0)
        self.q.append(q)
        self.qd.append(qd)
        self.qref.append(qref)
        self.vref.append(vref)
        self.base_pos.append(d.xpos[sim.sm.base_body].copy())
        self.cos_tilt.append(cos_tilt)
        self.sat.append(sat)
        self.nonfoot.append(nonfoot)
        self.com.append(d.subtree_com[sim.sm.base_body].copy())
        xm = d.xmat[sim.sm.base_body]
        self.yaw.append(math.atan2(xm[3], xm[0]))
        if nonfoot and self.first_nonfoot_contact_t is None:
            self.first_nonfoot_contact_t = t0
        for s in self.sides:
            c = sim.contacts[s]
            p = d.site_xpos[sim.sm.feet[s].sole_site].copy()
            self.fn[s].append(c.normal_force)
            self.loaded[s].append(sim.loaded[s])
            self.sole_pos[s].append(p)
            # contact-run bookkeeping
            if c.touching and not self._prev_touch[s]:
                if self._prev_p[s] is not None:
                    v = (p - self._prev_p[s]) / self.dt
                else:
                    v = np.zeros(3)
                self._run[s] = {"t": t0, "v": v, "peak": 0.0, "impact": 0.0}
            if not c.touching:
                self._run[s] = None
            if self._run[s] is not None and t0 <= self._run[s]["t"] + self.window + 1e-9:
                self._run[s]["peak"] = max(self._run[s]["peak"], c.normal_force)
                if t0 <= self._run[s]["t"] + self.transient + 1e-9:
                    self._run[s]["impact"] = max(self._run[s]["impact"], c.normal_force)
            ld = sim.loaded[s]
            if not ld and self._apex[s] is not None:
                self._apex[s] = max(self._apex[s], float(p[2]))
            if ld and not self._prev_loaded[s]:
                off = self._off_since[s]
                rose = (self._apex[s] is None
                        or self._apex[s] - float(p[2]) >= self.min_clearance - 1e-12)
                if off is not None and t0 - off >= self.min_air - 1e-9 and rose and not sim.fell:
                    run = self._run[s] or {"t": t0, "v": np.zeros(3), "peak": c.normal_force,
                                           "impact": c.normal_force}
                    ev = {"foot": s, "t_contact": run["t"], "t_loaded": t0,
                          "vz": float(run["v"][2]), "speed": float(np.linalg.norm(run["v"])),
                          "peak_n": run["peak"], "impact_n": run["impact"], "run": run,
                          "sole_xy": [float(p[0]), float(p[1])], "sole_z": float(p[2]),
                          "apex_z": self._apex[s], "t_unloaded": off}
                    self.events.append(ev)
                    self._open.append(ev)
                    old = self._pending[s]
                    if old is not None:
                        self._reject(old, "bounce: unloaded again before holding "
                                          f"{self.hold} s, then a new touchdown")
                    self._pending[s] = {"ev": ev, "hold_from": t0, "bounces": 0}
            if not ld and self._prev_loaded[s]:
                self._off_since[s] = t0
                self._apex[s] = float(p[2])
                if t0 >= self.settle:
                    self.liftoffs.append({"t": t0, "foot": s})
                    self.last_liftoff[s] = t0
                pend = self._pending[s]
                if pend is not None:
                    pend["hold_from"] = None
                    pend["bounces"] += 1
            pend = self._pending[s]
            if pend is not None and ld and not sim.fell:
                if pend["hold_from"] is None:
                    pend["hold_from"] = t0
                elif t0 - pend["hold_from"] >= self.hold - 1e-9:
                    self._confirm(s, pend, p, t0, c)
            self._prev_loaded[s] = ld
            self._prev_touch[s] = c.touching
            self._prev_p[s] = p
        # finish the peak of open events (the run dict keeps being updated while it lasts)
        still = []
        for ev in self._open:
            run = ev["run"]
            if self._run[ev["foot"]] is run and t0 <= ev["t_contact"] + self.window + 1e-9:
                still.append(ev)
            ev["peak_n"] = run["peak"]
            ev["impact_n"] = run["impact"]
        self._open = still

    def _reject(self, pend, why):
        ev = pend["ev"]
        self.rejected.append({"foot": ev["foot"], "t_contact_s": ev["t_contact"],
                              "t_loaded_s": ev["t_loaded"], "sole_xy_m": ev["sole_xy"],
                              "reason": why})
        self._pending[ev["foot"]] = None

    def _confirm(self, s, pend, p, t0, c):
        ev = pend["ev"]
        xy = [float(p[0]), float(p[1])]
        travel = math.hypot(xy[0] - self._rest[s][0], xy[1] - self._rest[s][1])
        if travel < self.min_travel - 1e-12:
            self._reject(pend, f"landed {travel * 1000:.1f} mm from where the foot rested "
                               f"(< {self.min_travel * 1000:.0f} mm): not a step")
            return
        _, _, area = self.support_region(s, c)
        self.steps.append({"foot": s, "t_contact_s": ev["t_contact"], "t_loaded_s": ev["t_loaded"],
                           "t_confirmed_s": t0, "sole_xy_m": xy, "sole_z_m": float(p[2]),
                           "travel_m": travel, "bounces": pend["bounces"],
                           "vz_mps": ev["vz"], "supported_fraction_at_confirm": area,
                           "touchdown_index": self.events.index(ev)})
        self._rest[s] = xy
        self._pending[s] = None
        self.last_progress_t = t0

    def support_region(self, s, c):
        """(CoP margin to the supported region, to the sole rectangle, supported area share)
        of one sole's contact `c` (sensors.FootContact), sole frame; see TRUTH."""
        pts = c.points
        if not pts or not c.normal_force > 0:
            return math.nan, math.nan, 0.0
        if self.cop_frac > 0:
            thr = self.cop_frac * c.normal_force
            carrying = [(u, v) for u, v, fn in pts if fn >= thr]
        else:
            carrying = [(u, v) for u, v, _ in pts]
        cop = (float(c.cop_sole[0]), float(c.cop_sole[1]))
        rect_margin = geometry.signed_distance(cop, self._rect[s])
        hull = geometry.convex_hull(carrying) if carrying else np.zeros((0, 2))
        if len(hull) < 3:
            return 0.0, rect_margin, 0.0
        margin = geometry.signed_distance(cop, hull)
        area = 0.5 * abs(sum(hull[i, 0] * hull[(i + 1) % len(hull), 1]
                             - hull[(i + 1) % len(hull), 0] * hull[i, 1] for i in range(len(hull))))
        return margin, rect_margin, float(area / self._rect_area[s])

    def log_sensors(self, t0):
        sim = self.sim
        self.st.append(t0)
        self.forces.append(np.concatenate([sim.readings[s].forces for s in self.sides]))
        self.clipped.append([sim.readings[s].clipped for s in self.sides])
        poly = sim.support_polygon()
        self.support.append(poly)
        self.com_s.append(sim.com_xy())
        self.qpos_trace.append(sim.d.qpos.copy())
        self.rects.append([sim.sole_rectangle_world(s) for s in self.sides])
        self.loaded_s.append([sim.loaded[s] for s in self.sides])
        n_loaded = sum(1 for s in self.sides if sim.loaded[s])
        for s in self.sides:
            if sim.loaded[s]:
                mg, rm, area = self.support_region(s, sim.contacts[s])
                self.sole_loaded_t[s].append(t0)
                self.sole_margin[s].append(mg)
                self.sole_rect_margin[s].append(rm)
                self.sole_area[s].append(area)
                self.sole_single[s].append(n_loaded == 1)
        for pt_fn, pts, margins in ((sim.measured_zmp, self.zmp, self.zmp_margin),
                                    (sim.contact_cop_world, self.cop, self.cop_margin)):
            z = pt_fn()
            pts.append(z if z is not None else np.full(2, np.nan))
            if z is None or poly is None or len(poly) < 3:
                margins.append(np.nan)
            else:
                margins.append(geometry.signed_distance(z, poly))

    # ---- arrays for plots / traces -------------------------------------------------------
    def arrays(self) -> dict:
        out = {
            "t": np.array(self.t), "q": np.array(self.q), "qd": np.array(self.qd),
            "qref": np.array(self.qref), "vref": np.array(self.vref),
            "base_pos": np.array(self.base_pos), "com": np.array(self.com),
            "cos_tilt": np.array(self.cos_tilt),
            "sensor_t": np.array(self.st), "forces": np.array(self.forces),
            "zmp": np.array(self.zmp), "zmp_margin": np.array(self.zmp_margin),
            "cop": np.array(self.cop), "cop_margin": np.array(self.cop_margin),
            "com_sensor_t": np.array(self.com_s),
            "sole_rects": np.array(self.rects).reshape(-1, len(self.sides), 4, 2),
            "loaded_sensor_t": np.array(self.loaded_s).reshape(-1, len(self.sides)),
            "sides": np.array(self.sides),
        }
        for s in self.sides:
            out[f"fn_{s}"] = np.array(self.fn[s])
            out[f"loaded_{s}"] = np.array(self.loaded[s])
            out[f"sole_{s}"] = np.array(self.sole_pos[s])
        return out


def _f(x):
    """JSON-safe float (None for nan/inf)."""
    x = float(x)
    return x if math.isfinite(x) else None


def _margin_stats(margins: np.ndarray, t: np.ndarray, t_end: float, where=None):
    sel = (t <= t_end) & np.isfinite(margins)
    if where is not None:
        sel &= where
    m = margins[sel]
    if len(m) == 0:
        return None, None, 0
    return _f(np.mean(m >= 0)), _f(np.min(m)), int(len(m))


def build_report(sim, extra: dict) -> dict:
    rec: Recorder = sim.rec
    a = rec.arrays()
    sm = sim.sm
    t = a["t"]
    t_end = sim.fall_time if sim.fell else (t[-1] if len(t) else 0.0)
    upto = t <= t_end
    err = (a["q"] - a["qref"])[upto] if len(t) else np.zeros((0, len(sm.joint_names)))
    weight = sm.weight_n
    events = [e for e in rec.events if not (sim.fell and e["t_contact"] > sim.fall_time)]
    per_joint = {}
    for i, n in enumerate(sm.joint_names):
        e = err[:, i] if len(err) else np.zeros(1)
        qd = a["qd"][upto][:, i] if len(t) else np.zeros(1)
        per_joint[n] = {"rms_rad": _f(np.sqrt(np.mean(e ** 2))), "max_abs_rad": _f(np.max(np.abs(e))),
                        "max_speed_radps": _f(np.max(np.abs(qd))),
                        "speed_limit_radps": _f(sm.velocity_limit[i]),
                        "over_speed_limit_fraction": _f(np.mean(np.abs(qd) > sm.velocity_limit[i]))
                        if np.isfinite(sm.velocity_limit[i]) else None,
                        "torque_saturated_fraction": _f(np.mean(np.array(rec.sat)[upto][:, i]))
                        if len(t) else 0.0,
                        # the node must never command beyond the URDF limits
                        "reference_outside_limits_fraction": _f(np.mean(
                            (a["qref"][upto][:, i] < sm.joint_range[i, 0] - 1e-9)
                            | (a["qref"][upto][:, i] > sm.joint_range[i, 1] + 1e-9))) if len(t) else 0.0}
    st = a["sensor_t"]
    zin, zmin, zn = _margin_stats(a["zmp_margin"], st, t_end)
    cin, cmin, _ = _margin_stats(a["cop_margin"], st, t_end)
    single = (a["loaded_sensor_t"].sum(axis=1) == 1) if len(st) else np.zeros(0, bool)
    zin1, zmin1, zn1 = _margin_stats(a["zmp_margin"], st, t_end, single)
    cin1, cmin1, _ = _margin_stats(a["cop_margin"], st, t_end, single)
    speeds = {n: v["max_speed_radps"] for n, v in per_joint.items()}
    fastest = max(speeds, key=lambda n: speeds[n] or 0.0) if speeds else None
    clipped = np.array(rec.clipped) if rec.clipped else np.zeros((0, 2), bool)
    sim_time = float(sim.t)
    base = a["base_pos"]
    rep = {
        "scenario": sim.scenario.name,
        "steps_completed": len(events),
        "touchdowns": {s: sum(1 for e in events if e["foot"] == s) for s in sim.sides},
        "fell": bool(sim.fell),
        "fall_time_s": _f(sim.fall_time) if sim.fell else None,
        "fall_reason": sim.fall_reason,
        "touchdown_velocity_mps": [_f(-e["vz"]) for e in events],
        "touchdown_peak_force_ratio": [_f(e["peak_n"] / weight) for e in events],
        "touchdown_events": [{"foot": e["foot"], "t_contact_s": _f(e["t_contact"]),
                              "t_loaded_s": _f(e["t_loaded"]), "vz_mps": _f(e["vz"]),
                              "speed_mps": _f(e["speed"]), "peak_force_n": _f(e["peak_n"]),
                              "impact_force_n": _f(e["impact_n"]),
                              "sole_xy_m": e["sole_xy"], "sole_z_m": _f(e["sole_z"]),
                              "t_unloaded_s": _f(e["t_unloaded"]),
                              "apex_z_m": _f(e["apex_z"]) if e["apex_z"] is not None else None}
                             for e in events],
        "zmp_inside_fraction": zin,
        "zmp_min_margin_m": zmin,
        "zmp_samples": zn,
        "zmp_samples_without_support": int(np.sum(np.isnan(a["zmp_margin"][st <= t_end])))
        if len(st) else 0,
        "contact_cop_inside_fraction": cin,
        "contact_cop_min_margin_m": cmin,
        "zmp_inside_fraction_single_support": zin1,
        "zmp_min_margin_single_support_m": zmin1,
        "zmp_samples_single_support": zn1,
        "contact_cop_inside_fraction_single_support": cin1,
        "contact_cop_min_margin_single_support_m": cmin1,
        # among the sensor samples where that foot was loaded
        "sensor_cop_clipped_fraction": {
            s: (_f(np.mean(clipped[a["loaded_sensor_t"][:, i].astype(bool), i]))
                if len(clipped) and a["loaded_sensor_t"][:, i].any() else 0.0)
            for i, s in enumerate(sim.sides)},
        "tracking_error": {
            "rms_rad": _f(np.sqrt(np.mean(err ** 2))) if err.size else None,
            "max_abs_rad": _f(np.max(np.abs(err))) if err.size else None,
            "per_joint": per_joint,
        },
        "max_joint_speed_radps": speeds[fastest] if fastest else None,
        "max_joint_speed_joint": fastest,
        "first_nonfoot_ground_contact_s": _f(rec.first_nonfoot_contact_t)
        if rec.first_nonfoot_contact_t is not None else None,
        "base_start_xyz_m": [_f(v) for v in base[0]] if len(base) else None,
        "base_end_xyz_m": [_f(v) for v in base[-1]] if len(base) else None,
        "sim_time_s": sim_time,
        "wall_time_s": sim.wall_time_s,
        "realtime_factor": _f(sim_time / sim.wall_time_s) if sim.wall_time_s > 0 else None,
        "stopped_reason": sim.stopped_reason,
        "robot": {"urdf": str(sm.urdf.path), "total_mass_kg": sm.total_mass, "weight_n": weight,
                  "joints": sm.joint_names},
        "timestep_s": float(sim.m.opt.timestep),
        "integrator": "implicitfast",
        "contact_settings": sim.cfg["contact"],
        "servo_settings": sim.cfg["servo"],
        "sensor_settings": sim.cfg["sensors"],
        "contact_state_settings": sim.cfg["contact_state"],
        "fall_settings": sim.cfg["fall"],
        "truth_settings": sim.cfg["truth"],
        "imu_settings": sim.cfg["imu"],
        "collision_exclusions": [list(p) for p in sm.excluded_pairs],
        "terrain": sm.terrain,
        "node_parameters": sim.scenario.node_parameters,
        "command": sim.scenario.command,
        "seed": sim.scenario.seed,
        "definitions": __doc__.split("Definitions", 1)[1].strip(),
    }
    rep["truth"] = truth(sim, a, t_end, extra)
    rep["pushes"] = sim.push_records()
    rep["model_error"] = {"spec": sim.scenario.model_error, "drawn": sim.model_error}
    rep["random_terrain"] = sim.scenario.random_terrain
    rep.update(extra)
    return rep


def _stats(v):
    v = np.asarray([x for x in v if math.isfinite(x)], dtype=float)
    if not len(v):
        return {"min": None, "p05": None, "median": None, "samples": 0}
    return {"min": _f(np.min(v)), "p05": _f(np.percentile(v, 5)), "median": _f(np.median(v)),
            "samples": int(len(v))}


def ending(sim, steps: int, required: int, completed: bool | None) -> str:
    """How the run ended (definitions: "ending" in the docstring)."""
    if completed is False:
        return "node_failed"
    if sim.fell:
        return "fell"
    if steps >= required:
        return "crossed"
    if sim.stopped_reason == "stalled":
        return "stalled"
    if sim.walk_finished:
        return "stopped_short"
    return "stalled"


def truth(sim, a, t_end, extra) -> dict:
    rec: Recorder = sim.rec
    t = a["t"]
    upto = t <= t_end + 1e-12
    required = sim.scenario.steps
    if sim.scenario.stop_after_steps is not None:
        required = min(required, sim.scenario.stop_after_steps)
    steps = [s for s in rec.steps if not (sim.fell and s["t_contact_s"] > sim.fall_time)]
    # how much of the sole the ground held up while the foot carried load after each step:
    # from its loading until it lifted off again (or the run ended / the fall)
    for ev in steps:
        side = ev["foot"]
        lt = np.asarray(rec.sole_loaded_t[side])
        nxt = [x["t"] for x in rec.liftoffs if x["foot"] == side and x["t"] > ev["t_confirmed_s"]]
        t1 = min(nxt[0] if nxt else t_end, t_end)
        sel = (lt >= ev["t_loaded_s"] - 1e-9) & (lt <= t1 + 1e-9) if len(lt) else np.zeros(0, bool)
        area = np.asarray(rec.sole_area[side])[sel] if len(lt) else np.zeros(0)
        ev["supported_fraction_max"] = _f(np.max(area)) if len(area) else None
        ev["supported_fraction_median"] = _f(np.median(area)) if len(area) else None
    out = {"ending": ending(sim, len(steps), required, extra.get("completed")),
           "steps": len(steps), "steps_required": required,
           "step_events": steps, "rejected_touchdowns": rec.rejected,
           "stall_s": sim.stall_s, "walk_finished": sim.walk_finished,
           "walk_finished_reason": sim.walk_finished_reason}
    if len(t) and upto.any():
        tilt = np.arccos(np.clip(np.array(a["cos_tilt"])[upto], -1.0, 1.0))
        i = int(np.argmax(tilt))
        yaw = np.unwrap(np.array(rec.yaw)[upto])
        base = a["base_pos"][upto]
        y0 = yaw[0]
        c, s_ = math.cos(y0), math.sin(y0)
        dx, dy = (base[-1, :2] - base[0, :2]).tolist()
        out.update({
            "peak_tilt_rad": _f(tilt[i]), "peak_tilt_deg": _f(math.degrees(tilt[i])),
            "peak_tilt_t_s": _f(t[upto][i]), "final_tilt_rad": _f(tilt[-1]),
            "yaw_drift_rad": _f(yaw[-1] - y0), "max_abs_yaw_rad": _f(np.max(np.abs(yaw - y0))),
            "forward_progress_m": _f(c * dx + s_ * dy), "lateral_drift_m": _f(-s_ * dx + c * dy)})
    per = {}
    all_single = []
    for side in sim.sides:
        lt = np.array(rec.sole_loaded_t[side])
        sel = lt <= t_end + 1e-12 if len(lt) else np.zeros(0, bool)
        mg = np.array(rec.sole_margin[side])[sel] if len(lt) else np.zeros(0)
        rm = np.array(rec.sole_rect_margin[side])[sel] if len(lt) else np.zeros(0)
        area = np.array(rec.sole_area[side])[sel] if len(lt) else np.zeros(0)
        single = np.array(rec.sole_single[side], bool)[sel] if len(lt) else np.zeros(0, bool)
        fin = np.isfinite(mg)
        per[side] = {
            "cop_margin_m": _stats(mg),
            "edge_loaded_fraction": _f(np.mean(mg[fin] < rec.edge_m)) if fin.any() else None,
            "single_support_cop_margin_m": _stats(mg[single]),
            "single_support_edge_loaded_fraction": _f(np.mean(mg[single & fin] < rec.edge_m))
            if (single & fin).any() else None,
            "rect_margin_min_m": _f(np.min(rm[np.isfinite(rm)])) if np.isfinite(rm).any() else None,
            "supported_fraction_median": _f(np.median(area)) if len(area) else None}
        all_single.extend(mg[single & fin].tolist())
    out["soles"] = per
    out["single_support_cop_margin_m"] = _stats(all_single)
    out["single_support_edge_loaded_fraction"] = (
        _f(np.mean(np.array(all_single) < rec.edge_m)) if all_single else None)
    out["definitions"] = "see 'definitions' (Ground truth)"
    return out
