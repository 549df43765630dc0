"""The Gymnasium environment: Gymnasium's own checker, seeding, spaces and the reward."""

from __future__ import annotations

import numpy as np
import pytest

import idlearn

gym = pytest.importorskip("gymnasium")
from gymnasium.utils.env_checker import check_env  # noqa: E402

import idlearn.env  # noqa: E402  (registers the id)


def test_passes_gymnasium_env_checker() -> None:
    env = gym.make(idlearn.env.ENV_ID, case=5)
    check_env(env.unwrapped, skip_render_check=True)


def test_spaces() -> None:
    env = idlearn.env.UR5TrackingEnv(case=2)
    limits = idlearn.Model.ur5().effort_limits
    np.testing.assert_array_equal(env.action_space.high, limits)
    np.testing.assert_array_equal(env.action_space.low, -limits)
    assert env.action_space.dtype == np.float64
    assert env.observation_space.shape == (33,)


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
    np.testing.assert_array_equal(obs_a[:6], traj.start)  # starts at rest at the trajectory start
    np.testing.assert_array_equal(obs_a[6:12], 0.0)


def test_observation_and_reward_are_the_tracking_error() -> None:
    env = idlearn.env.UR5TrackingEnv(case=1)
    model = idlearn.Model.ur5()
    obs, _ = env.reset(seed=2)
    assert env.trajectory is not None
    q, qd = obs[:6], obs[6:12]
    action = model.rnea(q, qd, obs[24:30])
    obs, reward, terminated, truncated, _ = env.step(action)
    t = idlearn.PAPER_DT
    q_d, qd_d, qdd_d = env.trajectory.sample(t)
    np.testing.assert_array_equal(obs[12:18], q_d)
    np.testing.assert_array_equal(obs[18:24], qd_d)
    np.testing.assert_array_equal(obs[24:30], qdd_d)
    error = model.fk(q_d)[:3, 3] - model.fk(obs[:6])[:3, 3]
    np.testing.assert_allclose(obs[30:], error, atol=1e-9)
    assert reward == pytest.approx(-np.linalg.norm(error), abs=1e-9)
    assert not terminated and not truncated


def test_episode_truncates_after_the_trajectory_and_matches_run_case() -> None:
    # backstepping through the environment gives the harness's run (same case, same trajectory)
    env = idlearn.env.UR5TrackingEnv(case=5)
    obs, info = env.reset(seed=4)
    controller = idlearn.Controller("backstepping", case=5)
    rewards = []
    steps = 0
    while True:
        tau = controller.torque(obs[:6], obs[6:12], obs[12:18], obs[18:24], obs[24:30])
        obs, reward, terminated, truncated, _ = env.step(tau)
        rewards.append(reward)
        steps += 1
        if terminated or truncated:
            break
    assert truncated and not terminated and steps == idlearn.PAPER_STEPS
    run = idlearn.run_case(5, "backstepping", seed=info["trajectory_seed"], trajectory=0)
    expected = np.linalg.norm(run.p_desired - run.p_actual, axis=1)
    np.testing.assert_allclose(-np.array(rewards), expected, atol=1e-9)


def test_divergence_terminates_with_the_penalty() -> None:
    env = idlearn.env.UR5TrackingEnv(case=1, divergence_penalty=7.0)
    env.reset(seed=0)
    high = env.action_space.high
    for _ in range(500):
        _, reward, terminated, _, info = env.step(high)
        if terminated:
            break
    assert terminated and reward == -7.0 and "diverged" in info
