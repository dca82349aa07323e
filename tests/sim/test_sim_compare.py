"""The comparison of the hip pattern generators (README "Comparison systems"): the README's
table is what the committed reports in docs/comparison/reports/ say (made by
`tests/sim/compare_generators.py run --out docs/comparison/reports`, ~25 min of simulation:
not run by the suite). test_sim_paper.py checks the PTA rows against the reports the suite
makes itself. Nothing here runs a simulation."""

import json
from pathlib import Path

import compare_generators as cg
import results_table

ROOT = Path(__file__).resolve().parent.parent.parent
COMMITTED = ROOT / "docs" / "comparison" / "reports"


def test_readme_comparison_table_is_what_the_committed_reports_say():
    reports = cg.load_dir(COMMITTED)
    assert set(reports) == {(s, g) for s in cg.SCENARIOS for g in cg.GENERATORS}, sorted(reports)
    want = cg.table(reports)
    got = cg.readme_section((ROOT / "README.md").read_text())
    assert got is not None, "README.md has no COMPARISON section"
    assert results_table.same_table(got, want), (
        "README comparison table differs from docs/comparison/reports; regenerate it with "
        f"tests/sim/compare_generators.py table docs/comparison/reports\n--- README\n{got}\n"
        f"--- reports\n{want}")


def test_committed_reports_were_made_with_the_tuned_settings():
    for (s, g), rep in cg.load_dir(COMMITTED).items():
        assert rep["scenario"] == s
        c = rep["comparison"]
        assert c["generator"] == g and c["settings"] == cg.TUNED[g], (s, g, c)
        assert f"gait.generator:={g}" in c["command"]


def _rep(events, velocities, ending="crossed", steps=2):
    return {"touchdown_events": events, "touchdown_velocity_mps": velocities,
            "truth": {"ending": ending, "steps": steps}, "command": {"steps": 2},
            "fall_time_s": None if ending != "fell" else 12.5}


def test_figures_and_ratios_follow_the_stated_definitions():
    ev = [{"foot": "left", "impact_force_n": 1.0, "peak_force_n": 3.0},
          {"foot": "right", "impact_force_n": 2.0, "peak_force_n": 5.0},
          {"foot": "left", "impact_force_n": 3.0, "peak_force_n": 4.0}]
    f = cg.figures(_rep(ev, [0.01, 0.03, 0.02]))
    assert f["v_median"] == 0.02 and f["v_max"] == 0.03
    assert f["fr_mean"] == 2.0 and f["fr_left_mean"] == 2.0 and f["peak_mean"] == 4.0
    pta = _rep(ev, [0.01, 0.03, 0.02])
    other = _rep([{"foot": "left", "impact_force_n": 4.0, "peak_force_n": 8.0}], [0.04],
                 ending="fell", steps=1)
    t = cg.table({("paper-exp1", "pta"): pta, ("paper-exp1", "park_gcipm"): other})
    lines = t.splitlines()
    assert lines[0] == cg.BEGIN and lines[-1] == cg.END and len(lines) == 2 + 2 + 2
    park = lines[-2]
    # 4 cm/s over PTA's 2 cm/s, F_R 4 N over 2 N, peak 8 N over 4 N; the paper's Park beside
    assert "| **fell** at 12.5 s (1/2) | 4.00 cm/s (4.00) | 2.00 | 4.00 N (4.00) | 2.00 |" in park
    assert "| 8.00 N | 2.00 | 8.82 cm/s (x2.78), 0.711 N (x6.46) |" in park


def test_choice_is_the_slowest_touchdown_among_the_settings_that_cross():
    ev = [{"foot": "left", "impact_force_n": 1.0, "peak_force_n": 1.0}]
    results = [({"a": 1}, _rep(ev, [0.001], ending="fell", steps=1)),
               ({"a": 2}, _rep(ev, [0.02])), ({"a": 3}, _rep(ev, [0.01])), ({"a": 4}, None)]
    assert cg.choose(results) == {"a": 3}
    # none crosses: the most true steps, whatever the velocity
    short = [({"a": 5}, _rep(ev, [0.001], ending="fell", steps=1)),
             ({"a": 6}, _rep(ev, [0.05], ending="stopped_short", steps=2))]
    assert cg.choose(short) == {"a": 6}
    assert cg.choose([({"a": 4}, None)]) is None


def test_committed_reports_carry_the_figures_sources():
    for p in sorted(COMMITTED.glob("*.json")):
        rep = json.loads(p.read_text())
        if "refused" in rep:  # the node refused the walk at start-up: its message is the result
            assert "is not possible" in rep["refused"], p
            continue
        assert rep["touchdown_events"], p
        assert all("impact_force_n" in e for e in rep["touchdown_events"]), p
        assert rep["truth"]["ending"] in ("crossed", "fell", "stopped_short", "stalled"), p
