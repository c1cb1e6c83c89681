"""Test-suite settings shared by every test directory.

Under ``CI`` (set by ``.ci/run``) hypothesis is derandomized and keeps no example
database, so a run is the same on every machine and a fresh clone cannot be turned red by a
replayed example; local runs keep exploring new examples.

Under ``CI`` a test that ``pytest.importorskip`` would skip fails instead: CI installs the
``test`` extra (gdist, pyvista, dipy, ...), so a missing or broken optional dependency there is
a broken environment, not a reason to run fewer tests. Local runs keep skipping such tests.
"""

import os

import pytest
from hypothesis import HealthCheck, settings

settings.register_profile(
    "ci", derandomize=True, database=None, deadline=None, print_blob=True, suppress_health_check=[HealthCheck.too_slow]
)
# local runs: no deadline and no too-slow check either (a loaded or slow machine must not turn a
# run red); they explore new examples and keep a database
settings.register_profile("dev", deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("ci" if os.environ.get("CI") else "dev")


def ci_import_failure(reason: str) -> str | None:
    """Under CI, the failure message for a skip whose ``reason`` is a ``pytest.importorskip`` one;
    None elsewhere or for any other skip."""
    reason = reason.removeprefix("Skipped: ")
    if not os.environ.get("CI") or not (reason.startswith("could not import") or "required is" in reason):
        return None
    return f"CI installs the test extra, yet {reason} (pip install --no-binary gdist '.[test]')"


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    report = (yield).get_result()
    if report.skipped and call.excinfo is not None and call.excinfo.errisinstance(pytest.skip.Exception):
        message = ci_import_failure(str(call.excinfo.value.msg))
        if message:
            report.outcome, report.longrepr = "failed", message


@pytest.hookimpl(hookwrapper=True)
def pytest_make_collect_report(collector):
    report = (yield).get_result()
    if report.skipped and isinstance(report.longrepr, tuple):  # a module-level importorskip
        message = ci_import_failure(str(report.longrepr[2]))
        if message:
            report.outcome, report.longrepr = "failed", message
