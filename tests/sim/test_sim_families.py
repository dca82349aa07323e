"""The robustness families (issue 14) in closed loop with the real release node, one fixed seed
each, cut short (run.duration_s) so that the whole file costs about a minute: each run
completes, its world is the seed's, and its report carries the ground truth. Nothing here
depends on the walker succeeding on random terrain (it does not yet); the full batches are
benchmark commands (tests/sim/README.md, "Robustness batches"), not tests."""

import json
import subprocess
from pathlib import Path

import pytest

from ptasim import plan, rosnode, scenario

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
RUN_SCENARIO = HERE / "run_scenario"
RUN_BATCH = HERE / "run_batch"
REPORTS = ROOT / "target" / "test-reports" / "sim-families"

# family -> (seed, extra --set): walk time after settling, and pushes brought into that time
FAMILIES = {
    "blocks2": (11, ["run.duration_s=7"]),
    "blocks1": (11, ["run.duration_s=6"]),
    "rough": (11, ["run.duration_s=6"]),
    "ramp": (11, ["run.duration_s=6"]),
    "flat-model-error": (11, ["run.duration_s=5"]),
    "flat-push-left": (11, ["run.duration_s=5", "pushes[0].at={time_s: 3.0}"]),
}
TRUTH_KEYS = {"ending", "steps", "steps_required", "step_events", "rejected_touchdowns",
              "peak_tilt_rad", "yaw_drift_rad", "lateral_drift_m", "forward_progress_m", "soles",
              "single_support_cop_margin_m", "single_support_edge_loaded_fraction"}


def _run(name, seed, sets, out):
    cmd = [str(RUN_SCENARIO), name, "--seed", str(seed), "--report", str(out),
           "--binary", str(plan.check_executable(plan.default_binary()))]
    for s in sets:
        cmd += ["--set", s]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, f"{cmd} exited {proc.returncode}\n{proc.stderr[-3000:]}"
    return json.loads(Path(out).read_text())


@pytest.mark.parametrize("name", list(FAMILIES))
def test_family_runs_in_closed_loop_with_ground_truth(name):
    seed, sets = FAMILIES[name]
    REPORTS.mkdir(parents=True, exist_ok=True)
    rep = _run(name, seed, sets, REPORTS / f"{name}-s{seed}.json")
    assert rep["completed"] and rep["error"] is None
    assert rep["seed"] == seed and rep["node"]["ticks_answered"] > 0
    sc = scenario.load(name, seed=seed, sets=sets)
    assert rep["terrain"] == json.loads(json.dumps(sc.terrain))      # the seed's world
    t = rep["truth"]
    assert TRUTH_KEYS <= set(t)
    assert t["ending"] in ("crossed", "fell", "stalled", "stopped_short")
    assert t["steps"] <= rep["steps_completed"]
    if name == "flat-push-left":
        (p,) = rep["pushes"]
        assert p["applied"] and p["t_after_settle_s"] == pytest.approx(3.0)
        assert p["direction"] == "left" and "node_phase" in p
    if name == "flat-model-error":
        assert set(rep["model_error"]["drawn"]) == {"link_mass_scale", "servo_kp", "sensor_bias_n"}
        assert rep["servo_settings"]["kp"] == 40.0      # the defaults; the drawn gains are apart
    assert rep["imu"]["frame_id"] == "base_link" and rep["sensor_messages_dropped"]["imu"] == 0


def test_batch_runner_table_summary_and_determinism(tmp_path):
    """Two seeds of a short blocks1 run on both cores: the table, one report per seed, the
    summary JSON; and a seed run again alone gives the same report (apart from the
    nondeterministic keys)."""
    sets = ["run.duration_s=4"]
    cmd = [str(RUN_BATCH), "blocks1", "--seeds", "3-4", "--out", str(tmp_path), "--jobs", "2",
           "--binary", str(plan.check_executable(plan.default_binary()))]
    for s in sets:
        cmd += ["--set", s]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert "success (crossed)" in proc.stdout and "peak trunk tilt" in proc.stdout
    summ = json.loads((tmp_path / "summary.json").read_text())
    assert [r["seed"] for r in summ["rows"]] == [3, 4]
    assert sum(summ["summary"]["endings"].values()) == 2
    a = json.loads((tmp_path / "blocks1-s3.json").read_text())
    b = json.loads((tmp_path / "blocks1-s4.json").read_text())
    assert a["terrain"] != b["terrain"]
    again = _run("blocks1", 3, sets, tmp_path / "again.json")

    def strip(r):
        return {k: v for k, v in r.items() if k not in rosnode.NONDETERMINISTIC_KEYS}
    assert strip(again) == strip(a)


