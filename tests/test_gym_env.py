"""The Gymnasium view passes Gymnasium's own checker and behaves like the world it wraps."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from sim_node.gym_env import ENV_ID, GOAL_REWARD, OMEGA_LEVELS, V_LEVELS, SoccerEnv


@pytest.mark.parametrize('action_type', ['discrete', 'box'])
def test_passes_gymnasium_check_env(action_type: str) -> None:
    env = gymnasium.make(ENV_ID, scenario='goalkeeper', action_type=action_type,
                         render_mode='rgb_array')
    check_env(env.unwrapped, skip_render_check=False)
    env.reset(seed=0)
    frame = env.render()
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.std() > 0


def test_same_seed_same_episode() -> None:
    def trajectory(seed: int) -> list[np.ndarray]:
        env = SoccerEnv('approachBall')
        obs, _ = env.reset(seed=seed)
        actions = np.random.default_rng(0).integers(env.action_space.n, size=50)
        return [obs, *(env.step(int(a))[0] for a in actions)]
    assert all(np.array_equal(a, b) for a, b in zip(trajectory(3), trajectory(3), strict=True))
    assert not np.array_equal(trajectory(3)[0], trajectory(4)[0])


def test_discrete_actions_cover_the_grid_and_a_goal_pays() -> None:
    env = SoccerEnv('approachBall')
    assert env.action_space.n == len(V_LEVELS) * len(OMEGA_LEVELS) * 2
    assert env._command(1) == (V_LEVELS[0] * 1.0, OMEGA_LEVELS[0] * env._config.robot.max_omega,
                               True)
    with pytest.raises(ValueError, match='not in'):
        env._command(999)
    env.reset(seed=1)
    world = env._world
    world.place_ball(4.45, 0.0, 3.0, 0.0)
    _, reward, terminated, truncated, info = env.step(6)  # stand still, no kick
    assert (reward, terminated, truncated) == (GOAL_REWARD - 1.0, True, False)
    assert info['episode_end'] == 'GOAL_FOR'


def test_observation_stays_in_its_space() -> None:
    env = SoccerEnv('handcoded', action_type='box')
    obs, _ = env.reset(seed=2)
    rng = np.random.default_rng(2)
    for _ in range(300):
        assert env.observation_space.contains(obs)
        obs, _, terminated, truncated, _ = env.step(rng.uniform([-1, -1, 0], [1, 1, 1]))
        if terminated or truncated:
            obs, _ = env.reset()
    with pytest.raises(ValueError, match='finite'):
        env.step([np.nan, 0.0, 0.0])
