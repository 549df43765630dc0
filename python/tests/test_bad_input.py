"""The bad-input suite at the Python boundary (the Rust side:
``crates/cli/tests/integration/bad_input/``).

Each row is one bad input given to the package: it must raise the documented class of the
``idlearn.Error`` tree with a message naming the offending link, joint, tensor, key, path or
index, and never a Rust panic (``pyo3_runtime.PanicException``, or the ``internal error`` that
the bindings turn a caught panic into).
"""

from __future__ import annotations

import json
import re
import struct
import tomllib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import idlearn

ROOT = Path(__file__).resolve().parents[2]
UR5_URDF = (ROOT / "assets/ur5/ur5.urdf").read_text()
SHIPPED_WEIGHTS = (ROOT / "assets/weights/ur5_table1.safetensors").read_bytes()
CASE5 = (ROOT / "assets/cases/case5.toml").read_text()

Q = np.array([0.1, -1.2, 1.0, -0.5, 1.4, 0.3])
Z = np.zeros(6)
NAN2 = np.array([0, 0, np.nan, 0, 0, 0])
INF3 = np.array([0, 0, 0, np.inf, 0, 0])


@dataclass
class Ctx:
    """What a row may use: a UR5 model and a scratch folder."""

    model: idlearn.Model
    tmp: Path


@dataclass
class Bad:
    """One bad input: ``call(ctx)`` must raise ``error`` with a message matching ``message``."""

    name: str
    call: Callable[[Ctx], Any]
    error: type[BaseException]
    message: str


def expect_rejection(row: Bad, ctx: Ctx) -> None:
    try:
        row.call(ctx)
    except BaseException as e:  # noqa: BLE001  (PanicException derives from BaseException)
        assert type(e).__name__ != "PanicException", f"{row.name}: a Rust panic reached Python: {e}"
        assert "internal error" not in str(e), f"{row.name}: a Rust panic was caught: {e}"
        assert isinstance(e, row.error), f"{row.name}: raised {type(e).__name__}: {e}"
        assert re.search(row.message, str(e)), (
            f"{row.name}: message `{e}` does not match `{row.message}`"
        )
    else:
        pytest.fail(f"{row.name}: accepted")


@pytest.fixture
def ctx(model: idlearn.Model, tmp_path: Path) -> Ctx:
    return Ctx(model, tmp_path)


def edit(text: str, old: str, new: str) -> str:
    assert old in text, f"edit `{old}` does not apply"
    return text.replace(old, new, 1)


def ids(rows: list[Bad]) -> list[str]:
    return [r.name for r in rows]


def test_exception_tree() -> None:
    assert issubclass(idlearn.InputError, idlearn.Error)
    assert issubclass(idlearn.InputError, ValueError)
    for cls in (
        idlearn.ModelError,
        idlearn.SimError,
        idlearn.ControllerError,
        idlearn.WeightsError,
        idlearn.CaseError,
    ):
        assert issubclass(cls, idlearn.Error)
        assert not issubclass(cls, ValueError)
    assert issubclass(idlearn.DivergenceError, idlearn.SimError)


# --- URDFs -------------------------------------------------------------------------------------

WRIST_3_MASS = '<mass value="0.1879"/>'
WRIST_2_INERTIAL = re.search(
    r'<link name="wrist_2_link">\s*(<inertial>.*?</inertial>)', UR5_URDF, re.S
)[1]  # type: ignore[index]
MESH_ONLY = '<visual><geometry><mesh filename="package://ur5/wrist2.dae"/></geometry></visual>'


def urdf(text: str) -> Callable[[Ctx], Any]:
    return lambda _: idlearn.Model.from_urdf_string(text)


