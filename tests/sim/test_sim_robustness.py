"""Seeded random worlds (issue 14): terrain expansion, pushes, model error, the pelvis IMU and
the ground truth of the report (true steps, endings). Open loop and cheap; the closed-loop runs
with the real node are in test_sim_families.py."""

import hashlib
import math

import mujoco
import numpy as np
import pytest
import yaml

from ptasim import csvplan, model, openloop, randomize, report, scenario, testgait, urdf_info
from ptasim.sim import Simulation
from sim_helpers import NAMES, write_plan

FAMILIES = ["blocks2", "blocks1", "rough", "ramp"]


def _base(**kw):
    d = {"name": "x", "run": {"duration_s": 30.0, "settle_s": 0.5}, "command": {"steps": 3}}
    d.update(kw)
    return d


# ---- terrain ---------------------------------------------------------------------------------

@pytest.mark.parametrize("family", FAMILIES)
def test_expansion_is_deterministic_and_seed_dependent(family):
    a = scenario.load(family, seed=7)
    b = scenario.load(family, seed=7)
    c = scenario.load(family, seed=8)
    assert a.terrain == b.terrain and a.seed == 7
    assert a.terrain != c.terrain
    assert scenario.load(family).seed == yaml.safe_load(a.path.read_text())["seed"]


def _footprint_ok(box, spec):
    return (spec["region"]["x_m"][0] <= box["pos"][0] <= spec["region"]["x_m"][1]
            and spec["region"]["y_m"][0] <= box["pos"][1] <= spec["region"]["y_m"][1])


def _in(v, r):
    lo, hi = (r, r) if not isinstance(r, list) else r
    return lo - 1e-12 <= v <= hi + 1e-12


@pytest.mark.parametrize("family", ["blocks2", "blocks1", "rough"])
def test_blocks_within_ranges(family):
    for seed in range(1, 31):
        sc = scenario.load(family, seed=seed)
        (spec,) = sc.random_terrain
        boxes = sc.terrain
        assert _in(len(boxes), spec["count"]), (seed, len(boxes))
        polys = []
        for b in boxes:
            assert _footprint_ok(b, spec)
            assert _in(b["size"][0], spec["length_m"]) and _in(b["size"][1], spec["width_m"])
            top = b["pos"][2] + b["size"][2] / 2
            assert top == pytest.approx(b["top_z_m"]) and _in(top, spec["height_m"])
            assert b["pos"][2] - b["size"][2] / 2 == pytest.approx(-randomize.BURY_M)
            assert _in(math.degrees(b["yaw_rad"]), spec["yaw_deg"])
            polys.append(randomize._rect(b["pos"][0], b["pos"][1], b["size"][0] / 2,
                                         b["size"][1] / 2, b["yaw_rad"]))
            assert min(x for x, _ in polys[-1]) >= spec["footprint_x_min_m"] - 1e-12
        if not spec.get("overlap", True):
            for i in range(len(polys)):
                for j in range(i):
                    assert randomize._separated(polys[i], polys[j], 0.0), (seed, i, j)
    # the blocks2 family is the paper's experiment 2, randomised
    sc = scenario.load("blocks2", seed=3)
    assert sc.node_parameters["gait.single_support_duration"] == 5.0
    assert sc.node_parameters["gait.double_support_duration"] == 2.0
    assert sc.node_parameters["gait.swing_height"] == 0.05
    assert all(b["size"][:2] == [0.10, 0.08] for b in sc.terrain)


@pytest.mark.parametrize("family", FAMILIES)
def test_start_position_is_clear_for_every_seed(family):
    """Every seed from 1 to 40 gives a world whose start pose touches only the floor (else the
    run would stop with a scenario error)."""
    for seed in range(1, 41):
        Simulation(scenario.load(family, seed=seed))


