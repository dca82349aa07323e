"""Rules shared by every pytest suite under tests/ (tests/python, tests/sim).

Skips are failures in this project ("never skip silently"): a test that cannot run because
something is missing must fail and say what is missing. Here a skip -- `pytest.skip`,
`@pytest.mark.skip`/`skipif`, `pytest.importorskip`, a skipped module -- and an xfail are turned
into failures. tests/run_all.sh also checks the JUnit report for skips and for "no tests".
"""
import pytest

_POLICY = "skipped tests count as failures in pta_walker (never skip silently)"


def _skip_reason(report):
    longrepr = report.longrepr
    if isinstance(longrepr, tuple) and len(longrepr) == 3:
        return str(longrepr[2])
    return str(longrepr)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    report = outcome.get_result()
    if report.skipped:
        if hasattr(report, "wasxfail"):
            reason = f"xfail: {report.wasxfail}"
            del report.wasxfail
        else:
            reason = _skip_reason(report)
        report.outcome = "failed"
        report.longrepr = f"{_POLICY}: {reason}"


@pytest.hookimpl(hookwrapper=True)
def pytest_make_collect_report(collector):
    outcome = yield
    report = outcome.get_result()
    if report.skipped:
        reason = _skip_reason(report)
        report.outcome = "failed"
        report.longrepr = f"{_POLICY}: collecting {collector.nodeid or collector.name}: {reason}"
