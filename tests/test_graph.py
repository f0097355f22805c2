"""Processes started with ``ros2 run`` talk over DDS, and the ros2 subset sees and steers them.

Each test runs in a ROS domain of its own with loopback-only discovery; every process is
stopped at teardown, pass or fail.
"""

from __future__ import annotations

import math
import re
import signal
import subprocess
import time
from collections.abc import Callable

import pytest
from conftest import ROS2, wait_until
from listeners import Listener

from soccer_bringup.processes import Child
from soccer_interfaces.msg import WorldModel
from worldmodel_node.topics import STREAM_QOS, WORLD_MODEL

pytestmark = [pytest.mark.ros, pytest.mark.timeout(120)]


def ros2(env: dict[str, str], *args: str, timeout: float = 30.0) -> subprocess.CompletedProcess:
    return subprocess.run([ROS2, *args], capture_output=True, text=True, env=env,
                          timeout=timeout, cwd='/')


def start_sim(spawn: Callable[..., Child], *ros_args: str) -> Child:
    sim = spawn('sim_node', ROS2, 'run', 'sim_node', 'sim_node', '--ros-args', *ros_args)
    assert wait_until(lambda: 'simulating' in sim.output(), 20.0), sim.output()
    return sim


def test_world_model_and_command_cross_between_processes(
        spawn: Callable[..., Child], listener: Listener) -> None:
    """sim_node publishes WorldModel; a second process's Command turns the robot."""
    start_sim(spawn, '-p', 'seed:=2', '-p', 'scenario:=approachBall')
    assert listener.spin_until(lambda: len(listener.models) >= 3, 20.0)
    still = listener.models[-1]
    assert still.source == 'sim/learner' and still.header.frame_id == 'field'
    pub = spawn('pub', ROS2, 'topic', 'pub', '-r', '20', 'command',
                'soccer_interfaces/msg/Command', '{v: 0.0, omega: 1.0}')
    assert listener.spin_until(lambda: listener.models[-1].omega > 0.8, 20.0), pub.output()
    turning = listener.models[-1]
    count = len(listener.models)
    assert listener.spin_until(lambda: len(listener.models) >= count + 10, 5.0)
    later = listener.models[-1]
    # 1 rad/s on the spot: 0.1 rad per cycle. Each heading has 1.5 degrees of noise, so the
    # difference of two has 0.037 rad: 0.15 rad is 4 sigma (0.1 failed once, 0.898 for 1.0).
    turned = math.remainder(later.theta - turning.theta, math.tau)
    assert turned == pytest.approx(0.1 * (later.cycle - turning.cycle), abs=0.15)
    assert math.hypot(later.x - turning.x, later.y - turning.y) < 0.2
    # Commands stop, so does the robot (command_timeout, 0.3 s of simulated time).
    pub.stop()
    assert listener.spin_until(lambda: abs(listener.models[-1].omega) < 0.2, 5.0)


