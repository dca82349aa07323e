"""Check a pytest JUnit XML report: at least one test ran, and none failed, errored or skipped.

Usage: check_junit.py REPORT.xml -- prints the number of passed tests on stdout, exits 1 (with
the reason on stderr) otherwise. Used by tests/run_all.sh independently of the conftest hooks,
so that "no tests collected" or a skip can never end in a green run.
"""
import sys
import xml.etree.ElementTree as ET


def summarize(path):
    root = ET.parse(path).getroot()
    suites = [root] if root.tag == "testsuite" else list(root.iter("testsuite"))
    if not suites:
        raise ValueError(f"{path}: no <testsuite> element")
    totals = {"tests": 0, "failures": 0, "errors": 0, "skipped": 0}
    for suite in suites:
        for key in totals:
            totals[key] += int(suite.get(key, "0"))
    # Cross-check the attributes against the <testcase> elements themselves.
    cases = [c for s in suites for c in s.iter("testcase")]
    skipped = [c for c in cases if c.find("skipped") is not None]
    failed = [c for c in cases if c.find("failure") is not None or c.find("error") is not None]
    totals["skipped"] = max(totals["skipped"], len(skipped))
    totals["failures"] = max(totals["failures"], len(failed))
    totals["tests"] = max(totals["tests"], len(cases))
    return totals, skipped


def main(argv):
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    try:
        totals, skipped = summarize(argv[1])
    except (OSError, ET.ParseError, ValueError) as exc:
        print(f"check_junit: cannot read report: {exc}", file=sys.stderr)
        return 1
    problems = []
    if totals["tests"] == 0:
        problems.append("no tests ran")
    if totals["failures"] or totals["errors"]:
        problems.append(f"{totals['failures']} failed, {totals['errors']} errors")
    if totals["skipped"]:
        names = ", ".join(f"{c.get('classname')}::{c.get('name')}" for c in skipped[:10])
        problems.append(f"{totals['skipped']} skipped (skips are failures here): {names}")
    if problems:
        print("check_junit: " + "; ".join(problems), file=sys.stderr)
        return 1
    passed = totals["tests"] - totals["failures"] - totals["errors"] - totals["skipped"]
    print(passed)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
