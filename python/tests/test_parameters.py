"""The controller parameters (`kp`, ..., `net_input`) of `run_case`, `bench` and `Controller`,
checked against identities of the controllers (online SGD at rate 0 is the frozen ablation; the
net reads the same acceleration at both inputs while the error is zero; paper eq. 14's bracket),
against the `idlearn` binary given the same options, and for their range checks.
"""

from __future__ import annotations

import json
import re
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import idlearn

ROOT = Path(__file__).resolve().parents[2]
BINARY = ROOT / "target" / "release" / "idlearn"

SIGNALS = ("q", "qd", "tau_command", "tau_applied", "offset", "prediction", "qdd_reference")

# every parameter away from its default, kp != kd so that a swap shows
TUNED: dict[str, Any] = {
    "kp": 4.0,
    "kd": 6.0,
    "offset_rate": 2e-4,
    "offset_scale": "scalar",
    "learning_rate": 1e-3,
    "polyak_c": 0.0,  # Adam online takes no Polyak cap
    "window": 50,
    "draws": 2,
    "sgd_steps": 2,
    "net_input": "desired",
    "offset_target": "desired",
    "online_optimizer": "adam",
    "online_batch": "window",
    "ki": 100.0,  # below the stability bound (kp + kd)(kd kp + 1) = 250
    "observer_gain": 30.0,
    "adaptation_gain": 10.0,
    "friction_adaptation_gain": 0.5,
    "model_armature": False,
}


def flag_defaults(help_text: str) -> dict[str, str]:
    """``--flag <VALUE> ... [default: X]`` of a clap help page, as ``{"flag_name": "X"}``."""
    blocks = re.split(r"\n(?=\s+(?:-\w, )?--)", help_text)
    found: dict[str, str] = {}
    for block in blocks:
        flag = re.match(r"\s+(?:-\w, )?--([a-z-]+) <", block)
        default = re.search(r"\[default: ([^\]]+)\]", block)
        if flag and default:
            found[flag.group(1).replace("-", "_")] = default.group(1)
    return found


def table_defaults(page: str, name_cell: int) -> dict[str, str]:
    """The last cell of each row of a docs page's tables, for the parameters the row's cell
    ``name_cell`` names (backticked, or as ``--flag``); a row of two names gives two values."""
    found: dict[str, str] = {}
    for line in (ROOT / "docs" / page).read_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if not line.startswith("|") or len(cells) <= name_cell:
            continue
        names = [
            n.removeprefix("--").replace("-", "_")
            for n in re.findall(r"`(--[a-z-]+|[a-z_]+)`", cells[name_cell])
        ]
        names = [n for n in names if n in TUNED]
        values = [v.strip(" `") for v in re.sub(r"\(.*\)", "", cells[-1]).split(",")]
        if names and len(names) == len(values):
            found.update(zip(names, values, strict=True))
    return found


def same_value(text: str, value: Any) -> bool:
    """Whether a default written as text is ``value`` (a number read as one)."""
    if isinstance(value, bool):
        return text == str(value).lower()
    return text == value if isinstance(value, str) else float(text) == value


def test_defaults_are_the_rust_defaults_and_a_fresh_dict() -> None:
    defaults = idlearn.default_parameters()
    assert set(defaults) == set(TUNED)
    # the values: the binary's `bench --help` (clap's defaults, from the Rust side), the page
    # generated from it, and the tables of docs/tuning.md and docs/baselines.md
    assert BINARY.is_file(), "the binary is built before the Python tests (scripts/test.sh)"
    help_text = subprocess.run(
        [str(BINARY), "bench", "--help"], capture_output=True, text=True, timeout=60, check=True
    ).stdout
    cli_md = (ROOT / "docs" / "cli.md").read_text()
    bench_md = cli_md[cli_md.index("Usage: idlearn bench") : cli_md.index("Usage: idlearn run")]
    documented = {**table_defaults("tuning.md", 0), **table_defaults("baselines.md", 3)}
    for source, texts in [
        ("bench --help", flag_defaults(help_text)),
        ("docs/cli.md", flag_defaults(bench_md)),
        ("docs/tuning.md, docs/baselines.md", documented),
    ]:
        assert set(defaults) <= set(texts), (source, set(defaults) - set(texts))
        for name, value in defaults.items():
            assert same_value(texts[name], value), (source, name, texts[name], value)
    assert all(dict(defaults)[k] != v for k, v in TUNED.items())  # TUNED changes every one
    defaults["kp"] = -1.0
    assert idlearn.default_parameters()["kp"] != -1.0


