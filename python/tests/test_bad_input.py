"""Bad input raises the documented exceptions with messages naming the problem."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import idlearn

Q = np.array([0.1, -1.2, 1.0, -0.5, 1.4, 0.3])


def test_exception_tree() -> None:
    assert issubclass(idlearn.InputError, idlearn.Error)
    assert issubclass(idlearn.InputError, ValueError)
    for cls in (idlearn.ModelError, idlearn.SimError, idlearn.ControllerError, idlearn.WeightsError, idlearn.CaseError):
        assert issubclass(cls, idlearn.Error)
        assert not issubclass(cls, ValueError)
    assert issubclass(idlearn.DivergenceError, idlearn.SimError)


@pytest.mark.parametrize(
    ("bad", "message"),
    [
        (np.zeros(5), r"q has shape \(5,\), expected \(6,\)"),
        (np.zeros((6, 1)), r"q has shape \(6, 1\), expected \(6,\)"),
        (np.zeros(7).tolist(), r"q has shape \(7,\)"),
        (np.zeros(6, dtype=complex), "expected real numbers, got an array of dtype complex128"),
        (np.array(["a"] * 6), "expected real numbers"),
        (np.zeros(6, dtype=bool), "expected real numbers, got an array of dtype bool"),
        (np.array([0, 0, np.nan, 0, 0, 0]), r"q\[2\] = NaN is not finite"),
        (np.array([0, 0, 0, np.inf, 0, 0]), r"q\[3\] = inf is not finite"),
        ([[1, 2], [3]], "q: cannot be read as an array"),
        (None, "q: "),
    ],
)
def test_bad_joint_vectors(model: idlearn.Model, bad: object, message: str) -> None:
    with pytest.raises(idlearn.InputError, match=message):
        model.gravity(bad)  # type: ignore[arg-type]


def test_every_argument_is_checked_by_name(model: idlearn.Model) -> None:
    z = np.zeros(6)
    with pytest.raises(ValueError, match="qd has shape"):
        model.rnea(Q, z[:3], z)
    with pytest.raises(ValueError, match=r"qdd\[0\] = NaN"):
        model.rnea(Q, z, np.full(6, np.nan))
    with pytest.raises(ValueError, match="tau has shape"):
        model.forward_dynamics(Q, z, z[:2])


def test_payload_errors(model: idlearn.Model) -> None:
    m = idlearn.Model.ur5()
    with pytest.raises(idlearn.ModelError, match="mass -1 must be positive"):
        m.set_payload(-1.0)
    with pytest.raises(idlearn.ModelError, match="not symmetric positive definite"):
        m.set_payload(1.0, [0, 0, 0], -np.eye(3))
    with pytest.raises(idlearn.InputError, match=r"inertia has shape \(3,\), expected \(3, 3\)"):
        m.set_payload(1.0, [0, 0, 0], np.ones(3))
    with pytest.raises(idlearn.InputError, match="payload mass = nan is not finite|payload mass = NaN is not finite"):
        m.set_payload(float("nan"))
    assert m.payload[0] == 0.0  # a rejected payload leaves the model unchanged


def test_bad_paths_and_urdf(tmp_path: Path) -> None:
    with pytest.raises(idlearn.ModelError, match="cannot read URDF file .*missing.urdf"):
        idlearn.Model.from_urdf(tmp_path / "missing.urdf")
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'/>")
    with pytest.raises(idlearn.ModelError, match="malformed URDF"):
        idlearn.Model.from_urdf(bad)
    urdf = (Path(__file__).resolve().parents[2] / "assets/ur5/ur5.urdf").read_text()
    with pytest.raises(idlearn.ModelError, match="tool frame `nope` is not a link"):
        idlearn.Model.from_urdf_string(urdf, tool="nope")


def test_plant_errors(model: idlearn.Model) -> None:
    with pytest.raises(idlearn.InputError, match="dt"):
        idlearn.Plant(model, dt=0.0)
    with pytest.raises(idlearn.InputError, match="substeps"):
        idlearn.Plant(model, substeps=0)
    with pytest.raises(idlearn.InputError, match="friction has shape"):
        idlearn.Plant(model, friction=np.zeros(3))
    with pytest.raises(idlearn.InputError, match="damping"):
        idlearn.Plant(model, damping=-np.ones(6))
    plant = idlearn.Plant(model)
    with pytest.raises(idlearn.InputError, match=r"tau\[1\] = inf is not finite"):
        plant.step([0, np.inf, 0, 0, 0, 0])
    with pytest.raises(idlearn.InputError, match="friction"):
        plant.friction = [-1.0] * 6
    with pytest.raises(OverflowError):
        idlearn.Plant(model, substeps=-1)


def test_divergence_is_an_error_on_the_step_and_needs_a_reset(model: idlearn.Model) -> None:
    plant = idlearn.Plant(model, max_speed=0.5, friction=np.zeros(6), damping=np.zeros(6))
    plant.reset(Q)
    full = model.effort_limits
    with pytest.raises(idlearn.DivergenceError, match="diverged at step"):
        for _ in range(200):
            plant.step(full)
    with pytest.raises(idlearn.DivergenceError, match="reset it before stepping"):
        plant.step(np.zeros(6))
    plant.reset(Q)
    assert plant.step(model.gravity(Q)).step == 1


def test_unknown_cases_and_controllers() -> None:
    with pytest.raises(idlearn.CaseError, match="unknown case 6: the paper has cases 1 to 5"):
        idlearn.run_case(6, "backstepping")
    with pytest.raises(idlearn.CaseError, match="unknown case 0"):
        idlearn.case(0)
    with pytest.raises(idlearn.CaseError, match="unknown case `nope`"):
        idlearn.case("nope")
    with pytest.raises(idlearn.InputError, match="unknown controller `pid` .*backstepping, learned"):
        idlearn.run_case(1, "pid")
    with pytest.raises(idlearn.InputError, match="case must be a number"):
        idlearn.case(1.5)  # type: ignore[arg-type]


def test_bad_case_files(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text("name = 'x'\n")
    with pytest.raises(idlearn.CaseError, match="malformed case"):
        idlearn.case(bad)
    negative = tmp_path / "neg.toml"
    negative.write_text(
        "name = 'neg'\ndescription = 'd'\ncontroller_knows_payload = true\n"
        "friction = [-1, 0, 0, 0, 0, 0]\ndamping = [0, 0, 0, 0, 0, 0]\n[payload]\nmass = 0.2\n"
    )
    with pytest.raises(idlearn.CaseError, match="invalid case neg: friction -1"):
        idlearn.case(negative)


def test_missing_weights_is_a_weights_error(tmp_path: Path) -> None:
    with pytest.raises(idlearn.WeightsError, match="no network weights at .*absent.safetensors"):
        idlearn.run_case(1, "learned", weights=tmp_path / "absent.safetensors")
    junk = tmp_path / "junk.safetensors"
    junk.write_bytes(b"not a safetensors file")
    with pytest.raises(idlearn.WeightsError):
        idlearn.run_case(1, "learned", weights=junk)


def test_controller_argument_errors() -> None:
    c = idlearn.Controller.backstepping(idlearn.Model.ur5())
    z = np.zeros(6)
    with pytest.raises(idlearn.InputError, match="qd_desired has shape"):
        c.torque(Q, z, Q, z[:5], z)
    with pytest.raises(idlearn.InputError, match="kp = -1 is out of range"):
        idlearn.Controller.backstepping(idlearn.Model.ur5(), kp=-1.0)
    with pytest.raises(idlearn.InputError, match="duration"):
        idlearn.Quintic(z, z, duration=0.0)
    with pytest.raises(idlearn.InputError, match="target has shape"):
        idlearn.Quintic(z, z[:3])