def test_ramp_surface_is_what_the_family_says():
    """The floor height along the walking line (MuJoCo ray casts on the visual geoms, which
    have the true size) follows the drawn slopes: up, level, down."""
    for seed in (1, 2, 3):
        sc = scenario.load("ramp", seed=seed)
        r = sc.terrain[0]["ramp"]
        assert 3.0 <= r["up_deg"] <= 5.0 and 3.0 <= r["down_deg"] <= 5.0
        sm = model.build(sc.terrain, sc.overrides)
        d = mujoco.MjData(sm.model)
        mujoco.mj_forward(sm.model, d)
        gid = np.zeros(1, np.int32)

        def height(x):
            dist = mujoco.mj_ray(sm.model, d, np.array([x, 0.05, 0.5]), np.array([0, 0, -1.0]),
                                 None, 1, -1, gid)
            return 0.5 - dist

        up, dn = math.tan(math.radians(r["up_deg"])), math.tan(math.radians(r["down_deg"]))
        for f in (0.1, 0.5, 0.9):
            x = r["start_x_m"] + f * (r["top_start_x_m"] - r["start_x_m"])
            assert height(x) == pytest.approx((x - r["start_x_m"]) * up, abs=2e-4)
            x = r["top_end_x_m"] + f * (r["end_x_m"] - r["top_end_x_m"])
            assert height(x) == pytest.approx((r["end_x_m"] - x) * dn, abs=2e-4)
        mid = (r["top_start_x_m"] + r["top_end_x_m"]) / 2
        assert height(mid) == pytest.approx(r["height_m"], abs=1e-9)
        assert height(r["start_x_m"] - 0.01) == pytest.approx(0.0, abs=1e-9)
        assert height(r["end_x_m"] + 0.01) == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("raw, key", [
    ({"random_terrain": [{"kind": "stairs"}]}, "random_terrain[0].kind"),
    ({"random_terrain": [{"kind": "blocks", "count": [8, 4], "length_m": 0.1, "width_m": 0.1,
                          "height_m": 0.01, "region": {"x_m": [0.2, 0.3], "y_m": 0}}]},
     "random_terrain[0].count: lo 8 is above hi 4"),
    ({"random_terrain": [{"kind": "blocks", "count": 3, "length_m": 0.1, "width_m": 0.1,
                          "height_m": 0.01, "region": {"x_m": [0.2, 0.3]}}]},
     "random_terrain[0].region.y_m: required"),
    ({"random_terrain": [{"kind": "ramp", "start_x_m": 0.2, "up_deg": 12, "up_length_m": 0.3,
                          "top_length_m": 0.2, "down_deg": 4}]}, "random_terrain[0].up_deg"),
    ({"random_terrain": [{"kind": "blocks", "count": 30, "length_m": 0.1, "width_m": 0.1,
                          "height_m": 0.01, "overlap": False,
                          "region": {"x_m": [0.2, 0.3], "y_m": [0, 0.1]}}]},
     "random_terrain[0]: cannot place block"),
    ({"pushes": [{"impulse_ns": 1, "direction": "up", "at": {"time_s": 1}}]}, "pushes[0].direction"),
    ({"pushes": [{"impulse_ns": 1, "direction": "left", "direction_deg": 90,
                  "at": {"time_s": 1}}]}, "pushes[0]: give exactly one of direction"),
    ({"pushes": [{"impulse_ns": 1, "direction": "left", "at": {"time_s": 1, "event": "liftoff"}}]},
     "pushes[0].at: give exactly one of"),
    ({"pushes": [{"impulse_ns": 1, "direction": "left", "at": {"time_s": 1, "count": 2}}]},
     "pushes[0].at: count and fraction go with event only"),
    ({"pushes": [{"impulse_ns": 1, "direction": "left"}]}, "pushes[0].at: required key missing"),
    ({"model_error": {"link_mass": 1.2}}, "model_error.link_mass: unknown key"),
    ({"model_error": {"servo_kp": [80, 20]}}, "model_error.servo_kp: lo 80.0 is above hi 20.0"),
    ({"model_error": {"sensor_dropout": 1.5}}, "model_error.sensor_dropout: must be <= 0.9"),
    ({"imu": {"gyro_noise": 0.1}}, "imu.gyro_noise: unknown key"),
    ({"truth": {"step_hold_s": -1}}, "truth.step_hold_s: must be >= 0"),
])
def test_schema_errors_name_file_and_key(tmp_path, raw, key):
    data = _base(**raw)
    p = tmp_path / "x.yaml"
    p.write_text(yaml.safe_dump(data))
    with pytest.raises(scenario.ScenarioError) as ei:
        scenario.load(str(p))
    msg = str(ei.value)
    assert str(p) in msg and key in msg, msg


