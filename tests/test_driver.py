"""The learner refuses world states that are marked valid but carry unsound features."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from learner_node.driver import LearnerDriver
from learner_node.hierarchy import HierarchicalAgent
from learner_node.trainer import STOP, HeadlessGame, execute_skill, perceive
from sim_node.scenarios import reset
from sim_node.world import World
from worldmodel_node.features import Features, unsound_feature
from worldmodel_node.model import EpisodeEnd, WorldModel
from worldmodel_node.processing import BAD_VALUE, ProcessingConfig, WorldModelProcessor

_FLOATS = [f.name for f in dataclasses.fields(Features) if f.type == 'float']
_ABSURD = (math.nan, math.inf, -math.inf, 1e308, -1e308)


def _weights(agent: HierarchicalAgent) -> list[np.ndarray]:
    tables = [agent.selector.weights] + [r.learner.weights for r in agent.skills.values()]
    return [w.copy() for w in tables]


def _game_states(n: int, seed: int = 3) -> list:
    """``n`` world states of a real episode start and its first cycles."""
    world = World(seed=seed)
    processor = WorldModelProcessor(ProcessingConfig(field=world.config.field))
    models = [reset(world, 'goalkeeper', EpisodeEnd.NONE)]
    models += [world.step(0.4, 0.2, False) for _ in range(n - 1)]
    return [perceive(processor, m) for m in models]


def test_the_simulators_features_are_all_sound() -> None:
    states = _game_states(200)
    assert [unsound_feature(s.features) for s in states] == [None] * 200


@pytest.mark.parametrize('value', _ABSURD)
@pytest.mark.parametrize('name', _FLOATS)
def test_an_absurd_feature_is_refused_naming_it(name: str, value: float) -> None:
    features = dataclasses.replace(_game_states(1)[0].features, **{name: value})
    assert name in unsound_feature(features)


def test_big_finite_features_that_overflow_a_sum_are_refused() -> None:
    features = dataclasses.replace(_game_states(1)[0].features, x=1e308, y=1e308)
    assert unsound_feature(features) == 'x is 1e+308, outside [-100, 100]'


def test_negative_goal_counters_are_refused() -> None:
    features = dataclasses.replace(_game_states(1)[0].features, goals_against=-1)
    assert 'negative' in unsound_feature(features)


def test_a_refused_state_stops_the_robot_and_teaches_nothing() -> None:
    agent = HierarchicalAgent(seed=1)
    driver = LearnerDriver(agent)
    states = _game_states(12)
    for state in states[:6]:
        driver.on_state(state)
    before, steps = _weights(agent), agent.total_steps
    for i, state in enumerate(states[6:]):
        name = _FLOATS[i % len(_FLOATS)]
        bad = dataclasses.replace(state, features=dataclasses.replace(
            state.features, **{name: _ABSURD[i % len(_ABSURD)]}))
        command = driver.on_state(bad)
        assert command.safety_stop and (command.v, command.omega, command.kick) == (0, 0, False)
        assert name in driver.last_refusal
    assert driver.refused_states == 6 and agent.total_steps == steps
    assert all(np.array_equal(a, b) for a, b in zip(before, _weights(agent), strict=True))


class _ShotOff(World):
    """A world whose solver shoots the ball off at 25 m/s on its ``at``-th step.

    What pymunk's warm start did before ``World._advance`` guarded against it; the world model
    is then beyond ``bounds.MAX_SPEED`` and the processing refuses it.
    """

    def __init__(self, at: int, seed: int) -> None:
        super().__init__(seed=seed)
        self.at, self.commands = at, []

    def step(self, v: float, omega: float, kick: bool = False) -> WorldModel:
        self.commands.append((v, omega, kick))
        model = super().step(v, omega, kick)
        if len(self.commands) == self.at:
            model = dataclasses.replace(model, ball_visible=True, ball_vx=25.0)
        return model


def test_a_refused_world_model_is_dropped_and_the_robot_stopped_as_in_the_graph() -> None:
    world = _ShotOff(at=6, seed=3)
    game = HeadlessGame(world, HierarchicalAgent(seed=1), 'goalkeeper', episode_timeout=3.0)
    plain = _ShotOff(at=0, seed=3)
    HeadlessGame(plain, HierarchicalAgent(seed=1), 'goalkeeper', episode_timeout=3.0).play(1)
    assert game.play(1)[0].reason == 'TIMEOUT'  # the episode goes on to its end
    assert game.processor.rejections[BAD_VALUE] == 1
    # Unanswered, as the world-model node drops it: sim_node's lockstep stop moves the world.
    assert plain.commands[6] != STOP == world.commands[6] and STOP == (0.0, 0.0, False)
    assert plain.commands[:6] == world.commands[:6]


def test_a_refused_world_model_cuts_a_skills_execution() -> None:
    plain = execute_skill(World(seed=3), HierarchicalAgent(seed=1), 'approachBall')
    shot = execute_skill(_ShotOff(at=3, seed=3), HierarchicalAgent(seed=1), 'approachBall')
    assert plain.cycles > 3 and (shot.outcome, shot.cycles) == ('cut', 3)
