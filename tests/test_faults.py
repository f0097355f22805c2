"""Fault injection on the running graph: restarted sources, and what would kill a node.

Each test injects one fault a real deployment meets (a simulator restarted, a robot rebooted,
input that makes counters run backwards, absurd values) and checks that the graph carries on:
world states resume, the learner keeps its weights and counters, no process dies.
"""

from __future__ import annotations

import re
import time
from collections import Counter
from collections.abc import Callable

import pytest
from conftest import ROS2
from diagnostic_msgs.msg import DiagnosticArray
from listeners import Watcher
from test_bridge import start_bridge
from test_learner_graph import start_graph
from test_processing import FLOAT_FIELDS, absurd_models, model

from learner_node.driver import EpisodeSummary as Summary
from learner_node.msgconv import summary_to_msg
from sim_node.scenarios import reset
from sim_node.world import World
from soccer_bringup.processes import Child
from soccer_interfaces.msg import EpisodeSummary, LearnerStatus, WorldModel, WorldState
from worldmodel_node.model import EpisodeEnd
from worldmodel_node.msgconv import world_model_to_msg
from worldmodel_node.processing import EVENT_SOURCE_CHANGED
from worldmodel_node.topics import (
    EPISODES_QOS,
    LEARNER_EPISODES,
    LEARNER_STATUS,
    STREAM_QOS,
    WORLD_MODEL,
    WORLD_STATE,
)

pytestmark = [pytest.mark.ros, pytest.mark.timeout(150)]


def test_a_restarted_simulator_is_heard_at_once_and_the_learner_carries_on(
        spawn: Callable[..., Child], watcher: Watcher) -> None:
    states: list[tuple[float, WorldState]] = []
    statuses: list[LearnerStatus] = []
    watcher.node.create_subscription(WorldState, WORLD_STATE,
                                      lambda m: states.append((time.monotonic(), m)), STREAM_QOS)
    watcher.node.create_subscription(LearnerStatus, LEARNER_STATUS, statuses.append, STREAM_QOS)
    sim_args = ['-p', 'scenario:=approachBall', '-p', 'seed:=3']
    procs = start_graph(spawn, watcher, sim_args, [])
    # Long enough that the first run's cycles lie well beyond the restarted run's: in realtime
    # the stamps are wall time and rise over the restart, the cycles begin again.
    assert watcher.spin_until(lambda: len(statuses) >= 40, 40.0), procs['learner'].output()
    before = statuses[-1]
    procs['sim'].stop()
    assert watcher.spin_until(lambda: states and not states[-1][1].valid, 5.0)
    count = len(states)
    sim = spawn('sim_node_again', *procs['sim'].cmd)
    assert watcher.spin_until(lambda: any(m.valid for _, m in states[count:]), 30.0), (
        sim.output() + procs['worldmodel'].output())
    first_at, first = next((t, m) for t, m in states[count:] if m.valid)
    assert first.events & EVENT_SOURCE_CHANGED
    # Every world model of the new run gets through: 10 Hz from its first one on.
    assert watcher.spin_until(lambda: time.monotonic() > first_at + 2.0, 5.0)
    resumed = [m for t, m in states[count:] if m.valid and t <= first_at + 2.0]
    assert len(resumed) >= 15, [m.cycle for m in resumed]
    # After the restart nothing of the new run is refused but its first world model sent again.
    later = procs['worldmodel'].output().split('a new run')[-1]
    assert all(a == b for a, b in re.findall(r'stamp (\S+) after (\S+)\)', later)), later
    assert watcher.spin_until(lambda: statuses[-1].total_steps > before.total_steps + 10, 10.0)
    assert statuses[-1].episode >= before.episode
    assert procs['learner'].poll() is None and procs['worldmodel'].poll() is None


def test_a_rebooted_robot_is_heard_within_a_second_and_the_learner_carries_on(
        spawn: Callable[..., Child], watcher: Watcher, ports: tuple[int, int]) -> None:
    """The emulator behind the bridge killed and started again: its stamps and sequence restart."""
    states: list[tuple[float, WorldState]] = []
    models: list[tuple[float, WorldModel]] = []
    statuses: list[LearnerStatus] = []
    node = watcher.node
    node.create_subscription(WorldState, WORLD_STATE,
                             lambda m: states.append((time.monotonic(), m)), STREAM_QOS)
    node.create_subscription(WorldModel, WORLD_MODEL,
                             lambda m: models.append((time.monotonic(), m)), STREAM_QOS)
    node.create_subscription(LearnerStatus, LEARNER_STATUS, statuses.append, STREAM_QOS)
    procs = start_graph(spawn, watcher, None, [])
    emulator_cmd = [ROS2, 'run', 'robot_bridge', 'robot_emulator', '--port', str(ports[1]),
                    '--bridge-port', str(ports[0]), '--scenario', 'approachBall']
    emulator = spawn('robot_emulator', *emulator_cmd)
    start_bridge(spawn, ports)
    assert watcher.spin_until(lambda: len(statuses) >= 40, 40.0), emulator.output()
    before = statuses[-1]
    emulator.stop()
    assert watcher.spin_until(lambda: states and not states[-1][1].valid, 5.0)
    count, heard = len(states), len(models)
    spawn('robot_emulator_again', *emulator_cmd)
    # The world state and the world model it was made of come on two topics, in either order.
    assert watcher.spin_until(
        lambda: len(models) > heard and any(m.valid for _, m in states[count:]), 30.0), (
        procs['worldmodel'].output()[-2000:])
    first_model_at = models[heard][0]
    first_at, first = next((t, m) for t, m in states[count:] if m.valid)
    assert first_at - first_model_at < 1.0
    assert first.events & EVENT_SOURCE_CHANGED and first.source == 'robot/learner'
    assert watcher.spin_until(lambda: time.monotonic() > first_at + 2.0, 5.0)
    resumed = [m for t, m in states[count:] if m.valid and t <= first_at + 2.0]
    assert len(resumed) >= 15, [m.cycle for m in resumed]
    assert watcher.spin_until(lambda: statuses[-1].total_steps > before.total_steps + 10, 10.0)
    assert statuses[-1].episode >= before.episode
    assert procs['learner'].poll() is None and procs['worldmodel'].poll() is None


