"""What a user sends to a worker pickles: models, states, trajectories, runs, reports and
exceptions come back equal bit for bit, under the ``idlearn`` module; a worker started by fork
after the thread pools have run computes the same numbers; the simulation objects refuse to
pickle with a TypeError."""

from __future__ import annotations

import multiprocessing
import pickle
from typing import Any

import numpy as np
import pytest

import idlearn
from idlearn import _native

RUN_ARRAYS = (
    "start",
    "target",
    "time",
    "q",
    "qd",
    "qdd",
    "q_desired",
    "qd_desired",
    "qdd_desired",
    "qdd_reference",
    "tau_command",
    "tau_applied",
    "saturated",
    "offset",
    "prediction",
    "p_desired",
    "p_actual",
    "payload_mass",
    "payload_estimate",
)
RUN_SCALARS = (
    "case",
    "case_id",
    "controller",
    "seed",
    "trajectory",
    "joint_names",
    "rms_tool_error",
    "final_tool_error",
    "max_tool_error",
    "rms_joint_error",
    "saturated_steps",
    "steps",
    "payload_events",
    "log_status",
)


def round_trip(obj: Any) -> Any:
    back = pickle.loads(pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL))
    assert type(back) is type(obj)
    return back


def test_classes_live_in_the_idlearn_module() -> None:
    for cls in (
        idlearn.Model,
        idlearn.State,
        idlearn.Quintic,
        idlearn.Run,
        idlearn.Report,
        idlearn.Plant,
        idlearn.Controller,
        idlearn.Episode,
    ):
        assert cls.__module__ == "idlearn", cls
        assert pickle.loads(pickle.dumps(cls)) is cls


def test_a_model_round_trips_with_its_payload_and_gravity() -> None:
    model = idlearn.Model.ur5()
    model.set_payload(1.3, [0.01, 0.0, 0.04], np.diag([2e-3, 3e-3, 4e-3]))
    model.world_gravity = [0.1, 0.0, -9.8]
    back = round_trip(model)
    rng = np.random.default_rng(3)
    for _ in range(3):
        q, qd, qdd = (rng.uniform(-2, 2, 6) for _ in range(3))
        assert np.array_equal(back.rnea(q, qd, qdd), model.rnea(q, qd, qdd))
        assert np.array_equal(back.mass_matrix(q), model.mass_matrix(q))
        assert np.array_equal(back.fk(q), model.fk(q))
    assert back.payload[0] == 1.3
    assert np.array_equal(back.world_gravity, model.world_gravity)
    assert back.joint_names == model.joint_names


def test_a_state_and_a_trajectory_round_trip() -> None:
    model = idlearn.Model.ur5()
    plant = idlearn.Plant(model)
    plant.reset(np.full(6, 0.3))
    state = plant.step(np.ones(6))
    back = round_trip(state)
    for name in ("q", "qd", "qdd", "tau_applied", "saturated", "tool_pose"):
        assert np.array_equal(getattr(back, name), getattr(state, name)), name
    assert (back.time, back.step) == (state.time, state.step)

    quintic = idlearn.sample_trajectory(seed=1, case=3, trajectory=4)
    again = round_trip(quintic)
    assert np.array_equal(again.start, quintic.start)
    assert again.steps == quintic.steps and again.duration == quintic.duration
    for k in (0, 100, 1539):
        for a, b in zip(
            again.sample(k * idlearn.PAPER_DT), quintic.sample(k * idlearn.PAPER_DT), strict=True
        ):
            assert np.array_equal(a, b)


@pytest.mark.parametrize("controller", ["learned", "adaptive"])
def test_a_run_round_trips_every_array_and_metric(controller: str) -> None:
    run = idlearn.run_case(5, controller, seed=2, trajectory=1)
    back = round_trip(run)
    for name in RUN_SCALARS:
        assert getattr(back, name) == getattr(run, name), name
    for name in RUN_ARRAYS:
        a, b = getattr(run, name), getattr(back, name)
        if a is None:
            assert b is None and controller != "adaptive", name
            continue
        assert a.dtype == b.dtype and np.array_equal(a, b), name
        assert not b.flags.writeable, f"{name} of an immutable Run is writable"
    with pytest.raises(ValueError):
        run.q[0, 0] = 1.0


