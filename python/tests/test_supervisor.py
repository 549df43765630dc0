"""The supervisor and the arm's protective stops through the bindings (docs/supervisor.md).

A supervisor that never trips leaves every number of a run as it is; a Python controller that
goes wild is caught and its run finishes on the fallback, the report counting the trip; the
protective stop ends a run that drives a joint past its rated speed; and every malformed
``supervisor`` names what is wrong.
"""

from __future__ import annotations

import csv
import io
from typing import Any

import numpy as np
import pytest

import idlearn

Array = np.ndarray[Any, np.dtype[np.float64]]

#: The UR5's rated joint speed (rad/s), the URDF's velocity limit on every joint.
RATED_SPEED = 3.15


def test_a_supervisor_that_never_trips_changes_no_number() -> None:
    plain = idlearn.run_case(2, "learned", trajectory=1)
    watched = idlearn.run_case(2, "learned", trajectory=1, supervisor=True)
    supervision = watched.supervision
    assert supervision is not None and plain.supervision is None
    assert supervision["trips"] == 0 and supervision["fallback_steps"] == 0
    assert supervision["steps"] == plain.steps
    # the peaks are measured, not zeros: the learned command leaves backstepping's
    assert 0 < supervision["peak_model"] < 0.75
    assert supervision["peak_tracking"] == pytest.approx(np.abs(plain.q - plain.q_desired).max())
    assert watched.rms_tool_error == plain.rms_tool_error
    np.testing.assert_array_equal(watched.tau_command, plain.tau_command)
    np.testing.assert_array_equal(watched.q, plain.q)


class Wild:
    """Backstepping on the nominal model (paper eq. 14) whose command on wrist 1 jumps by 25 N·m
    (its effort limit is 28) from step 300 on: a learner gone wrong."""

    def __init__(self, context: dict[str, Any]) -> None:
        self.model: idlearn.Model = context["model"]
        self.kp = context["parameters"]["kp"]
        self.kd = context["parameters"]["kd"]
        self.steps = 0

    def torque(self, q: Array, qd: Array, q_d: Array, qd_d: Array, qdd_d: Array) -> Array:
        e, e_dot = q_d - q, qd_d - qd
        qdd_ref = qdd_d + self.kp * e_dot + self.kd * (qd_d + self.kp * e - qd) + e
        tau: Array = self.model.rnea(q, qd, qdd_ref)
        if self.steps >= 300:
            tau[3] += 25.0
        self.steps += 1
        return tau

    def observe(self, qdd: Array, tau_applied: Array) -> None:
        pass


def bench_wild(**keywords: Any) -> idlearn.Report:
    return idlearn.bench(
        cases=[1], trajectories=1, controllers=["backstepping", ("wild", Wild)], **keywords
    )


def test_the_supervisor_catches_a_python_controller_gone_wild() -> None:
    alone = bench_wild(protective_stops=True)
    # without a supervisor the wrists pass their rated speed: a protective stop
    statuses = {r["controller"]: r["status"] for r in alone.runs}
    assert statuses == {"backstepping": "ok", "wild": "protective_stop"}
    watched = bench_wild(protective_stops=True, supervisor="pid")
    rows = {r["controller"]: r for r in watched.runs}
    assert rows["wild"]["status"] == "ok"
    supervision = rows["wild"]["supervision"]
    assert supervision["first_trip_step"] == 300
    assert supervision["bounds"] == ["slew", "model"]
    # backstepping, the model bound's own command, never trips: its numbers are unchanged
    assert rows["backstepping"]["supervision"]["trips"] == 0
    plain = {r["controller"]: r for r in alone.runs}
    assert rows["backstepping"]["rms_tool_error"] == plain["backstepping"]["rms_tool_error"]
    summary = watched.summary
    assert summary["supervisor"]["fallback"] == "pid"
    assert summary["protective_stops"] is True
    wild = summary["cases"][0]["controllers"][1]
    assert wild["supervision"]["runs_tripped"] == 1
    assert wild["supervision"]["fallback_steps"] == supervision["fallback_steps"]
    table = list(csv.DictReader(io.StringIO(watched.runs_csv())))
    assert table[1]["supervisor_first_trip_step"] == "300"
    assert table[0]["supervisor_trips"] == "0"


def test_the_protective_stop_ends_the_run_where_a_joint_passes_its_rated_speed() -> None:
    report = bench_wild(protective_stops=True)
    wild = next(r for r in report.runs if r["controller"] == "wild")
    assert "protective stop" in wild["error"] and "rated 3.15" in wild["error"]
    # the speed it names is past the rated speed, read off the message
    speed = float(wild["error"].split("speed ")[1].split()[0])
    assert speed > RATED_SPEED
    # off by default: the same run finishes, its wrists past the rated speed
    loose = {r["controller"]: r["status"] for r in bench_wild().runs}
    assert loose["wild"] == "ok"


@pytest.mark.parametrize(
    ("supervisor", "named"),
    [
        ({"slew_limit": -1.0}, "supervisor.slew_limit"),
        ({"return_bound": 1.0}, "supervisor.return_bound"),
        ({"recovery_time": 0.0}, "supervisor.recovery_time"),
        ({"fallback": "learned"}, "supervisor.fallback"),
        ({"fallback": "nonesuch"}, "nonesuch"),
        ({"slew": 3.0}, "slew"),
        ("tracking_bound=fast", "tracking_bound"),
        (3, "supervisor must be"),
    ],
)
def test_a_malformed_supervisor_is_refused_by_name(supervisor: Any, named: str) -> None:
    with pytest.raises(idlearn.InputError, match=named):
        idlearn.run_case(1, "backstepping", supervisor=supervisor)


def test_the_supervisors_forms() -> None:
    for form in (True, "pid", {"fallback": "adaptive", "hold_time": 0.5}, "fallback=pid"):
        assert idlearn.run_case(1, "backstepping", supervisor=form).supervision is not None
    for off in (False, "off"):
        assert idlearn.run_case(1, "backstepping", supervisor=off).supervision is None


def test_a_single_run_that_stops_raises_sim_error_naming_the_joint() -> None:
    # the drives alone leave wrist 3 at its light URDF inertia: the ripple spins it past its
    # rated speed within the first steps
    with pytest.raises(idlearn.SimError, match=r"protective stop after step \d+: joint wrist_3"):
        idlearn.run_case(1, "backstepping", seed=1, realism="ur5:actuators", protective_stops=True)
    with pytest.raises(idlearn.InputError, match="protective_stops must be True or False"):
        idlearn.run_case(1, "backstepping", protective_stops="yes")