def test_seed_and_set_on_the_command_line(tmp_path):
    sc = scenario.load("flat-push-forward", seed=5, sets=["pushes[0].impulse_ns=0.4",
                                                          "command.steps=4",
                                                          "node_parameters.gait.swing_height=0.03"])
    assert sc.seed == 5 and sc.pushes[0]["impulse_ns"] == 0.4 and sc.steps == 4
    assert sc.node_parameters["gait.swing_height"] == 0.03
    with pytest.raises(scenario.ScenarioError, match="pushes\\[3\\]: no item|no item \\[3\\]"):
        scenario.load("flat-push-forward", sets=["pushes[3].impulse_ns=0.4"])
    with pytest.raises(scenario.ScenarioError, match="pushes\\[0\\].impulse_ns: expected a number"):
        scenario.load("flat-push-forward", sets=["pushes[0].impulse_ns=strong"])
    with pytest.raises(scenario.ScenarioError, match="seed: must be an integer >= 0"):
        scenario.from_dict(_base(), seed=-1)


def test_push_timing_draws():
    """walking_steps [2, 3]: uniform over the nominal time of steps 2 and 3 (start 1 s, T 3 s:
    4..10 s after settling); every seed in that window, and not all in one place."""
    ts = [scenario.load("flat-push-left", seed=s).pushes[0]["trigger"]["time_s"] for s in range(1, 41)]
    assert all(4.0 <= t <= 10.0 for t in ts)
    assert max(ts) - min(ts) > 4.0


# ---- pushes: physics ------------------------------------------------------------------------

def _airborne(sim, height=0.6, quat=(1, 0, 0, 0)):
    fq = sim.sm.free_qpos
    sim.d.qpos[fq + 2] += height
    sim.d.qpos[fq + 3:fq + 7] = quat
    sim.d.qvel[:] = 0
    mujoco.mj_forward(sim.m, sim.d)
    sim._refresh_contacts()


@pytest.mark.parametrize("direction, yaw_deg, world", [("forward", 0, (1, 0)), ("left", 0, (0, 1)),
                                                        ("forward", 90, (0, 1)),
                                                        ("backward", 90, (0, -1))])
def test_push_changes_momentum_by_the_impulse(direction, yaw_deg, world):
    """A free robot in the air: the push changes the total horizontal momentum by J in the
    heading frame; vertically only gravity acts (-m g duration). Within 0.3 %: the force acts at
    base_link's CoM, not the robot's, so the robot also starts to turn, and the 1 ms
    semi-implicit Euler step does not conserve momentum exactly while it turns (measured:
    +0.09 % in x, -0.19 % in z, the same with the servo damping off)."""
    J = 0.7
    sc = scenario.from_dict(_base(run={"duration_s": 2.0, "settle_s": 0.0},
                                  pushes=[{"impulse_ns": J, "direction": direction,
                                           "duration_s": 0.1, "at": {"time_s": 0.05}}]))
    sim = Simulation(sc)
    y = math.radians(yaw_deg)
    _airborne(sim, quat=(math.cos(y / 2), 0, 0, math.sin(y / 2)))
    sim.step(250)
    (p,) = sim.push_records()
    assert p["applied"] and not any(sim.contacts[s].touching for s in sim.sides)
    assert p["duration_s"] == pytest.approx(0.1) and p["force_n"] == pytest.approx(7.0)
    dp = np.array(p["momentum_after_nskg"]) - np.array(p["momentum_before_nskg"])
    assert dp[:2] == pytest.approx(J * np.array(world), abs=3e-3 * J)
    assert dp[2] == pytest.approx(sim.sm.total_mass * sim.m.opt.gravity[2] * 0.1, rel=3e-3)
    assert p["support"] == "none"


