"""sim_node in its graph: 10 Hz in real time, cycle-for-cycle in lockstep, robust to bad input."""

from __future__ import annotations

import itertools
import math
import statistics
import time
from collections.abc import Callable

import pytest
from conftest import ROS2
from listeners import Listener
from test_graph import ros2, start_sim

from soccer_bringup.processes import Child
from soccer_interfaces.msg import Command, WorldModel
from soccer_interfaces.srv import ResetEpisode
from worldmodel_node.topics import COMMAND, COMMAND_QOS

pytestmark = [pytest.mark.ros, pytest.mark.timeout(180)]


@pytest.mark.slow
def test_realtime_mode_publishes_at_ten_hertz(spawn: Callable[..., Child],
                                              listener: Listener) -> None:
    start_sim(spawn)
    arrivals: list[tuple[float, int]] = []
    listener.node.create_subscription(
        WorldModel, 'world_model', lambda m: arrivals.append((time.monotonic(), m.cycle)), 10)
    assert listener.spin_until(lambda: len(arrivals) > 2, 20.0)
    assert listener.spin_until(lambda: arrivals[-1][0] - arrivals[1][0] >= 12.0, 30.0)
    (t0, c0), (t1, c1) = arrivals[1], arrivals[-1]
    assert (c1 - c0) / (t1 - t0) == pytest.approx(10.0, rel=0.02)
    gaps = [b[0] - a[0] for a, b in itertools.pairwise(arrivals[1:])]
    assert statistics.median(gaps) == pytest.approx(0.1, abs=0.01)
    assert [c for _, c in arrivals[1:]] == list(range(c0, c1 + 1))  # none lost, none doubled


class Answerer:
    """Answers every world model with a command for its cycle, and logs the order of events."""

    def __init__(self, listener: Listener, v: float = 0.3, omega: float = 0.5) -> None:
        self.events: list[tuple[str, int]] = []
        self._pub = listener.node.create_publisher(Command, COMMAND, COMMAND_QOS)
        self._v, self._omega = v, omega
        listener.node.create_subscription(WorldModel, 'world_model', self._on_model, 10)

    def _on_model(self, msg: WorldModel) -> None:
        self.events.append(('model', msg.cycle))
        self._pub.publish(Command(header=msg.header, source=msg.source, cycle=msg.cycle,
                                  v=self._v, omega=self._omega))
        self.events.append(('command', msg.cycle))


def test_lockstep_holds_the_first_cycle_until_someone_answers(
        spawn: Callable[..., Child], listener: Listener) -> None:
    sim = start_sim(spawn, '-p', 'mode:=lockstep', '-p', 'lockstep_timeout:=0.2')
    listener.spin_until(lambda: False, 1.5)
    assert len({m.cycle for m in listener.models}) <= 1  # no command publisher: no stepping
    assert 'no command for cycle' not in sim.output()


def test_lockstep_answers_cycle_for_cycle(spawn: Callable[..., Child],
                                          listener: Listener) -> None:
    answerer = Answerer(listener)  # subscribed before the first cycle is published
    sim = start_sim(spawn, '-p', 'mode:=lockstep', '-p', 'lockstep_timeout:=5.0')
    assert listener.spin_until(lambda: len(answerer.events) >= 400, 60.0), sim.output()
    cycles = [c for kind, c in answerer.events if kind == 'model']
    assert cycles == list(range(cycles[0], cycles[0] + len(cycles)))
    # Far faster than real time: lockstep waits for answers, not for the clock.
    start = time.monotonic()
    n = len(cycles)
    listener.spin_until(lambda: len(answerer.events) >= 2 * n + 200, 30.0)
    rate = (len(answerer.events) / 2 - n) / (time.monotonic() - start)
    assert rate > 50.0
    assert 'no command for cycle' not in sim.output()


