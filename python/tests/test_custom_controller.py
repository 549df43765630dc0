"""Python controllers through the benchmark's door: ``bench(controllers=[("name", make)])``.

A numpy re-implementation of backstepping (paper eq. 14 on the nominal model, the law and
gains of ``crates/controllers/src/backstepping.rs``) run as a custom controller gives the
built-in's errors, on the ideal arm and on a realistic one, where it reads and observes what the
built-ins do; controllers that raise, return NaN or the wrong shape fail their own runs and leave
the others' rows and statistics as they are.
"""

from __future__ import annotations

import csv
import io
import json
import pickle
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import idlearn

Array = np.ndarray[Any, np.dtype[np.float64]]

TRAJECTORIES = 2


class NumpyBackstepping:
    """Paper eq. 14: ``tau = rnea(q, qd, qdd_ref)`` with ``qdd_ref`` of the backstepping law."""

    def __init__(self, context: dict[str, Any]) -> None:
        self.model: idlearn.Model = context["model"]
        self.kp = context["parameters"]["kp"]
        self.kd = context["parameters"]["kd"]
        self.steps = 0

    def torque(self, q: Array, qd: Array, q_d: Array, qd_d: Array, qdd_d: Array) -> Array:
        # the same operations in the same order as the Rust law, so the same floats
        e = q_d - q
        e_dot = qd_d - qd
        alpha = qd_d + self.kp * e
        qdd_ref = qdd_d + self.kp * e_dot + self.kd * (alpha - qd) + e
        self.qdd_ref = qdd_ref
        self.steps += 1
        return self.model.rnea(q, qd, qdd_ref)

    def observe(self, qdd: Array, tau_applied: Array) -> None:
        pass

    def telemetry(self) -> dict[str, np.ndarray]:
        return {"qdd_reference": self.qdd_ref}


class RaisesAt700(NumpyBackstepping):
    def torque(self, q: Array, qd: Array, q_d: Array, qd_d: Array, qdd_d: Array) -> Array:
        if self.steps == 700:
            raise RuntimeError("gave up at 700")
        return super().torque(q, qd, q_d, qd_d, qdd_d)


class ReturnsNan(NumpyBackstepping):
    def torque(self, q: Array, qd: Array, q_d: Array, qd_d: Array, qdd_d: Array) -> Array:
        tau = super().torque(q, qd, q_d, qd_d, qdd_d)
        tau[2] = np.nan
        return tau


class WrongShape(NumpyBackstepping):
    def torque(self, q: Array, qd: Array, q_d: Array, qd_d: Array, qdd_d: Array) -> Array:
        return super().torque(q, qd, q_d, qd_d, qdd_d)[:5]


def rms(report: idlearn.Report, controller: str) -> dict[tuple[str, int], float]:
    return {
        (r["case"], r["trajectory"]): r["rms_tool_error"]
        for r in report.runs
        if r["controller"] == controller
    }


def test_numpy_backstepping_matches_the_built_in(tmp_path: Path) -> None:
    from mcap import reader

    report = idlearn.bench(
        cases=[1, 2],
        controllers=["backstepping", ("numpy-bs", NumpyBackstepping)],
        trajectories=TRAJECTORIES,
        mcap=tmp_path,
    )
    built_in, mine = rms(report, "backstepping"), rms(report, "numpy-bs")
    assert len(mine) == 2 * TRAJECTORIES and mine.keys() == built_in.keys()
    for key, value in mine.items():
        assert abs(value - built_in[key]) <= 1e-12, key
    for case in report.summary["cases"]:
        custom = case["controllers"][1]
        assert custom["controller"] == "numpy-bs"
        assert custom["against_backstepping"]["n"] == TRAJECTORIES
    # the MCAP log of each run states the same error
    for (case, trajectory), value in mine.items():
        with (tmp_path / f"{case}-numpy-bs-{trajectory:03}.mcap").open("rb") as f:
            meta = {m.name: m.metadata for m in reader.make_reader(f).iter_metadata()}[
                "idlearn.run"
            ]
        assert meta["controller"] == "numpy-bs"
        assert abs(float(meta["rms_tool_error_m"]) - value) <= 1e-12


