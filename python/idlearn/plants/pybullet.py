"""PyBullet as a plant: the robot's URDF loaded into a Featherstone multibody (``btMultiBody``)
in its own DIRECT physics client, driven by joint torques, with joint friction made as the
paper made it, by each joint's velocity motor at target speed 0.

Every choice PyBullet makes when it loads an arm is an option with two values: ``exact``, with
which PyBullet is the multibody idlearn's Rapier plant is (``loading = "exact"``, the default),
and PyBullet's own ``default``, as a user who loads the URDF meets it (``loading =
"default"``). An option given by name overrides ``loading``'s value:

{options}

Measured on the UR5 (engines.md and ``python/tests/test_plants.py``): with the exact values,
one step from rest at one substep is the articulated-body acceleration to 1e-13, and a moving
one-step acceleration is within 3e-2 / 7e-3 (median relative) of the exact step at 1 / 4
substeps, as Rapier's first-order integrator is. PyBullet's default velocity motor holds
1 N·m·s per substep (308 N·m over the paper's period): with ``velocity_motors = "on"`` an arm
whose torques stay within the UR5's effort limits does not move. Joint damping
(``jointDamping``) acts once per step, explicitly. PyBullet cannot add rotor inertia to a
joint: a context with armature is refused.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys
import tempfile
import threading
from collections.abc import Iterator, Mapping
from typing import Any

import numpy as np
import numpy.typing as npt

from . import _urdf
from ._setup import (
    Option,
    joint_vector,
    options_doc,
    payload_inertial,
    read_context,
    resolve_options,
)


class _Silencer:
    """The process's standard output and error (file descriptors 1 and 2, where PyBullet's C++
    side prints its build time and its loader's warnings) sent to /dev/null while any thread is
    in a ``_quiet()`` block: the first block in saves and redirects them, the last one out
    restores them, so that blocks that overlap on several threads (a benchmark builds its
    plants on its workers) never restore a redirected copy."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._depth = 0
        self._saved: list[int] = []

    @contextlib.contextmanager
    def __call__(self) -> Iterator[None]:
        with self._lock:
            if self._depth == 0:
                sys.stdout.flush()
                sys.stderr.flush()
                self._saved = [os.dup(1), os.dup(2)]
                devnull = os.open(os.devnull, os.O_WRONLY)
                os.dup2(devnull, 1)
                os.dup2(devnull, 2)
                os.close(devnull)
            self._depth += 1
        try:
            yield
        finally:
            with self._lock:
                self._depth -= 1
                if self._depth == 0:
                    # C's stdio holds what the blocks printed until it is flushed: flush it
                    # into /dev/null
                    ctypes.CDLL(None).fflush(None)
                    for fd, copy in zip((1, 2), self._saved, strict=True):
                        os.dup2(copy, fd)
                        os.close(copy)


_quiet = _Silencer()


try:
    with _quiet():  # PyBullet prints its build time when imported
        import pybullet
except ImportError as error:  # pragma: no cover - the extra is installed by the test command
    raise ImportError("the pybullet plant needs PyBullet: pip install idlearn[pybullet]") from error


_F64 = npt.NDArray[np.float64]

#: PyBullet's choices: the exact value, PyBullet's default, what each does.
OPTIONS: dict[str, Option] = {
    "inertia": Option(
        "file",
        "shapes",
        "link inertias from the URDF (flag URDF_USE_INERTIA_FROM_FILE), or recomputed from the "
        "collision shapes (a link without one gets a 2 mm box's: almost a point mass)",
        ("file", "shapes"),
    ),
    "empty_links": Option(
        "negligible",
        "unit",
        "a link without <inertial> attached rigidly to a moving link (the UR5's tool0) is "
        "massless, or PyBullet's 1 kg with unit inertia",
        ("negligible", "unit"),
    ),
    "link_damping": Option(
        0.0,
        0.04,
        "every link's linear and angular damping (PyBullet's velocity damping, 1/s)",
    ),
    "velocity_motors": Option(
        "off",
        "on",
        "each joint's default velocity motor (target 0, 1 N·m·s per substep) off, or left on "
        "where no friction sets its force",
        ("off", "on"),
    ),
    "max_joint_velocity": Option(
        float("inf"),
        100.0,
        "the speed (rad/s) at which PyBullet clamps each joint",
    ),
    "substeps": Option(
        None,
        1,
        "numSubSteps per control period: the context's (None), or PyBullet's one",
    ),
    "motor_force": Option(
        "per_step",
        "per_substep",
        "the friction motor's force divided by the substeps (a motor's force acts once per "
        "substep, so undivided it is multiplied by them), or set as is",
        ("per_step", "per_substep"),
    ),
    "joint_limits": Option(
        "none",
        "urdf",
        "the URDF's position limits off (Rapier's plant has none), or enforced",
        ("none", "urdf"),
    ),
    "joint_damping": Option(
        "implicit",
        "pybullet",
        "viscous joint damping as the torque −B·qd⁺ of a linearly implicit step over the "
        "period (qd⁺ from PyBullet's own mass matrix and bias forces), or as PyBullet's "
        "jointDamping, explicit and once per step: unstable where b·dt > 2·M_ii, as on the "
        "UR5's wrist 3 at case 4's 0.5 N·m·s/rad",
        ("implicit", "pybullet"),
    ),
}

