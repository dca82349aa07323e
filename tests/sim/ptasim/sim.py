"""The simulation loop: physics, servos fed by the follower, sensors, contact state, fall
detection and recording. It does not know where trajectories come from: call `submit(window)`
whenever one arrives (a CSV player, a ROS subscription, a test) and `step()` to advance."""

from __future__ import annotations

import math
import time as _time
from pathlib import Path

import mujoco
import numpy as np

from . import geometry, model, randomize, report, settings, urdf_info
from .follower import Follower, Window
from .scenario import Scenario
from .sensors import FootContact, FootReading, ImuModel, ImuReading, SensorModel, foot_contacts


class Simulation:
    def __init__(self, scenario: Scenario, initial_joints: dict | np.ndarray | None = None,
                 urdf_path: str | Path = model.DEFAULT_URDF, duration_s: float | None = None,
                 fixed_base_height: float | None = None, sensor_clock: str = "internal"):
        """`duration_s`: walk time after settling (default: the scenario's run.duration_s).
        `sensor_clock`: "internal" samples the foot sensors at sensors.rate_hz inside step();
        "external" leaves it to the driver, which calls sample_sensors() when it wants a
        reading (the lockstep ROS driver: once per control tick, of the state at that tick)."""
        if sensor_clock not in ("internal", "external"):
            raise ValueError(f"sensor_clock must be 'internal' or 'external', got {sensor_clock!r}")
        self.sensor_clock = sensor_clock
        self.scenario = scenario
        self.duration_s = scenario.duration_s if duration_s is None else float(duration_s)
        self.fixed_base_height = fixed_base_height
        info = urdf_info.load(urdf_path)
        sensor_names = [n for fc in settings.FEET.values() for n in fc["sensors"]]
        # the simulated robot's model error, drawn from the seed (the node never sees it)
        self.model_error = randomize.expand_model_error(
            scenario.model_error, scenario.seed, [ln for ln, mass in info.links.items() if mass > 0],
            [j.name for j in info.actuated], sensor_names)
        self.sm = model.build(scenario.terrain, scenario.overrides, urdf_path, fixed_base_height,
                              model_error=self.model_error)
        self.cfg = self.sm.settings
        self.m = self.sm.model
        self.d = mujoco.MjData(self.m)
        joints = scenario.start_joints if initial_joints is None else initial_joints
        q0 = model.set_standing(self.sm, self.d, joints, xy=scenario.start_xy)
        self.follower = Follower(self.sm.joint_names, q0)
        sc = self.cfg["sensors"]
        me = self.model_error
        self.sensor_model = SensorModel(
            self.sm, sc["noise_sigma_n"], scenario.seed,
            bias={n: me.get("sensor_bias_n", {}).get(n, 0.0) for n in sensor_names},
            extra_noise=me.get("sensor_noise_n", 0.0))
        self.imu = ImuModel(self.m, self.cfg["imu"], scenario.seed)
        self.walk_finished: bool | None = None   # set by the driver: the walk is over
        self.walk_finished_reason: str | None = None
        # no true step for this long while the walk is not finished: stalled (report.py)
        T = scenario.node_parameter("gait.single_support_duration") + \
            scenario.node_parameter("gait.double_support_duration")
        self.stall_s = (scenario.stall_s if scenario.stall_s is not None
                        else 3.0 * T + scenario.node_parameter("gait.start_duration"))
        self._js_rng = np.random.default_rng([int(scenario.seed), randomize.STREAM_NOISE, 1])
        self.sensor_period = 1.0 / sc["rate_hz"]
        self._next_sensor_t = 0.0
        self.sides = list(self.sm.feet)
        w = self.sm.weight_n
        cs = self.cfg["contact_state"]
        self._on_n, self._off_n = cs["on_fraction"] * w, cs["off_fraction"] * w
        self.loaded = {s: False for s in self.sides}
        self.readings: dict[str, FootReading] | None = None
        self.readings_stamp: float | None = None
        self.contacts: dict[str, FootContact] = {}
        self.fell = False
        self.fall_time: float | None = None
        self.fall_reason: str | None = None
        self.stopped_reason: str | None = None
        fall = self.cfg["fall"]
        self._min_h, self._cos_tilt = fall["min_base_height_m"], np.cos(fall["max_tilt_rad"])
        act_limit = self.m.actuator_forcerange[self.sm.actuator_ids, 1]
        self._sat_limit = 0.999 * act_limit
        ids = self.sm.actuator_ids
        self.servo_kp = self.m.actuator_gainprm[ids, 0].copy()          # per joint (model error)
        self.servo_kv = -self.m.actuator_biasprm[ids, 2].copy()
        self._kv_over_kp = self.servo_kv / self.servo_kp
        self._backlash_half = np.array([me.get("servo_backlash_rad", {}).get(n, 0.0)
                                        for n in self.sm.joint_names]) / 2.0
        self._servo_delay_steps = int(round(me.get("servo_delay_s", 0.0) / self.m.opt.timestep))
        self._ref_queue: list = []
        # pushes (scenario.pushes, expanded): absolute start times once known
        self.pushes = [dict(p, t_start=None, applied=False, record=None) for p in scenario.pushes]
        self._push_ending: list = []
        self._push_dt = self.m.opt.timestep
        self._foot_geoms = {g for f in self.sm.feet.values() for g in f.geoms}
        self._ground = set(int(g) for g in self.sm.ground_geoms)
        self._refresh_contacts()
        self._check_start_pose()
        # Feet placed on the ground at the start count as loaded (settling is not a touchdown).
        self.loaded = {s: self.contacts[s].touching for s in self.sides}
        self.rec = report.Recorder(self)
        self._wall = 0.0

    def _check_start_pose(self):
        """The start pose must touch the ground with the soles only (terrain boxes under the
        start position, or a pose with a leg through the floor, are scenario errors)."""
        m, d = self.m, self.d
        foot = {g for f in self.sm.feet.values() for g in f.geoms}
        for i in range(d.ncon):
            g1, g2 = (int(x) for x in d.contact.geom[i])
            if (g1 in foot and g2 == self.sm.ground_geoms[0]) or (g2 in foot and g1 == self.sm.ground_geoms[0]):
                continue
            n1 = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g1)
            n2 = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g2)
            raise model.ModelError(f"scenario '{self.scenario.name}': the start pose touches "
                                   f"'{n1}' with '{n2}' (only the soles may touch the floor at the start)")

    # ---- inputs ----------------------------------------------------------------------------
    @property
    def t(self) -> float:
        return float(self.d.time)

    def submit(self, window: Window):
        """Hand a trajectory window to the follower (raises follower.TrajectoryError)."""
        self.follower.receive(window, self.t)

    # ---- stepping --------------------------------------------------------------------------
    def _refresh_contacts(self):
        self.contacts = foot_contacts(self.sm, self.d)
        for s, c in self.contacts.items():
            if self.loaded[s]:
                self.loaded[s] = c.normal_force > self._off_n
            else:
                self.loaded[s] = c.normal_force > self._on_n

    def _nonfoot_ground_contact(self) -> bool:
        ncon = self.d.ncon
        if ncon == 0:
            return False
        for g1, g2 in self.d.contact.geom[:ncon].tolist():
            if g1 in self._ground and g2 not in self._foot_geoms and g2 not in self._ground:
                return True
            if g2 in self._ground and g1 not in self._foot_geoms and g1 not in self._ground:
                return True
        return False

    def step(self, n: int = 1):
        """Advance n physics steps. Each step: sample the follower at the current time, command
        the servos, integrate; then the contact state, sensors, fall check and recording refer
        to the state at the start of the step (that is what MuJoCo's contact data describe)."""
        m, d, sm = self.m, self.d, self.sm
        w0 = _time.perf_counter()
        for _ in range(n):
            t0 = d.time
            q = d.qpos[sm.qpos_adr].copy()
            qd = d.qvel[sm.dof_adr].copy()
            qref, vref = self.follower.sample(t0)
            sq, sv = qref, vref
            if self._servo_delay_steps:
                self._ref_queue.append((qref, vref))
                if len(self._ref_queue) > self._servo_delay_steps:
                    sq, sv = self._ref_queue.pop(0)
                else:
                    sq, sv = self._ref_queue[0]
            if self._backlash_half.any():
                e = sq - q
                e = np.sign(e) * np.maximum(np.abs(e) - self._backlash_half, 0.0)
                sq = q + e
            d.ctrl[sm.actuator_ids] = sq + self._kv_over_kp * sv
            if self.pushes:
                self._apply_pushes(t0)
            mujoco.mj_step(m, d)
            if self._push_ending:
                for p in self._push_ending:         # the state after the push's last step
                    p["record"]["momentum_after_nskg"] = self.linear_momentum()
                    p["record"]["base_velocity_after_mps"] = d.qvel[sm.free_dof:sm.free_dof + 3].tolist() \
                        if sm.free_dof >= 0 else None
                self._push_ending = []
            # after mj_step, kinematics and contacts are those of the state at t0
            self._refresh_contacts()
            sensor_due = self.sensor_clock == "internal" and t0 + 1e-9 >= self._next_sensor_t
            if sensor_due:
                self.readings = self.sensor_model.read(self.contacts)
                self.readings_stamp = t0
                self._next_sensor_t += self.sensor_period
            base_z = d.xpos[sm.base_body, 2]
            cos_tilt = d.xmat[sm.base_body, 8]
            force = d.actuator_force[sm.actuator_ids]
            self.rec.log_step(t0, q, qd, qref, vref, base_z, cos_tilt,
                              np.abs(force) >= self._sat_limit, self._nonfoot_ground_contact())
            if sensor_due:
                self.rec.log_sensors(t0)
            if not self.fell:
                reason = None
                if base_z < self._min_h:
                    reason = f"base height {base_z:.4f} m below the {self._min_h} m limit"
                elif cos_tilt < self._cos_tilt:
                    reason = (f"trunk tilt {np.degrees(np.arccos(np.clip(cos_tilt, -1, 1))):.2f} deg "
                              f"beyond the {np.degrees(np.arccos(self._cos_tilt)):.2f} deg limit")
                if reason:
                    self.fell, self.fall_time, self.fall_reason = True, t0, reason
            if not np.all(np.isfinite(d.qpos)):
                raise FloatingPointError(f"simulation diverged at t = {t0:.3f} s")
        self._wall += _time.perf_counter() - w0

    # ---- pushes ----------------------------------------------------------------------------
    def _support_state(self) -> str:
        ld = [s for s in self.sides if self.loaded[s]]
        return "double" if len(ld) == 2 else (f"single_{ld[0]}" if ld else "none")

    def _apply_pushes(self, t0: float):
        """Set xfrc_applied on the pelvis for the pushes acting during the step from t0.
        Force = J / (n dt) for n = round(duration / dt) whole steps, so the impulse is exactly J;
        it acts at base_link's centre of mass, horizontally, in the direction direction_deg from
        the robot's heading (base_link's x axis projected on the floor) at the push's start."""
        d, b = self.d, self.sm.base_body
        force = np.zeros(3)
        settle = self.scenario.settle_s
        for p in self.pushes:
            trig = p["trigger"]
            if p["t_start"] is None:
                if "time_s" in trig:
                    p["t_start"] = settle + trig["time_s"]
                elif trig["event"] == "liftoff" and len(self.rec.liftoffs) >= trig["count"]:
                    p["t_start"] = self.rec.liftoffs[trig["count"] - 1]["t"] + trig["delay_s"]
                elif trig["event"] == "touchdown" and len(self.rec.events) >= trig["count"]:
                    p["t_start"] = self.rec.events[trig["count"] - 1]["t_loaded"] + trig["delay_s"]
                if p["t_start"] is not None:
                    p["t_start"] = round(p["t_start"] / self._push_dt) * self._push_dt
            if p["t_start"] is None or self.fell and not p["applied"]:
                continue
            n = max(1, int(round(p["duration_s"] / self._push_dt)))
            k = int(round((t0 - p["t_start"]) / self._push_dt))
            if 0 <= k < n:
                if not p["applied"]:
                    R = d.xmat[b].reshape(3, 3)
                    yaw = math.atan2(R[1, 0], R[0, 0])
                    ang = yaw + math.radians(p["direction_deg"])
                    p["dir_world"] = np.array([math.cos(ang), math.sin(ang), 0.0])
                    p["applied"] = True
                    p["record"] = self._push_record(p, t0, yaw, n)
                    p["record"]["momentum_before_nskg"] = self.linear_momentum()
                force += p["dir_world"] * (p["impulse_ns"] / (n * self._push_dt))
                if k == n - 1:
                    self._push_ending.append(p)
        d.xfrc_applied[b, :3] = force

    def _push_record(self, p, t0, yaw, n) -> dict:
        sup = self._support_state()
        rec = {"index": p["index"], "impulse_ns": p["impulse_ns"], "direction": p["direction"],
               "direction_deg": p["direction_deg"], "duration_s": n * self._push_dt,
               "force_n": p["impulse_ns"] / (n * self._push_dt), "trigger": p["trigger"],
               "t_start_s": t0, "t_after_settle_s": t0 - self.scenario.settle_s,
               "heading_rad": yaw, "world_direction_xy": p["dir_world"][:2].tolist(),
               "support": sup}
        if sup.startswith("single_"):
            stance = sup.split("_")[1]
            swing = [s for s in self.sides if s != stance][0]
            lift = self.rec.last_liftoff.get(swing)
            rec["stance_side"] = stance
            # since the swing foot last unloaded (its load may flicker as it leaves)
            rec["single_support_elapsed_s"] = (t0 - lift) if lift is not None else None
            lat = math.sin(math.radians(p["direction_deg"]))
            if abs(lat) > 0.5:
                toward = "left" if lat > 0 else "right"
                rec["lateral_toward"] = "swing side" if toward == swing else "stance side"
        elif sup == "double":
            last = self.rec.events[-1]["t_loaded"] if self.rec.events else None
            rec["double_support_elapsed_s"] = (t0 - last) if last is not None else None
        return rec

    def linear_momentum(self) -> list[float]:
        """Total linear momentum of the robot (kg m/s, world frame) of the current state: sum
        of m_i v_i over the bodies. mj_step leaves the derived quantities of the state before
        it, so they are recomputed first (mj_forward, as sample_sensors does)."""
        mujoco.mj_forward(self.m, self.d)
        mujoco.mj_subtreeVel(self.m, self.d)
        b = self.sm.base_body
        return (self.d.subtree_linvel[b] * self.m.body_subtreemass[b]).tolist()

    def push_records(self) -> list[dict]:
        out = []
        for p in self.pushes:
            r = dict(p["record"]) if p["record"] else {
                "index": p["index"], "impulse_ns": p["impulse_ns"], "direction": p["direction"],
                "direction_deg": p["direction_deg"], "trigger": p["trigger"], "applied": False,
                "t_start_s": p["t_start"]}
            if p["record"]:
                r["applied"] = True
                r["fell_after_s"] = (self.fall_time - r["t_start_s"]) if self.fell else None
                r["survived"] = not self.fell
            out.append(r)
        return out

    def sample_sensors(self) -> dict[str, tuple[str, float, list[float]]]:
        """Read the foot sensors now, from the contacts of the current state (not those of the
        state one physics step ago that step() leaves behind), record the sample like step()
        does, and return foot_pressure(). mj_forward only recomputes derived quantities from
        the state; the next mj_step recomputes them itself, so this changes no trajectory."""
        mujoco.mj_forward(self.m, self.d)
        self._refresh_contacts()        # contacts and loaded flags of this state
        self.readings = self.sensor_model.read(self.contacts)
        self.readings_stamp = self.t
        self.rec.log_sensors(self.t)
        return self.foot_pressure()

    def done(self) -> bool:
        """True once the run should stop: fall (+ grace), step count reached, or duration."""
        if self.fell and self.t >= self.fall_time + self.cfg["fall"]["stop_after_s"]:
            self.stopped_reason = "fell"
            return True
        if (not self.walk_finished and not self.fell
                and self.t - self.rec.last_progress_t >= self.stall_s - 1e-9):
            self.stopped_reason = "stalled"
            return True
        lim = self.scenario.stop_after_steps
        if lim is not None and self.rec.touchdown_count() >= lim:
            self.stopped_reason = "stop_after_steps"
            return True
        if self.t >= self.scenario.settle_s + self.duration_s - 1e-9:
            self.stopped_reason = "duration"
            return True
        return False

    # ---- measurements available to a driver ----------------------------------------------
    def foot_pressure(self) -> dict[str, tuple[str, float, list[float]]]:
        """Latest readings as a FootPressure message would carry them:
        side -> (frame_id = sole frame, stamp s, forces N in the sensor-frame order)."""
        if self.readings is None:
            return {}
        return {s: (self.sm.feet[s].sole_frame, float(self.readings_stamp),
                    self.readings[s].forces.tolist()) for s in self.sides}

    def joint_state(self):
        """The servos' joint_states as measured: position, velocity and effort of every actuated
        joint. With model_error.joint_state_delay_s the values of that long ago (physics steps,
        from the recording), with joint_state_noise_rad / _velocity_noise_radps Gaussian noise
        (seeded); the effort is the actuator force of the last step."""
        d, sm, me = self.d, self.sm, self.model_error
        q, qd = d.qpos[sm.qpos_adr].copy(), d.qvel[sm.dof_adr].copy()
        n = int(round(me.get("joint_state_delay_s", 0.0) / self.m.opt.timestep))
        if n > 0 and self.rec.q:
            i = max(0, len(self.rec.q) - n)
            q, qd = self.rec.q[i].copy(), self.rec.qd[i].copy()
        if me.get("joint_state_noise_rad", 0.0) > 0:
            q = q + self._js_rng.normal(0.0, me["joint_state_noise_rad"], len(q))
        if me.get("joint_state_velocity_noise_radps", 0.0) > 0:
            qd = qd + self._js_rng.normal(0.0, me["joint_state_velocity_noise_radps"], len(qd))
        return (list(sm.joint_names), q, qd, d.actuator_force[sm.actuator_ids].copy())

    def imu_reading(self, forward: bool = True) -> ImuReading:
        """The pelvis IMU (sensors.ImuModel) of the current state; `forward=False` when
        mj_forward already ran on it (sample_sensors)."""
        if forward:
            mujoco.mj_forward(self.m, self.d)
        return self.imu.read(self.d)

    def sole_rectangle_world(self, side: str) -> list[tuple[float, float]]:
        """xy corners (world) of the bottom face of the sole box, counter-clockwise from above
        for a foot that is roughly upright."""
        f = self.sm.feet[side]
        g = f.geoms[0]
        r = self.d.geom_xmat[g].tolist()
        cx, cy, cz = self.d.geom_xpos[g].tolist()
        hx, hy, hz = f.box_half.tolist()
        out = []
        for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1)):
            lx, ly, lz = sx * hx, sy * hy, -hz
            out.append((cx + r[0] * lx + r[1] * ly + r[2] * lz,
                        cy + r[3] * lx + r[4] * ly + r[5] * lz))
        return out

    def support_polygon(self) -> np.ndarray | None:
        """Convex hull (CCW, world xy) of the sole rectangles of the loaded feet."""
        pts = []
        for s in self.sides:
            if self.loaded[s]:
                pts.extend(self.sole_rectangle_world(s))
        if not pts:
            return None
        return geometry.convex_hull(pts)

    def measured_zmp(self) -> np.ndarray | None:
        """CoP of all sensor forces (latest readings), world xy."""
        if self.readings is None:
            return None
        tot = mx = my = 0.0
        xpos = self.d.site_xpos
        for s in self.sides:
            forces = self.readings[s].forces.tolist()
            for f, site in zip(forces, self.sm.feet[s].sensor_sites):
                x, y, _ = xpos[site].tolist()
                tot += f
                mx += f * x
                my += f * y
        if tot < self._on_n:
            return None
        return np.array([mx / tot, my / tot])

    def contact_cop_world(self) -> np.ndarray | None:
        """CoP of the true contact normal forces of both soles, world xy."""
        tot = mx = my = 0.0
        for s, c in self.contacts.items():
            if c.normal_force > 0 and c.touching and math.isfinite(c.cop_sole[0]):
                f = self.sm.feet[s]
                r = self.d.site_xmat[f.sole_site].tolist()
                ox, oy, _ = self.d.site_xpos[f.sole_site].tolist()
                u, v = c.cop_sole.tolist()
                fn = float(c.normal_force)
                tot += fn
                mx += fn * (ox + r[0] * u + r[1] * v)
                my += fn * (oy + r[3] * u + r[4] * v)
        if tot < self._on_n:
            return None
        return np.array([mx / tot, my / tot])

    def com_xy(self) -> np.ndarray:
        return self.d.subtree_com[self.sm.base_body][:2].copy()

    def report(self, extra: dict | None = None) -> dict:
        return report.build_report(self, extra or {})

    @property
    def wall_time_s(self) -> float:
        return self._wall