def test_push_on_an_event_records_the_gait_phase(tmp_path):
    """A push 0.5 Ts after the first lift-off of the test walk: in single support, recorded
    with the stance side and the time since lift-off."""
    info = urdf_info.load(model.DEFAULT_URDF)
    t, Q, _ = testgait.walk(info, NAMES, steps=1)
    csvplan.write(tmp_path / "w.csv", t, NAMES, Q)
    sc = scenario.from_dict(_base(pushes=[{"impulse_ns": 0.05, "direction": "right",
                                           "at": {"event": "liftoff", "count": 1,
                                                  "fraction": 0.25}}]))
    sim, _ = openloop.run(tmp_path / "w.csv", sc)
    (p,) = sim.push_records()
    assert p["applied"] and p["support"] == "single_left" and p["stance_side"] == "left"
    # 0.25 Ts (default Ts 2 s) after the first lift-off; the swing foot's load may flicker
    # around the threshold as it leaves, so its last unloading can be a little later
    assert p["t_start_s"] - sim.rec.liftoffs[0]["t"] == pytest.approx(0.5, abs=1.5e-3)
    assert 0 < p["single_support_elapsed_s"] <= 0.5
    assert p["lateral_toward"] == "swing side" and p["survived"]


# ---- model error ----------------------------------------------------------------------------

def test_model_error_changes_the_simulated_robot_only(tmp_path):
    urdf_hash = hashlib.sha256(model.DEFAULT_URDF.read_bytes()).hexdigest()
    ref = Simulation(scenario.from_dict(_base()))
    sc = scenario.from_dict(_base(seed=4, model_error={
        "link_mass_scale": [0.8, 1.2], "link_com_offset_m": 0.004, "servo_kp": [20, 80],
        "servo_kv": 0.3, "sensor_bias_n": 0.3}))
    sim = Simulation(sc)
    me = sim.model_error
    info = urdf_info.load(model.DEFAULT_URDF)
    for ln, mass in info.links.items():
        if mass <= 0:
            continue
        b = mujoco.mj_name2id(sim.m, mujoco.mjtObj.mjOBJ_BODY, ln)
        b0 = mujoco.mj_name2id(ref.m, mujoco.mjtObj.mjOBJ_BODY, ln)
        s = me["link_mass_scale"][ln]
        assert 0.8 <= s <= 1.2
        assert sim.m.body_mass[b] == pytest.approx(mass * s)
        assert ref.m.body_mass[b0] == pytest.approx(mass)
        assert np.allclose(sim.m.body_inertia[b], ref.m.body_inertia[b0] * s)
        assert np.allclose(sim.m.body_ipos[b] - ref.m.body_ipos[b0], me["link_com_offset_m"][ln])
        assert np.all(np.abs(me["link_com_offset_m"][ln]) <= 0.004)
    kp = dict(zip(sim.sm.joint_names, sim.servo_kp))
    assert all(20 <= kp[j] <= 80 for j in kp) and len(set(kp.values())) == len(kp)
    assert kp == pytest.approx(me["servo_kp"]) and np.allclose(sim.servo_kv, 0.3)
    assert np.allclose(ref.servo_kp, 40.0)
    assert all(abs(b) <= 0.3 for b in me["sensor_bias_n"].values())
    # drawn from the seed: the same again, another seed differs
    assert Simulation(sc).model_error == me
    assert Simulation(scenario.from_dict(_base(seed=5, model_error=sc.model_error))).model_error != me
    # the node's side is untouched: its parameter file and the URDF file
    text = sc.write_node_params(tmp_path / "p.yaml").read_text()
    assert "stiffness" not in text and "mass" not in text
    assert hashlib.sha256(model.DEFAULT_URDF.read_bytes()).hexdigest() == urdf_hash