def test_zero_learning_rate_is_the_frozen_ablation() -> None:
    # the online step p <- p - 0 * g leaves every weight as it is, so only the kind name differs
    frozen = idlearn.run_case(2, "frozen", seed=1, trajectory=3)
    still = idlearn.run_case(2, "learned", seed=1, trajectory=3, learning_rate=0.0)
    for name in SIGNALS:
        np.testing.assert_array_equal(getattr(still, name), getattr(frozen, name), err_msg=name)
    assert still.rms_tool_error == frozen.rms_tool_error
    learning = idlearn.run_case(2, "learned", seed=1, trajectory=3)
    assert not np.array_equal(learning.prediction, frozen.prediction)


def test_gains_change_backstepping() -> None:
    default = idlearn.run_case(1, "backstepping")
    soft = idlearn.run_case(1, "backstepping", kp=4.0, kd=6.0)
    swapped = idlearn.run_case(1, "backstepping", kp=6.0, kd=4.0)
    assert soft.rms_tool_error != default.rms_tool_error
    assert soft.rms_tool_error != swapped.rms_tool_error
    explicit = idlearn.run_case(1, "backstepping", kp=idlearn.default_parameters()["kp"], kd=None)
    np.testing.assert_array_equal(explicit.q, default.q)


def eq14_reference(
    kp: float,
    kd: float,
    q: np.ndarray,
    qd: np.ndarray,
    q_d: np.ndarray,
    qd_d: np.ndarray,
    qdd_d: np.ndarray,
) -> np.ndarray:
    """The bracket of paper eq. 14, with alpha = qd_d + Kp e."""
    e, e_dot = q_d - q, qd_d - qd
    qdd_ref: np.ndarray = qdd_d + kp * e_dot + kd * (qd_d + kp * e - qd) + e
    return qdd_ref


@pytest.mark.parametrize("kind", ["backstepping", "learned", "offset-only"])
def test_controller_gains_enter_eq14(kind: str) -> None:
    controller = idlearn.Controller(kind, case=1, kp=4.0, kd=6.0)
    rng = np.random.default_rng(11)
    q, qd = rng.uniform(-2, 2, 6), rng.uniform(-1, 1, 6)
    q_d, qd_d, qdd_d = rng.uniform(-2, 2, 6), rng.uniform(-1, 1, 6), rng.uniform(-3, 3, 6)
    controller.torque(q, qd, q_d, qd_d, qdd_d)
    expected = eq14_reference(4.0, 6.0, q, qd, q_d, qd_d, qdd_d)
    np.testing.assert_allclose(
        controller.telemetry()["qdd_reference"], expected, rtol=1e-12, atol=1e-12
    )


def test_net_input_desired_differs_only_through_the_feedback() -> None:
    reference = idlearn.run_case(1, "learned")
    desired = idlearn.run_case(1, "learned", net_input="desired")
    # the run starts at rest on the trajectory: e = e_dot = 0, so qdd_ref = qdd_d on step 0
    np.testing.assert_array_equal(desired.prediction[0], reference.prediction[0])
    np.testing.assert_array_equal(desired.qdd_reference[0], reference.qdd_reference[0])
    assert not np.array_equal(desired.prediction, reference.prediction)
    assert desired.rms_tool_error != reference.rms_tool_error


