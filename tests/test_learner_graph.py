"""The three-process graph: sim_node -> worldmodel_node -> learner_node -> sim_node."""

from __future__ import annotations

import copy
import math
import os
import re
import signal
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from conftest import ROS2, wait_until
from diagnostic_msgs.msg import DiagnosticArray
from listeners import Listener, Watcher
from test_graph import ros2

from learner_node.checkpoint import load, save
from learner_node.hierarchy import HierarchicalAgent
from learner_node.skills import SKILL_NAMES
from learner_node.trainer import HeadlessGame, perceive, pretrain
from sim_node.scenarios import reset
from sim_node.world import World
from soccer_bringup.bench import lockstep_rate, measure
from soccer_bringup.graph import GraphOptions
from soccer_bringup.processes import Child
from soccer_interfaces.msg import Command, LearnerStatus, WorldModel, WorldState
from soccer_interfaces.srv import SaveCheckpoint
from worldmodel_node.model import EpisodeEnd
from worldmodel_node.msgconv import world_model_to_msg, world_state_to_msg
from worldmodel_node.processing import WorldModelProcessor
from worldmodel_node.topics import (
    COMMAND,
    DIAGNOSTICS,
    LEARNER_STATUS,
    STREAM_QOS,
    WORLD_MODEL,
    WORLD_STATE,
)

pytestmark = [pytest.mark.ros, pytest.mark.timeout(300)]
EPISODE_LINE = re.compile(r'episode (\d+): (\w+), return (-?\d+) in (\d+) cycles')


def start_graph(spawn: Callable[..., Child], watcher: Listener, sim_args: list[str] | None,
                learner_args: list[str], worldmodel_args: list[str] = ()) -> dict[str, Child]:
    """Learner and world-model node first; the simulator (unless None) once they connect."""
    learner = spawn('learner_node', ROS2, 'run', 'learner_node', 'learner_node', '--ros-args',
                    *learner_args)
    worldmodel = spawn('worldmodel_node', ROS2, 'run', 'worldmodel_node', 'worldmodel_node',
                       '--ros-args', *worldmodel_args)
    node = watcher.node
    assert watcher.spin_until(
        lambda: node.count_publishers('/' + WORLD_STATE) >= 1
        and node.count_subscribers('/' + WORLD_STATE) >= 1, 30.0), learner.output()
    watcher.spin_until(lambda: False, 1.0)  # their own discovery of each other (< 1 s here)
    if sim_args is None:
        return {'learner': learner, 'worldmodel': worldmodel}
    sim = spawn('sim_node', ROS2, 'run', 'sim_node', 'sim_node', '--ros-args', *sim_args)
    return {'learner': learner, 'worldmodel': worldmodel, 'sim': sim}


def graph_episodes(learner: Child) -> list[tuple[int, str, int, int]]:
    return [(int(a), b, int(c), int(d)) for a, b, c, d in EPISODE_LINE.findall(learner.output())]


def test_lockstep_graph_equals_the_headless_trainer(spawn: Callable[..., Child],
                                                    watcher: Watcher, tmp_path: Path) -> None:
    """Pre-trained skills (so that goals happen), then 20 episodes both ways, cycle for cycle."""
    episodes, checkpoint = 20, tmp_path / 'pretrained.npz'
    pretrained = HierarchicalAgent(seed=4)
    pretrain(pretrained, World(seed=4), list(SKILL_NAMES), 300, show=False)
    save(pretrained, checkpoint)
    headless_agent = HierarchicalAgent(seed=99)
    load(headless_agent, checkpoint)
    game = HeadlessGame(World(seed=3), headless_agent, 'goalkeeper', episode_timeout=20.0)
    headless = [(s.episode, s.reason, round(s.episode_return), s.steps)
                for s in game.play(episodes)]
    assert {reason for _, reason, _, _ in headless} >= {'GOAL_FOR', 'TIMEOUT'}

    procs = start_graph(
        spawn, watcher,
        ['-p', 'mode:=lockstep', '-p', 'seed:=3', '-p', 'scenario:=goalkeeper',
         '-p', 'episode_timeout:=20.0', '-p', 'lockstep_timeout:=5.0'],
        ['-p', f'checkpoint:={checkpoint}', '-p', 'checkpoint_every:=0'],
        ['-p', 'stale_timeout:=5.0'])
    assert wait_until(lambda: len(graph_episodes(procs['learner'])) >= episodes, 240.0), (
        procs['learner'].output()[-2000:] + procs['sim'].output()[-2000:])
    assert graph_episodes(procs['learner'])[:episodes] == headless, (
        procs['learner'].output()[:1500] + procs['sim'].output()[:1500])
    assert 'no command for cycle' not in procs['sim'].output()