def test_batch_runner_shows_why_a_node_failed(tmp_path):
    """A node that dies at start-up: the seed's ending is node_failed, the batch exits 3, and
    its stderr carries the node's own last words (kept beside the report too), so that a failed
    run in CI can be read from the log alone."""
    fake = tmp_path / "dying_node"
    fake.write_text("#!/bin/sh\necho 'fake node: cannot start (a test)' >&2\nexit 4\n")
    fake.chmod(0o755)
    out = tmp_path / "out"
    proc = subprocess.run([str(RUN_BATCH), "flat", "--seeds", "1", "--out", str(out),
                           "--binary", str(fake)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 3, proc.stdout + proc.stderr
    assert "seed 1: node_failed" in proc.stdout
    assert "fake node: cannot start (a test)" in proc.stderr
    assert "node exited with code 4" in proc.stderr
    assert "fake node: cannot start" in (out / "flat-s1.stderr.txt").read_text()
    summ = json.loads((out / "summary.json").read_text())
    assert summ["summary"]["endings"]["node_failed"] == 1


def test_batch_runner_rejects_bad_input(tmp_path):
    for args, text in ((["blocks1", "--seeds", "5-2"], "bad seed range"),
                       (["nosuch", "--seeds", "1"], "unknown scenario"),
                       (["blocks1", "--seeds", "1", "--set", "run.duration=3"], "run.duration")):
        proc = subprocess.run([str(RUN_BATCH), *args, "--out", str(tmp_path)],
                              capture_output=True, text=True, timeout=60)
        assert proc.returncode == 2 and text in proc.stderr, proc.stderr


def test_a_push_that_topples_the_robot_is_predicted_and_the_walk_halted():
    """A 1.4 N s push forward 3 s into the walk (in double support) topples the robot, halt or
    no halt. The node must see it coming from the simulated IMU: its ~/state shows the halt
    before the simulator's ground truth marks the fall (trunk tilt past 40 deg), and the walk
    is not resumed."""
    REPORTS.mkdir(parents=True, exist_ok=True)
    sets = ["run.duration_s=8", "pushes[0].at={time_s: 3.0}", "pushes[0].impulse_ns=1.4"]
    rep = _run("flat-push-forward", 11, sets, REPORTS / "push-topples-s11.json")
    assert rep["completed"] and rep["pushes"][0]["applied"]
    assert rep["truth"]["ending"] == "fell", rep["truth"]["ending"]
    halted = rep["node"]["halted_at_s"]
    assert halted is not None, rep["node"]["phase_ticks"]
    push_t = rep["pushes"][0]["t_after_settle_s"] + rep["protocol"]["settle_s"]
    assert push_t < halted < rep["fall_time_s"], (push_t, halted, rep["fall_time_s"])
    assert rep["node"]["final_phase"] in ("halt", "stand")


def test_a_push_in_single_support_is_caught_with_a_step_and_without_the_catch_it_falls():
    """A 0.8 N s push forward 0.83 s into a single support (seed 4 of flat-push-forward; the
    issue's level for this direction): the node recognises it from the simulated IMU and
    steps to the capture point; the simulator's truth has the robot walk on without a fall.
    The control: the same world and push with push.enabled false falls (as every node before
    the catch step did)."""
    REPORTS.mkdir(parents=True, exist_ok=True)
    sets = ["run.duration_s=12"]
    rep = _run("flat-push-forward", 4, sets, REPORTS / "push-caught-s4.json")
    p = rep["pushes"][0]
    assert rep["completed"] and p["applied"] and p["support"].startswith("single")
    push_t = p["t_after_settle_s"] + rep["protocol"]["settle_s"]
    catches = rep["node"]["catch_at_s"]
    assert catches and push_t < catches[0] < push_t + 0.1, (push_t, catches)
    # The node's log names it a push (its lean rate rose from calm within push.rise_time).
    first = next(x for x in rep["node"]["leans_recognised"] if x["t_s"] >= push_t)
    assert first["cause"] == "push" and first["t_s"] <= catches[0], rep["node"]["leans_recognised"]
    assert not rep["fell"], rep["fall_reason"]
    assert rep["node"]["halted_at_s"] is None
    assert rep["truth"]["steps"] >= 4, rep["truth"]["steps"]
    off = _run("flat-push-forward", 4, sets + ["node_parameters={push.enabled: false}"],
               REPORTS / "push-not-caught-s4.json")
    assert off["node_parameters"].get("push.enabled") is False, off["node_parameters"]
    assert off["node"]["catch_at_s"] == []
    assert off["fell"] and off["truth"]["ending"] == "fell", off["truth"]["ending"]


def test_a_sole_tipping_over_a_block_edge_is_recognised_as_tipping_not_as_a_push():
    """blocks1 seed 3 (no push in it): 5 s after settling the stance sole tips over a block's
    edge and the pelvis leans faster than push.lean_rate - slowly risen, so the node's log calls
    it tipping, not a push, and the walker still steps to catch it (the full run crosses)."""
    REPORTS.mkdir(parents=True, exist_ok=True)
    rep = _run("blocks1", 3, ["run.duration_s=6"], REPORTS / "blocks1-tipping-s3.json")
    assert not any(p.get("applied") for p in rep.get("pushes") or [])
    leans = rep["node"]["leans_recognised"]
    assert leans and all(x["cause"] == "tipping" for x in leans), leans
    catches = rep["node"]["catch_at_s"]
    assert catches and leans[0]["t_s"] <= catches[0] < leans[0]["t_s"] + 0.3, (leans, catches)
    assert not rep["fell"], rep["fall_reason"]
