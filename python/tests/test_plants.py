"""PyBullet and MuJoCo as plants (idlearn.plants) against idlearn's own dynamics and against the
Rapier plant in closed loop.

Each engine is checked against something independent of it: ``idlearn.Model``'s forward
dynamics, mass matrix and gravity torques (the Rust reference), closed forms for friction and
damping on one joint, and ``idlearn.run_case`` on Rapier for the closed loop, driven here by a
hand-written loop (``hand_run``) that is itself checked against ``run_case`` on Rapier.
"""

from __future__ import annotations

import importlib
import sys
import xml.etree.ElementTree as ET
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import idlearn
from idlearn import plants

pybullet = pytest.importorskip("pybullet", reason="the pybullet extra is not installed")
mujoco = pytest.importorskip("mujoco", reason="the mujoco extra is not installed")

ENGINES = sorted(plants.PLANTS)
ASSETS = Path(__file__).resolve().parents[2] / "assets"
UR5_URDF = (ASSETS / "ur5" / "ur5.urdf").read_text()
DT = idlearn.PAPER_DT
Q = np.array([0.1, -1.2, 1.0, -0.5, 1.4, 0.3])
ZERO = np.zeros(6)
Factory = Callable[[Mapping[str, Any]], plants.Plant]


def bodies_of(model: idlearn.Model, urdf: str) -> list[dict[str, Any]]:
    """The door's ``bodies`` from a model: each body's mass, com and inertia about the com,
    from its ten dynamic parameters (about the body origin, RBDA 2.63's parallel axes back)."""
    child = {j.get("name"): j.find("child").get("link") for j in ET.fromstring(urdf).iter("joint")}  # type: ignore[union-attr]
    bodies = []
    for name, pi in zip(model.joint_names, model.dynamic_parameters().reshape(-1, 10), strict=True):
        mass, com = pi[0], pi[1:4] / pi[0]
        xx, xy, yy, xz, yz, zz = pi[4:]
        at_origin = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
        at_com = at_origin - mass * (com @ com * np.eye(3) - np.outer(com, com))
        bodies.append({"link": child[name], "mass": mass, "com": com, "inertia": at_com})
    return bodies


def context(
    model: idlearn.Model | None = None, urdf: str = UR5_URDF, **given: Any
) -> dict[str, Any]:
    """A context as the door gives it, for ``model`` (the UR5 by default) and no joint effects;
    ``given`` overrides any key."""
    model = model or idlearn.Model.from_urdf_string(urdf)
    nq = model.nq
    ctx: dict[str, Any] = {
        "urdf": urdf,
        "tool_frame": model.tool,
        "joint_names": model.joint_names,
        "dt": DT,
        "substeps": 4,
        "friction": np.zeros(nq),
        "friction_model": "coulomb",
        "damping": np.zeros(nq),
        "armature": np.zeros(nq),
        "stribeck": None,
        "bodies": bodies_of(model, urdf),
        "options": {},
        "case": "test",
        "seed": 0,
        "trajectory": 0,
        "locked": {name: position for name, position, _ in model.locked_joints},
    }
    ctx.update(given)
    return ctx


def make(engine: str, **given: Any) -> Any:
    return plants.factory(engine)(context(**given))


def stuck_but(joint: int, friction: float = 0.0) -> np.ndarray:
    """Friction that holds every joint but ``joint`` (which gets ``friction``)."""
    f = np.full(6, 1000.0)
    f[joint] = friction
    return f


@pytest.fixture(scope="module")
def ur5() -> idlearn.Model:
    return idlearn.Model.ur5()


# ---------------------------------------------------------------------------------------------
# one step against the model's dynamics


@pytest.mark.parametrize("engine", ENGINES)
def test_a_step_from_rest_is_the_forward_dynamics(engine: str, ur5: idlearn.Model) -> None:
    # from rest one semi-implicit Euler step gives qd = dt·qdd(q, 0, tau) exactly
    rng = np.random.default_rng(3)
    plant = make(engine, substeps=1)
    for _ in range(5):
        q = rng.uniform(-np.pi, np.pi, 6)
        tau = ur5.rnea(q, ZERO, rng.uniform(-2, 2, 6))
        plant.reset(q, ZERO)
        q_next, qd_next = plant.step(tau)
        assert q_next.dtype == np.float64 and qd_next.shape == (6,)
        np.testing.assert_allclose(
            qd_next / DT, ur5.forward_dynamics(q, ZERO, tau), rtol=1e-9, atol=1e-9
        )


