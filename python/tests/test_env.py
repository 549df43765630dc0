"""The Gymnasium environment: Gymnasium's own checker and vectorisation, registration, seeding,
float32 spaces and the normalised action option, the reward, rendering, and that its engine is
the benchmark's run loop (the same numbers as `run_case`)."""

from __future__ import annotations

import warnings
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import idlearn
import idlearn.env


@pytest.mark.parametrize("normalize_actions", [False, True])
@pytest.mark.parametrize("render_mode", [None, "rgb_array"])
def test_passes_gymnasium_env_checker(normalize_actions: bool, render_mode: str | None) -> None:
    env = gym.make(
        idlearn.env.ENV_ID, case=5, normalize_actions=normalize_actions, render_mode=render_mode
    )
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped, skip_render_check=render_mode is None)
    messages = [str(w.message) for w in caught]
    # the normalised option is what the checker (and Stable-Baselines3's) asks for
    assert any("normalized space" in m for m in messages) != normalize_actions, messages
    assert not any("float64" in m or "precision" in m for m in messages), messages


def test_make_vec_steps_copies_of_the_environment() -> None:
    envs = gym.make_vec(idlearn.env.ENV_ID, num_envs=2, vectorization_mode="sync", case=2)
    obs, _ = envs.reset(seed=[7, 8])
    assert obs.shape == (2, 33) and obs.dtype == np.float32
    single = [idlearn.env.UR5TrackingEnv(case=2) for _ in range(2)]
    expected = [env.reset(seed=s)[0] for env, s in zip(single, [7, 8], strict=True)]
    np.testing.assert_array_equal(obs, expected)
    action = np.zeros((2, 6), dtype=np.float32)  # the arm falls under gravity
    for _ in range(3):
        obs, _, terminated, truncated, _ = envs.step(action)
        expected = [env.step(action[0])[0] for env in single]
    np.testing.assert_array_equal(obs, expected)
    assert not terminated.any() and not truncated.any()
    envs.close()


def test_the_module_path_id_needs_no_import() -> None:
    env = gym.make("idlearn.env:idlearn/UR5Tracking-v0", case=1)
    assert isinstance(env.unwrapped, idlearn.env.UR5TrackingEnv)


def test_spaces() -> None:
    env = idlearn.env.UR5TrackingEnv(case=2)
    limits = idlearn.Model.ur5().effort_limits
    np.testing.assert_array_equal(env.action_space.high, limits.astype(np.float32))
    np.testing.assert_array_equal(env.action_space.low, -limits.astype(np.float32))
    assert env.action_space.dtype == np.float32 and env.observation_space.dtype == np.float32
    assert env.observation_space.shape == (33,)
    normalized = idlearn.env.UR5TrackingEnv(case=2, normalize_actions=True)
    np.testing.assert_array_equal(normalized.action_space.high, np.ones(6, dtype=np.float32))
    np.testing.assert_array_equal(normalized.action_space.low, -np.ones(6, dtype=np.float32))
    a = np.linspace(-1, 1, 6)
    np.testing.assert_array_equal(normalized.torque(a), a * limits)
    np.testing.assert_array_equal(env.torque(a), a)


def test_normalised_actions_command_the_same_torques() -> None:
    plain = idlearn.env.UR5TrackingEnv(case=3)
    normalized = idlearn.env.UR5TrackingEnv(case=3, normalize_actions=True)
    limits = plain.model.effort_limits
    plain.reset(seed=5)
    normalized.reset(seed=5)
    for k in range(5):
        a = np.sin(np.arange(6) + k) * 0.3
        obs_p, *_ = plain.step(a * limits)
        obs_n, *_ = normalized.step(a)
        np.testing.assert_array_equal(obs_p, obs_n)


def test_seeded_reset_replays_the_trajectory() -> None:
    env = idlearn.env.UR5TrackingEnv(case=1)
    obs_a, info_a = env.reset(seed=11)
    obs_b, info_b = env.reset(seed=11)
    np.testing.assert_array_equal(obs_a, obs_b)
    assert info_a["trajectory_seed"] == info_b["trajectory_seed"]
    obs_c, _ = env.reset(seed=12)
    assert not np.array_equal(obs_a, obs_c)
    traj = idlearn.sample_trajectory(seed=info_a["trajectory_seed"], case=1)
    env.reset(seed=11)
    np.testing.assert_array_equal(obs_a[:6], traj.start.astype(np.float32))  # at rest on the start
    np.testing.assert_array_equal(obs_a[6:12], 0.0)


