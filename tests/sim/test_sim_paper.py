"""The closed loop with the real node: the release `pta_walker` in lockstep with the MuJoCo
simulator, through the README's command `tests/sim/run_scenario SCENARIO --report FILE`, on the
scenarios of the issue (flat 20 steps, the paper's experiments 1 and 2, a fast gait). The
reports land in target/test-reports/sim/ and are the source of the README's results table.

Truth here is physics, not the node's word: falls, touchdowns, their speed and the CoP come from
the simulated contacts and sensors (ptasim/report.py defines each figure). Each scenario runs
once per session (~20-30 s of wall time each on 2 cores)."""

import json
import statistics
import subprocess
import sys
from pathlib import Path

import pytest

import compare_generators
import results_table
from ptasim import plan

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
RUN_SCENARIO = HERE / "run_scenario"
OPEN_LOOP = HERE / "run_open_loop.py"
REPORTS = ROOT / "target" / "test-reports" / "sim"
TABLE_ORDER = ("flat", "fast-flat", "paper-exp1", "paper-exp2")
BLOCK_HEIGHT = 0.02  # paper-exp2's blocks


def binary() -> Path:
    """The release binary (PTA_WALKER_BIN or target/release); missing is an error naming it."""
    return plan.check_executable(plan.default_binary())


_cache: dict[str, dict] = {}


def report(name: str) -> dict:
    """Runs scenario `name` against the release node once and returns its report."""
    if name not in _cache:
        REPORTS.mkdir(parents=True, exist_ok=True)
        out = REPORTS / f"{name}.json"
        out.unlink(missing_ok=True)
        proc = subprocess.run([str(RUN_SCENARIO), name, "--report", str(out),
                               "--binary", str(binary())],
                              capture_output=True, text=True, timeout=600)
        assert proc.returncode == 0, (f"run_scenario {name} exited {proc.returncode}\n"
                                      f"{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}")
        _cache[name] = json.loads(out.read_text())
    return _cache[name]


def node_log(name: str) -> str:
    return (REPORTS / f"{name}.node.stderr.log").read_text()


def assert_walked_to_the_end(rep: dict, steps: int):
    assert rep["completed"] and rep["error"] is None, rep["error"]
    assert not rep["fell"], f"fell at {rep['fall_time_s']} s: {rep['fall_reason']}"
    assert rep["fall_time_s"] is None
    assert rep["first_nonfoot_ground_contact_s"] is None  # only the soles touched the ground
    assert rep["stopped_reason"] == "walk finished"
    # the ground truth (report.py) agrees: every step a real one, no bounce among them
    truth = rep["truth"]
    assert truth["ending"] == "crossed" and truth["steps"] == steps, truth["rejected_touchdowns"]
    node = rep["node"]
    assert node["steps_begun"] == steps and node["final_phase"] == "stand"
    assert node["states_missing"] == 0 and node["sensors_live_fraction"] == 1.0
    assert rep["protocol"]["windows_rejected"] == 0
    # it went forward by about the commanded distance (Ls = 10 cm a step; the last step closes
    # the feet, so the base travels (steps - 1/2) x Ls give or take a few centimetres)
    dx = rep["base_end_xyz_m"][0] - rep["base_start_xyz_m"][0]
    assert dx == pytest.approx((steps - 0.5) * 0.10, abs=0.04), dx


@pytest.mark.timeout(600)
def test_flat_20_steps_without_a_fall_soft_touchdowns_zmp_inside():
    rep = report("flat")
    assert_walked_to_the_end(rep, 20)
    assert rep["steps_completed"] == 20  # touchdowns counted by the simulator
    v = rep["touchdown_velocity_mps"]
    assert len(v) == 20 and all(x is not None for x in v)
    # the paper's m7 velocity before the impact: PTA 3.17 cm/s on the real robot (Table 2)
    assert statistics.median(v) <= 0.010, v
    assert max(v) <= 0.015, v
    # measured ZMP (the six simulated sensors, noise included) inside the support polygon
    assert rep["zmp_samples_single_support"] > 20 * 2.0 * 100 * 0.8  # 20 swings of 2 s at 100 Hz
    assert rep["zmp_inside_fraction_single_support"] >= 0.99
    # touchdowns are soft: the force as the foot lands stays near the 2 N touchdown threshold
    assert max(rep["touchdown_peak_force_ratio"]) < 0.5


@pytest.mark.timeout(600)
def test_paper_exp1_one_cm_rise_completed_without_a_fall():
    rep = report("paper-exp1")
    assert_walked_to_the_end(rep, 6)
    assert rep["steps_completed"] == 6
    # every foothold is on the 1 cm rise (the first step lands on it already)
    z = [e["sole_z_m"] for e in rep["touchdown_events"]]
    assert all(abs(x - 0.01) < 0.002 for x in z), z
    assert rep["zmp_inside_fraction_single_support"] >= 0.99