def test_learned_controller_takes_the_learning_rate() -> None:
    """Driven by hand with the same inputs, the learned controller at rate 0 commands what the
    frozen one does; at the default rate the SGD step on the first outcome shows in the second
    command already (the paper's order: predict with the weights after the last update)."""
    controllers = {
        "frozen": idlearn.Controller("frozen", case=1),
        "rate 0": idlearn.Controller("learned", case=1, learning_rate=0.0),
        "default": idlearn.Controller("learned", case=1),
    }
    rng = np.random.default_rng(2)
    torques: dict[str, list[np.ndarray]] = {name: [] for name in controllers}
    for _ in range(4):
        q, qd = rng.uniform(-1, 1, 6), rng.uniform(-0.5, 0.5, 6)
        q_d, qd_d, qdd_d = q + rng.normal(0, 0.01, 6), qd, rng.uniform(-1, 1, 6)
        qdd, tau = rng.uniform(-1, 1, 6), rng.uniform(-20, 20, 6)
        for name, c in controllers.items():
            torques[name].append(c.torque(q, qd, q_d, qd_d, qdd_d))
            c.observe(qdd, tau)
    np.testing.assert_array_equal(torques["rate 0"], torques["frozen"])
    np.testing.assert_array_equal(torques["default"][0], torques["frozen"][0])
    assert not np.array_equal(torques["default"][1], torques["frozen"][1])


BAD: list[tuple[str, Any]] = [
    ("kp", float("nan")),
    ("kd", -1.0),
    ("kp", "ten"),
    ("offset_rate", 2.0),
    ("offset_rate", float("inf")),
    ("learning_rate", -1e-3),
    ("learning_rate", float("nan")),
    ("polyak_c", -0.25),
    ("window", 0),
    ("window", -5),
    ("draws", 1.5),
    ("sgd_steps", -1),
    ("net_input", "acceleration"),
    ("net_input", 1),
]


@pytest.mark.parametrize(("name", "value"), BAD, ids=[f"{n}={v!r}" for n, v in BAD])
@pytest.mark.parametrize("call", ["run_case", "bench", "Controller"])
def test_invalid_parameters_raise_input_error_naming_them(call: str, name: str, value: Any) -> None:
    kwargs = {name: value}
    with pytest.raises(idlearn.InputError, match=name) as info:
        if call == "run_case":
            idlearn.run_case(1, "learned", **kwargs)
        elif call == "bench":
            idlearn.bench(cases=[1], controllers=["backstepping"], trajectories=1, **kwargs)
        else:
            idlearn.Controller("backstepping", **kwargs)
    assert isinstance(info.value, ValueError)


def test_net_threads_change_no_number() -> None:
    # case 5 picks up and releases the payload; the nets then run on two and on three threads
    serial = idlearn.run_case(5, "learned", seed=1, trajectory=2, draws=2)
    for threads in (2, 3):
        parallel = idlearn.run_case(
            5, "learned", seed=1, trajectory=2, draws=2, net_threads=threads
        )
        for name in SIGNALS:
            np.testing.assert_array_equal(
                getattr(parallel, name), getattr(serial, name), err_msg=name
            )
    stepped = {}
    for threads in (1, 2):
        c = idlearn.Controller("learned", case=1, net_threads=threads)
        q, qd = np.zeros(6), np.zeros(6)
        stepped[threads] = []
        for k in range(4):
            tau = c.torque(q, qd, q + 1e-3 * k, qd, np.full(6, 0.1))
            stepped[threads].append(tau)
            c.observe(np.full(6, 0.05), tau)
    np.testing.assert_array_equal(stepped[1], stepped[2])


@pytest.mark.parametrize("value", [0, -1, 1.5, "two"])
@pytest.mark.parametrize("call", ["run_case", "Controller"])
def test_invalid_net_threads_raise_input_error(call: str, value: Any) -> None:
    with pytest.raises(idlearn.InputError, match="net_threads"):
        if call == "run_case":
            idlearn.run_case(1, "learned", net_threads=value)
        else:
            idlearn.Controller("learned", net_threads=value)