def test_param_get_set_changes_a_running_node(
        spawn: Callable[..., Child], ros_env: dict[str, str], listener: Listener) -> None:
    start_sim(spawn)
    assert ros2(ros_env, 'param', 'get', '/sim_node', 'real_time_factor').stdout == \
        'Double value is: 1.0\n'
    assert ros2(ros_env, 'param', 'get', 'sim_node', 'robot_name').stdout == \
        'String value is: learner\n'
    result = ros2(ros_env, 'param', 'set', '/sim_node', 'real_time_factor', '2.0')
    assert (result.returncode, result.stdout) == (0, 'Set parameter successful\n')
    assert ros2(ros_env, 'param', 'get', '/sim_node', 'real_time_factor').stdout == \
        'Double value is: 2.0\n'
    # The change takes effect: 20 cycles of simulated time per wall-clock second.
    arrivals: list[tuple[float, int]] = []
    listener.node.create_subscription(
        WorldModel, WORLD_MODEL, lambda m: arrivals.append((time.monotonic(), m.cycle)),
        STREAM_QOS)
    assert listener.spin_until(lambda: len(arrivals) >= 2, 10.0)
    listener.spin_until(lambda: arrivals[-1][0] - arrivals[0][0] > 4.0, 10.0)
    settled = [a for a in arrivals if a[0] > arrivals[0][0] + 1.0]
    (t0, c0), (t1, c1) = settled[0], settled[-1]
    # Twice the 10 Hz (its precision is test_sim_node's; here the change is what counts).
    assert (c1 - c0) / (t1 - t0) == pytest.approx(20.0, rel=0.1)

    # A refused value is reported on stderr and, as ros2param's set verb returns nothing
    # then, the exit status is 0 (jazzy: ros2param/verb/set.py).
    refused = ros2(ros_env, 'param', 'set', '/sim_node', 'real_time_factor', '50.0')
    assert refused.returncode == 0 and refused.stdout == ''
    assert refused.stderr.startswith('Setting parameter failed: ')
    assert 'out of range' in refused.stderr
    huge = ros2(ros_env, 'param', 'set', '/sim_node', 'episode_timeout', '9' * 20)
    assert (huge.returncode, huge.stderr) == (
        0, f'Setting parameter failed: {"9" * 20} does not fit a 64-bit integer\n')
    read_only = ros2(ros_env, 'param', 'set', '/sim_node', 'seed', '4')
    assert read_only.returncode == 0 and 'read-only' in read_only.stderr
    # With a node named, ros2param lists its parameters without a '/node:' line.
    listing = ros2(ros_env, 'param', 'list', '/sim_node').stdout.split('\n')
    assert listing[0] == '  auto_reset' and '  real_time_factor' in listing
    assert ros2(ros_env, 'param', 'get', '/nobody', 'x', '--timeout', '1').stderr == \
        'Node not found\n'


def test_parameters_pass_through_ros2_run(spawn: Callable[..., Child],
                                          ros_env: dict[str, str]) -> None:
    start_sim(spawn, '-p', 'seed:=7', '-p', 'robot_name:=alpha', '-r', '__node:=sim_alpha')
    assert ros2(ros_env, 'param', 'get', '/sim_alpha', 'seed').stdout == 'Integer value is: 7\n'
    echo = ros2(ros_env, 'topic', 'echo', 'world_model', '--once', '--field', 'source')
    assert echo.stdout == 'sim/alpha\n---\n'


def test_topic_hz_reports_ten_hertz(spawn: Callable[..., Child],
                                    ros_env: dict[str, str]) -> None:
    start_sim(spawn)
    hz = spawn('hz', ROS2, 'topic', 'hz', 'world_model')
    assert wait_until(lambda: hz.output().count('average rate') >= 6, 30.0), hz.output()
    rates = [float(r) for r in re.findall(r'average rate: ([\d.]+)', hz.output())]
    assert rates[-1] == pytest.approx(10.0, rel=0.05)
    assert re.search(r'\tmin: [\d.]+s max: [\d.]+s std dev: [\d.]+s window: \d+', hz.output())


def test_node_and_topic_list_and_echo(spawn: Callable[..., Child],
                                      ros_env: dict[str, str]) -> None:
    start_sim(spawn)
    assert '/sim_node' in ros2(ros_env, 'node', 'list').stdout.split()
    topics = ros2(ros_env, 'topic', 'list', '-t').stdout.split('\n')
    assert '/world_model [soccer_interfaces/msg/WorldModel]' in topics
    assert '/clock [rosgraph_msgs/msg/Clock]' in topics
    assert '/command [soccer_interfaces/msg/Command]' in topics
    echo = ros2(ros_env, 'topic', 'echo', '/world_model', '--once')
    assert echo.returncode == 0
    assert echo.stdout.startswith('header:\n  stamp:\n    sec: ')
    assert '\nsource: sim/learner\n' in echo.stdout and echo.stdout.endswith('---\n')
    missing = ros2(ros_env, 'topic', 'echo', '/nothing_here', '--spin-time', '1')
    assert missing.returncode == 1
    assert 'Could not determine the type for the passed topic' in missing.stderr


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM])
def test_node_exits_cleanly_on_signals(spawn: Callable[..., Child], sig: int) -> None:
    sim = start_sim(spawn)
    sim.signal(sig)
    sim.process.wait(timeout=10)
    assert sim.poll() == 0, sim.output()
    assert 'Traceback' not in sim.output()
