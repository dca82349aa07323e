"""The lockstep rclpy simulator node (ptasim/rosnode.py, tests/sim/run_scenario) against the
stand-in node (fake_walker.py), which plays `pta_walker plan` over the same protocol as the
real node. Short walks: a few simulated seconds each."""

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from ptasim import csvplan, model, rosnode, urdf_info

HERE = Path(__file__).resolve().parent
FAKE = HERE / "fake_walker.py"
RUN_SCENARIO = HERE / "run_scenario"
NAMES = [j.name for j in urdf_info.load(model.DEFAULT_URDF).actuated]


def scenario_file(tmp_path, name="short", steps=1, settle=0.5, duration=20.0, **extra):
    data = {"name": name, "description": "short flat walk for the rosnode tests", "terrain": [],
            "node_parameters": {}, "command": {"steps": steps},
            "run": {"duration_s": duration, "settle_s": settle}}
    data.update(extra)
    p = tmp_path / f"{name}.yaml"
    p.write_text(yaml.safe_dump(data))
    return p


def run(tmp_path, scenario, sub="run", **opts):
    out = tmp_path / sub
    out.mkdir(exist_ok=True)
    o = rosnode.Options(binary=FAKE, **opts)
    return rosnode.run(str(scenario), out / "report.json", o)


def deterministic_part(rep: dict) -> dict:
    return {k: v for k, v in rep.items() if k not in rosnode.NONDETERMINISTIC_KEYS}


@pytest.mark.timeout(180)
def test_lockstep_walk_follows_the_plan_tick_by_tick(tmp_path):
    res = run(tmp_path, scenario_file(tmp_path, steps=1))
    rep = res.report
    assert res.code == rosnode.EXIT_OK, res.message
    assert json.loads((tmp_path / "run" / "report.json").read_text()) == json.loads(json.dumps(rep))
    for k in ("scenario", "steps_completed", "fell", "fall_time_s", "touchdown_velocity_mps",
              "touchdown_peak_force_ratio", "zmp_inside_fraction", "zmp_min_margin_m",
              "contact_settings", "tracking_error", "node", "wall_time_s", "sim_time_s"):
        assert k in rep, k
    assert rep["completed"] and rep["error"] is None
    assert rep["stopped_reason"] == "walk finished"
    assert not rep["fell"] and rep["steps_completed"] == 1
    proto, node = rep["protocol"], rep["node"]
    # every tick answered once, with the right stamp, and its state
    assert proto["ticks"] == node["ticks_answered"] == node["states_received"] > 0
    assert proto["windows_rejected"] == proto["late_windows"] == proto["future_windows"] == 0
    assert node["states_missing"] == 0 and node["sensors_live_fraction"] == 1.0
    assert node["final_phase"] == "stand" and node["steps_begun"] == 1
    # ticks ran from the first grid time after settling to the end, 5 ms apart
    assert proto["first_tick_s"] == 0.5 and proto["control_period_ns"] == 5_000_000
    assert rep["sim_time_s"] == pytest.approx(0.5 + proto["ticks"] * 0.005, abs=1e-9)
    # The follower's reference at each tick is exactly the plan row of that tick: window point
    # i of tick k holds row k + i + 1 at t_k + (i + 1) dt, so nothing is shifted or skipped.
    sim = res.run.sim
    plan = csvplan.load(res.run.plan_csv, NAMES)
    a = sim.rec.arrays()
    ms = np.rint(a["t"] * 1000).astype(int)
    at_tick = (ms >= 500) & (ms % 5 == 0)
    rows = (ms[at_tick] - 500) // 5
    rows = np.minimum(rows, len(plan.t) - 1)
    assert at_tick.sum() == proto["ticks"]
    assert np.max(np.abs(a["qref"][at_tick] - plan.q[rows])) < 1e-9
    # the node saw the touchdown (its swing_contact) within two ticks of the simulated contact
    (td,) = node["touchdowns"]
    assert 0.0 <= td["after_sim_contact_s"] <= 0.010 + 1e-9
    # the node's sensor CoP (at the planned foot positions) agrees with the simulator's to cm
    assert node["zmp_measured_vs_sim_sensor_cop_m"]["samples"] > 0
    assert node["zmp_measured_vs_sim_sensor_cop_m"]["median"] < 0.02
    assert rep["realtime_factor"] > 0


def _busy_processes(n):
    return [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(n)]


@pytest.mark.timeout(300)
def test_same_report_on_an_idle_and_a_loaded_machine(tmp_path):
    sc = scenario_file(tmp_path, steps=2, sensors={"noise_sigma_n": 0.05}, seed=7)
    first = run(tmp_path, sc, "idle")
    load = _busy_processes(os.cpu_count() or 2)
    try:
        second = run(tmp_path, sc, "loaded")
    finally:
        for p in load:
            p.kill()
            p.wait(timeout=10)
    assert first.code == second.code == rosnode.EXIT_OK, (first.message, second.message)
    a, b = first.report, second.report
    assert a["steps_completed"] == 2 and a["node"]["ticks_answered"] > 500
    assert deterministic_part(a) == deterministic_part(b)
    # and the runs really were different processes on different domains and timings
    assert a["run_info"]["node_stdout"] != b["run_info"]["node_stdout"]
    assert a["wall_time_s"] != b["wall_time_s"]