def test_lockstep_proceeds_with_a_stop_when_no_answer_comes(spawn: Callable[..., Child],
                                                            listener: Listener) -> None:
    # A learner that is connected (publishes on command) but never answers.
    silent = listener.node.create_publisher(Command, COMMAND, COMMAND_QOS)
    sim = start_sim(spawn, '-p', 'mode:=lockstep', '-p', 'lockstep_timeout:=0.2')
    assert listener.spin_until(lambda: len(listener.models) >= 5, 20.0)
    del silent
    cycles = [m.cycle for m in listener.models]
    assert cycles == list(range(cycles[0], cycles[0] + len(cycles)))
    assert all(abs(m.v) < 0.2 for m in listener.models)
    assert 'no command for cycle' in sim.output()


def test_bad_commands_are_rejected_counted_and_never_crash(
        spawn: Callable[..., Child], listener: Listener, ros_env: dict[str, str]) -> None:
    sim = start_sim(spawn, '-p', 'scenario:=approachBall')
    for values in ('{v: .nan, omega: 0.0}', '{v: 0.0, omega: .inf}', '{v: 50.0, omega: -90.0}'):
        result = ros2(ros_env, 'topic', 'pub', '-t', '3', '-r', '20', 'command',
                      'soccer_interfaces/msg/Command', values)
        assert result.returncode == 0, result.stderr
    count = len(listener.models)
    assert listener.spin_until(lambda: len(listener.models) >= count + 5, 10.0)
    model = listener.models[-1]
    assert all(math.isfinite(v) for v in (model.x, model.y, model.theta, model.v, model.omega))
    assert abs(model.v) <= 1.0 + 0.3
    assert sim.poll() is None
    out = sim.output()
    assert 'rejected a non-finite command' in out and 'clamped a command' in out


def test_reset_service_starts_a_new_episode_of_another_scenario(
        spawn: Callable[..., Child], listener: Listener) -> None:
    start_sim(spawn)
    client = listener.node.create_client(ResetEpisode, '/sim_node/reset')
    assert client.wait_for_service(timeout_sec=10.0)

    def call(scenario: str, seed: int = -1) -> ResetEpisode.Response:
        future = client.call_async(ResetEpisode.Request(scenario=scenario, seed=seed))
        assert listener.spin_until(future.done, 10.0)
        return future.result()

    bad = call('nope')
    assert not bad.success and 'unknown scenario' in bad.message
    good = call('turnBall', seed=5)
    assert good.success and good.episode >= 2
    assert listener.spin_until(lambda: listener.models and listener.models[-1].episode
                               == good.episode, 5.0)
    first = next(m for m in listener.models if m.episode == good.episode)
    assert first.last_episode_end == WorldModel.END_RESET
    assert first.ball_in_fingers  # turnBall starts with the ball held


def test_scenario_and_kicker_parameters_are_checked(spawn: Callable[..., Child],
                                                    ros_env: dict[str, str]) -> None:
    start_sim(spawn)
    refused = ros2(ros_env, 'param', 'set', '/sim_node', 'scenario', 'basketball')
    assert refused.returncode == 0 and 'scenario must be one of' in refused.stderr  # as Jazzy
    assert ros2(ros_env, 'param', 'set', '/sim_node', 'kicker', 'strong').returncode == 0
    kicker = ros2(ros_env, 'param', 'get', '/sim_node', 'kicker').stdout
    assert kicker == 'String value is: strong\n'


def test_a_bad_parameter_at_start_is_a_clear_error(spawn: Callable[..., Child]) -> None:
    sim = spawn('sim_node', ROS2, 'run', 'sim_node', 'sim_node', '--ros-args',
                '-p', 'scenario:=basketball')
    sim.process.wait(timeout=30)
    assert sim.poll() != 0
    assert "scenario='basketball'" in sim.output()




@pytest.mark.parametrize('use_cmd_vel', [True, False])
def test_cmd_vel_mirror_drives_only_when_asked(spawn: Callable[..., Child], listener: Listener,
                                               use_cmd_vel: bool) -> None:
    start_sim(spawn, '-p', 'scenario:=approachBall', '-p', f'use_cmd_vel:={use_cmd_vel}')
    spawn('twist', ROS2, 'topic', 'pub', '-r', '20', 'cmd_vel', 'geometry_msgs/msg/Twist',
          '{angular: {z: 1.0}}')
    turned = listener.spin_until(lambda: bool(listener.models)
                                 and listener.models[-1].omega > 0.8, 8.0)
    assert turned == use_cmd_vel
