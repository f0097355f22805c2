"""A Gymnasium view of the simulator, so any learner can be put on the same world.

It drives the same ``World`` and scenarios as the node and the headless trainer; observations
are the learner's features of the robot's own world model.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from sim_node import scenarios
from sim_node.config import WorldConfig
from sim_node.world import World
from worldmodel_node.features import Features, compute_features
from worldmodel_node.model import EpisodeEnd

# (name, low, high) of every observation entry, in order.
OBSERVATION = (
    ('x', -6.0, 6.0), ('y', -3.5, 3.5), ('theta', -math.pi, math.pi),
    ('v', -3.0, 3.0), ('omega', -10.0, 10.0),
    ('stalled', 0.0, 1.0), ('ball_in_fingers', 0.0, 1.0), ('kick_ready', 0.0, 1.0),
    ('ball_visible', 0.0, 1.0), ('ball_dist', 0.0, 12.0), ('ball_angle', -math.pi, math.pi),
    ('ball_vx', -12.0, 12.0), ('ball_vy', -12.0, 12.0),
    ('opp_visible', 0.0, 1.0), ('opp_dist', 0.0, 12.0), ('opp_angle', -math.pi, math.pi),
    ('goal_dist', 0.0, 12.0), ('goal_angle', -math.pi, math.pi),
    ('goal_left_angle', -math.pi, math.pi), ('goal_right_angle', -math.pi, math.pi),
    ('own_goal_dist', 0.0, 12.0), ('own_goal_angle', -math.pi, math.pi),
)
V_LEVELS = (-0.5, 0.0, 0.5, 1.0)
"""Discrete translational velocities, as fractions of the robot's top speed."""
OMEGA_LEVELS = (-1.0, -0.4, -0.1, 0.0, 0.1, 0.4, 1.0)
"""Discrete rotational velocities, as fractions of the robot's top turn rate."""
GOAL_REWARD = 100.0
STEP_REWARD = -1.0
ENV_ID = 'sim_node/Soccer-v0'
"""``gymnasium.make(ENV_ID, scenario=..., action_type=...)`` after importing this module."""


class SoccerEnv(gym.Env):
    """The learner's robot in one of the simulator's scenarios.

    ## Observation space

    ``Box(22,)`` of float32, the features of the robot's world model (``worldmodel_node.
    features``): own pose (m, rad) and velocity, stall/possession/kicker flags (0 or 1), ball
    visibility, distance (m), angle (rad) and velocity (m/s), nearest opponent's visibility,
    distance and angle, distance and angles to the opponent goal's centre and posts, distance
    and angle to the own goal. The names and bounds are ``OBSERVATION``.

    ## Action space

    ``action_type='discrete'``: ``Discrete(56)``, every combination of ``V_LEVELS`` x
    ``OMEGA_LEVELS`` x kick (off, on); index = (v * 7 + omega) * 2 + kick.
    ``action_type='box'``: ``Box([-1, -1, 0], [1, 1, 1])``, translational and rotational
    velocity as fractions of the limits, and kick when the third entry is above 0.5.

    ## Reward

    +100 for a goal scored, -100 for a goal conceded, -1 per step (the paper's rewards of the
    skill-selection level).

    ## Starting state

    The scenario's placement (``sim_node.scenarios``), drawn from the env's seeded generator.

    ## Episode end

    Terminated when a goal is scored or conceded; truncated at the scenario's timeout.
    """

    metadata = {'render_modes': ['rgb_array'], 'render_fps': 10}  # noqa: RUF012

    def __init__(self, scenario: str = 'goalkeeper', action_type: str = 'discrete',
                 config: WorldConfig | None = None, render_mode: str | None = None) -> None:
        if scenario not in scenarios.SCENARIOS:
            raise ValueError(f'unknown scenario {scenario!r}; known: '
                             f'{", ".join(scenarios.SCENARIOS)}')
        if action_type not in {'discrete', 'box'}:
            raise ValueError("action_type must be 'discrete' or 'box'")
        if render_mode not in {None, 'rgb_array'}:
            raise ValueError("render_mode must be None or 'rgb_array'")
        self.scenario = scenario
        self.action_type = action_type
        self.render_mode = render_mode
        self._config = config or WorldConfig()
        self._world: World | None = None
        self._renderer = None
        self.observation_space = spaces.Box(
            low=np.array([lo for _, lo, _ in OBSERVATION], dtype=np.float32),
            high=np.array([hi for _, _, hi in OBSERVATION], dtype=np.float32),
            dtype=np.float32)
        if action_type == 'discrete':
            self.action_space = spaces.Discrete(len(V_LEVELS) * len(OMEGA_LEVELS) * 2)
        else:
            self.action_space = spaces.Box(low=np.array([-1.0, -1.0, 0.0], dtype=np.float32),
                                           high=np.array([1.0, 1.0, 1.0], dtype=np.float32),
                                           dtype=np.float32)

    def _observation(self, f: Features) -> np.ndarray:
        values = [float(getattr(f, name)) for name, _, _ in OBSERVATION]
        return np.clip(np.array(values, dtype=np.float32), self.observation_space.low,
                       self.observation_space.high)

    def _command(self, action: Any) -> tuple[float, float, bool]:
        robot = self._config.robot
        if self.action_type == 'discrete':
            if not self.action_space.contains(action):
                raise ValueError(f'action {action!r} is not in {self.action_space}')
            index = int(action)
            kick, rest = index % 2, index // 2
            v, omega = V_LEVELS[rest // len(OMEGA_LEVELS)], OMEGA_LEVELS[rest % len(OMEGA_LEVELS)]
            return v * robot.max_v, omega * robot.max_omega, bool(kick)
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (3,) or not np.all(np.isfinite(a)):
            raise ValueError(f'action {action!r} must be 3 finite numbers')
        a = np.clip(a, self.action_space.low, self.action_space.high)
        return float(a[0]) * robot.max_v, float(a[1]) * robot.max_omega, bool(a[2] > 0.5)

    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Start an episode; a seed re-seeds the world."""
        super().reset(seed=seed)
        if self._world is None or seed is not None:
            self._world = World(self._config, seed=int(self.np_random.integers(2**63)))
        model = scenarios.reset(self._world, self.scenario)
        return self._observation(compute_features(model, self._config.field)), {
            'episode': model.episode}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """One 10 Hz cycle under an action."""
        if self._world is None:
            raise RuntimeError('call reset() before step()')
        model = self._world.step(*self._command(action))
        done = self._world.done
        reward = STEP_REWARD
        if done == EpisodeEnd.GOAL_FOR:
            reward += GOAL_REWARD
        elif done == EpisodeEnd.GOAL_AGAINST:
            reward -= GOAL_REWARD
        terminated = done in {EpisodeEnd.GOAL_FOR, EpisodeEnd.GOAL_AGAINST}
        truncated = done == EpisodeEnd.TIMEOUT
        info = {'episode_end': done.name if done is not None else None}
        return (self._observation(compute_features(model, self._config.field)), reward,
                terminated, truncated, info)

    def render(self) -> np.ndarray | None:
        """An RGB picture of the true state, when render_mode is 'rgb_array'."""
        if self.render_mode != 'rgb_array' or self._world is None:
            return None
        from sim_node.render import Renderer, Snapshot
        if self._renderer is None:
            c = self._config
            self._renderer = Renderer(c.field, c.robot, c.sensor, c.ball.radius)
        return np.asarray(self._renderer.frame(Snapshot.from_truth(self._world.truth())))


gym.register(id=ENV_ID, entry_point='sim_node.gym_env:SoccerEnv', max_episode_steps=None)