def test_observation_and_reward_are_the_tracking_error() -> None:
    env = idlearn.env.UR5TrackingEnv(case=1)
    model = idlearn.Model.ur5()
    obs, _ = env.reset(seed=2)
    assert env.trajectory is not None
    q, qd = obs[:6].astype(np.float64), obs[6:12].astype(np.float64)
    action = model.rnea(q, qd, obs[24:30].astype(np.float64))
    obs, reward, terminated, truncated, _ = env.step(action)
    q_d, qd_d, qdd_d = env.trajectory.sample(idlearn.PAPER_DT)
    np.testing.assert_array_equal(obs[12:18], q_d.astype(np.float32))
    np.testing.assert_array_equal(obs[18:24], qd_d.astype(np.float32))
    np.testing.assert_array_equal(obs[24:30], qdd_d.astype(np.float32))
    assert env.episode is not None
    error = model.fk(q_d)[:3, 3] - model.fk(env.episode.state.q)[:3, 3]
    np.testing.assert_allclose(obs[30:], error, atol=1e-7)
    assert reward == pytest.approx(-np.linalg.norm(error), abs=1e-12)
    assert not terminated and not truncated


def test_an_episode_is_the_run_of_run_case() -> None:
    # backstepping through the environment, fed the float64 state, is the harness's run exactly:
    # the same loop (payload pick at step 200 and release at 1300 included)
    env = idlearn.env.UR5TrackingEnv(case=5)
    _, info = env.reset(seed=4)
    controller = idlearn.Controller("backstepping", case=5)
    rewards, masses = [], []
    steps = 0
    while True:
        assert env.episode is not None
        state, (q_d, qd_d, qdd_d) = env.episode.state, env.episode.reference()
        tau = controller.torque(state.q, state.qd, q_d, qd_d, qdd_d)
        _, reward, terminated, truncated, _ = env.step(tau)
        rewards.append(reward)
        masses.append(env.episode.payload_mass)
        steps += 1
        if terminated or truncated:
            break
    assert truncated and not terminated and steps == idlearn.PAPER_STEPS
    run = idlearn.run_case(5, "backstepping", seed=info["trajectory_seed"], trajectory=0)
    expected = np.linalg.norm(run.p_desired - run.p_actual, axis=1)
    np.testing.assert_allclose(-np.array(rewards), expected, rtol=1e-15, atol=0)
    np.testing.assert_array_equal(masses, run.payload_mass)
    np.testing.assert_array_equal(env.episode.state.q, run.q[-1])
    assert env.episode.metrics()["rms_tool_error"] == run.rms_tool_error
    with pytest.raises(idlearn.SimError, match="finished"):
        env.episode.step(np.zeros(6))


def test_divergence_terminates_with_the_penalty() -> None:
    env = idlearn.env.UR5TrackingEnv(case=1, divergence_penalty=7.0)
    env.reset(seed=0)
    high = env.action_space.high
    for _ in range(500):
        _, reward, terminated, _, info = env.step(high)
        if terminated:
            break
    assert terminated and reward == -7.0 and "diverged" in info


def test_rgb_array_draws_the_arm_as_it_moves() -> None:
    env = idlearn.env.UR5TrackingEnv(case=1, render_mode="rgb_array")
    env.reset(seed=3)
    first = env.render()
    assert first is not None and first.shape == (480, 480, 3) and first.dtype == np.uint8
    assert len(np.unique(first.reshape(-1, 3), axis=0)) > 20  # a drawing, not a blank canvas
    for _ in range(300):
        env.step(env.action_space.high * 0.2)
    assert not np.array_equal(env.render(), first)
    assert idlearn.env.UR5TrackingEnv(case=1).render() is None
    with pytest.raises(idlearn.InputError, match="render_mode"):
        idlearn.env.UR5TrackingEnv(render_mode="human")


def test_the_rendered_arm_is_the_models_body_poses(monkeypatch: pytest.MonkeyPatch) -> None:
    # the figure each frame is drawn on, kept for its lines (the renderer's drawing is matplotlib's)
    import idlearn.render

    figures: list[Any] = []

    class Recorded(idlearn.render.Figure):  # type: ignore[misc]
        def __init__(self, *args: Any, **kwargs: Any) -> None:
            super().__init__(*args, **kwargs)
            figures.append(self)

    monkeypatch.setattr(idlearn.render, "Figure", Recorded)
    env = idlearn.env.UR5TrackingEnv(case=1, render_mode="rgb_array")
    env.reset(seed=3)
    model = idlearn.Model.ur5()
    _, q_path, _, _ = env.trajectory.samples()  # type: ignore[union-attr]
    path = np.array([model.fk(q)[:3, 3] for q in q_path[::20]])
    for _ in range(2):
        env.render()
        chain, drawn_path = figures[-1].axes[0].get_lines()[:2]
        q = env.episode.state.q  # type: ignore[union-attr]
        # the arm: the base, then every body's origin from Model.body_poses, in chain order
        joints = np.vstack([np.zeros(3), model.body_poses(q)[:, :3, 3]])
        np.testing.assert_allclose(np.array(chain.get_data_3d()).T, joints, rtol=0, atol=1e-12)
        np.testing.assert_allclose(np.array(drawn_path.get_data_3d()).T, path, rtol=0, atol=1e-12)
        for _ in range(300):
            env.step(env.action_space.high * 0.2)