@pytest.mark.timeout(120)
def test_node_that_stops_answering_ends_the_run(tmp_path):
    sc = scenario_file(tmp_path, steps=2)
    report = tmp_path / "r.json"
    t0 = time.monotonic()
    # a relative --binary is relative to the caller's directory (the node runs in the repo root)
    r = subprocess.run([str(RUN_SCENARIO), str(sc), "--report", str(report), "--binary", FAKE.name,
                        "--answer-timeout", "2", "--node-arg=-p", "--node-arg=fake.stop_answering_at:=1.0"],
                       capture_output=True, text=True, timeout=100, cwd=HERE)
    assert r.returncode == rosnode.EXIT_NODE, r.stderr
    assert "node did not answer at t=1.000 s" in r.stderr
    assert time.monotonic() - t0 < 60
    rep = json.loads(report.read_text())
    assert rep["completed"] is False and "did not answer at t=1.000" in rep["error"]
    assert rep["node"]["ticks_answered"] == 100          # 0.5 s .. 0.995 s
    assert rep["stopped_reason"] == "error"


@pytest.mark.timeout(60)
def test_missing_binary_is_refused_before_anything_runs(tmp_path):
    sc = scenario_file(tmp_path)
    r = subprocess.run([str(RUN_SCENARIO), str(sc), "--report", str(tmp_path / "r.json"),
                        "--binary", str(tmp_path / "no_such_node")],
                       capture_output=True, text=True, timeout=50)
    assert r.returncode == rosnode.EXIT_BAD_INPUT
    assert "no_such_node does not exist" in r.stderr
    assert not (tmp_path / "r.json").exists()


@pytest.mark.timeout(60)
def test_node_that_exits_is_reported(tmp_path):
    sc = scenario_file(tmp_path)
    node = tmp_path / "crashing_node"
    node.write_text("#!/bin/sh\necho 'cannot start: no robot' >&2\nexit 7\n")
    node.chmod(0o755)
    r = subprocess.run([str(RUN_SCENARIO), str(sc), "--report", str(tmp_path / "r.json"),
                        "--binary", str(node)], capture_output=True, text=True, timeout=50)
    assert r.returncode == rosnode.EXIT_NODE
    assert "node exited with code 7" in r.stderr and "cannot start: no robot" in r.stderr


@pytest.mark.timeout(60)
def test_node_that_never_appears_is_bounded_and_stopped(tmp_path):
    sc = scenario_file(tmp_path)
    pidfile = tmp_path / "pid"
    node = tmp_path / "silent_node"
    node.write_text(f"#!/bin/sh\necho $$ > {pidfile}\nexec sleep 300\n")
    node.chmod(0o755)
    t0 = time.monotonic()
    r = subprocess.run([str(RUN_SCENARIO), str(sc), "--report", str(tmp_path / "r.json"),
                        "--binary", str(node), "--discovery-timeout", "2"],
                       capture_output=True, text=True, timeout=50)
    assert r.returncode == rosnode.EXIT_NODE
    assert "node did not appear within 2.0 s" in r.stderr
    assert "a subscriber on /clock" in r.stderr
    assert time.monotonic() - t0 < 40
    pid = int(pidfile.read_text())
    with pytest.raises(ProcessLookupError):           # the sim stopped it
        os.kill(pid, 0)


@pytest.mark.parametrize("case, match", [
    ("unknown", "unknown scenario 'no-such-scenario'"),
    ("bad_param", "not a pta_walker parameter"),
    ("bad_urdf", "cannot read URDF"),
    ("bad_rate", "not a whole number of 1 ms physics steps"),
])
def test_bad_input_exits_2_with_a_message(tmp_path, case, match):
    args = []
    if case == "unknown":
        sc = "no-such-scenario"
    elif case == "bad_param":
        sc = scenario_file(tmp_path, node_parameters={"gait.swing_hieght": 0.03})
    elif case == "bad_rate":
        sc = scenario_file(tmp_path, node_parameters={"control.rate_hz": 300.0})
    else:
        sc = scenario_file(tmp_path)
        bad = tmp_path / "broken.urdf"
        bad.write_text("<robot name='x'><link name='a'>")
        args = ["--urdf", str(bad)]
    r = subprocess.run([str(RUN_SCENARIO), str(sc), "--report", str(tmp_path / "r.json"),
                        "--binary", str(FAKE), *args], capture_output=True, text=True, timeout=60)
    assert r.returncode == rosnode.EXIT_BAD_INPUT, (r.stdout, r.stderr)
    assert match in r.stderr
    assert not (tmp_path / "r.json").exists()


def test_window_from_message_and_node_command():
    from builtin_interfaces.msg import Duration, Time
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
    msg = JointTrajectory()
    msg.header.stamp = Time(sec=3, nanosec=5_000_000)
    msg.joint_names = ["a", "b"]
    for i in range(2):
        p = JointTrajectoryPoint(positions=[i, -i], velocities=[0.5, 0.5],
                                 time_from_start=Duration(sec=0, nanosec=(i + 1) * 5_000_000))
        msg.points.append(p)
    w = rosnode.window_from_msg(msg)
    assert w.stamp == pytest.approx(3.005, abs=1e-12) and list(w.joint_names) == ["a", "b"]
    assert [p.time_from_start for p in w.points] == pytest.approx([0.005, 0.010])
    assert w.points[1].positions == [1.0, -1.0] and w.points[0].velocities == [0.5, 0.5]
    assert w.points[0].accelerations is None            # empty array = not given
    cmd = rosnode.node_command(Path("/x/pta_walker"), Path("/p.yaml"), 6, ["-p", "a:=1"])
    assert cmd == ["/x/pta_walker", "--ros-args", "-p", "use_sim_time:=true", "--params-file",
                   "/p.yaml", "-p", "command.walk_on_start:=true", "-p", "command.steps:=6",
                   "-p", "a:=1"]
    assert rosnode.node_command(FAKE, Path("/p.yaml"), 1)[:2] == [sys.executable, str(FAKE)]
