"""Whole runs through the open-loop driver: touchdowns, falls, tracking, the report."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from make_test_csv import crouch, smooth
from ptasim import csvplan, model, openloop, scenario, urdf_info

HERE = Path(__file__).resolve().parent
from sim_helpers import NAMES, write_plan  # noqa: E402
REQUIRED_KEYS = ["scenario", "steps_completed", "fell", "fall_time_s", "touchdown_velocity_mps",
                 "touchdown_peak_force_ratio", "zmp_inside_fraction", "zmp_min_margin_m",
                 "contact_settings"]


def test_march_in_place_counts_touchdowns(flat, tmp_path):
    plan = write_plan(tmp_path / "march.csv", "march", 10.0)
    sim, extra = openloop.run(plan, flat)
    rep = json.loads(json.dumps(sim.report(extra)))       # JSON-serialisable
    for k in REQUIRED_KEYS:
        assert k in rep
    assert not rep["fell"]
    # cycle 1 lifts the right foot, cycle 2 the left one (5 s cycles, plan starts after 1 s)
    assert rep["touchdowns"] == {"left": 1, "right": 1}
    assert rep["steps_completed"] == 2
    ev = rep["touchdown_events"]
    assert [e["foot"] for e in ev] == ["right", "left"]
    settle = flat.settle_s
    for k, e in enumerate(ev):
        lower_start = settle + 5.0 * k + 1.5 + 0.8
        assert lower_start < e["t_contact_s"] <= lower_start + 0.8 + 0.05
    assert len(rep["touchdown_velocity_mps"]) == 2
    # the foot comes down slowly (the plan lands with zero velocity; servo lag makes it ~cm/s)
    assert all(0.0 < v < 0.1 for v in rep["touchdown_velocity_mps"])
    assert all(0.05 < r < 1.5 for r in rep["touchdown_peak_force_ratio"])
    # single support really happened: the swing foot was unloaded
    a = sim.rec.arrays()
    assert (~a["loaded_right"]).sum() > 300 and (~a["loaded_left"]).sum() > 300
    assert rep["zmp_inside_fraction"] > 0.95
    assert rep["zmp_min_margin_m"] is not None and rep["zmp_min_margin_m"] < 0.04


def test_fall_is_detected_with_its_time(flat, tmp_path):
    t = np.arange(0.0, 4.0 + 1e-9, 0.01)
    Q = np.tile(crouch(NAMES, 0.3), (len(t), 1))
    for s in ("l", "r"):                       # toes down: the robot tips over backwards
        Q[:, NAMES.index(f"{s}_ankle_pitch")] += 0.8 * smooth((t - 0.5) / 0.5)
    csvplan.write(tmp_path / "fall.csv", t, NAMES, Q)
    sim, extra = openloop.run(tmp_path / "fall.csv", flat)
    rep = sim.report(extra)
    assert rep["fell"]
    assert flat.settle_s + 0.5 < rep["fall_time_s"] < flat.settle_s + 2.0
    assert "tilt" in rep["fall_reason"] or "height" in rep["fall_reason"]
    assert rep["stopped_reason"] == "fell"
    assert rep["sim_time_s"] == pytest.approx(rep["fall_time_s"] + sim.cfg["fall"]["stop_after_s"], abs=0.01)
    # it went backwards
    assert rep["base_end_xyz_m"][0] < -0.05
    assert rep["steps_completed"] == 0


def test_servo_tracking_of_a_sine_in_the_air(flat, tmp_path):
    plan = write_plan(tmp_path / "sine.csv", "sine", 4.0, amp=0.2, freq=1.0)
    sim, extra = openloop.run(plan, flat, fixed_base_height=0.5)
    a = sim.rec.arrays()
    # away from the plan's start and end, where the sine starts/stops with a velocity step
    steady = (a["t"] > flat.settle_s + 0.5) & (a["t"] < flat.settle_s + 3.5)
    err = a["q"][steady] - a["qref"][steady]
    assert np.sqrt(np.mean(err ** 2)) < 0.005
    assert np.max(np.abs(err)) < 0.015
    # the reference really moved (0.2 rad amplitude)
    assert np.ptp(a["qref"][steady], axis=0).min() > 0.35


def test_open_loop_cli_and_report_file(tmp_path):
    plan = write_plan(tmp_path / "crouch.csv", "crouch", 1.0)
    out = tmp_path / "r.json"
    r = subprocess.run([sys.executable, str(HERE / "run_open_loop.py"), str(plan), "--scenario",
                        "flat", "--report", str(out), "--trace", str(tmp_path / "t.npz")],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    rep = json.loads(out.read_text())
    assert rep["scenario"] == "flat" and rep["fell"] is False
    assert rep["contact_settings"]["solref"] == [0.005, 1.0]
    assert (tmp_path / "t.npz").exists()


@pytest.mark.parametrize("args, message", [
    (["--scenario", "no-such-scenario"], "unknown scenario 'no-such-scenario'"),
    (["--scenario", "flat", "--duration", "-1"], "--duration must be > 0"),
])
def test_open_loop_cli_bad_input(tmp_path, args, message):
    plan = write_plan(tmp_path / "crouch.csv", "crouch", 1.0)
    r = subprocess.run([sys.executable, str(HERE / "run_open_loop.py"), str(plan), *args,
                        "--report", str(tmp_path / "r.json")], capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 2
    assert message in r.stderr
    assert not (tmp_path / "r.json").exists()


def test_runs_are_deterministic(flat, tmp_path):
    plan = write_plan(tmp_path / "sway.csv", "sway", 1.0, amp=0.1)
    r1 = openloop.run(plan, flat)[0].rec.arrays()
    r2 = openloop.run(plan, flat)[0].rec.arrays()
    assert np.array_equal(r1["q"], r2["q"]) and np.array_equal(r1["forces"], r2["forces"])


def test_reference_beyond_joint_limits_is_reported(flat, tmp_path):
    t = np.arange(0.0, 1.0 + 1e-9, 0.01)
    Q = np.tile(crouch(NAMES, 0.3), (len(t), 1))
    k = NAMES.index("l_knee")
    Q[50:, k] = -0.2                       # the knee never bends backwards: limit is [0, 2.3]
    csvplan.write(tmp_path / "bad.csv", t, NAMES, Q)
    sim, extra = openloop.run(tmp_path / "bad.csv", flat, duration_s=1.0)
    pj = sim.report(extra)["tracking_error"]["per_joint"]
    assert pj["l_knee"]["reference_outside_limits_fraction"] > 0.05
    assert pj["r_knee"]["reference_outside_limits_fraction"] == 0.0