__doc__ = (__doc__ or "").format(options=options_doc(OPTIONS))

#: A speed bound that never binds, for ``max_joint_velocity = inf`` (PyBullet takes no inf).
_UNBOUNDED_SPEED = 1e30


class PyBulletPlant:
    """One arm in one PyBullet DIRECT client; see the module's documentation."""

    def __init__(self, context: Mapping[str, Any]) -> None:
        setup = read_context(context)
        self._setup = setup
        self._options = resolve_options("pybullet", setup.options, OPTIONS)
        if np.any(setup.armature > 0):
            raise ValueError("pybullet cannot apply armature")
        substeps = self._options["substeps"]
        if substeps is None:
            substeps = setup.substeps
        if isinstance(substeps, bool) or not isinstance(substeps, int) or substeps < 1:
            raise ValueError(f"pybullet option substeps = {substeps!r}: an integer >= 1 expected")
        self._substeps: int = substeps
        self._robot = _urdf.rewrite(
            setup.urdf,
            setup.joint_names,
            setup.bodies,
            setup.tool_frame,
            setup.locked,
            keep_primitive_collisions=self._options["inertia"] == "shapes",
            empty_links=self._options["empty_links"],
        )
        if self._options["joint_limits"] == "none":
            for name in setup.joint_names:
                limit = self._robot.joints[name].find("limit")
                if limit is not None:  # PyBullet makes no limit constraint where lower > upper
                    limit.set("lower", "1")
                    limit.set("upper", "-1")
        nq = setup.nq
        self._q: _F64 = np.zeros(nq)
        self._qd: _F64 = np.zeros(nq)
        self._dir = tempfile.TemporaryDirectory(prefix="idlearn-pybullet-")
        with _quiet():  # PyBullet prints its build time on a first connection
            self._client: int = pybullet.connect(pybullet.DIRECT)
        # PyBullet caches a file it loaded by its name, and the arm is reloaded from one name
        pybullet.setPhysicsEngineParameter(enableFileCaching=0, physicsClientId=self._client)
        self._body = -1
        self._load()

    @property
    def client(self) -> int:
        """The PyBullet physics client id (for inspection)."""
        return self._client

    @property
    def body(self) -> int:
        """The arm's PyBullet body id (for inspection)."""
        return self._body

    @property
    def joint_indices(self) -> list[int]:
        """PyBullet's joint index of each controlled joint, in the context's order."""
        return list(self._joints)

    @property
    def substeps(self) -> int:
        return self._substeps

    def _load(self) -> None:
        """(Re)builds the world from the current URDF text and puts the arm at ``(q, qd)``."""
        client = self._client
        setup = self._setup
        # resetSimulation also resets gravity, the time step and the substeps to PyBullet's
        # defaults (0, 1/240 s, 0), so they are set after it
        pybullet.resetSimulation(physicsClientId=client)
        path = os.path.join(self._dir.name, "robot.urdf")
        with open(path, "w", encoding="utf-8") as file:
            file.write(self._robot.text())
        flags = pybullet.URDF_USE_INERTIA_FROM_FILE if self._options["inertia"] == "file" else 0
        with _quiet():
            # the loader prints a warning per link without <inertial> (the default loading's
            # 1 kg unit-inertia tool0) on the process's standard output
            self._body = pybullet.loadURDF(
                path, useFixedBase=True, flags=flags, physicsClientId=client
            )
        pybullet.setGravity(*setup.gravity, physicsClientId=client)
        pybullet.setTimeStep(setup.dt, physicsClientId=client)
        pybullet.setPhysicsEngineParameter(numSubSteps=self._substeps, physicsClientId=client)
        by_name = {}
        for j in range(pybullet.getNumJoints(self._body, physicsClientId=client)):
            info = pybullet.getJointInfo(self._body, j, physicsClientId=client)
            by_name[info[1].decode()] = j
        self._joints = [by_name[name] for name in setup.joint_names]
        # PyBullet's dynamics functions take the movable joints in their index order
        self._dof_order = np.argsort(self._joints)
        self._implicit_damping = self._options["joint_damping"] == "implicit" and bool(
            np.any(setup.damping > 0)
        )
        speed = self._options["max_joint_velocity"]
        damping = float(self._options["link_damping"])
        for link in [-1, *by_name.values()]:
            pybullet.changeDynamics(
                self._body,
                link,
                linearDamping=damping,
                angularDamping=damping,
                physicsClientId=client,
            )
        joint_damping = (
            setup.damping if self._options["joint_damping"] == "pybullet" else 0 * setup.damping
        )
        for j, b in zip(self._joints, joint_damping, strict=True):
            # one call each: changeDynamics drops jointDamping when maxJointVelocity comes with it
            pybullet.changeDynamics(self._body, j, jointDamping=float(b), physicsClientId=client)
            pybullet.changeDynamics(
                self._body,
                j,
                maxJointVelocity=_UNBOUNDED_SPEED if np.isinf(speed) else float(speed),
                physicsClientId=client,
            )
        # joints whose motor carries friction; with velocity_motors "on" the others keep the
        # motor PyBullet loaded
        if self._options["velocity_motors"] == "off" or setup.varying_friction:
            self._motors = list(range(setup.nq))
        else:
            self._motors = [i for i in range(setup.nq) if setup.friction[i] > 0]
        self._set_motors(setup.friction)
        for j, q_i, qd_i in zip(self._joints, self._q, self._qd, strict=True):
            pybullet.resetJointState(self._body, j, q_i, qd_i, physicsClientId=client)

    def _set_motors(self, bound: _F64) -> None:
        """Each friction joint's velocity motor at target speed 0 with maximum force ``bound``
        (per step: a motor's force acts in each substep)."""
        if not self._motors:
            return
        divisor = self._substeps if self._options["motor_force"] == "per_step" else 1
        pybullet.setJointMotorControlArray(
            self._body,
            [self._joints[i] for i in self._motors],
            pybullet.VELOCITY_CONTROL,
            targetVelocities=[0.0] * len(self._motors),
            forces=[float(bound[i]) / divisor for i in self._motors],
            physicsClientId=self._client,
        )

    def reset(self, q: npt.ArrayLike, qd: npt.ArrayLike) -> None:
        """Puts the arm at ``(q, qd)``."""
        self._q = joint_vector(q, "q", self._setup.nq).copy()
        self._qd = joint_vector(qd, "qd", self._setup.nq).copy()
        for j, q_i, qd_i in zip(self._joints, self._q, self._qd, strict=True):
            pybullet.resetJointState(self._body, j, q_i, qd_i, physicsClientId=self._client)

    def set_payload(self, mass: float, com: npt.ArrayLike, inertia: npt.ArrayLike) -> None:
        """A rigid payload fixed to the tool frame (com and inertia about it in the tool frame),
        replacing the previous one; mass 0 removes it. PyBullet cannot move a link's centre of
        mass once loaded, so the arm is reloaded with the payload link's new inertial and put
        back at its state."""
        _urdf.set_payload_inertial(self._robot, payload_inertial(mass, com, inertia))
        self._load()

    def step(self, tau: npt.ArrayLike) -> tuple[_F64, _F64]:
        """Holds ``tau`` over one control period; the state after it."""
        tau = joint_vector(tau, "tau", self._setup.nq)
        client = self._client
        if self._setup.varying_friction:
            self._set_motors(self._setup.friction_bound(tau, self._qd))
        if self._implicit_damping:
            tau = tau - self._setup.damping * self._damped_speed(tau)
        pybullet.setJointMotorControlArray(
            self._body,
            self._joints,
            pybullet.TORQUE_CONTROL,
            forces=[float(t) for t in tau],
            physicsClientId=client,
        )
        pybullet.stepSimulation(physicsClientId=client)
        states = pybullet.getJointStates(self._body, self._joints, physicsClientId=client)
        self._q = np.array([s[0] for s in states], dtype=np.float64)
        self._qd = np.array([s[1] for s in states], dtype=np.float64)
        return self._q.copy(), self._qd.copy()

    def _damped_speed(self, tau: _F64) -> _F64:
        """``qd⁺`` of the linearly implicit step ``(M + dt·B)·qd⁺ = M·qd + dt·(tau − h(q, qd))``
        (``h`` PyBullet's bias: Coriolis, centrifugal, gravity), in the context's order."""
        order = self._dof_order
        q = [float(v) for v in self._q[order]]
        qd = [float(v) for v in self._qd[order]]
        client = self._client
        mass = np.array(pybullet.calculateMassMatrix(self._body, q, physicsClientId=client))
        bias = np.array(
            pybullet.calculateInverseDynamics(
                self._body, q, qd, [0.0] * len(q), physicsClientId=client
            )
        )
        dt = self._setup.dt
        lhs = mass + dt * np.diag(self._setup.damping[order])
        rhs = mass @ self._qd[order] + dt * (tau[order] - bias)
        qd_next = np.empty(self._setup.nq)
        qd_next[order] = np.linalg.solve(lhs, rhs)
        return qd_next

    def close(self) -> None:
        """Disconnects the physics client (the plant is unusable after)."""
        if self._client >= 0:
            pybullet.disconnect(physicsClientId=self._client)
            self._client = -1
            self._dir.cleanup()

    def __del__(self) -> None:
        # at interpreter shutdown pybullet's module may be gone before the plant
        if getattr(self, "_client", -1) >= 0 and pybullet.isConnected(self._client):
            self.close()


make = PyBulletPlant
