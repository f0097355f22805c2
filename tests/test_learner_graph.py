"""The three-process graph: sim_node -> worldmodel_node -> learner_node -> sim_node."""

from __future__ import annotations

import re
import time
from collections.abc import Callable
from pathlib import Path

import pytest
from conftest import ROS2, wait_until
from test_graph import Listener, ros2

from learner_node.checkpoint import load, save
from learner_node.hierarchy import HierarchicalAgent
from learner_node.skills import SKILL_NAMES
from learner_node.trainer import HeadlessGame, pretrain
from sim_node.world import World
from soccer_bringup.processes import Child
from soccer_interfaces.msg import Command, WorldState
from worldmodel_node.topics import COMMAND, STREAM_QOS, WORLD_STATE

pytestmark = [pytest.mark.ros, pytest.mark.timeout(300)]
EPISODE_LINE = re.compile(r'episode (\d+): (\w+), return (-?\d+) in (\d+) cycles')


class Watcher(Listener):
    """A test node that does not subscribe to world_model.

    So sim_node waits for the graph's own subscriber, worldmodel_node, before its first cycle.
    """

    def __init__(self) -> None:
        super().__init__()
        self.node.destroy_subscription(self._models_subscription)


@pytest.fixture
def listener(ros_domain: int) -> Watcher:
    watcher = Watcher()
    yield watcher
    watcher.close()


def start_graph(spawn: Callable[..., Child], listener: Listener, sim_args: list[str],
                learner_args: list[str], worldmodel_args: list[str] = ()) -> dict[str, Child]:
    """Learner and world-model node first; the simulator once they are connected."""
    learner = spawn('learner_node', ROS2, 'run', 'learner_node', 'learner_node', '--ros-args',
                    *learner_args)
    worldmodel = spawn('worldmodel_node', ROS2, 'run', 'worldmodel_node', 'worldmodel_node',
                       '--ros-args', *worldmodel_args)
    node = listener.node
    assert listener.spin_until(
        lambda: node.count_publishers('/' + WORLD_STATE) >= 1
        and node.count_subscribers('/' + WORLD_STATE) >= 1, 30.0), learner.output()
    listener.spin_until(lambda: False, 1.0)  # their own discovery of each other (< 1 s here)
    sim = spawn('sim_node', ROS2, 'run', 'sim_node', 'sim_node', '--ros-args', *sim_args)
    return {'learner': learner, 'worldmodel': worldmodel, 'sim': sim}


def graph_episodes(learner: Child) -> list[tuple[int, str, int, int]]:
    return [(int(a), b, int(c), int(d)) for a, b, c, d in EPISODE_LINE.findall(learner.output())]


def test_lockstep_graph_equals_the_headless_trainer(spawn: Callable[..., Child],
                                                    listener: Listener, tmp_path: Path) -> None:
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
        spawn, listener,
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
        spawn: Callable[..., Child], listener: Listener, tmp_path: Path,
        ros_env: dict[str, str]) -> None:
    commands: list[tuple[float, Command]] = []
    states: list[tuple[float, WorldState]] = []
    listener.node.create_subscription(Command, COMMAND,
                                      lambda m: commands.append((time.monotonic(), m)), 10)
    listener.node.create_subscription(WorldState, WORLD_STATE,
                                      lambda m: states.append((time.monotonic(), m)), STREAM_QOS)
    checkpoint = tmp_path / 'learner.npz'
    procs = start_graph(spawn, listener, ['-p', 'scenario:=approachBall'],
                        ['-p', f'checkpoint:={checkpoint}', '-p', 'checkpoint_every:=1'])
    assert listener.spin_until(lambda: len(commands) >= 20, 30.0), procs['learner'].output()
    # Each command answers the cycle of a world state, within a cycle.
    answered = {m.cycle for _, m in commands}
    assert {m.cycle for _, m in states if m.valid} - answered <= {states[-1][1].cycle}
    procs['sim'].stop()
    stopped = time.monotonic()
    assert listener.spin_until(lambda: commands and commands[-1][1].safety_stop, 5.0)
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
