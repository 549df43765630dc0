"""MuJoCo as a plant: the robot's URDF compiled by MuJoCo itself (``MjModel.from_xml_string``),
driven by joint torques (``qfrc_applied``), with joint friction as ``frictionloss``, viscous
damping as ``damping`` and rotor inertia as ``armature``.

The URDF is rewritten by code (``idlearn.plants._urdf``: visuals and collisions out, the
plant's bodies in, a payload link on the tool frame) and given a ``<mujoco><compiler
fusestatic="false"/></mujoco>`` element: MuJoCo otherwise fuses the bodies attached by fixed
joints into their parents, and the tool frame the payload hangs on would be gone. The payload
is that link's body: its mass, centre of mass and inertia are written into the compiled model
at run time, and ``mj_setConst`` recomputes what the compiler derived from them, the body's
``body_sameframe`` flag included (MuJoCo's kinematics trust it, and with the compiled flag
would keep the centre of mass on the body frame).

The integrator is MuJoCo's semi-implicit Euler (``mjINT_EULER``, joint damping implicit), at
``timestep = dt / substeps``: the method of idlearn's Rapier plant, whose one-step error is
first order in the substep. Measured on the UR5 from random moving states (|qd| <= 1.5 rad/s):
the one-step acceleration is within 3.1e-2 / 7.8e-3 / 3.9e-3 (median relative) of the exact
step at 1 / 4 / 8 substeps, against Rapier's 2.9e-2 / 7.2e-3 / 3.6e-3; ``implicit`` is within
2.7e-2 / 6.7e-3 / 3.4e-3, and ``rk4`` within 2e-11 at 4 substeps, far more accurate than the
plant it is compared with.

Options (``loading = "exact"``, the default, or ``"default"``, MuJoCo's own; one given by name
overrides it):

{options}

MuJoCo's friction loss is a soft constraint: with its default impedance a UR5 joint held below
its friction torque creeps at about 1e-4 rad/s and slides 0.4 % fast; the hardest it allows
(``solref = (2·timestep, 1)``, ``solimp`` 0.9999) creeps at about 1e-8 rad/s at 4 substeps.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Mapping
from typing import Any

import numpy as np
import numpy.typing as npt

try:
    import mujoco
except ImportError as error:  # pragma: no cover - the extra is installed by the test command
    raise ImportError("the mujoco plant needs MuJoCo: pip install idlearn[mujoco]") from error

from . import _urdf
from ._setup import (
    Option,
    joint_vector,
    options_doc,
    payload_inertial,
    read_context,
    resolve_options,
)

_F64 = npt.NDArray[np.float64]

_INTEGRATORS = {
    "euler": mujoco.mjtIntegrator.mjINT_EULER,
    "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
    "rk4": mujoco.mjtIntegrator.mjINT_RK4,
}

#: MuJoCo's choices: the exact value, MuJoCo's default, what each does.
OPTIONS: dict[str, Option] = {
    "integrator": Option(
        "euler",
        "euler",
        "MuJoCo's integrator at timestep dt / substeps",
        tuple(_INTEGRATORS),
    ),
    "friction_constraint": Option(
        "hard",
        "soft",
        "the friction loss constraint's impedance: the hardest MuJoCo allows (solref "
        "(2·timestep, 1), solimp 0.9999), or MuJoCo's default (solref (0.02, 1), solimp 0.9-0.95)",
        ("hard", "soft"),
    ),
    "joint_limits": Option(
        "none",
        "urdf",
        "the URDF's position limits off (Rapier's plant has none), or enforced",
        ("none", "urdf"),
    ),
}

__doc__ = (__doc__ or "").format(options=options_doc(OPTIONS))

#: MuJoCo's largest constraint impedance (mjMAXIMP).
_HARDEST_IMPEDANCE = 0.9999


class MujocoPlant:
    """One arm in one MuJoCo model and data; see the module's documentation."""

    def __init__(self, context: Mapping[str, Any]) -> None:
        setup = read_context(context)
        self._setup = setup
        options = resolve_options("mujoco", setup.options, OPTIONS)
        robot = _urdf.rewrite(
            setup.urdf, setup.joint_names, setup.bodies, setup.tool_frame, setup.locked
        )
        extension = ET.Element("mujoco")
        ET.SubElement(extension, "compiler", fusestatic="false")
        robot.root.insert(0, extension)
        try:
            model = mujoco.MjModel.from_xml_string(robot.text())
        except ValueError as error:
            raise ValueError(f"MuJoCo cannot compile the URDF: {error}") from error
        self.model = model
        self.data = mujoco.MjData(model)
        joints = [model.joint(name) for name in setup.joint_names]
        self._qpos = np.array([int(j.qposadr[0]) for j in joints])
        self._dofs = np.array([int(j.dofadr[0]) for j in joints])
        self._payload = int(model.body(_urdf.PAYLOAD_LINK).id)

        model.opt.timestep = setup.dt / setup.substeps
        model.opt.integrator = _INTEGRATORS[options["integrator"]]
        model.opt.gravity[:] = setup.gravity
        if options["joint_limits"] == "none":
            model.jnt_limited[:] = 0
        model.dof_damping[self._dofs] = setup.damping
        model.dof_armature[self._dofs] = setup.armature
        model.dof_frictionloss[self._dofs] = setup.friction
        if options["friction_constraint"] == "hard":
            model.dof_solref[self._dofs] = [2.0 * model.opt.timestep, 1.0]
            imp = _HARDEST_IMPEDANCE
            model.dof_solimp[self._dofs] = [imp, imp, 0.001, 0.5, 2.0]
        self._substeps = setup.substeps
        mujoco.mj_setConst(model, self.data)
        self.reset(np.zeros(setup.nq), np.zeros(setup.nq))

    def reset(self, q: npt.ArrayLike, qd: npt.ArrayLike) -> None:
        """Puts the arm at ``(q, qd)``, discarding the solver's warm start."""
        q = joint_vector(q, "q", self._setup.nq)
        qd = joint_vector(qd, "qd", self._setup.nq)
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[self._qpos] = q
        self.data.qvel[self._dofs] = qd
        mujoco.mj_forward(self.model, self.data)

    def set_payload(self, mass: float, com: npt.ArrayLike, inertia: npt.ArrayLike) -> None:
        """A rigid payload fixed to the tool frame (com and inertia about it in the tool frame),
        replacing the previous one; mass 0 removes it. The state is kept."""
        payload = payload_inertial(mass, com, inertia)
        moments, axes = _urdf.principal_axes(payload.inertia)
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, axes.reshape(-1))
        body = self._payload
        self.model.body_mass[body] = payload.mass
        self.model.body_ipos[body] = payload.com
        self.model.body_iquat[body] = quat
        self.model.body_inertia[body] = np.maximum(moments, 0.0)
        # mj_setConst runs the model at qpos0 in the data: the state is saved around it
        qpos, qvel = self.data.qpos.copy(), self.data.qvel.copy()
        mujoco.mj_setConst(self.model, self.data)
        self.data.qpos[:] = qpos
        self.data.qvel[:] = qvel
        mujoco.mj_forward(self.model, self.data)

    def step(self, tau: npt.ArrayLike) -> tuple[_F64, _F64]:
        """Holds ``tau`` over one control period (``substeps`` MuJoCo steps); the state after."""
        tau = joint_vector(tau, "tau", self._setup.nq)
        data = self.data
        if self._setup.varying_friction:
            qd = data.qvel[self._dofs]
            self.model.dof_frictionloss[self._dofs] = self._setup.friction_bound(tau, qd)
        data.qfrc_applied[self._dofs] = tau
        for _ in range(self._substeps):
            mujoco.mj_step(self.model, data)
        return (
            np.array(data.qpos[self._qpos], dtype=np.float64),
            np.array(data.qvel[self._dofs], dtype=np.float64),
        )

    def close(self) -> None:
        """Nothing to release (MuJoCo's model and data are freed with the plant)."""


make = MujocoPlant
