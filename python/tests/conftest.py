"""Fixtures shared by the test modules."""

from __future__ import annotations

import pytest

import idlearn


@pytest.fixture(scope="module")
def model() -> idlearn.Model:
    """The shipped UR5, one per test module; a test that changes a model builds its own."""
    return idlearn.Model.ur5()


@pytest.fixture(scope="session")
def omitted_at_default() -> dict[str, str | bool]:
    """The parameters a summary leaves out at their defaults, with those defaults
    (``ControllerParams::OMITTED_AT_DEFAULT``): those added after the first committed results."""
    return {
        "offset_scale": "inertia",
        "online_optimizer": "sgd",
        "online_batch": "draws",
        "model_armature": True,
    }


#: Every reason a test may be skipped for, in one place: the test command installs every
#: reference library and builds every binary the tests use, so any other skip fails the run
#: (a missing package would otherwise turn its tests into silent skips).
ALLOWED_SKIPS: dict[str, str] = {}

_skipped: list[tuple[str, str]] = []


def pytest_runtest_logreport(report: pytest.TestReport) -> None:
    """Records each skipped test and its reason."""
    if report.skipped:
        reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)
        _skipped.append((report.nodeid, reason))


def pytest_sessionfinish(session: pytest.Session, exitstatus: int) -> None:
    """Fails the session on a skip whose reason `ALLOWED_SKIPS` does not list."""
    unexpected = [(test, why) for test, why in _skipped if not any(r in why for r in ALLOWED_SKIPS)]
    if unexpected:
        for test, why in unexpected:
            print(f"\nunexpected skip: {test}: {why}")
        session.exitstatus = pytest.ExitCode.TESTS_FAILED