@pytest.mark.timeout(600)
def test_paper_exp2_blocks_crossed_by_pressure_touchdown_handling():
    rep = report("paper-exp2")
    assert_walked_to_the_end(rep, 10)
    # the feet stood on the four blocks of the path, then stepped down to the floor again
    z = [e["sole_z_m"] for e in rep["touchdown_events"]]
    on_blocks = [i for i, x in enumerate(z) if abs(x - BLOCK_HEIGHT) < 0.003]
    assert len(on_blocks) == 4 and on_blocks == list(range(on_blocks[0], on_blocks[0] + 4)), z
    assert all(abs(x) < 0.003 for x in z[on_blocks[-1] + 2:]), z
    # ... and the node found them by the sole forces alone: an early touchdown stepping up onto
    # the first block, a late one (searching downwards) stepping off the last
    log = node_log("paper-exp2")
    assert "touched down early" in log and "higher ground" in log, log
    late = [float(line.split("touched down late, ")[1].split(" s")[0])
            for line in log.splitlines() if "touched down late" in line]
    assert max(late) > 5.0 + 0.5, late  # Ts = 5 s: the step down took over half a second more
    assert rep["zmp_inside_fraction_single_support"] >= 0.99


@pytest.mark.timeout(300)
def test_paper_exp2_the_same_plan_without_sensing_falls(tmp_path):
    """The contrast that makes the previous test mean something: the node's own plan for the
    same gait, played open loop (no touchdown handling), falls on the blocks."""
    out = tmp_path / "open.json"
    proc = subprocess.run([sys.executable, str(OPEN_LOOP), "--plan", "--scenario", "paper-exp2",
                           "--report", str(out), "--binary", str(binary())],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    rep = json.loads(out.read_text())
    assert rep["fell"] and rep["fall_time_s"] is not None, rep["fall_reason"]


@pytest.mark.timeout(600)
def test_fast_flat_gait_ts_1s_without_a_fall():
    rep = report("fast-flat")
    assert_walked_to_the_end(rep, 10)
    assert rep["steps_completed"] == 10
    assert rep["zmp_inside_fraction_single_support"] >= 0.99


@pytest.mark.timeout(1200)
def test_readme_results_table_is_what_the_reports_say():
    reps = [report(n) for n in TABLE_ORDER]
    assert_readme_table(
        results_table.readme_section, results_table.table(reps),
        "README results table differs from the reports; regenerate it with "
        "tests/sim/results_table.py target/test-reports/sim/{flat,fast-flat,paper-exp1,"
        "paper-exp2}.json")


def assert_readme_table(section, want: str, hint: str):
    """The README's table found by `section` is `want`: equal, but for a rounding flip in the
    last printed digit (another CPU's floating point can move a figure by a hair; anything
    more is a real difference)."""
    got = section((ROOT / "README.md").read_text())
    assert got is not None, f"README.md has no such section: {want.splitlines()[0]}"
    assert results_table.same_table(got, want), f"{hint}\n--- README\n{got}\n--- want\n{want}"


@pytest.mark.timeout(1200)
def test_readme_comparison_table_pta_rows_are_what_this_build_does():
    """The generator comparison's reference rows (PTA on flat, paper-exp1, paper-exp2, the
    divisor of every ratio) from this build's reports; the other rows from the committed ones
    (test_sim_compare.py)."""
    reports = compare_generators.load_dir(ROOT / "docs" / "comparison" / "reports")
    for s in compare_generators.SCENARIOS:
        reports[(s, "pta")] = report(s)
    assert_readme_table(
        compare_generators.readme_section, compare_generators.table(reports),
        "README comparison table: the PTA rows differ from this build's; re-run "
        "tests/sim/compare_generators.py run --out docs/comparison/reports (README "
        "'Comparison systems')")


def test_results_table_comparison_allows_only_a_last_digit_rounding_flip():
    rep = {"scenario": "flat", "steps_completed": 20, "fell": False, "fall_time_s": None,
           "touchdown_velocity_mps": [0.0099, 0.0101], "node_parameters": {},
           "touchdown_events": [{"foot": "left", "peak_force_n": 3.0},
                                {"foot": "right", "peak_force_n": 3.5}],
           "zmp_inside_fraction_single_support": 1.0, "zmp_min_margin_single_support_m": 0.0157}
    t = results_table.table([rep])
    assert "| `flat` | 2 s | 20 | no | 1.00 cm/s (1.01) | 3.25 N (3.00 N) | 100.00 % | 15.7 mm |" in t
    same = results_table.same_table
    assert same(t, t) and same(t, t.replace("15.7 mm", "15.8 mm"))
    for changed in (t.replace("15.7 mm", "15.9 mm"), t.replace("| 20 |", "| 19 |"),
                    t.replace("| no |", "| yes, at 3.0 s |"), t.replace("`flat`", "`fast`"),
                    t + "\n| extra |"):
        assert not same(t, changed), changed