def exact_step(model: idlearn.Model, q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """qd after one period under constant tau: RK4 over 50 steps of the model's forward dynamics
    (error about 1e-12, far below a first-order integrator's)."""
    h = DT / 50
    x = np.concatenate([q, qd])

    def f(x: np.ndarray) -> np.ndarray:
        return np.concatenate([x[6:], model.forward_dynamics(x[:6], x[6:], tau)])

    for _ in range(50):
        k1 = f(x)
        k2 = f(x + h / 2 * k1)
        k3 = f(x + h / 2 * k2)
        k4 = f(x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x[6:]


@pytest.mark.parametrize("engine", ENGINES)
def test_a_moving_step_has_a_first_order_error_like_rapiers(
    engine: str, ur5: idlearn.Model
) -> None:
    # Rapier's semi-implicit Euler is within 2.9e-2 / 7.2e-3 (median relative) of the exact step
    # at 1 / 4 substeps from such states (crates/sim docs); each engine must be the same kind of
    # integrator: within 1.5e-2 at 4 substeps, and about 4 times better than at one substep
    rng = np.random.default_rng(5)
    states = [
        (q, qd, ur5.rnea(q, qd, rng.uniform(-5, 5, 6)))
        for q, qd in ((rng.uniform(-3, 3, 6), rng.uniform(-1.5, 1.5, 6)) for _ in range(8))
    ]
    errors = {}
    for substeps in (1, 4):
        plant = make(engine, substeps=substeps)
        rel = []
        for q, qd, tau in states:
            plant.reset(q, qd)
            _, qd_next = plant.step(tau)
            exact = exact_step(ur5, q, qd, tau)
            rel.append(np.linalg.norm(qd_next - exact) / np.linalg.norm(exact - qd))
        errors[substeps] = float(np.median(rel))
    assert errors[4] < 1.5e-2, errors
    assert 2.5 < errors[1] / errors[4] < 6, errors


@pytest.mark.parametrize("engine", ENGINES)
def test_the_gravity_torque_holds_the_arm(engine: str, ur5: idlearn.Model) -> None:
    plant = make(engine)
    plant.reset(Q, ZERO)
    hold = ur5.rnea(Q, ZERO, ZERO)
    for _ in range(308):  # 1 s
        q, _ = plant.step(hold)
    assert np.abs(q - Q).max() < 1e-8
    # and without it the arm falls
    plant.reset(Q, ZERO)
    q, _ = plant.step(ZERO)
    assert np.abs(q - Q).max() > 1e-4


@pytest.mark.parametrize("engine", ENGINES)
def test_the_payload_changes_the_arm_as_it_changes_the_model(
    engine: str, ur5: idlearn.Model
) -> None:
    mass, com, inertia = 2.0, np.array([0.0, 0.02, 0.05]), np.diag([1e-3, 2e-3, 2e-3])
    loaded = idlearn.Model.ur5()
    loaded.set_payload(mass, com, inertia)
    plant = make(engine, substeps=1)
    plant.set_payload(mass, com, inertia)
    plant.reset(Q, ZERO)
    _, qd = plant.step(ur5.gravity(Q))  # holds the unloaded arm, not the loaded one
    np.testing.assert_allclose(
        qd / DT, loaded.forward_dynamics(Q, ZERO, ur5.gravity(Q)), rtol=1e-9, atol=1e-9
    )
    assert np.linalg.norm(qd / DT) > 1.0
    # the loaded model's hold torque holds it; mid-run, a new payload keeps the state
    plant.reset(Q, ZERO)
    for _ in range(100):
        q, qd = plant.step(loaded.gravity(Q))
    np.testing.assert_allclose(q, Q, atol=1e-8)
    plant.set_payload(0.0, ZERO[:3], np.zeros((3, 3)))
    q, _ = plant.step(ur5.gravity(Q))
    np.testing.assert_allclose(q, Q, atol=1e-8)


@pytest.mark.parametrize("engine", ENGINES)
def test_the_bodies_of_the_context_are_the_plants(engine: str) -> None:
    # a profile's inertia draws reach the plant: the context's bodies come from a perturbed
    # model, the URDF stays the file's, and the plant follows the perturbed model
    perturbed_urdf = UR5_URDF.replace('<mass value="2.33"/>', '<mass value="2.9"/>').replace(
        '<origin xyz="0 -0.01634 0.10735" rpy="0 0 0"/>',
        '<origin xyz="0.01 -0.02 0.1" rpy="0.3 0 0.2"/>',
    )
    perturbed = idlearn.Model.from_urdf_string(perturbed_urdf)
    plant = make(engine, substeps=1, bodies=bodies_of(perturbed, UR5_URDF))
    tau = np.array([1.0, 30.0, 10.0, 1.0, 0.5, 0.1])
    plant.reset(Q, ZERO)
    _, qd = plant.step(tau)
    np.testing.assert_allclose(
        qd / DT, perturbed.forward_dynamics(Q, ZERO, tau), rtol=1e-9, atol=1e-9
    )


def test_locked_joints_and_merged_links_follow_the_model() -> None:
    # the Panda: its fingers locked (one a mimic), its hand and fingers merged into link 7
    panda_urdf = (ASSETS / "robots" / "panda" / "panda.urdf").read_text()
    panda = idlearn.Model.robot("panda")
    q = np.array([0.1, -0.5, 0.2, -2.0, 0.3, 1.5, 0.7])
    tau = panda.gravity(q) + np.array([1.0, -1.0, 0.5, 0.5, 0.2, 0.1, 0.05])
    for engine in ENGINES:
        plant = plants.factory(engine)(context(panda, panda_urdf, substeps=1))
        plant.reset(q, np.zeros(7))
        _, qd = plant.step(tau)
        np.testing.assert_allclose(
            qd / DT, panda.forward_dynamics(q, np.zeros(7), tau), rtol=1e-8, atol=1e-8
        )


def test_locked_joints_are_fixed_where_pinocchio_puts_them() -> None:
    # the fingers' links are massless in the rewrite (their mass is in link 7's body), so only
    # their placement shows the lock: MuJoCo's finger bodies against Pinocchio's full model
    pin = pytest.importorskip("pinocchio")
    panda_urdf = (ASSETS / "robots" / "panda" / "panda.urdf").read_text()
    panda = idlearn.Model.robot("panda")
    q = np.array([0.1, -0.5, 0.2, -2.0, 0.3, 1.5, 0.7])
    plant = plants.factory("mujoco")(context(panda, panda_urdf))
    plant.reset(q, np.zeros(7))
    full = pin.buildModelFromXML(panda_urdf)
    data = full.createData()
    pin.framesForwardKinematics(full, data, np.concatenate([q, [0.02, 0.02]]))
    for link in ("panda_leftfinger", "panda_rightfinger"):
        expected = data.oMf[full.getFrameId(link)]
        body = plant.model.body(link).id
        np.testing.assert_allclose(plant.data.xpos[body], expected.translation, atol=1e-12)
        np.testing.assert_allclose(
            plant.data.xmat[body].reshape(3, 3), expected.rotation, atol=1e-12
        )


# ---------------------------------------------------------------------------------------------
# joint effects on one joint, against closed forms


@pytest.mark.parametrize("engine", ENGINES)
def test_coulomb_friction_sticks_below_and_slides_above(engine: str, ur5: idlearn.Model) -> None:
    # gravity off, every other joint held by friction: joint 0 alone has inertia M_00
    m00 = ur5.mass_matrix(Q)[0, 0]
    f = 0.5
    for substeps in (1, 4):  # PyBullet's motor force must not be multiplied by the substeps
        plant = make(engine, substeps=substeps, friction=stuck_but(0, f), gravity=(0.0, 0.0, 0.0))
        plant.reset(Q, ZERO)
        for _ in range(20):
            _, qd = plant.step(np.array([0.4, 0, 0, 0, 0, 0]))
        # a free joint 0 would reach 0.4/M_00·t = 1.7e-2 rad/s; velocity motors creep (engines.md)
        assert abs(qd[0]) < 1e-4, qd
        plant.reset(Q, ZERO)
        for _ in range(20):
            _, qd = plant.step(np.array([2.0, 0, 0, 0, 0, 0]))
        assert qd[0] == pytest.approx((2.0 - f) / m00 * 20 * DT, rel=2e-3)


@pytest.mark.parametrize("engine", ENGINES)
def test_the_papers_friction_is_a_third_of_the_torque_above_its_threshold(
    engine: str, ur5: idlearn.Model
) -> None:
    m00 = ur5.mass_matrix(Q)[0, 0]
    plant = make(
        engine, friction=stuck_but(0, 0.5), friction_model="paper", gravity=(0.0, 0.0, 0.0)
    )
    for tau, bound in ((1.2, 0.5), (6.0, 2.0)):  # max(0.5, |tau|/3)
        plant.reset(Q, ZERO)
        for _ in range(20):
            _, qd = plant.step(np.array([tau, 0, 0, 0, 0, 0]))
        assert qd[0] == pytest.approx((tau - bound) / m00 * 20 * DT, rel=2e-3)


@pytest.mark.parametrize("engine", ENGINES)
def test_stribeck_friction_holds_what_coulomb_alone_lets_slide(
    engine: str, ur5: idlearn.Model
) -> None:
    stribeck = [{"static_excess": 1.0, "velocity": 0.02}] * 6
    for given, moving in (({}, True), ({"stribeck": stribeck}, False)):
        plant = make(engine, friction=stuck_but(0, 0.5), gravity=(0.0, 0.0, 0.0), **given)
        plant.reset(Q, ZERO)
        for _ in range(20):
            _, qd = plant.step(np.array([1.2, 0, 0, 0, 0, 0]))
        assert (abs(qd[0]) > 1e-2) == moving, qd


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("joint, b", [(0, 5.0), (5, 0.5)])
def test_viscous_damping_decays_a_joints_speed(
    engine: str, joint: int, b: float, ur5: idlearn.Model
) -> None:
    # qd(t) = qd0·exp(−b·t/M_jj); implicit Euler over n steps of h gives (1 + b·h/M)^−n, which
    # stays stable where b·h/M is large (wrist 3 at 0.5 N·m·s/rad: b·dt/M = 10.8)
    m_jj = ur5.mass_matrix(Q)[joint, joint]
    damping = np.zeros(6)
    damping[joint] = b
    plant = make(
        engine, substeps=1, friction=stuck_but(joint), damping=damping, gravity=(0.0, 0.0, 0.0)
    )
    qd0 = np.zeros(6)
    qd0[joint] = 1.0
    plant.reset(Q, qd0)
    for _ in range(20):
        _, qd = plant.step(ZERO)
    implicit = (1.0 + b * DT / m_jj) ** -20
    assert qd[joint] == pytest.approx(implicit, rel=2e-3, abs=1e-6)


def test_armature_adds_to_the_mass_matrix_diagonal_on_mujoco_and_is_refused_by_pybullet(
    ur5: idlearn.Model,
) -> None:
    armature = np.array([0.65, 0.65, 0.65, 0.12, 0.12, 0.12])
    with_rotors = idlearn.Model.ur5()
    with_rotors.set_armature(armature)
    plant = make("mujoco", substeps=1, armature=armature)
    tau = ur5.gravity(Q) + 1.0
    plant.reset(Q, ZERO)
    _, qd = plant.step(tau)
    np.testing.assert_allclose(
        qd / DT, with_rotors.forward_dynamics(Q, ZERO, tau), rtol=1e-9, atol=1e-9
    )
    with pytest.raises(ValueError, match="pybullet cannot apply armature"):
        make("pybullet", armature=armature)


# ---------------------------------------------------------------------------------------------
# options, names and bad input


def test_pybullets_default_loading_is_pybullets_arm(ur5: idlearn.Model) -> None:
    exact = make("pybullet")
    default = make("pybullet", options={"loading": "default"})
    for plant, tool_mass, inertia in ((exact, 0.0, 9.43e-5), (default, 1.0, 2 / 3 * 1e-6 * 0.1879)):
        link = {
            pybullet.getJointInfo(plant.body, j, physicsClientId=plant.client)[12].decode(): j
            for j in range(pybullet.getNumJoints(plant.body, physicsClientId=plant.client))
        }
        assert (
            pybullet.getDynamicsInfo(plant.body, link["tool0"], physicsClientId=plant.client)[0]
            == tool_mass
        )
        wrist = pybullet.getDynamicsInfo(
            plant.body, link["wrist_3_link"], physicsClientId=plant.client
        )
        assert min(wrist[2]) == pytest.approx(inertia, rel=1e-3)
    assert default.substeps == 1 and exact.substeps == 4
    # PyBullet's own motors hold the arm against the gravity torque and any torque in the limits
    default.reset(Q, ZERO)
    for _ in range(10):
        q, _ = default.step(ur5.effort_limits)
    assert np.abs(q - Q).max() < 1e-3
    # one option overrides loading; link damping slows a free joint
    speeds = []
    for damping in (0.0, 0.04):
        plant = make(
            "pybullet",
            friction=stuck_but(5),
            gravity=(0.0, 0.0, 0.0),
            options={"link_damping": damping},
        )
        plant.reset(Q, np.array([0, 0, 0, 0, 0, 1.0]))
        for _ in range(100):
            _, qd = plant.step(ZERO)
        speeds.append(qd[5])
    assert speeds[0] == pytest.approx(1.0, abs=1e-9) and speeds[1] < 0.999
    # PyBullet clamps joint speed at 100 rad/s by default
    clamps = []
    for speed in (100.0, float("inf")):
        plant = make("pybullet", gravity=(0.0, 0.0, 0.0), options={"max_joint_velocity": speed})
        plant.reset(Q, ZERO)
        for _ in range(10):
            _, qd = plant.step(np.array([0, 0, 0, 0, 0, 1.0]))
        clamps.append(qd[5])
    assert clamps[0] == pytest.approx(100.0) and clamps[1] > 150.0


def test_pybullets_substep_trap_multiplies_the_motor_force(ur5: idlearn.Model) -> None:
    # with numSubSteps = 4 an undivided motor force acts four times: 0.5 N·m of friction
    # holds 1.6 N·m
    plant = make(
        "pybullet",
        friction=stuck_but(0, 0.5),
        gravity=(0.0, 0.0, 0.0),
        options={"motor_force": "per_substep"},
    )
    plant.reset(Q, ZERO)
    for _ in range(20):
        _, qd = plant.step(np.array([1.6, 0, 0, 0, 0, 0]))
    assert abs(qd[0]) < 1e-4  # free: (1.6 − 0.5)/M_00·t = 4.7e-2 rad/s


def test_pybullets_joint_damping_is_explicit_and_unstable_on_the_wrist() -> None:
    damping = np.array([0, 0, 0, 0, 0, 0.5])
    plant = make(
        "pybullet",
        substeps=1,
        friction=stuck_but(5),
        damping=damping,
        gravity=(0.0, 0.0, 0.0),
        options={"joint_damping": "pybullet"},
    )
    plant.reset(Q, np.array([0, 0, 0, 0, 0, 1.0]))
    _, qd = plant.step(ZERO)
    assert qd[5] < -5.0  # 1 − b·dt/M = −9.8


def test_mujocos_soft_friction_creeps() -> None:
    creep = {}
    for constraint in ("hard", "soft"):
        plant = make(
            "mujoco",
            friction=stuck_but(0, 0.5),
            gravity=(0.0, 0.0, 0.0),
            options={"friction_constraint": constraint},
        )
        plant.reset(Q, ZERO)
        for _ in range(20):
            _, qd = plant.step(np.array([0.4, 0, 0, 0, 0, 0]))
        creep[constraint] = abs(qd[0])
    assert creep["hard"] < 1e-7
    assert creep["soft"] > 1e-5


@pytest.mark.parametrize("engine", ENGINES)
def test_bad_options_and_contexts_are_refused_by_name(engine: str) -> None:
    with pytest.raises(ValueError, match=r"unknown .* option\(s\) \['warp'\]; valid: \['loading'"):
        make(engine, options={"warp": 1})
    with pytest.raises(ValueError, match="loading = 'fast'"):
        make(engine, options={"loading": "fast"})
    with pytest.raises(ValueError, match="lacks \\['urdf'\\]"):
        plants.factory(engine)({k: v for k, v in context().items() if k != "urdf"})
    with pytest.raises(ValueError, match="tool frame `flange`"):
        make(engine, tool_frame="flange")
    plant = make(engine)
    with pytest.raises(ValueError, match="tau must be 6 finite values"):
        plant.step(np.zeros(5))
    with pytest.raises(ValueError, match="payload mass"):
        plant.set_payload(-1.0, ZERO[:3], np.zeros((3, 3)))


def test_the_registry_names_every_plant_and_the_extra_to_install(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    with pytest.raises(ValueError, match=r"unknown plant 'ode'; plants: \['mujoco', 'pybullet'\]"):
        plants.factory("ode")
    for engine in ENGINES:
        monkeypatch.setitem(sys.modules, engine, None)  # the engine is not installed
        monkeypatch.delitem(sys.modules, f"idlearn.plants.{engine}", raising=False)
        with pytest.raises(ImportError, match=rf"pip install idlearn\[{engine}\]"):
            plants.factory(engine)
    monkeypatch.undo()
    for engine in ENGINES:
        importlib.import_module(f"idlearn.plants.{engine}")


# ---------------------------------------------------------------------------------------------
# the closed loop against Rapier


class RapierPlant:
    """idlearn's Rapier plant behind the plants' protocol, built from the door's context: the
    plant's model (inertias and armature as the realism profile draws them), friction,
    damping and friction model; it cannot apply a Stribeck rise."""

    def __init__(self, ctx: Mapping[str, Any]) -> None:
        if ctx["stribeck"] is not None:
            raise ValueError("rapier-in-python cannot apply stribeck friction")
        self.plant = idlearn.Plant(
            ctx["model"],
            dt=ctx["dt"],
            substeps=ctx["substeps"],
            friction=ctx["friction"],
            damping=ctx["damping"],
            friction_model=ctx["friction_model"],
        )

    def reset(self, q: np.ndarray, qd: np.ndarray) -> None:
        self.plant.reset(q, qd)

    def set_payload(self, mass: float, com: np.ndarray, inertia: np.ndarray) -> None:
        self.plant.set_payload(mass, com, inertia)

    def step(self, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        state = self.plant.step(tau)
        return state.q, state.qd


def plant_effects_profile(tmp_path: Path) -> Path:
    """The UR5 profile's plant effects but its Stribeck rise: inertia draws, armature, viscous
    friction; exact sensors and drives."""
    text = (ASSETS / "realism" / "ur5.toml").read_text()
    plant = text.split("[plant]")[1].split("[sensors]")[0]
    kept = [line for line in plant.splitlines() if not line.startswith("stribeck")]
    path = tmp_path / "plant.toml"
    path.write_text('name = "plant-effects"\n[plant]\n' + "\n".join(kept) + "\n")
    return path


@pytest.mark.parametrize(
    "case, controller, realism",
    [
        (5, "learned", None),
        (4, "backstepping", None),
        (2, "observer", "ur5:sensors"),
        (2, "learned", "ur5:actuators"),
        (3, "learned", "plant-effects"),
    ],
)
def test_a_python_rapier_behind_the_door_is_the_built_in_plant_bit_for_bit(
    tmp_path: Path, case: int, controller: str, realism: str | None
) -> None:
    # payload events (case 5), friction and damping (cases 3-4), a profile's sensors, drives
    # and plant draws all reach a plant through the door as they reach Rapier's own
    profile = str(plant_effects_profile(tmp_path)) if realism == "plant-effects" else realism
    built_in = idlearn.run_case(case, controller, seed=1, trajectory=2, realism=profile)
    door = idlearn.run_case(
        case,
        controller,
        seed=1,
        trajectory=2,
        realism=profile,
        plant=("rapier-in-python", RapierPlant),
    )
    for signal in ("q", "qd", "qdd", "tau_applied", "tau_command", "payload_mass"):
        np.testing.assert_array_equal(getattr(door, signal), getattr(built_in, signal), signal)
    assert door.saturated_steps == built_in.saturated_steps
    # the door places the tool by forward kinematics, Rapier by its link poses: one rounding
    np.testing.assert_allclose(door.p_actual, built_in.p_actual, rtol=0, atol=1e-14)
    assert door.rms_tool_error == pytest.approx(built_in.rms_tool_error, rel=1e-12, abs=1e-15)


def test_an_effect_the_engine_cannot_apply_is_refused_by_name() -> None:
    with pytest.raises(idlearn.InputError, match=r"rapier-in-python.*stribeck"):
        idlearn.run_case(2, "backstepping", realism="ur5", plant=("rapier-in-python", RapierPlant))
    with pytest.raises(idlearn.InputError, match="pybullet cannot apply armature"):
        idlearn.run_case(2, "backstepping", realism="ur5:plant", plant="pybullet")


CASES = [1, 2, 3, 4, 5]
CONTROLLERS = ["backstepping", "learned"]


@pytest.fixture(scope="module")
def rapier_runs() -> dict[tuple[int, str], float]:
    return {(c, k): idlearn.run_case(c, k).rms_tool_error for c in CASES for k in CONTROLLERS}


#: Relative |RMS error − Rapier's| allowed, per engine and controller. Both engines integrate to
#: first order in the substep, as Rapier does, and agree with the exact step as closely
#: (test_a_moving_step_...); their one-step accelerations differ from Rapier's by about 1e-3
#: relative, so backstepping, whose error is the plant's response to its feedback, agrees to
#: that order (measured: MuJoCo ≤ 3.6e-3, PyBullet ≤ 6.3e-3, the largest in case 1 whose error
#: is 11 µm). PyBullet's damping is implicit over the whole period (Rapier's and MuJoCo's in each
#: substep), which on wrist 3 (b·dt/M = 10.8) changes the damped response by O(1/substeps): the
#: learned controller, whose errors are 5-140 µm and trains on the measured accelerations,
#: then differs most (measured: ≤ 5.2e-2 in case 5; MuJoCo ≤ 1.6e-4).
PARITY = {
    ("mujoco", "backstepping"): 1e-2,
    ("mujoco", "learned"): 1e-3,
    ("pybullet", "backstepping"): 2e-2,
    ("pybullet", "learned"): 1e-1,
}


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("controller", CONTROLLERS)
def test_the_closed_loop_through_the_door_reproduces_rapiers(
    engine: str, controller: str, rapier_runs: dict[tuple[int, str], float]
) -> None:
    differences = {}
    for case in CASES:
        ours = idlearn.run_case(case, controller, plant=engine).rms_tool_error
        reference = rapier_runs[case, controller]
        differences[case] = abs(ours - reference) / reference
    assert max(differences.values()) < PARITY[engine, controller], differences


class BadPlant(RapierPlant):
    """Rapier behind the door, but its step ``fault`` from step 3 on: a wrong shape, a NaN, an
    exception."""

    fault = "shape"

    def __init__(self, ctx: Mapping[str, Any]) -> None:
        super().__init__(ctx)
        self.steps = 0

    def step(self, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        q, qd = super().step(tau)
        self.steps += 1
        if self.steps > 3 and self.fault == "shape":
            return q[:5], qd
        if self.steps > 3 and self.fault == "nan":
            q = q.copy()
            q[1] = np.nan
        if self.steps > 3 and self.fault == "raise":
            raise RuntimeError("the solver gave up")
        return q, qd


class NanPlant(BadPlant):
    fault = "nan"


class RaisingPlant(BadPlant):
    fault = "raise"


def test_a_plant_that_fails_a_step_fails_its_runs_only() -> None:
    # the controllers' rows on the other plants' runs are untouched, and each failure names
    # the engine, the step and what it did
    plain = idlearn.bench(cases=[2], controllers=["backstepping"], trajectories=2)
    for make, says in [
        (BadPlant, "step()'s q has shape (5,)"),
        (NanPlant, "step()'s q[1] = NaN is not finite"),
        (RaisingPlant, "RuntimeError: the solver gave up"),
    ]:
        report = idlearn.bench(
            cases=[2], controllers=["backstepping"], trajectories=2, plant=("bad", make)
        )
        assert [r["status"] for r in report.runs] == ["failed", "failed"], report.runs
        for run in report.runs:
            assert "engine `bad` failed at step 3" in run["error"], run["error"]
            assert says in run["error"], run["error"]
        assert report.summary["plant"] == "bad"
    assert "plant" not in plain.summary
    with pytest.raises(idlearn.SimError, match="engine `bad` failed at step 3"):
        idlearn.run_case(2, "backstepping", plant=("bad", NanPlant))


def test_unknown_plants_options_and_missing_engines_name_what_there_is(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    with pytest.raises(
        idlearn.InputError, match=r"unknown plant `bullet` .*rapier, pybullet, mujoco"
    ):
        idlearn.run_case(1, "backstepping", plant="bullet")
    with pytest.raises(idlearn.InputError, match=r"valid: .*loading"):
        idlearn.run_case(1, "backstepping", plant="pybullet", plant_options={"inertias": "file"})
    with pytest.raises(idlearn.InputError, match="plant_options without a plant"):
        idlearn.run_case(1, "backstepping", plant_options={"loading": "default"})
    with pytest.raises(idlearn.InputError, match="takes no plant_options"):
        idlearn.run_case(1, "backstepping", plant="rapier", plant_options={"loading": "default"})
    with pytest.raises(idlearn.InputError, match="plant must be"):
        idlearn.run_case(1, "backstepping", plant=3)

    def missing(name: str) -> Any:
        raise ImportError(f"the {name} plant needs its engine: pip install idlearn[{name}]")

    monkeypatch.setattr(plants, "factory", missing)
    with pytest.raises(idlearn.InputError, match=r"pip install idlearn\[mujoco\]"):
        idlearn.run_case(1, "backstepping", plant="mujoco")
    # rapier is no engine of idlearn.plants: it needs no factory
    assert idlearn.run_case(1, "backstepping", plant="rapier").rms_tool_error > 0


def test_pybullets_output_is_silenced_on_overlapping_threads_and_then_restored() -> None:
    # A benchmark builds its PyBullet plants on several workers at once: the silenced blocks
    # overlap, and the last one out must give the process its own output back.
    import subprocess

    script = (
        "import idlearn\n"
        "idlearn.bench(plant='pybullet', cases=[1], controllers=['backstepping'],"
        " trajectories=6, threads=2)\n"
        "print('output after the benchmark', flush=True)\n"
        "import os; os.write(2, b'error output after the benchmark')\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=300, check=True
    )
    assert "output after the benchmark" in done.stdout
    assert "error output after the benchmark" in done.stderr
    assert "build time" not in done.stdout + done.stderr


def test_overlapping_quiet_blocks_restore_the_descriptors_once_the_last_ends() -> None:
    import os
    import threading

    from idlearn.plants import pybullet as pybullet_plant

    before = os.fstat(1)
    inside = threading.Barrier(2)
    leave_first = threading.Event()

    def first() -> None:
        with pybullet_plant._quiet():
            inside.wait()
            leave_first.wait()

    worker = threading.Thread(target=first)
    worker.start()
    with pybullet_plant._quiet():
        inside.wait()
        leave_first.set()
        worker.join()
        # the first block has ended, this one has not: still silenced
        assert os.path.samestat(os.fstat(1), os.stat(os.devnull))
    assert os.path.samestat(os.fstat(1), before)
