"""Scenario files: the shipped ones load; bad ones fail with the file and the key named."""

import pytest
import yaml

from ptasim import csvplan, model, scenario, urdf_info

SHIPPED = ["flat", "paper-exp1", "paper-exp2", "fast-flat"]


def test_shipped_scenarios_load_and_build():
    assert set(SHIPPED) <= set(scenario.available())
    for name in scenario.available():
        sc = scenario.load(name)
        assert sc.name == name and sc.path.name == f"{name}.yaml"
        sm = model.build(sc.terrain, sc.overrides)
        assert len(sm.ground_geoms) == 1 + len(sc.terrain)


def test_paper_terrains():
    e1 = scenario.load("paper-exp1")
    (rise,) = e1.terrain
    assert rise["pos"][0] - rise["size"][0] / 2 == pytest.approx(0.06)       # edge 6 cm ahead
    assert rise["pos"][2] + rise["size"][2] / 2 == pytest.approx(0.01)       # 1 cm high
    assert e1.node_parameters["gait.single_support_duration"] == 5.0
    assert e1.node_parameters["gait.step_length"] == 0.10
    e2 = scenario.load("paper-exp2")
    assert len(e2.terrain) >= 3
    for b in e2.terrain:
        assert b["size"] == pytest.approx([0.10, 0.08, 0.02])
        # "begin at about 15 cm ... end at about 50 cm" (paper 5.1.2)
        assert 0.15 - 1e-9 <= b["pos"][0] - 0.05 and b["pos"][0] + 0.05 <= 0.52 + 1e-9
    assert scenario.load("fast-flat").node_parameters["gait.single_support_duration"] == 1.0
    assert scenario.load("flat").steps == 20


def write(tmp_path, name, data):
    p = tmp_path / f"{name}.yaml"
    p.write_text(yaml.safe_dump(data) if not isinstance(data, str) else data)
    return p


GOOD = {"name": "x", "run": {"duration_s": 5.0}, "command": {"steps": 1}}


@pytest.mark.parametrize("patch, key", [
    ({"terrian": []}, "terrian: unknown key"),
    ({"run": {"duration_s": 5.0, "setle_s": 1}}, "run.setle_s: unknown key"),
    ({"run": {"duration_s": "long"}}, "run.duration_s: expected a number"),
    ({"run": {"duration_s": 0}}, "run.duration_s: must be > 0"),
    ({"run": {}}, "run.duration_s: required key missing"),
    ({"terrain": [{"pos": [0, 0], "size": [1, 1, 1]}]}, "terrain[0].pos: expected a list of 3 numbers"),
    ({"terrain": [{"pos": [0, 0, 0], "size": [1, -1, 1]}]}, "terrain[0].size[1]: must be > 0"),
    ({"terrain": [{"pos": [0, 0, 0]}]}, "terrain[0].size: required key missing"),
    ({"terrain": [{"name": "a", "pos": [0, 0, 0], "size": [1, 1, 1]},
                  {"name": "a", "pos": [0, 0, 0], "size": [1, 1, 1]}]}, "terrain[1].name"),
    ({"command": {"forward_speed_mps": 0.1, "steps": 3}}, "command.forward_speed_mps: unknown key"),
    ({"command": {"steps": 2.5}}, "command.steps: expected an integer"),
    ({"command": {"steps": 0}}, "command.steps: must be >= 1"),
    ({"command": {}}, "command.steps: required key missing"),
    ({"node_parameters": {"gait.ts": 5.0}}, "node_parameters.gait.ts: not a pta_walker parameter"),
    ({"node_parameters": {"gait.single_support_duraton": 5.0}},
     "did you mean gait.single_support_duration"),
    ({"node_parameters": {"gait.single_support_duration": "5"}},
     "node_parameters.gait.single_support_duration: expected a double"),
    ({"node_parameters": {"control.window_points": 2.5}},
     "node_parameters.control.window_points: expected an integer"),
    ({"node_parameters": {"command.steps": 3}}, "node_parameters.command.steps: not settable here"),
    ({"node_parameters": {"use_sim_time": True}}, "node_parameters.use_sim_time: not settable here"),
    ({"contact": {"solref": [0.0005, 1.0]}}, "contact.solref: time constant"),
    ({"contact": {"cone": "round"}}, "contact.cone: must be one of"),
    ({"servo": {"kp": True}}, "servo.kp: expected a number"),
    ({"sensors": {"noise_sigma_n": -1}}, "sensors.noise_sigma_n: must be >= 0"),
    ({"node_parameters": [1, 2]}, "node_parameters: expected a mapping"),
    ({"seed": "one"}, "seed: expected an integer"),
    ({"contact_state": {"on_fraction": 0.01, "off_fraction": 0.02}}, "off_fraction"),
])
def test_bad_scenarios_name_file_and_key(tmp_path, patch, key):
    data = dict(GOOD)
    data.update(patch)
    p = write(tmp_path, "x", data)
    with pytest.raises(scenario.ScenarioError) as ei:
        scenario.load(str(p))
    msg = str(ei.value)
    assert str(p) in msg
    assert key in msg


