#!/usr/bin/env python3
"""Validate scenario files: `check_scenarios.py [NAME_OR_FILE ...]` (default: all in
tests/sim/scenarios). Prints one line per scenario; exit 0 if all are valid, 2 otherwise."""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from ptasim import model, scenario  # noqa: E402


def main(argv=None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    if any(a in ("-h", "--help") for a in args):
        print(__doc__)
        return 0
    names = args or scenario.available()
    if not names:
        print(f"error: no scenario files in {scenario.SCENARIO_DIR}", file=sys.stderr)
        return 2
    bad = 0
    for n in names:
        try:
            sc = scenario.load(n)
            model.build(sc.terrain, sc.overrides)        # the terrain and overrides compile too
            print(f"ok    {sc.path}: {sc.description or sc.name}")
        except (scenario.ScenarioError, model.ModelError) as exc:
            print(f"error {exc}", file=sys.stderr)
            bad += 1
    return 2 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
