"""A benchmark in parts: ``bench(part=(i, n))`` and ``Report.merge``, and ``bench(workers=N)``,
which runs the parts in worker processes, give the report one process gives, byte for byte,
for Python controllers too; arguments that cannot reach a worker, bad parts and Ctrl-C are
handled without losing the runs that finished.
"""

from __future__ import annotations

import functools
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import idlearn
from test_custom_controller import NumpyBackstepping, RaisesAt700

HERE = Path(__file__).resolve().parent


def controllers() -> list[Any]:
    return ["backstepping", ("numpy", NumpyBackstepping), ("raises", RaisesAt700)]


def test_workers_give_the_one_process_report_byte_for_byte(tmp_path: Path) -> None:
    kwargs: dict[str, Any] = dict(cases=[1, 2], controllers=controllers(), trajectories=3, seed=4)
    one = idlearn.bench(**kwargs, threads=1, mcap=tmp_path / "one")
    two = idlearn.bench(**kwargs, workers=2, mcap=tmp_path / "two")
    assert two.runs_csv() == one.runs_csv()
    assert two.to_json() == one.to_json()
    assert two.status == "complete"
    statuses = {(r["controller"], r["status"]) for r in two.runs}
    assert statuses == {("backstepping", "ok"), ("numpy", "ok"), ("raises", "failed")}
    one_logs = sorted(p.name for p in (tmp_path / "one").iterdir())
    assert sorted(p.name for p in (tmp_path / "two").iterdir()) == one_logs
    assert len(one_logs) == 2 * 3 * 3


def test_parts_merge_into_the_whole_in_any_order() -> None:
    kwargs: dict[str, Any] = dict(
        cases=[3], controllers=["backstepping", "observer"], trajectories=3, seed=2
    )
    whole = idlearn.bench(**kwargs)
    parts = [idlearn.bench(**kwargs, part=(i, 4)) for i in (3, 1, 0, 2)]
    assert [len(p.runs) for p in parts] == [1, 2, 2, 1]
    assert all(p.summary["part"]["count"] == 4 for p in parts)
    assert "part" not in whole.summary
    merged = idlearn.Report.merge(parts)
    assert merged.to_json() == whole.to_json()
    with pytest.raises(idlearn.InputError, match="parts 0 to 3 of 4"):
        idlearn.Report.merge(parts[:3])
    with pytest.raises(idlearn.InputError, match="whole plan"):
        idlearn.Report.merge([whole])


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"workers": 0}, "workers must be at least 1"),
        ({"workers": 2, "part": (0, 2)}, "part and workers"),
        ({"part": (2, 2)}, "part 2 of 2 does not exist"),
    ],
)
def test_bad_parts_and_workers_are_refused(kwargs: dict[str, Any], message: str) -> None:
    with pytest.raises(idlearn.InputError, match=message):
        idlearn.bench(cases=[1], controllers=["backstepping"], trajectories=1, **kwargs)


def test_a_factory_that_cannot_reach_a_worker_is_refused_before_any_starts() -> None:
    local = ("local", lambda context: NumpyBackstepping(context))
    # in one process a lambda is fine
    report = idlearn.bench(cases=[1], controllers=[local], trajectories=1)
    assert report.runs[0]["status"] == "ok"
    with pytest.raises(idlearn.InputError, match=r"do not pickle.*module-level"):
        idlearn.bench(cases=[1], controllers=[local], trajectories=1, workers=2)
    # a partial of an importable class pickles
    partial = ("partial", functools.partial(NumpyBackstepping))
    report = idlearn.bench(cases=[1], controllers=[partial], trajectories=2, workers=2)
    assert [r["status"] for r in report.runs] == ["ok", "ok"]


class OneHereUnknownThere(int):
    """Case 1 in this process, an unknown case in a worker: an error only a worker meets."""

    def __reduce__(self) -> tuple[Any, ...]:
        return (str, ("no-such-case",))


def _refuse() -> None:
    raise RuntimeError("not in this process")


class UnpicklesNowhere:
    """A factory that pickles here and cannot be unpickled in a worker, which then exits."""

    def __call__(self, context: dict[str, Any]) -> NumpyBackstepping:
        return NumpyBackstepping(context)

    def __reduce__(self) -> tuple[Any, ...]:
        return (_refuse, ())


def test_a_worker_that_fails_fails_the_call_with_its_error() -> None:
    with pytest.raises(idlearn.CaseError, match="no-such-case"):
        idlearn.bench(
            cases=[OneHereUnknownThere(1)], controllers=["backstepping"], trajectories=2, workers=2
        )
    with pytest.raises(idlearn.Error, match=r"worker 0 exited .code 1. before it returned"):
        idlearn.bench(
            cases=[1], controllers=[("nowhere", UnpicklesNowhere())], trajectories=2, workers=2
        )


def test_an_unusable_log_folder_is_refused(tmp_path: Path) -> None:
    (tmp_path / "file").write_text("")
    with pytest.raises(idlearn.Error, match="file/logs: Not a directory"):
        idlearn.bench(
            cases=[1],
            controllers=[("numpy", NumpyBackstepping)],
            trajectories=2,
            workers=2,
            mcap=tmp_path / "file" / "logs",
        )


class Slow(NumpyBackstepping):
    """Backstepping that takes a millisecond a step: a run lasts about 1.5 s."""

    def torque(self, q: Any, qd: Any, q_d: Any, qd_d: Any, qdd_d: Any) -> np.ndarray:
        time.sleep(1e-3)
        return super().torque(q, qd, q_d, qd_d, qdd_d)


INTERRUPTED = """
import signal, sys, time
# Ctrl-C as in a terminal, even where this test runs with SIGINT ignored (a background job)
signal.signal(signal.SIGINT, signal.default_int_handler)
sys.path.insert(0, {here!r})
import idlearn
from test_bench_workers import Slow
if __name__ == "__main__":
    report = idlearn.bench(cases=[1], controllers=[("slow", Slow)], trajectories=12,
                           workers={workers}, threads=1, mcap={mcap!r})
    print(report.status, len(report.runs), flush=True)
"""


@pytest.mark.parametrize("workers", [1, 2])
def test_ctrl_c_returns_the_runs_that_finished(tmp_path: Path, workers: int) -> None:
    script = tmp_path / "interrupted.py"
    script.write_text(
        INTERRUPTED.format(here=str(HERE), workers=workers, mcap=str(tmp_path / "logs"))
    )
    child = subprocess.Popen(
        [sys.executable, str(script)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    # Ctrl-C once the first run has finished: its log is renamed from `.part` when it is whole
    deadline = time.monotonic() + 120.0
    while not list((tmp_path / "logs").glob("*.mcap")):
        if child.poll() is not None or time.monotonic() > deadline:
            child.kill()
            _, err = child.communicate()
            pytest.fail(f"no run finished before it exited or 120 s passed: {err}")
        time.sleep(0.05)
    os.kill(child.pid, signal.SIGINT)
    out, err = child.communicate(timeout=120)
    assert child.returncode == 0, err
    status, runs = out.split()
    assert status == "interrupted", out
    assert 0 < int(runs) < 12, out
    # every log that was started is finished (readable to its end)
    from mcap import reader

    logs = sorted((tmp_path / "logs").iterdir())
    assert len(logs) >= int(runs)
    for log in logs:
        with log.open("rb") as f:
            assert reader.make_reader(f).get_summary() is not None, log.name