def test_bench_takes_no_net_threads() -> None:
    # its trajectories already run on every core
    with pytest.raises(TypeError, match="net_threads"):
        idlearn.bench(cases=[1], trajectories=1, net_threads=2)  # type: ignore[call-arg]


def test_unknown_keyword_is_a_type_error() -> None:
    with pytest.raises(TypeError, match="kpp"):
        idlearn.run_case(1, "backstepping", kpp=1.0)  # type: ignore[call-arg]


def test_bench_equals_the_binary_given_the_same_options(
    tmp_path: Path, omitted_at_default: dict[str, str]
) -> None:
    # a flag's boolean is Rust's `true` or `false`
    options = [
        f"--{k.replace('_', '-')}={str(v).lower() if isinstance(v, bool) else v}"
        for k, v in TUNED.items()
    ]
    done = subprocess.run(
        [
            str(BINARY),
            "bench",
            "--cases",
            "1",
            "--controllers",
            "backstepping,learned",
            "--trajectories",
            "1",
            "--seed",
            "2",
            "--out",
            str(tmp_path),
            *options,
        ],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    rows = json.loads((tmp_path / "runs.json").read_text())
    summary = json.loads((tmp_path / "summary.json").read_text())
    result = idlearn.bench(
        cases=[1], controllers=["backstepping", "learned"], trajectories=1, seed=2, **TUNED
    )
    assert result.summary["parameters"] == summary["parameters"] == TUNED
    by_controller = {r["controller"]: r for r in result.runs}
    for row in rows:
        for metric in ("rms_tool_error", "final_tool_error", "max_tool_error", "rms_joint_error"):
            assert by_controller[row["controller"]][metric] == row[metric], (
                row["controller"],
                metric,
            )
    default = idlearn.bench(
        cases=[1], controllers=["backstepping", "learned"], trajectories=1, seed=2
    )
    # a summary leaves out the parameters added after the first results at their defaults
    expected = {
        k: v for k, v in idlearn.default_parameters().items() if omitted_at_default.get(k) != v
    }
    assert default.summary["parameters"] == expected
    for tuned, plain in zip(result.runs, default.runs, strict=True):
        assert tuned["rms_tool_error"] != plain["rms_tool_error"]


def test_a_controllers_own_parameters_reach_it_alone() -> None:
    kinds = ["pid", "observer"]
    own = idlearn.bench(
        cases=[2],
        controllers=kinds,
        trajectories=1,
        kp=30.0,
        controller_params={"observer": {"observer_gain": 80.0, "kp": 50.0}},
    )
    # each controller's run is its run at those values given to every controller
    shared = {
        "pid": idlearn.bench(cases=[2], controllers=["pid"], trajectories=1, kp=30.0),
        "observer": idlearn.bench(
            cases=[2], controllers=["observer"], trajectories=1, kp=50.0, observer_gain=80.0
        ),
    }
    for kind in kinds:
        (row,) = [r for r in own.runs_csv().splitlines()[1:] if f",{kind}," in r]
        assert row == shared[kind].runs_csv().splitlines()[1], kind
    recorded = own.summary["controller_parameters"]
    assert set(recorded) == {"observer"}
    assert (recorded["observer"]["observer_gain"], recorded["observer"]["kp"]) == (80.0, 50.0)
    assert own.summary["parameters"]["kp"] == 30.0


@pytest.mark.parametrize(
    ("value", "words"),
    [
        ({"observer": {"window": 3}}, "observer.window"),
        ({"observers": {"kp": 3.0}}, "observers"),
        ({"observer": {"kp": "high"}}, "observer.kp"),
        ({"observer": 3.0}, "a dict of each controller's parameters"),
    ],
)
def test_a_controllers_own_parameter_it_does_not_read_is_refused(
    value: dict[str, Any], words: str
) -> None:
    with pytest.raises(idlearn.InputError, match=re.escape(words)):
        idlearn.bench(cases=[2], controllers=["observer"], trajectories=1, controller_params=value)
