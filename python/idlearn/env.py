"""Gymnasium environment: track the paper's random quintic trajectories with joint torques.

The id is registered when this module is imported, the Gymnasium 1.x convention (Gymnasium
no longer loads entry-point plugins), so either of::

    import gymnasium as gym
    env = gym.make("idlearn.env:idlearn/UR5Tracking-v0", case=2)   # imports idlearn.env

    import idlearn.env
    gym.register_envs(idlearn.env)
    env = gym.make("idlearn/UR5Tracking-v0", case=2)

Each episode is one trajectory of a Table II case, stepped by :class:`idlearn.Episode`, the
engine of :func:`idlearn.run_case`: the case's payload (and its pick and release), friction and
damping, the desired motion and the tool error are the benchmark's own. The trajectory is drawn
with a seed taken from the environment's seeded generator, so ``reset(seed=s)`` replays it.

Action: joint torques (N·m), a float32 ``Box`` bounded by the URDF effort limits; with
``normalize_actions=True`` a ``Box(-1, 1)`` scaled by those limits, as Gymnasium's MuJoCo
environments do. The plant clamps to the limits either way.

Observation (float32, 33 values): ``q`` (6), ``qd`` (6), the desired ``q_d``, ``qd_d``,
``qdd_d`` (6 each) at the current time, and the tool position error ``p_d − p`` (3, m) in the
world frame. ``q`` and ``qd`` are what a controller may read (:meth:`idlearn.Episode.measured`),
and ``p`` is then the model's forward kinematics of the measured ``q``: with ``realism`` (a
profile as :func:`idlearn.run_case` takes it, e.g. ``"ur5"``) the encoders' readings, otherwise
the plant's state and tool position. The info dict holds the plant's true ``q``, ``qd`` and tool
position ``p_actual`` on every step.

Reward: ``−‖p_d − p‖`` (m) after the step, with the plant's true tool position. An episode is
truncated after the trajectory's 1540 steps; it terminates early, with reward
``−divergence_penalty``, if the plant diverges.

``render_mode="rgb_array"`` draws the arm (its link origins from the model's forward
kinematics), the desired tool path and the tool's desired and actual positions with matplotlib.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import numpy.typing as npt
from gymnasium import spaces

from . import _native

ENV_ID = "idlearn/UR5Tracking-v0"

_F32 = npt.NDArray[np.float32]
_F64 = npt.NDArray[np.float64]


class UR5TrackingEnv(gym.Env[_F32, _F32]):
    """The UR5 plant following a random quintic of a Table II case under torque control."""

    # gymnasium's Env declares `metadata` so, an attribute each subclass replaces
    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 30}  # noqa: RUF012

    def __init__(
        self,
        case: int | str | dict[str, Any] = 1,
        *,
        normalize_actions: bool = False,
        divergence_penalty: float = 10.0,
        render_mode: str | None = None,
        assets: str | Path | None = None,
        realism: str | Path | None = None,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise _native.InputError(
                f"render_mode {render_mode!r} is not one of {self.metadata['render_modes']}"
            )
        self.render_mode = render_mode
        self.case_info = _native.case(case, assets=assets)
        self._case = case
        self._assets = assets
        self._realism = None if realism is None else str(realism)
        # read through sensors: the tool position from the measured angles
        self._measured_tool = self._realism not in (None, "ideal")
        if self._realism is not None:
            # an unknown or malformed profile is the constructor's error, not the first reset's
            _native.Episode(case, assets=assets, realism=self._realism)
        self.model = _native.Model.ur5(assets=assets)
        self.divergence_penalty = float(divergence_penalty)
        self.normalize_actions = bool(normalize_actions)
        nq = self.model.nq
        self._effort = self.model.effort_limits
        if self.normalize_actions:
            self.action_space = spaces.Box(low=-1.0, high=1.0, shape=(nq,), dtype=np.float32)
        else:
            limit = self._effort.astype(np.float32)
            self.action_space = spaces.Box(low=-limit, high=limit, dtype=np.float32)
        self.observation_space = spaces.Box(
            low=-np.inf, high=np.inf, shape=(5 * nq + 3,), dtype=np.float32
        )
        self.episode: _native.Episode | None = None
        self._obs = np.zeros(5 * nq + 3, dtype=np.float32)
        self._path: _F64 | None = None

    @property
    def trajectory(self) -> _native.Quintic | None:
        """The quintic of the current episode."""
        return None if self.episode is None else self.episode.trajectory

    def _observe(self) -> _F32:
        assert self.episode is not None
        read = self.episode.measured()
        q_d, qd_d, qdd_d = self.episode.reference()
        p = self.model.fk(read["q"])[:3, 3] if self._measured_tool else self.episode.p_actual
        error = self.episode.p_desired - p
        self._obs = np.concatenate([read["q"], read["qd"], q_d, qd_d, qdd_d, error]).astype(
            np.float32
        )
        return self._obs

    def _true_state(self) -> dict[str, Any]:
        assert self.episode is not None
        state = self.episode.state
        return {"q": state.q, "qd": state.qd, "p_actual": self.episode.p_actual}

    def torque(self, action: npt.ArrayLike) -> _F64:
        """The joint torques (N·m) an action commands."""
        a = np.asarray(action, dtype=np.float64)
        return a * self._effort if self.normalize_actions else a

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[_F32, dict[str, Any]]:
        super().reset(seed=seed)
        trajectory_seed = int(self.np_random.integers(0, 2**63 - 1))
        self.episode = _native.Episode(
            self._case, seed=trajectory_seed, assets=self._assets, realism=self._realism
        )
        self._path = None
        obs = self._observe()
        info = {"trajectory_seed": trajectory_seed, "time": self.episode.state.time}
        return obs.copy(), info | self._true_state()

    def step(self, action: _F32) -> tuple[_F32, float, bool, bool, dict[str, Any]]:
        if self.episode is None:
            raise _native.SimError("call reset() before step()")
        try:
            state = self.episode.step(self.torque(action))
        except _native.DivergenceError as err:
            info = {"diverged": str(err), "time": self.episode.state.time}
            return self._obs.copy(), -self.divergence_penalty, True, False, info
        obs = self._observe()
        reward = -float(np.linalg.norm(self.episode.p_desired - self.episode.p_actual))
        truncated = self.episode.is_finished
        info = {"time": state.time, "saturated": state.saturated} | self._true_state()
        return obs.copy(), reward, False, truncated, info

    def render(self) -> npt.NDArray[np.uint8] | None:
        """An RGB image of the arm, ``(480, 480, 3)`` uint8, when ``render_mode="rgb_array"``."""
        if self.render_mode != "rgb_array" or self.episode is None:
            return None
        from .render import render_arm

        if self._path is None:
            _, q_path, _, _ = self.episode.trajectory.samples()
            self._path = np.array([self.model.fk(q)[:3, 3] for q in q_path[::20]])
        return render_arm(
            self.model.body_poses(self.episode.state.q)[:, :3, 3],
            self._path,
            self.episode.p_desired,
            self.episode.p_actual,
            self.episode.state.time,
        )


def register() -> None:
    """Registers :data:`ENV_ID` with Gymnasium (idempotent)."""
    if ENV_ID not in gym.registry:
        gym.register(id=ENV_ID, entry_point="idlearn.env:UR5TrackingEnv")


register()