def test_name_must_match_file_and_yaml_must_parse(tmp_path):
    p = write(tmp_path, "y", GOOD)
    with pytest.raises(scenario.ScenarioError, match="does not match the file name"):
        scenario.load(str(p))
    p = write(tmp_path, "z", "name: z\nrun: {duration_s: [1,\n")
    with pytest.raises(scenario.ScenarioError, match="not valid YAML"):
        scenario.load(str(p))
    p = write(tmp_path, "w", "- a\n- b\n")
    with pytest.raises(scenario.ScenarioError, match="top level must be a mapping"):
        scenario.load(str(p))


def test_unknown_scenario_lists_available():
    with pytest.raises(scenario.ScenarioError) as ei:
        scenario.load("nope")
    assert "unknown scenario 'nope'" in str(ei.value) and "paper-exp1" in str(ei.value)


def test_node_parameters_dotted_or_nested(tmp_path):
    data = dict(GOOD, node_parameters={"gait.single_support_duration": 3, "gait": {"swing_height": 0.04},
                                       "sensors.left_frames": ["a", "b", "c"]})
    sc = scenario.load(str(write(tmp_path, "x", data)))
    # flattened; an integer for a double parameter becomes a float
    assert sc.node_parameters == {"gait.single_support_duration": 3.0, "gait.swing_height": 0.04,
                                  "sensors.left_frames": ["a", "b", "c"]}
    assert isinstance(sc.node_parameters["gait.single_support_duration"], float)
    assert sc.node_parameter("gait.swing_height") == 0.04
    assert sc.node_parameter("gait.step_length") == 0.10          # the node's default
    assert sc.control_rate_hz == 200.0