URDF_ROWS = [
    Bad(
        "not XML",
        urdf("name: ur5\njoints: [shoulder_pan_joint]\n"),
        idlearn.ModelError,
        "malformed URDF",
    ),
    Bad(
        "bad XML",
        urdf(edit(UR5_URDF, '<link name="tool0"/>', '<link name="tool0">')),
        idlearn.ModelError,
        "malformed URDF",
    ),
    Bad(
        "missing inertial",
        urdf(
            re.sub(
                r'(<link name="wrist_3_link">)\s*<inertial>.*?</inertial>',
                r"\1",
                UR5_URDF,
                flags=re.S,
            )
        ),
        idlearn.ModelError,
        "moving body `wrist_3_link` has no mass",
    ),
    Bad(
        "mesh-only link",
        urdf(edit(UR5_URDF, WRIST_2_INERTIAL, MESH_ONLY)),
        idlearn.ModelError,
        "`wrist_2_link` has no mass",
    ),
    Bad(
        "zero mass",
        urdf(edit(UR5_URDF, WRIST_3_MASS, '<mass value="0"/>')),
        idlearn.ModelError,
        "link `wrist_3_link`: mass 0 must be positive",
    ),
    Bad(
        "negative mass",
        urdf(edit(UR5_URDF, '<mass value="8.393"/>', '<mass value="-8.393"/>')),
        idlearn.ModelError,
        "link `upper_arm_link`: mass -8.393 must be positive",
    ),
    Bad(
        "non-positive-definite inertia",
        urdf(edit(UR5_URDF, 'ixx="0.0018640000000000002"', 'ixx="-0.002"')),
        idlearn.ModelError,
        "link `forearm_link`: inertia is not symmetric positive definite",
    ),
    Bad(
        "kinematic loop",
        urdf(edit(UR5_URDF, '<parent link="base_link"/>', '<parent link="wrist_3_link"/>')),
        idlearn.ModelError,
        "kinematic loop through link `shoulder_link`",
    ),
    Bad(
        "missing parent",
        urdf(edit(UR5_URDF, '<parent link="upper_arm_link"/>', '<parent link="arm"/>')),
        idlearn.ModelError,
        "joint `elbow_joint` refers to undefined parent link `arm`",
    ),
    Bad(
        "unknown joint type",
        urdf(
            edit(
                UR5_URDF,
                'name="wrist_1_joint" type="revolute"',
                'name="wrist_1_joint" type="hinge"',
            )
        ),
        idlearn.ModelError,
        "joint `wrist_1_joint` has unsupported type `hinge`",
    ),
    Bad(
        "unknown tool frame",
        lambda _: idlearn.Model.from_urdf_string(UR5_URDF, tool="nope"),
        idlearn.ModelError,
        "tool frame `nope` is not a link",
    ),
    Bad(
        "missing URDF file",
        lambda c: idlearn.Model.from_urdf(c.tmp / "missing.urdf"),
        idlearn.ModelError,
        r"cannot read URDF file .*missing\.urdf",
    ),
]


@pytest.mark.parametrize("row", URDF_ROWS, ids=ids(URDF_ROWS))
def test_bad_urdf(row: Bad, ctx: Ctx) -> None:
    expect_rejection(row, ctx)


# --- joint-space arrays: wrong shape or dtype, NaN, inf ----------------------------------------

