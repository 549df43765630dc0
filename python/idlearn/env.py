"""Gymnasium environment: track the paper's random quintic trajectories with joint torques.

``import idlearn.env`` registers ``idlearn/UR5Tracking-v0``::

    import gymnasium as gym
    import idlearn.env  # noqa: F401  (registers the id)

    env = gym.make("idlearn/UR5Tracking-v0", case=2)
    obs, info = env.reset(seed=0)

Each episode is one trajectory of a Table II case (payload, its changes, friction and damping
come from the case), drawn by :func:`idlearn.sample_trajectory` from a seed taken from the
environment's seeded generator, so ``reset(seed=s)`` replays the same trajectory.

Action: joint torques (N·m), a ``Box`` bounded by the URDF effort limits (the plant clamps too).

Observation (float64, 33 values): ``q`` (6), ``qd`` (6), the desired ``q_d``, ``qd_d``,
``qdd_d`` (6 each) at the current time, and the tool position error ``p_d − p`` (3, m) in the
world frame.

Reward: ``−‖p_d − p‖`` (m) after the step. An episode is truncated after the trajectory's 1540
steps; it terminates early, with reward ``−divergence_penalty``, if the plant diverges.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import numpy.typing as npt
from gymnasium import spaces

from . import _native

ENV_ID = "idlearn/UR5Tracking-v0"

_F64 = npt.NDArray[np.float64]


class UR5TrackingEnv(gym.Env[_F64, _F64]):
    """The UR5 plant following a random quintic of a Table II case under torque control."""

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(
        self,
        case: int | str = 1,
        substeps: int = 4,
        divergence_penalty: float = 10.0,
    ) -> None:
        self.case_info = _native.case(case)
        self._case = case
        self.model = _native.Model.ur5()
        self.plant = _native.Plant(
            self.model,
            substeps=substeps,
            friction=self.case_info["friction"],
            damping=self.case_info["damping"],
        )
        self.divergence_penalty = float(divergence_penalty)
        nq = self.model.nq
        effort = self.model.effort_limits
        self.action_space = spaces.Box(low=-effort, high=effort, dtype=np.float64)
        self.observation_space = spaces.Box(
            low=-np.inf, high=np.inf, shape=(5 * nq + 3,), dtype=np.float64
        )
        self.trajectory: _native.Quintic | None = None
        self._events = {step: p for step, p in self.case_info["events"]}
        self._step = 0
        self._obs = np.zeros(5 * nq + 3)
        self._error = np.zeros(3)

    def _set_payload(self, payload: _native._PayloadSpec) -> None:
        self.plant.set_payload(
            payload["mass"], payload["com_in_tool"], np.diag(payload["inertia_diagonal"])
        )

    def _observe(self, state: _native.State) -> _F64:
        assert self.trajectory is not None
        q_d, qd_d, qdd_d = self.trajectory.sample(state.time)
        p_d = self.model.fk(q_d)[:3, 3]
        self._error = p_d - state.tool_position
        self._obs = np.concatenate([state.q, state.qd, q_d, qd_d, qdd_d, self._error])
        return self._obs

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[_F64, dict[str, Any]]:
        super().reset(seed=seed)
        trajectory_seed = int(self.np_random.integers(0, 2**63 - 1))
        self.trajectory = _native.sample_trajectory(seed=trajectory_seed, case=self._case)
        self._set_payload(self.case_info["payload"])
        state = self.plant.reset(self.trajectory.start)
        self._step = 0
        obs = self._observe(state)
        return obs.copy(), {"trajectory_seed": trajectory_seed, "time": state.time}

    def step(
        self, action: _F64
    ) -> tuple[_F64, float, bool, bool, dict[str, Any]]:
        assert self.trajectory is not None, "call reset() before step()"
        if self._step in self._events and self._step > 0:
            self._set_payload(self._events[self._step])
        try:
            state = self.plant.step(np.asarray(action, dtype=np.float64))
        except _native.DivergenceError as err:
            info = {"diverged": str(err), "time": self.plant.state.time}
            return self._obs.copy(), -self.divergence_penalty, True, False, info
        self._step += 1
        obs = self._observe(state)
        reward = -float(np.linalg.norm(self._error))
        truncated = self._step >= self.trajectory.steps
        info = {"time": state.time, "saturated": state.saturated}
        return obs.copy(), reward, False, truncated, info


def register() -> None:
    """Registers :data:`ENV_ID` with Gymnasium (idempotent)."""
    if ENV_ID not in gym.registry:
        gym.register(id=ENV_ID, entry_point="idlearn.env:UR5TrackingEnv")


register()
