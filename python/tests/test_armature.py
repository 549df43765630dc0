"""Joint armature (reflected rotor inertia) against Pinocchio's `model.armature`.

Pinocchio adds `model.armature` to the mass matrix diagonal in `crba` and uses it in `rnea` and
`aba`, as idlearn's `Model.set_armature` does (Featherstone, RBDA ch. 9; MuJoCo's
`dof_armature`). The algorithms must agree to round-off; the Rapier plant built from a model
with armature must follow a Pinocchio plant (`pin.aba` with the same armature, integrated by
semi-implicit Euler at the same substep) within the two integrators' first-order error.
"""

from __future__ import annotations

import pickle
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import idlearn

URDF = Path(__file__).resolve().parents[2] / "assets" / "ur5" / "ur5.urdf"
TOL = 1e-10
# of the order of the UR5's rotors reflected through gear ratio 101 (kg m²)
ARMATURE = np.array([0.4, 0.4, 0.3, 0.1, 0.1, 0.1])
Q0 = np.array([0.1, -1.2, 1.0, -0.5, 1.4, 0.3])

Step = Callable[[np.ndarray, np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]
Control = Callable[[np.ndarray, np.ndarray], np.ndarray]


@pytest.fixture()
def geared() -> idlearn.Model:
    m = idlearn.Model.ur5()
    m.set_armature(ARMATURE)
    return m


def pinocchio_model(armature: np.ndarray = ARMATURE) -> tuple[pin.Model, pin.Data]:
    m = pin.buildModelFromUrdf(str(URDF))
    m.armature[:] = armature
    return m, m.createData()


def states(n: int = 8, seed: int = 11) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(seed)
    return [
        (rng.uniform(-np.pi, np.pi, 6), rng.uniform(-2, 2, 6), rng.uniform(-5, 5, 6))
        for _ in range(n)
    ]


def test_a_model_has_zero_armature_until_one_is_set(geared: idlearn.Model) -> None:
    np.testing.assert_array_equal(idlearn.Model.ur5().armature, np.zeros(6))
    np.testing.assert_array_equal(geared.armature, ARMATURE)
    np.testing.assert_array_equal(pickle.loads(pickle.dumps(geared)).armature, ARMATURE)


def test_mass_matrix_rnea_and_forward_dynamics_match_pinocchio(geared: idlearn.Model) -> None:
    pm, pd = pinocchio_model()
    for q, qd, qdd in states():
        m_pin = pin.crba(pm, pd, q)
        m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T
        np.testing.assert_allclose(geared.mass_matrix(q), m_pin, rtol=0, atol=TOL)
        tau = geared.rnea(q, qd, qdd)
        np.testing.assert_allclose(tau, pin.rnea(pm, pd, q, qd, qdd), rtol=0, atol=TOL)
        np.testing.assert_allclose(
            geared.forward_dynamics(q, qd, tau), pin.aba(pm, pd, q, qd, tau), rtol=0, atol=TOL
        )


def test_set_armature_refuses_bad_values_with_value_error(geared: idlearn.Model) -> None:
    for bad in ([0.1] * 5, [0.1, 0.1, np.nan, 0.1, 0.1, 0.1], [0.1, 0.1, 0.1, -0.1, 0.1, 0.1]):
        with pytest.raises(ValueError):
            geared.set_armature(np.array(bad))
    np.testing.assert_array_equal(geared.armature, ARMATURE)


def closed_loop(step: Step, q0: np.ndarray, control: Control, steps: int) -> np.ndarray:
    """`q` after each control step of `step(q, qd, tau) -> (q, qd)` under `control(q, qd)`."""
    q, qd, out = q0.copy(), np.zeros(6), []
    for _ in range(steps):
        q, qd = step(q, qd, control(q, qd))
        out.append(q.copy())
    return np.array(out)


def pinocchio_plant(armature: np.ndarray, substeps: int) -> Step:
    """Semi-implicit Euler on `pin.aba` with `substeps` substeps per control step."""
    pm, pd = pinocchio_model(armature)
    h = idlearn.PAPER_DT / substeps

    def step(q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        for _ in range(substeps):
            qd = qd + h * pin.aba(pm, pd, q, qd, tau)
            q = q + h * qd
        return q, qd

    return step


def rapier_plant(model: idlearn.Model, substeps: int) -> Step:
    plant = idlearn.Plant(model, substeps=substeps, friction=np.zeros(6), damping=np.zeros(6))
    plant.reset(Q0)

    def step(q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        s = plant.step(tau)
        return s.q, s.qd

    return step


def test_rapier_plant_with_armature_follows_a_pinocchio_plant(geared: idlearn.Model) -> None:
    # PD about a target 0.3 rad away with gravity compensation, gains scaled by the plain arm's
    # mass-matrix diagonal (stable for both arms), for 0.5 s: the armature slows every joint
    plain = idlearn.Model.ur5()
    gain = np.diag(plain.mass_matrix(Q0))
    target = Q0 + 0.3

    def control(q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        return geared.gravity(q) + gain * (100.0 * (target - q) - 20.0 * qd)

    steps = round(0.5 / idlearn.PAPER_DT)
    gaps = {}
    for substeps in (4, 16):
        rapier = closed_loop(rapier_plant(geared, substeps), Q0, control, steps)
        ref = closed_loop(pinocchio_plant(ARMATURE, substeps), Q0, control, steps)
        half = closed_loop(pinocchio_plant(ARMATURE, 2 * substeps), Q0, control, steps)
        gap = np.abs(rapier - ref).max()
        # Both are first-order integrators of one ODE, each O(h) from the exact motion, h the
        # substep; |ref - half| estimates the reference's own error at h (about half of it).
        # Measured: the gap is about 0.45 of that estimate at 4 and at 16 substeps.
        own_error = np.abs(ref - half).max()
        assert gap < own_error, (substeps, gap, own_error)
        gaps[substeps] = gap
    # first order: four times the substeps, about a quarter of the gap
    assert gaps[16] < gaps[4] / 3, gaps
    # and the armature matters far beyond that: without it the arm moves otherwise
    no_armature = closed_loop(pinocchio_plant(np.zeros(6), 16), Q0, control, steps)
    rapier = closed_loop(rapier_plant(geared, 16), Q0, control, steps)
    assert np.abs(rapier - no_armature).max() > 100 * gaps[16]