ARRAY_ROWS = [
    Bad(
        "q too short",
        lambda c: c.model.gravity(np.zeros(5)),
        idlearn.InputError,
        r"q has shape \(5,\), expected \(6,\)",
    ),
    Bad(
        "q a column",
        lambda c: c.model.gravity(np.zeros((6, 1))),
        idlearn.InputError,
        r"q has shape \(6, 1\), expected \(6,\)",
    ),
    Bad(
        "q a long list",
        lambda c: c.model.gravity([0.0] * 7),
        idlearn.InputError,
        r"q has shape \(7,\)",
    ),
    Bad(
        "q complex",
        lambda c: c.model.gravity(np.zeros(6, dtype=complex)),
        idlearn.InputError,
        "expected real numbers, got an array of dtype complex128",
    ),
    Bad(
        "q strings",
        lambda c: c.model.gravity(np.array(["a"] * 6)),
        idlearn.InputError,
        "expected real numbers",
    ),
    Bad(
        "q booleans",
        lambda c: c.model.gravity(np.zeros(6, dtype=bool)),
        idlearn.InputError,
        "expected real numbers, got an array of dtype bool",
    ),
    Bad(
        "q ragged",
        lambda c: c.model.gravity([[1, 2], [3]]),
        idlearn.InputError,
        "q: cannot be read as an array",
    ),
    Bad("q None", lambda c: c.model.gravity(None), idlearn.InputError, "q: "),  # type: ignore[arg-type]
    Bad(
        "q NaN", lambda c: c.model.gravity(NAN2), idlearn.InputError, r"q\[2\] = NaN is not finite"
    ),
    Bad(
        "q inf", lambda c: c.model.gravity(INF3), idlearn.InputError, r"q\[3\] = inf is not finite"
    ),
    Bad(
        "rnea qd too short",
        lambda c: c.model.rnea(Q, Z[:3], Z),
        idlearn.InputError,
        r"qd has shape \(3,\)",
    ),
    Bad(
        "rnea qdd NaN",
        lambda c: c.model.rnea(Q, Z, np.full(6, np.nan)),
        idlearn.InputError,
        r"qdd\[0\] = NaN",
    ),
    Bad(
        "regressor qdd too long",
        lambda c: c.model.joint_torque_regressor(Q, Z, np.zeros(7)),
        idlearn.InputError,
        r"qdd has shape \(7,\)",
    ),
    Bad(
        "forward dynamics tau too short",
        lambda c: c.model.forward_dynamics(Q, Z, Z[:2]),
        idlearn.InputError,
        r"tau has shape \(2,\)",
    ),
    Bad(
        "mass matrix q a matrix",
        lambda c: c.model.mass_matrix(np.zeros((2, 3))),
        idlearn.InputError,
        r"q has shape \(2, 3\)",
    ),
    Bad(
        "jacobian q -inf",
        lambda c: c.model.jacobian(-INF3),
        idlearn.InputError,
        r"q\[3\] = -inf is not finite",
    ),
    Bad(
        "payload NaN mass",
        lambda c: idlearn.Model.ur5().set_payload(float("nan")),
        idlearn.InputError,
        "payload mass = (nan|NaN) is not finite",
    ),
    Bad(
        "payload negative mass",
        lambda c: idlearn.Model.ur5().set_payload(-1.0),
        idlearn.ModelError,
        "mass -1 must be positive",
    ),
    Bad(
        "payload inertia not positive",
        lambda c: idlearn.Model.ur5().set_payload(1.0, [0, 0, 0], -np.eye(3)),
        idlearn.ModelError,
        "not symmetric positive definite",
    ),
    Bad(
        "payload inertia a vector",
        lambda c: idlearn.Model.ur5().set_payload(1.0, [0, 0, 0], np.ones(3)),
        idlearn.InputError,
        r"inertia has shape \(3,\), expected \(3, 3\)",
    ),
    Bad(
        "plant NaN torque",
        lambda c: idlearn.Plant(c.model).step(NAN2),
        idlearn.InputError,
        r"tau\[2\] = NaN is not finite",
    ),
    Bad(
        "plant inf torque",
        lambda c: idlearn.Plant(c.model).step(INF3),
        idlearn.InputError,
        r"tau\[3\] = inf is not finite",
    ),
    Bad(
        "plant -inf torque",
        lambda c: idlearn.Plant(c.model).step(-INF3),
        idlearn.InputError,
        r"tau\[3\] = -inf is not finite",
    ),
    Bad(
        "plant torque too long",
        lambda c: idlearn.Plant(c.model).step(np.zeros(7)),
        idlearn.InputError,
        r"tau has shape \(7,\)",
    ),
    Bad(
        "plant reset NaN",
        lambda c: idlearn.Plant(c.model).reset(NAN2),
        idlearn.InputError,
        r"q\[2\] = NaN is not finite",
    ),
    Bad(
        "plant friction too short",
        lambda c: idlearn.Plant(c.model, friction=np.zeros(3)),
        idlearn.InputError,
        "friction has shape",
    ),
    Bad(
        "plant negative damping",
        lambda c: idlearn.Plant(c.model, damping=-np.ones(6)),
        idlearn.InputError,
        "joint `shoulder_pan_joint`: damping = -1",
    ),
    Bad(
        "plant negative friction",
        lambda c: setattr(idlearn.Plant(c.model), "friction", [-1.0] * 6),
        idlearn.InputError,
        "friction = -1",
    ),
    Bad("plant zero dt", lambda c: idlearn.Plant(c.model, dt=0.0), idlearn.InputError, "dt = 0"),
    Bad(
        "plant zero substeps",
        lambda c: idlearn.Plant(c.model, substeps=0),
        idlearn.InputError,
        "substeps = 0",
    ),
    Bad(
        "plant negative substeps",
        lambda c: idlearn.Plant(c.model, substeps=-1),
        OverflowError,
        "negative|unsigned",
    ),
    Bad(
        "controller qd_desired too short",
        lambda c: idlearn.Controller.backstepping(c.model).torque(Q, Z, Q, Z[:5], Z),
        idlearn.InputError,
        "qd_desired has shape",
    ),
    Bad(
        "controller qdd_desired NaN",
        lambda c: idlearn.Controller("backstepping").torque(Q, Z, Q, Z, NAN2),
        idlearn.InputError,
        r"qdd_desired\[2\] = NaN",
    ),
    Bad(
        "learned controller q inf",
        lambda c: idlearn.Controller("learned").torque(INF3, Z, Q, Z, Z),
        idlearn.InputError,
        r"q\[3\] = inf",
    ),
    Bad(
        "learned observe too short",
        lambda c: idlearn.Controller("learned").observe(Z[:2], Z),
        idlearn.InputError,
        r"qdd has shape \(2,\)",
    ),
    Bad(
        "controller negative gain",
        lambda c: idlearn.Controller.backstepping(c.model, kp=-1.0),
        idlearn.InputError,
        "kp = -1 is out of range",
    ),
    Bad(
        "quintic inf target",
        lambda c: idlearn.Quintic(Z, INF3),
        idlearn.InputError,
        r"target\[3\] = inf is not finite",
    ),
    Bad(
        "quintic target too short",
        lambda c: idlearn.Quintic(Z, Z[:3]),
        idlearn.InputError,
        "target has shape",
    ),
    Bad(
        "quintic zero duration",
        lambda c: idlearn.Quintic(Z, Z, duration=0.0),
        idlearn.InputError,
        "duration",
    ),
    Bad(
        "negative ki",
        lambda c: idlearn.run_case(2, "pid", ki=-1.0),
        idlearn.InputError,
        r"ki = -1 is out of range",
    ),
    Bad(
        "unstable ki",
        lambda c: idlearn.run_case(2, "pid", kp=1.0, kd=1.0, ki=10.0),
        idlearn.InputError,
        r"ki = 10 .*unstable",
    ),
    Bad(
        "observer gain past 1/dt",
        lambda c: idlearn.run_case(2, "observer", observer_gain=1e3),
        idlearn.InputError,
        r"observer_gain = 1000",
    ),
    Bad(
        "NaN adaptation gain",
        lambda c: idlearn.run_case(2, "adaptive", adaptation_gain=float("nan")),
        idlearn.InputError,
        r"adaptation_gain = NaN",
    ),
    Bad(
        "unknown controller",
        lambda c: idlearn.run_case(1, "mpc"),
        idlearn.InputError,
        "unknown controller `mpc` .*backstepping, learned.*pid, adaptive, observer",
    ),
]