def test_stale_input_gets_a_stop_at_once_and_learning_carries_on(
        spawn: Callable[..., Child], watcher: Watcher, tmp_path: Path,
        ros_env: dict[str, str]) -> None:
    commands: list[tuple[float, Command]] = []
    states: list[tuple[float, WorldState]] = []
    watcher.node.create_subscription(Command, COMMAND,
                                      lambda m: commands.append((time.monotonic(), m)), 10)
    watcher.node.create_subscription(WorldState, WORLD_STATE,
                                      lambda m: states.append((time.monotonic(), m)), STREAM_QOS)
    checkpoint = tmp_path / 'learner.npz'
    procs = start_graph(spawn, watcher, ['-p', 'scenario:=approachBall'],
                        ['-p', f'checkpoint:={checkpoint}', '-p', 'checkpoint_every:=1'])
    assert watcher.spin_until(lambda: len(commands) >= 20, 30.0), procs['learner'].output()
    # Each command answers the cycle of a world state, within a cycle.
    answered = {m.cycle for _, m in commands}
    assert {m.cycle for _, m in states if m.valid} - answered <= {states[-1][1].cycle}
    procs['sim'].stop()
    stopped = time.monotonic()
    assert watcher.spin_until(lambda: commands and commands[-1][1].safety_stop, 5.0)
    stop_at, stop = commands[-1]
    assert (stop.v, stop.omega, stop.kick) == (0.0, 0.0, False)
    assert stop_at - stopped < 0.6
    # The parameter switch reaches the learner; a clean stop saves the checkpoint.
    result = ros2(ros_env, 'param', 'set', '/learner_node', 'learn_skills', 'false')
    assert result.returncode == 0, result.stderr
    assert wait_until(lambda: 'learn_skills now False' in procs['learner'].output(), 5.0)
    procs['learner'].stop()
    assert checkpoint.is_file()
    assert 'saved' in procs['learner'].output()


def _weights(path: Path) -> dict[str, np.ndarray]:
    with np.load(path) as data:
        return {k: data[k].copy() for k in data.files if k != 'meta'}


def _save(watcher: Listener, path: Path) -> None:
    """Ask the running learner to save itself to ``path`` (the ~/save service)."""
    client = watcher.node.create_client(SaveCheckpoint, '/learner_node/save')
    assert watcher.spin_until(client.service_is_ready, 20.0)
    future = client.call_async(SaveCheckpoint.Request(path=str(path)))
    assert watcher.spin_until(future.done, 20.0)
    assert future.result().success, future.result().message
    watcher.node.destroy_client(client)


def _pretrained(tmp_path: Path, executions: int = 150) -> Path:
    agent = HierarchicalAgent(seed=4)
    pretrain(agent, World(seed=4), list(SKILL_NAMES), executions, show=False)
    return save(agent, tmp_path / 'pretrained.npz')


def test_bad_input_is_counted_and_teaches_the_learner_nothing(
        spawn: Callable[..., Child], watcher: Watcher, tmp_path: Path) -> None:
    """NaN, out-of-field and nonsense world models: diagnostics count them, weights stay."""
    checkpoint = _pretrained(tmp_path, 30)
    diagnostics: list[DiagnosticArray] = []
    commands: list[Command] = []
    watcher.node.create_subscription(DiagnosticArray, '/diagnostics', diagnostics.append, 10)
    watcher.node.create_subscription(Command, COMMAND, commands.append, 10)
    injector = watcher.node.create_publisher(WorldModel, WORLD_MODEL, STREAM_QOS)
    procs = start_graph(spawn, watcher, None, ['-p', f'checkpoint:={checkpoint}'],
                        ['-p', 'diagnostics_period:=0.2'])
    assert watcher.spin_until(lambda: injector.get_subscription_count() >= 1, 10.0)
    world = World(seed=8)
    good = world_model_to_msg(reset(world, 'goalkeeper', EpisodeEnd.NONE), 'field')
    for i in range(60):
        bad = copy.deepcopy(good)
        bad.cycle = good.cycle + i
        if i % 3 == 0:
            bad.x = math.nan
        elif i % 3 == 1:
            bad.ball_visible, bad.ball_x = True, 40.0
        else:
            bad.last_episode_end = 77  # no such end
        injector.publish(bad)
        watcher.spin_until(lambda: False, 0.01)

    def counts() -> dict[str, int]:
        if not diagnostics:
            return {}
        return {kv.key: int(kv.value) for kv in diagnostics[-1].status[0].values
                if kv.value.isdigit()}

    assert watcher.spin_until(lambda: counts().get('rejected_non_finite', 0) >= 20
                               and counts().get('rejected_out_of_field', 0) >= 20, 10.0), counts()
    _save(watcher, tmp_path / 'after_bad.npz')
    after_bad = _weights(tmp_path / 'after_bad.npz')
    assert all(np.array_equal(after_bad[k], v) for k, v in _weights(checkpoint).items())
    assert all(c.safety_stop and c.v == 0.0 for c in commands)
    assert procs['learner'].poll() is None and procs['worldmodel'].poll() is None

    # The comparison can tell: a few genuine world models and the weights move.
    model = good
    injector.publish(model)
    for _ in range(40):
        watcher.spin_until(lambda: False, 0.02)
        model = world_model_to_msg(world.step(0.5, 0.0, False), 'field')
        injector.publish(model)
    watcher.spin_until(lambda: False, 0.5)
    _save(watcher, tmp_path / 'after_good.npz')
    after_good = _weights(tmp_path / 'after_good.npz')
    assert any(not np.array_equal(after_good[k], v) for k, v in after_bad.items())


