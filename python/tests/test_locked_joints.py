"""Locked joints against Pinocchio: the Franka Panda with its hand (``assets/robots/panda``, a
``<mimic>`` finger) loads with the mimic finger locked and a warning naming it, and with both
fingers locked its RNEA, mass matrix and gravity equal those of Pinocchio's
``buildReducedModel`` of the same URDF with the fingers locked at the same positions."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import idlearn

URDF = Path(__file__).resolve().parents[2] / "assets" / "robots" / "panda" / "panda.urdf"
FINGERS = ("panda_finger_joint1", "panda_finger_joint2")
TOL = 1e-10


def test_the_mimic_finger_is_locked_with_a_warning_naming_it() -> None:
    with pytest.warns(UserWarning, match="panda_finger_joint2.*mimics `panda_finger_joint1`"):
        model = idlearn.Model.from_urdf(URDF, tool="panda_hand_tcp")
    assert model.nq == 8
    assert model.locked_joints == [("panda_finger_joint2", 0.0, "panda_finger_joint1")]
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the master locked too: the relation holds, no warning
        locked = idlearn.Model.from_urdf_string(
            URDF.read_text(), "panda_hand_tcp", lock={"panda_finger_joint1": 0.03}
        )
    assert locked.locked_joints == [
        ("panda_finger_joint1", 0.03, None),
        ("panda_finger_joint2", 0.03, "panda_finger_joint1"),
    ]
    with pytest.raises(idlearn.ModelError, match="panda_joint9"):
        idlearn.Model.from_urdf(URDF, tool="panda_hand_tcp", lock={"panda_joint9": 0.0})


@pytest.mark.parametrize("opening", [0.0, 0.03])
def test_the_arm_with_locked_fingers_matches_pinocchios_reduced_model(opening: float) -> None:
    full = pin.buildModelFromUrdf(str(URDF))
    q_lock = pin.neutral(full)
    for name in FINGERS:
        q_lock[full.joints[full.getJointId(name)].idx_q] = opening
    reduced = pin.buildReducedModel(full, [full.getJointId(n) for n in FINGERS], q_lock)
    data = reduced.createData()
    model = idlearn.Model.from_urdf(
        URDF, tool="panda_hand_tcp", lock={"panda_finger_joint1": opening}
    )
    assert model.joint_names == [str(n) for n in reduced.names[1:]]
    rng = np.random.default_rng(11)
    for _ in range(10):
        q, qd, qdd = (rng.uniform(-2, 2, 7) for _ in range(3))
        np.testing.assert_allclose(
            model.rnea(q, qd, qdd), pin.rnea(reduced, data, q, qd, qdd), atol=TOL, rtol=0
        )
        upper = np.triu(pin.crba(reduced, data, q))
        np.testing.assert_allclose(
            model.mass_matrix(q), upper + np.triu(upper, 1).T, atol=TOL, rtol=0
        )
        np.testing.assert_allclose(
            model.gravity(q), pin.computeGeneralizedGravity(reduced, data, q), atol=TOL, rtol=0
        )


def test_a_locked_model_pickles_with_its_locks() -> None:
    import pickle

    model = idlearn.Model.from_urdf(URDF, tool="panda_hand_tcp", lock={"panda_finger_joint1": 0.01})
    back = pickle.loads(pickle.dumps(model))
    assert back.locked_joints == model.locked_joints
    q = np.linspace(-1, 1, 7)
    assert np.array_equal(back.rnea(q, q, q), model.rnea(q, q, q))