def test_node_parameters_file_is_accepted_by_the_planner(tmp_path):
    """The written parameter file is what `pta_walker plan --params` reads: the plan changes
    as the overrides say (Ts = 1.5 s of single support per step)."""
    import csv
    import os
    import subprocess
    from ptasim import plan
    data = dict(GOOD, node_parameters={"gait.single_support_duration": 1.5,
                                       "gait.double_support_duration": 0.5})
    sc = scenario.load(str(write(tmp_path, "x", data)))
    params = sc.write_node_params(tmp_path / "p.yaml")
    text = params.read_text()
    assert "/**:" in text and "single_support_duration: 1.5" in text
    binary = plan.default_binary()
    assert binary.is_file() and os.access(binary, os.X_OK), f"{binary}: build it first"
    out = tmp_path / "plan.csv"
    r = subprocess.run([str(binary), "plan", "--params", str(params), "--steps", "1",
                        "--out", str(out)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader(out.open()))
    single = [float(x["t"]) for x in rows if x["phase"] == "single"]
    assert max(single) - min(single) == pytest.approx(1.5, abs=0.006)


NAMES = [j.name for j in urdf_info.load(model.DEFAULT_URDF).actuated]


@pytest.mark.parametrize("text, match", [
    ("", "empty file"),
    ("x,y\n1,2\n", "no 't' column"),
    ("t," + ",".join(NAMES[:-1]) + "\n0" + ",0" * 9 + "\n", "missing joint columns"),
    ("t," + ",".join(NAMES) + "\n0" + ",0" * 10 + "\n0.01" + ",0" * 9 + ",abc\n", ":3: column 'r_ankle_roll': not a number"),
    ("t," + ",".join(NAMES) + "\n0" + ",0" * 10 + "\n0" + ",0" * 10 + "\n", ":3: t must increase strictly"),
    ("t," + ",".join(NAMES) + "\n0" + ",0" * 10 + "\n", "at least 2 data rows"),
    ("t," + ",".join(NAMES) + "\n0" + ",0" * 10 + "\n0.1,0\n", ":3: 2 fields"),
])
def test_plan_csv_errors(tmp_path, text, match):
    p = tmp_path / "p.csv"
    p.write_text(text)
    with pytest.raises(csvplan.PlanError, match=match):
        csvplan.load(p, NAMES)


def test_plan_windows(tmp_path):
    import numpy as np
    t = np.arange(0, 1.0001, 0.01)
    q = np.outer(np.sin(t), np.ones(len(NAMES)))
    csvplan.write(tmp_path / "p.csv", t, NAMES, q)
    plan = csvplan.load(tmp_path / "p.csv", NAMES)
    w = plan.window(10, 5, stamp=3.0)
    assert w.stamp == 3.0 and list(w.joint_names) == NAMES
    assert [round(p.time_from_start, 9) for p in w.points] == [0.0, 0.01, 0.02, 0.03, 0.04]
    assert w.points[0].positions[0] == pytest.approx(np.sin(0.1), abs=1e-8)
    assert w.points[0].velocities[0] == pytest.approx(np.cos(0.1), abs=1e-3)
    assert len(plan.window(len(t) - 2, 5, 0.0).points) == 2


def test_terrain_under_the_start_pose_is_refused(tmp_path):
    from ptasim.model import ModelError
    from ptasim.sim import Simulation
    data = dict(GOOD, terrain=[{"name": "under", "pos": [0.0, 0.05, 0.005], "size": [0.3, 0.3, 0.01]}])
    sc = scenario.load(str(write(tmp_path, "x", data)))
    with pytest.raises(ModelError, match="start pose touches 'under'"):
        Simulation(sc)


def test_contact_override_reaches_the_report(tmp_path):
    from ptasim.sim import Simulation
    data = dict(GOOD, contact={"solref": [0.02, 1.0]}, servo={"kp": 30.0})
    sim = Simulation(scenario.load(str(write(tmp_path, "x", data))))
    sim.step(10)
    rep = sim.report()
    assert rep["contact_settings"]["solref"] == [0.02, 1.0]
    assert rep["contact_settings"]["friction"] == [1.0, 0.005, 0.0001]   # the rest: defaults
    assert rep["servo_settings"]["kp"] == 30.0
    assert sim.m.actuator_gainprm[0, 0] == 30.0


def test_check_scenarios_cli(tmp_path):
    import subprocess
    import sys
    from pathlib import Path
    here = Path(__file__).resolve().parent
    r = subprocess.run([sys.executable, str(here / "check_scenarios.py")], capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.count("ok ") == len(scenario.available())
    bad = write(tmp_path, "bad", {"name": "bad", "run": {"duration_s": 1}, "command": {"steps": 1}, "wind": 3})
    r = subprocess.run([sys.executable, str(here / "check_scenarios.py"), "flat", str(bad)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2
    assert "wind: unknown key" in r.stderr and str(bad) in r.stderr