def test_a_killed_learner_resumes_from_its_last_checkpoint(
        spawn: Callable[..., Child], watcher: Watcher, tmp_path: Path) -> None:
    """Kill -9 mid-run; the restarted learner carries on its episode count, losing <= every."""
    checkpoint, every = tmp_path / 'learner.npz', 2
    learner_args = ['-p', f'checkpoint:={checkpoint}', '-p', f'checkpoint_every:={every}']
    procs = start_graph(
        spawn, watcher,
        ['-p', 'mode:=lockstep', '-p', 'scenario:=goalkeeper', '-p', 'episode_timeout:=2.0'],
        learner_args, ['-p', 'stale_timeout:=5.0'])
    assert wait_until(lambda: len(graph_episodes(procs['learner'])) >= 5, 60.0), (
        procs['learner'].output()[-2000:])
    procs['learner'].signal(signal.SIGKILL)
    assert wait_until(lambda: procs['learner'].poll() is not None, 5.0)
    reached = graph_episodes(procs['learner'])[-1][0]

    again = spawn('learner_again', ROS2, 'run', 'learner_node', 'learner_node', '--ros-args',
                  *learner_args)
    loaded = re.compile(r'loaded .* \(episode (\d+)\)')
    assert wait_until(lambda: loaded.search(again.output()), 20.0), again.output()
    resumed_at = int(loaded.search(again.output()).group(1))
    assert reached - every <= resumed_at <= reached
    assert wait_until(lambda: len(graph_episodes(again)) >= 2, 60.0), (
        again.output()[-2000:] + procs['sim'].output()[-2000:]
        + procs['worldmodel'].output()[-2000:])
    numbers = [n for n, *_ in graph_episodes(again)]
    assert numbers[:2] == [resumed_at + 1, resumed_at + 2]


def test_switching_skill_learning_off_at_runtime(
        spawn: Callable[..., Child], watcher: Watcher, tmp_path: Path,
        ros_env: dict[str, str]) -> None:
    """After ``ros2 param set ... learn_skills false`` and one more skill, skills stay put."""
    checkpoint = _pretrained(tmp_path, 30)
    statuses: list[LearnerStatus] = []
    watcher.node.create_subscription(LearnerStatus, 'learner_status', statuses.append,
                                      STREAM_QOS)
    procs = start_graph(
        spawn, watcher,
        ['-p', 'mode:=lockstep', '-p', 'scenario:=goalkeeper', '-p', 'episode_timeout:=10.0'],
        ['-p', f'checkpoint:={checkpoint}', '-p', 'checkpoint_every:=0'],
        ['-p', 'stale_timeout:=5.0'])
    assert watcher.spin_until(lambda: len(statuses) > 50, 30.0), procs['learner'].output()
    result = ros2(ros_env, 'param', 'set', '/learner_node', 'learn_skills', 'false')
    assert result.returncode == 0, result.stderr
    assert wait_until(lambda: 'learn_skills now False' in procs['learner'].output(), 5.0)
    count = len(statuses)

    def skills_begun_since(index: int) -> int:
        return sum(1 for s in statuses[index:] if s.skill_age == 0 and s.active_skill)

    assert watcher.spin_until(lambda: skills_begun_since(count) >= 2, 30.0)
    _save(watcher, tmp_path / 'b.npz')
    count = len(statuses)
    assert watcher.spin_until(lambda: skills_begun_since(count) >= 10, 60.0)
    _save(watcher, tmp_path / 'c.npz')
    b, c = _weights(tmp_path / 'b.npz'), _weights(tmp_path / 'c.npz')
    assert all(np.array_equal(b[k], c[k]) for k in b if k.startswith('skill_'))
    assert not np.array_equal(b['selector'], c['selector'])  # the selection still learns
    assert not statuses[-1].learn_skills and statuses[-1].learn_selection