@pytest.mark.parametrize("row", ARRAY_ROWS, ids=ids(ARRAY_ROWS))
def test_bad_array_or_argument(row: Bad, ctx: Ctx) -> None:
    expect_rejection(row, ctx)


def test_a_rejected_payload_leaves_the_model_unchanged() -> None:
    m = idlearn.Model.ur5()
    m.set_payload(0.5, [0, 0, 0.1])
    for mass, com in (
        (-1.0, [0.0, 0.0, 0.0]),
        (float("nan"), [0.0, 0.0, 0.0]),
        (1.0, [0.0, np.inf, 0.0]),
    ):
        with pytest.raises(idlearn.Error):
            m.set_payload(mass, com)
    assert m.payload[0] == 0.5
    np.testing.assert_array_equal(m.payload[1], [0, 0, 0.1])


def test_torques_far_past_the_limits_are_clamped_and_reported(model: idlearn.Model) -> None:
    # an unbounded speed: full torque on the light wrist passes any bound within one step
    plant = idlearn.Plant(model, max_speed=float("inf"))
    plant.reset(Q)
    tau = np.array([1e9, -1e9, 1e300, -1e12, np.finfo(float).max, -5e3])
    state = plant.step(tau)
    # the limits as written in the URDF, not as the model reports them
    limits = np.array([float(x) for x in re.findall(r'effort="([^"]+)"', UR5_URDF)])
    np.testing.assert_array_equal(state.tau_applied, np.copysign(limits, tau))
    assert state.saturated.tolist() == [True] * 6
    assert np.isfinite(state.q).all() and np.isfinite(state.qd).all()
    assert not plant.step(np.zeros(6)).saturated.any()


