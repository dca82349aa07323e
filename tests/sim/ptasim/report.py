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
- touchdown_events[].apex_z_m: the highest the sole frame got between the foot unloading and
  this touchdown (swing clearance as achieved; the plan's apex is swing_height above the ground).
- Single support (for the *_single_support fractions): exactly one foot loaded.
- Measured ZMP: the CoP of all six sensor readings (as published, noise included), world xy,
  sampled at the sensor rate while their sum is above on_fraction x weight. Support polygon:
  the sole rectangles (collision box bottom faces) of the loaded feet, their convex hull in
  double support. Margin: signed distance to its edge, positive inside.
- Tracking error: measured joint position minus the follower's reference, every physics step
  until the run ended (or until the fall).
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
                self._run[s] = {"t": t0, "v": v, "peak": 0.0}
            if not c.touching:
                self._run[s] = None
            if self._run[s] is not None and t0 <= self._run[s]["t"] + self.window + 1e-9:
                self._run[s]["peak"] = max(self._run[s]["peak"], c.normal_force)
            ld = sim.loaded[s]
            if not ld and self._apex[s] is not None:
                self._apex[s] = max(self._apex[s], float(p[2]))
            if ld and not self._prev_loaded[s]:
                off = self._off_since[s]
                rose = (self._apex[s] is None
                        or self._apex[s] - float(p[2]) >= self.min_clearance - 1e-12)
                if off is not None and t0 - off >= self.min_air - 1e-9 and rose and not sim.fell:
                    run = self._run[s] or {"t": t0, "v": np.zeros(3), "peak": c.normal_force}
                    ev = {"foot": s, "t_contact": run["t"], "t_loaded": t0,
                          "vz": float(run["v"][2]), "speed": float(np.linalg.norm(run["v"])),
                          "peak_n": run["peak"], "run": run,
                          "sole_xy": [float(p[0]), float(p[1])], "sole_z": float(p[2]),
                          "apex_z": self._apex[s], "t_unloaded": off}
                    self.events.append(ev)
                    self._open.append(ev)
            if not ld and self._prev_loaded[s]:
                self._off_since[s] = t0
                self._apex[s] = float(p[2])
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
        self._open = still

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
        "collision_exclusions": [list(p) for p in sm.excluded_pairs],
        "terrain": sm.terrain,
        "node_parameters": sim.scenario.node_parameters,
        "command": sim.scenario.command,
        "seed": sim.scenario.seed,
        "definitions": __doc__.split("Definitions", 1)[1].strip(),
    }
    rep.update(extra)
    return rep