def test_sensor_bias_and_servo_backlash_and_delay_act():
    """Bias shifts every reading (then clamped at 0); a servo delay makes the joints follow a
    step of the reference later by that much; backlash leaves an error of up to half of it."""
    sc = scenario.from_dict(_base(run={"duration_s": 1.0, "settle_s": 0.0},
                                  model_error={"sensor_bias_n": [0.25, 0.25]}))
    sim = Simulation(sc, sensor_clock="external")
    ref = Simulation(scenario.from_dict(_base(run={"duration_s": 1.0, "settle_s": 0.0})),
                     sensor_clock="external")
    for s_ in (sim, ref):
        s_.step(100)
    a, b = sim.sample_sensors(), ref.sample_sensors()
    for side in a:
        assert np.allclose(np.array(a[side][2]), np.array(b[side][2]) + 0.25, atol=1e-6)
    from ptasim.follower import Point, Window

    def lag(me):
        s_ = Simulation(scenario.from_dict(_base(run={"duration_s": 1.0, "settle_s": 0.0},
                                                 model_error=me)), fixed_base_height=0.5)
        q0 = s_.d.qpos[s_.sm.qpos_adr].copy()
        target = q0.copy()
        target[NAMES.index("l_knee")] += 0.2
        s_.submit(Window(0.0, list(s_.sm.joint_names), [Point(0.001, target.tolist())]))
        s_.step(400)
        q = np.array(s_.rec.q)[:, NAMES.index("l_knee")] - q0[NAMES.index("l_knee")]
        return int(np.argmax(q > 0.1)), q[-1]
    t_ref, end_ref = lag({})
    t_del, _ = lag({"servo_delay_s": 0.02})
    assert t_del - t_ref == pytest.approx(20, abs=1)
    _, end_bl = lag({"servo_backlash_rad": 0.04})
    assert 0.2 - end_bl == pytest.approx(0.2 - end_ref + 0.02, abs=2e-3)


# ---- IMU ------------------------------------------------------------------------------------

NO_NOISE = {k: 0.0 for k in ("orientation_noise_rad", "gyro_noise_radps", "gyro_bias_radps",
                             "accel_noise_mps2", "accel_bias_mps2")}


def test_imu_reads_gravity_at_rest_and_a_known_rotation():
    sim = Simulation(scenario.from_dict(_base(imu=NO_NOISE, run={"duration_s": 2, "settle_s": 0})))
    sim.step(1000)                                     # standing, settled
    r = sim.imu_reading()
    R = sim.d.xmat[sim.sm.base_body].reshape(3, 3)
    assert np.allclose(r.linear_acceleration, R.T @ np.array([0, 0, 9.81]), atol=0.02)
    assert np.linalg.norm(r.angular_velocity) < 0.01
    q = sim.d.xquat[sim.sm.base_body]
    assert np.allclose(r.orientation_xyzw, [q[1], q[2], q[3], q[0]], atol=1e-9)
    # in the air, rolled 30 deg and spinning about the world z axis: free fall reads 0, the
    # gyro reads the body-frame rate, the orientation is the rotation that was set
    a = math.radians(30)
    _airborne(sim, quat=(math.cos(a / 2), math.sin(a / 2), 0, 0))
    sim.d.qvel[sim.sm.free_dof + 3:sim.sm.free_dof + 6] = [0, 0, 0.5]   # free joint: body frame
    r = sim.imu_reading()
    assert np.allclose(r.orientation_xyzw, [math.sin(a / 2), 0, 0, math.cos(a / 2)], atol=1e-9)
    assert np.allclose(r.angular_velocity, [0, 0, 0.5], atol=1e-9)
    assert np.linalg.norm(r.linear_acceleration) < 0.2     # free fall (+ the spin's tiny part)


def test_imu_noise_and_bias_are_seeded():
    cfg = {"gyro_bias_radps": 0.01, "accel_bias_mps2": 0.1}
    a = Simulation(scenario.from_dict(_base(seed=3, imu=cfg)))
    b = Simulation(scenario.from_dict(_base(seed=3, imu=cfg)))
    c = Simulation(scenario.from_dict(_base(seed=4, imu=cfg)))
    assert np.array_equal(a.imu.gyro_bias, b.imu.gyro_bias)
    assert not np.array_equal(a.imu.gyro_bias, c.imu.gyro_bias)
    assert np.all(np.abs(a.imu.gyro_bias) <= 0.01) and np.all(np.abs(a.imu.accel_bias) <= 0.1)
    ra, rb = a.imu_reading(), b.imu_reading()
    assert np.array_equal(ra.linear_acceleration, rb.linear_acceleration)


