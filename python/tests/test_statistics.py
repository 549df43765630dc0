"""The statistics of the benchmark's report against scipy on the same data: the 95 % confidence
interval of the mean (Student's t), the median, the paired Wilcoxon signed-rank test and the
wins; and the report's per-joint RMS against the runs' own arrays."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.stats as stats

import idlearn


@pytest.fixture(scope="module")
def report() -> idlearn.Report:
    # case 1 (backstepping has the exact model) gives a close race; case 2 a one-sided one
    return idlearn.bench(
        cases=[1, 2], controllers=["backstepping", "learned"], trajectories=12, seed=5
    )


def errors(report: idlearn.Report, case: str, controller: str) -> np.ndarray:
    rows = sorted(
        (r for r in report.runs if r["case"] == case and r["controller"] == controller),
        key=lambda r: r["trajectory"],
    )
    return np.array([r["rms_tool_error"] for r in rows])


@pytest.mark.parametrize("case", ["case1", "case2"])
def test_summary_statistics_equal_scipys(report: idlearn.Report, case: str) -> None:
    (entry,) = [c for c in report.summary["cases"] if c["case"] == case]
    for c in entry["controllers"]:
        x = errors(report, case, c["controller"])
        s = c["rms_tool_error"]
        assert s["n"] == len(x) == 12
        assert s["mean"] == pytest.approx(x.mean(), rel=1e-13)
        assert s["median"] == pytest.approx(np.median(x), rel=1e-13)
        low, high = stats.t.interval(0.95, len(x) - 1, loc=x.mean(), scale=stats.sem(x))
        assert s["ci95_low"] == pytest.approx(low, rel=1e-9)
        assert s["ci95_high"] == pytest.approx(high, rel=1e-9)
    learned = next(c for c in entry["controllers"] if c["controller"] == "learned")
    x, y = errors(report, case, "learned"), errors(report, case, "backstepping")
    paired = learned["against_backstepping"]
    assert paired["n"] == 12 and paired["wins"] == int((x < y).sum())
    expected = stats.wilcoxon(x, y)
    assert paired["wilcoxon"]["statistic"] == expected.statistic
    assert paired["wilcoxon"]["p_value"] == pytest.approx(expected.pvalue, rel=1e-9)
    assert paired["wilcoxon"]["exact"]


def test_per_joint_rms_is_the_runs_own(report: idlearn.Report) -> None:
    row = next(r for r in report.runs if r["case"] == "case2" and r["controller"] == "learned")
    run = idlearn.run_case(2, "learned", seed=5, trajectory=row["trajectory"])
    per_joint = np.sqrt(np.mean((run.q_desired - run.q) ** 2, axis=0))
    np.testing.assert_allclose(row["rms_joint_errors"], per_joint, rtol=1e-12)
    assert report.summary["joint_names"] == run.joint_names
    assert report.summary["hold_joints"] == [5]
    # wrist 3 is held: its desired angle stays at the start (to the quintic's rounding)
    np.testing.assert_allclose(run.q_desired[:, 5], run.start[5], rtol=0, atol=1e-15)
    np.testing.assert_array_equal(run.qd_desired[:, 5], 0.0)
    moving = idlearn.run_case(2, "learned", seed=5, trajectory=row["trajectory"], hold_joints=[])
    assert not np.all(moving.q_desired[:, 5] == moving.start[5])