def test_divergence_is_an_error_on_the_step_and_needs_a_reset(model: idlearn.Model) -> None:
    plant = idlearn.Plant(model, max_speed=0.5, friction=np.zeros(6), damping=np.zeros(6))
    plant.reset(Q)
    rows = [
        Bad(
            "speed bound passed",
            lambda _: [plant.step(model.effort_limits) for _ in range(200)],
            idlearn.DivergenceError,
            r"diverged at step \d+: joint `\w+` has qd = ",
        ),
        Bad(
            "step after a divergence",
            lambda _: plant.step(np.zeros(6)),
            idlearn.DivergenceError,
            "reset it before stepping",
        ),
    ]
    for row in rows:
        expect_rejection(row, Ctx(model, Path()))
    plant.reset(Q)
    assert plant.step(model.gravity(Q)).step == 1


# --- weights files: missing, truncated, mismatched ---------------------------------------------


def rewrite(edit_header: Callable[[dict[str, Any]], None], blob: bytes = SHIPPED_WEIGHTS) -> bytes:
    """The safetensors file ``blob`` with its JSON header edited (the data section unchanged)."""
    (n,) = struct.unpack("<Q", blob[:8])
    header = json.loads(blob[8 : 8 + n])
    edit_header(header)
    text = json.dumps(header).encode()
    return struct.pack("<Q", len(text)) + text + blob[8 + n :]


def metadata(key: str, value: str) -> Callable[[dict[str, Any]], None]:
    return lambda h: h["__metadata__"].__setitem__(key, value)


def rename_tensor(old: str, new: str) -> Callable[[dict[str, Any]], None]:
    return lambda h: h.__setitem__(new, h.pop(old))


def set_shape(
    name: str, shape: list[int], dtype: str | None = None
) -> Callable[[dict[str, Any]], None]:
    """Changes a tensor's declared shape (and dtype), keeping its byte range: the sizes agree."""

    def edit_header(h: dict[str, Any]) -> None:
        h[name]["shape"] = shape
        if dtype:
            h[name]["dtype"] = dtype

    return edit_header


def nan_bias() -> bytes:
    (n,) = struct.unpack("<Q", SHIPPED_WEIGHTS[:8])
    start = json.loads(SHIPPED_WEIGHTS[8 : 8 + n])["net1.layers.0.bias"]["data_offsets"][0]
    at = 8 + n + start + 4 * 3
    return SHIPPED_WEIGHTS[:at] + struct.pack("<f", float("nan")) + SHIPPED_WEIGHTS[at + 4 :]


SHIPPED_INPUTS = "q0,q1,q2,q3,q4,q5,qd0,qd1,qd2,qd3,qd4,qd5,qdd0,qdd1,qdd2,qdd3,qdd4"

# (name, file bytes or None for no file, message)
WEIGHTS = [
    ("missing file", None, r"weights .*weights\.safetensors: .*No such file"),
    ("empty file", b"", r"weights .*weights\.safetensors: .*corrupt safetensors data"),
    ("not safetensors", b"PK\x03\x04 a zip archive, not weights", "corrupt safetensors data"),
    ("truncated inside the header", SHIPPED_WEIGHTS[:100], "corrupt safetensors data"),
    (
        "truncated inside the data",
        SHIPPED_WEIGHTS[:-1000],
        "truncated file: tensor `.*` needs bytes up to",
    ),
    (
        "wrong shape",
        rewrite(set_shape("net2.layers.2.bias", [2, 100])),
        r"tensor `net2.layers.2.bias` has shape \[2, 100\], expected \[200\]",
    ),
    (
        "layer widths disagree",
        rewrite(set_shape("net2.layers.2.weight", [100, 400])),
        r"tensor `net2.layers.2.weight` takes 400 inputs but the previous layer has 200 outputs",
    ),
    (
        "wrong dtype",
        rewrite(set_shape("output_std", [10], "F32")),
        "tensor `output_std` has dtype F32, expected F64",
    ),
    (
        "wrong input width",
        rewrite(metadata("inputs", SHIPPED_INPUTS.removesuffix(",qdd4"))),
        r"`net0.layers.0.weight` has shape \[200, 17\], expected \[200, 16\]",
    ),
    (
        "fewer nets than listed",
        rewrite(metadata("outputs", "tau0,tau1,tau2,tau3,tau4,tau5")),
        "missing tensor `net5.layers.0.weight`",
    ),
    (
        "a tensor misnamed",
        rewrite(rename_tensor("net4.layers.6.bias", "net4.layers.6.b")),
        "missing tensor `net4.layers.6.bias`",
    ),
    (
        "a bank for a 7-joint arm",
        rewrite(metadata("outputs", "tau0,tau1,tau2,tau3,tau6")),
        "the bank refers to joint 6 of a 6-joint model",
    ),
    (
        "NaN weight",
        nan_bias(),
        "tensor `net1.layers.0.bias` holds an invalid value at index 3: NaN",
    ),
]