class Recording(NumpyBackstepping):
    """Backstepping that keeps the state it reads and what it observes, step by step."""

    def __init__(self, context: dict[str, Any]) -> None:
        super().__init__(context)
        self.read: list[Array] = []
        self.observed: list[tuple[Array, Array]] = []

    def torque(self, q: Array, qd: Array, q_d: Array, qd_d: Array, qdd_d: Array) -> Array:
        self.read.append(q.copy())
        return super().torque(q, qd, q_d, qd_d, qdd_d)

    def observe(self, qdd: Array, tau_applied: Array) -> None:
        self.observed.append((qdd.copy(), tau_applied.copy()))


def gains(realism: str) -> dict[str, float]:
    """Backstepping's gains on `realism` (the profile's own for it), to give every controller:
    a custom controller reads the shared parameters."""
    own = idlearn.default_parameters(realism=realism, controller="backstepping")
    return {"kp": own["kp"], "kd": own["kd"]}


def recorded_run(realism: str) -> tuple[Recording, idlearn.Report]:
    """The run of a `Recording` beside the built-in backstepping on `realism`, both at the
    built-in's gains there."""
    made: list[Recording] = []

    def make(context: dict[str, Any]) -> Recording:
        made.append(Recording(context))
        return made[-1]

    report = idlearn.bench(
        cases=[2],
        controllers=["backstepping", ("recording", make)],
        trajectories=1,
        seed=1,
        realism=realism,
        **gains(realism),
    )
    (controller,) = made
    return controller, report


def test_on_realistic_sensors_it_reads_the_measured_state_as_the_built_ins() -> None:
    controller, report = recorded_run("ur5:sensors")
    built_in = idlearn.run_case(
        2, "backstepping", seed=1, realism="ur5:sensors", **gains("ur5:sensors")
    )
    read = np.array(controller.read)
    assert read.shape == (built_in.steps, 6)
    # step k reads what the sensors gave after step k - 1: whole encoder counts, not the plant's
    np.testing.assert_array_equal(read[1:], built_in.measured_q[:-1])
    quantum = 2 * np.pi / 524288
    assert np.all(np.abs(read / quantum - np.round(read / quantum)) < 1e-6)
    assert not np.array_equal(read[1:], built_in.q[:-1])
    (error,) = rms(report, "recording").values()
    assert abs(error - rms(report, "backstepping")[("case2", 0)]) <= 1e-12
    assert abs(error - built_in.rms_tool_error) <= 1e-12


def test_on_the_ur5_profile_it_observes_the_reported_torque() -> None:
    controller, _ = recorded_run("ur5")
    built_in = idlearn.run_case(2, "backstepping", seed=1, realism="ur5", **gains("ur5"))
    qdd = np.array([o[0] for o in controller.observed])
    tau = np.array([o[1] for o in controller.observed])
    np.testing.assert_array_equal(qdd, built_in.measured_qdd)
    np.testing.assert_array_equal(tau, built_in.measured_tau_applied)
    # the drives' report noise (0.1 to 0.25 N·m) on every step: not what the plant applied
    assert np.all(np.any(tau != built_in.tau_applied, axis=1))


def test_the_context_is_the_runs() -> None:
    seen: list[dict[str, Any]] = []

    def make(context: dict[str, Any]) -> NumpyBackstepping:
        seen.append(context)
        return NumpyBackstepping(context)

    idlearn.bench(cases=[2], controllers=[("mine", make)], trajectories=1, seed=5)
    (context,) = seen
    assert isinstance(context["model"], idlearn.Model)
    assert (context["case"], context["robot"], context["seed"], context["trajectory"]) == (
        "case2",
        "ur5",
        5,
        0,
    )
    run = idlearn.run_case(2, "backstepping", seed=5)
    assert context["dt"] == run.time[0]
    assert context["parameters"] == idlearn.default_parameters("ur5")


