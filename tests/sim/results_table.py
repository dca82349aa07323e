#!/usr/bin/env python3
"""The README's simulation results table (next to the paper's Tables 2 and 3), made from run
reports of tests/sim/run_scenario:

  for s in flat fast-flat paper-exp1 paper-exp2; do
      tests/sim/run_scenario $s --report out/$s.json; done
  .venv/bin/python tests/sim/results_table.py out/flat.json out/fast-flat.json \\
      out/paper-exp1.json out/paper-exp2.json

The simulator tests (test_sim_paper.py) make the same reports under target/test-reports/sim/ and
check that the table between the README's SIM_RESULTS markers is exactly this output.
"""

from __future__ import annotations

import argparse
import json
import re
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from ptasim import nodeparams  # noqa: E402

BEGIN = "<!-- SIM_RESULTS_BEGIN (tests/sim/results_table.py) -->"
END = "<!-- SIM_RESULTS_END -->"

HEADER = [
    "| scenario (simulation) | Ts | touchdowns | fell | m7 velocity before impact, median (max) |"
    " peak force at impact, mean (left foot mean) | measured ZMP inside, single support |"
    " min margin |",
    "|---|---|---|---|---|---|---|---|",
]


def row(rep: dict) -> str:
    v = [x for x in rep["touchdown_velocity_mps"] if x is not None]
    ev = rep["touchdown_events"]
    peaks = [e["peak_force_n"] for e in ev if e["peak_force_n"] is not None]
    left = [e["peak_force_n"] for e in ev if e["foot"] == "left" and e["peak_force_n"] is not None]
    # node_parameters holds the scenario's overrides only; the rest are the node's defaults
    ts = nodeparams.effective(rep["node_parameters"])["gait.single_support_duration"]
    fell = f"yes, at {rep['fall_time_s']:.1f} s" if rep["fell"] else "no"
    vel = f"{statistics.median(v) * 100:.2f} cm/s ({max(v) * 100:.2f})" if v else "-"
    force = (f"{statistics.mean(peaks):.2f} N ({statistics.mean(left):.2f} N)"
             if peaks and left else "-")
    inside = rep["zmp_inside_fraction_single_support"]
    margin = rep["zmp_min_margin_single_support_m"]
    return (f"| `{rep['scenario']}` | {ts:g} s | {rep['steps_completed']} | {fell} | {vel} | "
            f"{force} | {inside * 100:.2f} % | {margin * 1000:.1f} mm |")


def table(reports: list[dict]) -> str:
    return "\n".join([BEGIN, *HEADER, *(row(r) for r in reports), END])


_NUMBER = re.compile(r"-?\d+(?:\.\d+)?")


def _cells_match(a: str, b: str) -> bool:
    """Two table cells are the same text, up to one unit in the last printed digit of each
    decimal number in them (counts and other integers must be equal)."""
    na, nb = _NUMBER.findall(a), _NUMBER.findall(b)
    if _NUMBER.sub("#", a) != _NUMBER.sub("#", b) or len(na) != len(nb):
        return False
    for x, y in zip(na, nb):
        if "." not in x or "." not in y:
            if x != y:
                return False
        elif abs(float(x) - float(y)) > 1.5 * 10.0 ** -len(x.split(".")[1]):
            return False
    return True


def same_table(a: str, b: str) -> bool:
    """The tables `a` and `b` (as `table` writes them) agree cell for cell (see _cells_match)."""
    ra, rb = a.strip().splitlines(), b.strip().splitlines()
    return len(ra) == len(rb) and all(
        len(x.split("|")) == len(y.split("|"))
        and all(_cells_match(p, q) for p, q in zip(x.split("|"), y.split("|")))
        for x, y in zip(ra, rb))


def readme_section(text: str) -> str | None:
    """The marked section of a README text (markers included), or None."""
    i, j = text.find(BEGIN), text.find(END)
    if i < 0 or j < i:
        return None
    return text[i:j + len(END)]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("reports", nargs="+", help="run_scenario JSON reports, in table order")
    args = ap.parse_args(argv)
    reps = []
    for p in args.reports:
        try:
            with open(p) as f:
                reps.append(json.load(f))
        except (OSError, ValueError) as exc:
            print(f"results_table.py: cannot read report {p}: {exc}", file=sys.stderr)
            return 2
    print(table(reps))
    return 0


if __name__ == "__main__":
    sys.exit(main())