def weights_row(name: str, blob: bytes | None, message: str) -> Bad:
    def call(c: Ctx) -> Any:
        path = c.tmp / "weights.safetensors"
        if blob is not None:
            path.write_bytes(blob)
        return idlearn.Controller("learned", weights=path)

    return Bad(name, call, idlearn.WeightsError, message)


WEIGHTS_ROWS = [weights_row(*w) for w in WEIGHTS]


@pytest.mark.parametrize("row", WEIGHTS_ROWS, ids=ids(WEIGHTS_ROWS))
def test_bad_weights_file(row: Bad, ctx: Ctx) -> None:
    expect_rejection(row, ctx)


def test_bad_weights_also_fail_run_case(tmp_path: Path) -> None:
    junk = tmp_path / "junk.safetensors"
    junk.write_bytes(SHIPPED_WEIGHTS[:-1000])
    expect_rejection(
        Bad(
            "truncated",
            lambda _: idlearn.run_case(1, "learned", weights=junk),
            idlearn.WeightsError,
            r"junk\.safetensors: .*truncated file",
        ),
        Ctx(idlearn.Model.ur5(), tmp_path),
    )


# --- cases: unknown, unknown keys, bad values --------------------------------------------------


def case_file(name: str, text: str) -> Callable[[Ctx], Any]:
    def call(c: Ctx) -> Any:
        path = c.tmp / name
        path.write_text(text)
        return idlearn.case(path)

    return call


CASE_ROWS = [
    Bad(
        "case 6",
        lambda _: idlearn.run_case(6, "backstepping"),
        idlearn.CaseError,
        r"unknown case `6`: no file .*case6\.toml \(available: case1, case2, case3, case4, case5\)",
    ),
    Bad("case 0", lambda _: idlearn.case(0), idlearn.CaseError, "unknown case `0`"),
    Bad("negative case", lambda _: idlearn.case(-1), idlearn.CaseError, "unknown case `-1`"),
    Bad(
        "inline case with an unknown key",
        lambda _: idlearn.case({**tomllib.loads(CASE5), "colour": "red"}),
        idlearn.CaseError,
        "unknown field `colour`",
    ),
    Bad("unknown name", lambda _: idlearn.case("nope"), idlearn.CaseError, "unknown case `nope`"),
    Bad(
        "missing file",
        lambda c: idlearn.case(c.tmp / "mine.toml"),
        idlearn.CaseError,
        r"unknown case `.*mine\.toml`",
    ),
    Bad("not a case", lambda _: idlearn.case(1.5), idlearn.InputError, "case must be a number"),  # type: ignore[arg-type]
    Bad(
        "unknown top-level key",
        case_file("typo.toml", edit(CASE5, "controller_knows_payload", "controller_know_payload")),
        idlearn.CaseError,
        r"malformed case file .*typo\.toml: (.|\n)*unknown field `controller_know_payload`",
    ),
    Bad(
        "unknown payload key",
        case_file("p.toml", edit(CASE5, "[payload]\n", "[payload]\ncolour = 'red'\n")),
        idlearn.CaseError,
        "unknown field `colour`",
    ),
    Bad(
        "unknown event key",
        case_file("e.toml", edit(CASE5, "[[events]]\n", "[[events]]\nwhen = 3\n")),
        idlearn.CaseError,
        "unknown field `when`",
    ),
    Bad(
        "missing name",
        case_file("bad.toml", "description = 'no name'\n"),
        idlearn.CaseError,
        r"malformed case file .*bad\.toml",
    ),
    Bad(
        "payload event past the run's end",
        lambda _: idlearn.run_case(
            {**tomllib.loads(CASE5), "events": [{"step": 1540, "payload": {"mass": 2.2}}]},
            "backstepping",
        ),
        idlearn.CaseError,
        r"payload event at step 1540 never takes effect: the run has 1540 steps \(0 to 1539\)",
    ),
    Bad(
        "negative friction",
        case_file(
            "neg.toml",
            "name = 'neg'\ndescription = 'd'\ncontroller_knows_payload = true\n"
            "friction = [-1, 0, 0, 0, 0, 0]\ndamping = [0, 0, 0, 0, 0, 0]\n[payload]\nmass = 0.2\n",
        ),
        idlearn.CaseError,
        "invalid case neg: friction -1",
    ),
]