def test_a_report_round_trips_to_the_same_files() -> None:
    report = idlearn.bench(
        cases=[2], controllers=["backstepping", "adaptive"], trajectories=2, seed=4
    )
    back = round_trip(report)
    assert back.to_json() == report.to_json()
    assert back.table() == report.table()
    assert back.runs_csv() == report.runs_csv()
    assert back.status == report.status


@pytest.mark.parametrize(
    "name",
    [
        "Error",
        "InputError",
        "ModelError",
        "SimError",
        "DivergenceError",
        "ControllerError",
        "WeightsError",
        "CaseError",
    ],
)
def test_exceptions_pickle_with_their_class_and_message(name: str) -> None:
    cls = getattr(idlearn, name)
    back = round_trip(cls("what happened"))
    assert str(back) == "what happened"
    assert isinstance(back, idlearn.Error)


def test_a_raised_error_pickles_as_raised() -> None:
    with pytest.raises(idlearn.CaseError) as info:
        idlearn.case(99)
    back = round_trip(info.value)
    assert str(back) == str(info.value) and "99" in str(back)


def test_the_simulation_objects_refuse_to_pickle() -> None:
    model = idlearn.Model.ur5()
    for obj in (idlearn.Plant(model), idlearn.Controller("backstepping"), idlearn.Episode(1)):
        with pytest.raises(TypeError, match="cannot pickle"):
            pickle.dumps(obj)


def test_a_corrupt_or_foreign_state_is_an_input_error() -> None:
    good = pickle.dumps(idlearn.Model.ur5())
    with pytest.raises(idlearn.InputError, match="cannot unpickle a Model"):
        _native._unpickle("Model", b"\x00garbage")
    with pytest.raises(idlearn.InputError, match="Plant"):
        _native._unpickle("Plant", b"")
    # a state cut short (a truncated file) is refused, the whole one accepted
    reducer, (cls, state) = idlearn.Model.ur5().__reduce__()
    assert reducer is _native._unpickle and cls == "Model"
    assert pickle.loads(good).nq == 6
    assert _native._unpickle("Model", state).nq == 6
    with pytest.raises(idlearn.InputError):
        _native._unpickle("Model", bytes(state)[: len(state) // 2])


def _bench_json(threads: int) -> str:
    report = idlearn.bench(
        cases=[1, 4],
        controllers=["backstepping", "learned"],
        trajectories=2,
        seed=6,
        threads=threads,
    )
    return report.to_json()


def _learned_on_two_threads() -> float:
    return idlearn.run_case(2, "learned", trajectory=1, net_threads=2).rms_tool_error


def test_a_worker_forked_after_the_thread_pools_ran_computes_the_same() -> None:
    parent = _bench_json(threads=2)
    parent_run = _learned_on_two_threads()
    context = multiprocessing.get_context("fork")
    with context.Pool(2) as pool:
        forked = pool.apply(_bench_json, (2,))
        forked_run = pool.apply(_learned_on_two_threads)
    assert forked == parent
    assert forked_run == parent_run


def _run_from(model: idlearn.Model, params: dict[str, Any]) -> idlearn.Run:
    assert model.payload[0] == 0.0
    return idlearn.run_case(3, "learned", trajectory=2, **params)


def test_a_spawned_worker_gets_its_inputs_and_returns_its_run_by_pickle() -> None:
    params = {"learning_rate": 1e-3, "window": 8}
    here = _run_from(idlearn.Model.ur5(), params)
    with multiprocessing.get_context("spawn").Pool(1) as pool:
        there = pool.apply(_run_from, (idlearn.Model.ur5(), params))
    assert there.rms_tool_error == here.rms_tool_error
    assert np.array_equal(there.tau_command, here.tau_command)