def test_a_score_that_falls_within_an_episode_kills_no_learner(
        spawn: Callable[..., Child], watcher: Watcher) -> None:
    """The score drops from 5 to 0, then a goal is conceded: one goal against, nothing else."""
    summaries: list[EpisodeSummary] = []
    watcher.node.create_subscription(EpisodeSummary, LEARNER_EPISODES, summaries.append,
                                     EPISODES_QOS)
    injector = watcher.node.create_publisher(WorldModel, WORLD_MODEL, STREAM_QOS)
    procs = start_graph(spawn, watcher, None, [])
    assert watcher.spin_until(lambda: injector.get_subscription_count() >= 1, 10.0)
    world = World(seed=5)
    model = world_model_to_msg(reset(world, 'goalkeeper', EpisodeEnd.NONE), 'field')
    for i in range(12):
        model.goals_for = 5 if i == 0 else 0
        model.goals_against = 1 if i >= 10 else 0
        injector.publish(model)
        watcher.spin_until(lambda: False, 0.05)
        model = world_model_to_msg(world.step(0.3, 0.0, False), 'field')
    assert watcher.spin_until(lambda: summaries, 10.0), procs['learner'].output()
    done = summaries[-1]
    assert (done.end_reason, done.goals_for, done.goals_against) == ('GOAL_AGAINST', 0, 1)
    assert watcher.spin_until(lambda: False, 0.5) or procs['learner'].poll() is None
    assert 'Traceback' not in procs['learner'].output()


def test_counters_beyond_a_field_are_clamped_into_the_message() -> None:
    done = Summary(10**30, -5.0, 2**40, 'TIMEOUT', -3, 2**33, Counter(shootGoal=2**35))
    message = summary_to_msg(done, WorldState())
    assert (message.episode, message.steps, message.goals_for, message.goals_against) == (
        2**32 - 1, 2**32 - 1, 0, 2**32 - 1)
    assert max(message.skill_executions) == 2**32 - 1


def test_no_absurd_world_model_reaches_the_learner(spawn: Callable[..., Child],
                                                   watcher: Watcher) -> None:
    """Every field in turn set absurd (as far as a message can carry it): each one refused."""
    states: list[WorldState] = []
    rejected: list[int] = []

    def on_diagnostics(array: DiagnosticArray) -> None:
        for status in array.status:
            if status.name == 'worldmodel_node: input':
                rejected.append(sum(int(kv.value) for kv in status.values
                                    if kv.key.startswith('rejected_')))

    watcher.node.create_subscription(WorldState, WORLD_STATE, states.append, STREAM_QOS)
    watcher.node.create_subscription(DiagnosticArray, '/diagnostics', on_diagnostics, 10)
    injector = watcher.node.create_publisher(WorldModel, WORLD_MODEL, STREAM_QOS)
    procs = start_graph(spawn, watcher, None, [], ['-p', 'diagnostics_period:=0.2'])
    assert watcher.spin_until(lambda: injector.get_subscription_count() >= 1, 10.0)
    # The floats and the opponent count: the stamp and the integers are a message's own types,
    # which cannot carry such values at all.
    carried = {*FLOAT_FIELDS, 'vx', 'vy', 'opponents'} - {'stamp'}
    absurd = [(name, bad) for name, bad in absurd_models() if name.split('.')[-1] in carried]
    assert len(absurd) >= 70
    for i, (_, bad) in enumerate(absurd):
        # Stamps and cycles rising, so that only the absurd field can refuse the model.
        bad.stamp, bad.cycle = 2.0 + 0.01 * i, 10**6 + i
    absurd = [world_model_to_msg(bad) for _, bad in absurd]
    sound = [world_model_to_msg(model(stamp=1.0 + 0.1 * k, cycle=k)) for k in range(3)]
    for msg in sound + absurd:
        injector.publish(msg)
        watcher.spin_until(lambda: False, 0.01)
    assert watcher.spin_until(lambda: rejected and rejected[-1] >= len(absurd), 10.0), (
        rejected[-1:], procs['worldmodel'].output()[-2000:])
    assert rejected[-1] == len(absurd)
    assert [s.cycle for s in states if s.valid] == [0, 1, 2]
    assert procs['learner'].poll() is None and procs['worldmodel'].poll() is None
    assert 'Traceback' not in procs['learner'].output() + procs['worldmodel'].output()