@pytest.mark.parametrize("row", CASE_ROWS, ids=ids(CASE_ROWS))
def test_bad_case(row: Bad, ctx: Ctx) -> None:
    expect_rejection(row, ctx)


def test_the_unedited_inputs_are_accepted(tmp_path: Path) -> None:
    """Each row above breaks one thing: what it starts from is valid."""
    assert idlearn.Model.from_urdf_string(UR5_URDF).nq == 6
    shipped = tmp_path / "weights.safetensors"
    shipped.write_bytes(rewrite(lambda h: None))
    assert idlearn.Controller("learned", weights=shipped).nq == 6
    case_file("case5.toml", CASE5)(Ctx(idlearn.Model.ur5(), tmp_path))


# --- unwritable outputs ------------------------------------------------------------------------

# a regular file where a folder is needed (unwritable even for root), and a folder where a file
# is needed; each row names the path its message must name
BLOCKER, FOLDER = "not-a-folder", "a-folder"


def quick_report() -> idlearn.Report:
    return idlearn.bench(cases=[1], controllers=["backstepping"], trajectories=1)


OUTPUT_ROWS: list[tuple[str, Callable[[Path], Any], type[BaseException], str]] = [
    (
        "run_case mcap under a file",
        lambda d: idlearn.run_case(1, "backstepping", mcap=d / BLOCKER / "run.mcap"),
        idlearn.Error,
        BLOCKER,
    ),
    (
        "run_case mcap is a folder",
        lambda d: idlearn.run_case(1, "backstepping", mcap=d / FOLDER),
        idlearn.InputError,
        FOLDER,
    ),
    (
        "bench mcap under a file",
        lambda d: idlearn.bench(
            cases=[1], controllers=["backstepping"], trajectories=1, mcap=d / BLOCKER / "logs"
        ),
        idlearn.Error,
        f"{BLOCKER}/logs",
    ),
    (
        "Report.write under a file",
        lambda d: quick_report().write(d / BLOCKER / "results"),
        idlearn.Error,
        f"{BLOCKER}/results",
    ),
    ("Report.write is a file", lambda d: quick_report().write(d / BLOCKER), idlearn.Error, BLOCKER),
]


@pytest.mark.parametrize(
    ("name", "call", "error", "culprit"), OUTPUT_ROWS, ids=[r[0] for r in OUTPUT_ROWS]
)
def test_unwritable_outputs_fail_and_leave_no_file(
    name: str, call: Callable[[Path], Any], error: type[BaseException], culprit: str, tmp_path: Path
) -> None:
    (tmp_path / BLOCKER).write_text("x")
    (tmp_path / FOLDER).mkdir()
    before = {p: p.read_bytes() if p.is_file() else None for p in tmp_path.rglob("*")}
    row = Bad(name, lambda _: call(tmp_path), error, re.escape(str(tmp_path / culprit)))
    expect_rejection(row, Ctx(idlearn.Model.ur5(), tmp_path))
    # no file left behind (no partial log, no `.part`, no results folder), the blocker untouched
    after = {p: p.read_bytes() if p.is_file() else None for p in tmp_path.rglob("*")}
    assert after == before, f"{name}: left {sorted(set(after) - set(before))}"