def test_joint_states_delay_and_noise():
    sc = scenario.from_dict(_base(run={"duration_s": 1, "settle_s": 0},
                                  model_error={"joint_state_delay_s": 0.01,
                                               "joint_state_noise_rad": 0.001}))
    sim = Simulation(sc, fixed_base_height=0.5)
    sim.step(100)
    names, q, qd, tau = sim.joint_state()
    assert names == NAMES and len(q) == len(qd) == len(tau) == len(NAMES)
    old = sim.rec.q[-10]
    assert 0 < np.std(q - old) < 0.003


# ---- ground truth: the endings ------------------------------------------------------------

def _crouch_plan(tmp_path, duration):
    return write_plan(tmp_path / "crouch.csv", "crouch", duration)


def test_truth_marks_a_known_fall(tmp_path):
    """Standing still, a 3 N s push forward: the robot falls; ending "fell". The three-sensor
    ZMP the report has had since issue 9 stays inside the support polygon while it does."""
    sc = scenario.from_dict(_base(pushes=[{"impulse_ns": 3.0, "direction": "forward",
                                           "at": {"time_s": 0.5}}]))
    sim, extra = openloop.run(_crouch_plan(tmp_path, 6.0), sc)
    rep = sim.report(extra)
    t = rep["truth"]
    assert rep["fell"] and t["ending"] == "fell" and t["steps"] == 0
    assert t["peak_tilt_rad"] >= 0.7 and rep["pushes"][0]["survived"] is False
    assert rep["pushes"][0]["support"] == "double"


def test_truth_marks_a_known_stall(tmp_path):
    """Standing in a crouch while the plan still runs (20 s): no step for run.stall_s = 3 s,
    the run stops there and ends "stalled"."""
    sc = scenario.from_dict(_base(run={"duration_s": 30.0, "settle_s": 0.5, "stall_s": 3.0}))
    sim, extra = openloop.run(_crouch_plan(tmp_path, 20.0), sc)
    rep = sim.report(extra)
    assert rep["truth"]["ending"] == "stalled" and sim.stopped_reason == "stalled"
    assert rep["sim_time_s"] == pytest.approx(3.5, abs=0.01) and not rep["fell"]


def test_truth_counts_a_bounce_as_no_step_and_marks_crossed_and_stopped_short(tmp_path):
    """The test walk with a dip to the floor in the middle of step 2's swing: that foot
    touches down for a moment (counted as a touchdown by steps_completed), lifts again and
    lands as planned. Truth: 3 steps, the dip rejected as a bounce; ending "crossed" with
    3 steps required, "stopped_short" with 4 (the plan ended first)."""
    info = urdf_info.load(model.DEFAULT_URDF)
    t, Q, _ = testgait.walk(info, NAMES, steps=3, bounce_step=1)
    csvplan.write(tmp_path / "b.csv", t, NAMES, Q)
    sc = scenario.from_dict(_base(command={"steps": 3}))
    sim, extra = openloop.run(tmp_path / "b.csv", sc)
    rep = sim.report(extra)
    tr = rep["truth"]
    assert not rep["fell"] and rep["steps_completed"] == 4           # touchdowns: + the bounce
    assert tr["steps"] == 3, tr["step_events"]
    (rej,) = tr["rejected_touchdowns"]
    assert rej["foot"] == "left" and rej["reason"].startswith("bounce")
    assert [e["foot"] for e in tr["step_events"]] == ["right", "left", "right"]
    assert all(e["travel_m"] > 0.04 for e in tr["step_events"])
    assert tr["ending"] == "crossed" and tr["walk_finished"]
    # the same run had 4 steps been asked for: the plan ended first (the report's function)
    assert report.ending(sim, tr["steps"], 4, None) == "stopped_short"
    assert report.ending(sim, tr["steps"], 4, False) == "node_failed"
    # the ground-truth figures are there and sensible on a flat floor
    assert tr["peak_tilt_deg"] < 10 and abs(tr["yaw_drift_rad"]) < 0.1
    assert 0.05 < tr["forward_progress_m"] < 0.2
    m = tr["single_support_cop_margin_m"]
    assert m["samples"] > 100 and 0 <= m["min"] <= m["median"] <= 0.045