ANSWER_MS = 20.0
"""The learner's median answer, a fifth of a 100 ms cycle: quiet runs answer in 1-3 ms, and a
fresh-clone CI run on this loaded 2-core machine measured 5.6 ms."""


def test_realtime_graph_runs_at_10_hz_and_answers_within_milliseconds(ros_domain: int) -> None:
    probe = measure(GraphOptions(mode='realtime'), 5.0)
    for topic in probe.arrivals:
        assert probe.rate(topic) == pytest.approx(10.0, rel=0.1), topic
    latency = probe.latencies_ms()
    assert latency.size >= 40
    p50, p99 = np.percentile(latency, [50, 99])
    print(f'learner answer latency: p50 {p50:.2f} ms, p99 {p99:.2f} ms')
    assert 0.0 < p50 < ANSWER_MS


def test_a_valid_marked_state_with_absurd_features_is_refused_and_counted(
        spawn: Callable[..., Child], watcher: Watcher) -> None:
    """A foreign publisher on world_state: NaN, inf and 1e308 features get stops, not learning."""
    commands: list[Command] = []
    statuses: list[LearnerStatus] = []
    reports: list[DiagnosticArray] = []
    watcher.node.create_subscription(Command, COMMAND, commands.append, 10)
    watcher.node.create_subscription(LearnerStatus, LEARNER_STATUS, statuses.append,
                                     STREAM_QOS)
    watcher.node.create_subscription(DiagnosticArray, DIAGNOSTICS, reports.append, 10)
    injector = watcher.node.create_publisher(WorldState, WORLD_STATE, STREAM_QOS)
    learner = spawn('learner_node', ROS2, 'run', 'learner_node', 'learner_node', '--ros-args',
                    '-p', 'diagnostics_period:=0.2')
    assert watcher.spin_until(lambda: injector.get_subscription_count() >= 1, 30.0), (
        learner.output())
    state = perceive(WorldModelProcessor(), reset(World(seed=2), 'goalkeeper', EpisodeEnd.NONE))
    for i, value in enumerate([math.nan, math.inf, 1e308] * 4):
        bad = world_state_to_msg(state)
        bad.cycle, bad.ball_dist = i, value
        injector.publish(bad)
        watcher.spin_until(lambda: False, 0.05)

    def counted() -> dict[str, str]:
        mine = [s for r in reports for s in r.status if s.name == 'learner_node: input']
        return {kv.key: kv.value for kv in mine[-1].values} if mine else {}

    assert watcher.spin_until(lambda: int(counted().get('refused_states', 0)) == 12, 10.0), (
        learner.output())
    assert 'ball_dist is' in counted()['last_refusal']
    assert all(c.safety_stop and (c.v, c.omega, c.kick) == (0.0, 0.0, False) for c in commands)
    assert commands and statuses[-1].total_steps == 0
    assert learner.poll() is None and 'Traceback' not in learner.output()
    assert 'ball_dist is' in learner.output()


LOCKSTEP_FLOOR = 50.0
"""Cycles per second the three-process lockstep graph sustains at the least: 411-550 quiet on
this 2-core machine, 75-130 measured under load with the view and a probe beside it."""


def test_the_bench_reads_the_lockstep_rate_off_the_cycle_counter(ros_domain: int) -> None:
    """Unwatched, the lockstep graph runs far faster than 10 Hz; each node's CPU is counted."""
    seconds = 3.0
    run = lockstep_rate(GraphOptions(mode='lockstep', episode_timeout=20.0, view=False), seconds)
    print(f'lockstep: {run.rate:.0f} cycles/s, of a core: {run.cpu}')
    assert set(run.cpu) == {'sim_node', 'worldmodel_node', 'learner_node'}
    assert all(0.0 < share <= os.cpu_count() for share in run.cpu.values())
    assert run.rate >= LOCKSTEP_FLOOR
    assert run.cycles == pytest.approx(run.rate * seconds, rel=0.3)