def test_bad_controllers_fail_their_own_runs(tmp_path: Path) -> None:
    def broken_factory(context: dict[str, Any]) -> NumpyBackstepping:
        raise ValueError("no such model")

    report = idlearn.bench(
        cases=[1],
        controllers=[
            "backstepping",
            ("raises", RaisesAt700),
            ("nan", ReturnsNan),
            ("short", WrongShape),
            ("unbuilt", broken_factory),
        ],
        trajectories=TRAJECTORIES,
    )
    assert report.status == "complete"
    errors = {}
    for row in report.runs:
        if row["controller"] == "backstepping":
            assert row["status"] == "ok"
        else:
            assert row["status"] == "failed"
            errors[row["controller"]] = row["error"]
    assert (
        "controller `raises` failed at step 700: RuntimeError: gave up at 700" in errors["raises"]
    )
    assert "controller `nan` failed at step 0" in errors["nan"]
    assert "not finite" in errors["nan"]
    assert "controller `short` failed at step 0" in errors["short"]
    assert "shape (5,)" in errors["short"]
    assert "controller `unbuilt` could not be built" in errors["unbuilt"]
    assert "ValueError: no such model" in errors["unbuilt"]
    (case,) = report.summary["cases"]
    assert case["controllers"][0]["rms_tool_error"] is not None
    for c in case["controllers"][1:]:
        assert (c["runs"], c["failed"], c["diverged"]) == (TRAJECTORIES, TRAJECTORIES, 0)
    # the built-in's rows and statistics are those of a bench without the failing controllers
    alone = idlearn.bench(cases=[1], controllers=["backstepping"], trajectories=TRAJECTORIES)
    rows = [r for r in report.runs_csv().splitlines() if ",backstepping," in r]
    assert rows == alone.runs_csv().splitlines()[1:]
    (alone_case,) = alone.summary["cases"]
    assert json.dumps(case["controllers"][0]) == json.dumps(alone_case["controllers"][0])
    report.write(tmp_path)
    rows = list(csv.DictReader(io.StringIO((tmp_path / "runs.csv").read_text())))
    assert [r["status"] for r in rows].count("failed") == 4 * TRAJECTORIES
    assert "(2 failed)" in report.table()
    back = pickle.loads(pickle.dumps(report))
    assert back.runs_csv() == report.runs_csv() and back.to_json() == report.to_json()


@pytest.mark.parametrize(
    ("entry", "message"),
    [
        (("Mine", NumpyBackstepping), "invalid controller name"),
        (("learned", NumpyBackstepping), "a built-in controller has it"),
        (("mine", 3), "neither a controller name nor"),
    ],
)
def test_bad_custom_entries_are_refused(entry: Any, message: str) -> None:
    with pytest.raises(idlearn.InputError, match=message):
        idlearn.bench(cases=[1], controllers=[entry], trajectories=1)


class WithPrediction(NumpyBackstepping):
    def telemetry(self) -> dict[str, np.ndarray]:
        return {"qdd_reference": self.qdd_ref, "prediction": np.full(6, 0.5), "offset": None}


def test_its_telemetry_is_in_its_log(tmp_path: Path) -> None:
    from mcap import reader

    idlearn.bench(cases=[1], controllers=[("told", WithPrediction)], trajectories=1, mcap=tmp_path)
    with (tmp_path / "case1-told-000.mcap").open("rb") as f:
        topics = ["/controller/prediction", "/controller/offset"]
        messages = list(reader.make_reader(f).iter_messages(topics=topics))
    assert {channel.topic for _, channel, _ in messages} == {"/controller/prediction"}
    assert len(messages) == idlearn.PAPER_STEPS
    assert json.loads(messages[0][2].data)["value"] == [0.5] * 6
