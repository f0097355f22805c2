"""Shared test fixtures: ROS traffic on loopback, in a domain of each test's own.

Child processes started through ``spawn`` are always stopped, even when a test fails.
"""

from __future__ import annotations

import itertools
import os
import socket
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING

import pytest
import rclpy
from listeners import Listener, Watcher

from soccer_bringup.processes import Child
from soccer_ros2cli.api.ament import apply_graph_defaults

if TYPE_CHECKING:
    from sim_node.world import World

ROOT = Path(__file__).resolve().parent.parent
VENV_BIN = Path(sys.executable).parent
ROS2 = str(VENV_BIN / 'ros2')

# Discovery never leaves this machine, for the test process itself and everything it starts,
# and uses the project's Fast DDS profile, as the ros2 command and the launcher do.
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
apply_graph_defaults(os.environ)
_domains = itertools.count()


def _next_domain() -> int:
    """A ROS_DOMAIN_ID for one test: 100..199, spread by pid so parallel runs never meet."""
    return 100 + (os.getpid() * 7 + next(_domains)) % 100


@pytest.fixture
def ros_domain() -> Iterator[int]:
    """A domain of the test's own, also set for in-process nodes; restored afterwards."""
    domain = _next_domain()
    old = os.environ.get('ROS_DOMAIN_ID')
    os.environ['ROS_DOMAIN_ID'] = str(domain)
    yield domain
    if old is None:
        os.environ.pop('ROS_DOMAIN_ID', None)
    else:
        os.environ['ROS_DOMAIN_ID'] = old


@pytest.fixture
def ros_env(ros_domain: int) -> dict[str, str]:
    """Environment for child processes: loopback discovery and the test's domain."""
    env = dict(os.environ)
    env['ROS_DOMAIN_ID'] = str(ros_domain)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env['PYTHONUNBUFFERED'] = '1'
    env['PYTHONFAULTHANDLER'] = '1'  # a child that hangs or crashes shows its threads' stacks
    return env


@pytest.fixture
def spawn(ros_env: dict[str, str]) -> Iterator[Callable[..., Child]]:
    """Start a child process in the test's domain; every child is stopped at teardown."""
    children: list[Child] = []

    def start(name: str, *cmd: str) -> Child:
        child = Child(name, list(cmd), env=ros_env, out=None)
        children.append(child)
        return child

    yield start
    for child in children:
        child.stop(timeout=5.0)


def wait_until(condition: Callable[[], bool], timeout: float, interval: float = 0.05) -> bool:
    """Poll ``condition`` until it holds or ``timeout`` seconds pass; return whether it held."""
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            return False
        time.sleep(interval)
    return True


def carried(world: World, v0: float, speeds: list[float]) -> list[bool]:
    """Whether the ball is between the learner's fingers after each cycle, straight ahead.

    The learner starts at ``v0`` m/s with the ball rolling along in its fingers, then is
    commanded each of ``speeds`` (m/s) in turn, without turning: braking loses the ball.
    """
    world.place_robot(world.learner, 0.0, 0.0, 0.0, v=v0)
    world.place_ball(*world.ball_in_front(world.learner), vx=v0)
    world.start_episode()
    return [world.step(v, 0.0).ball_in_fingers for v in speeds]


@pytest.fixture
def listener(ros_domain: int) -> Iterator[Listener]:
    """An in-test node keeping every world model, in the test's domain; closed afterwards."""
    node = Listener()
    yield node
    node.close()


@pytest.fixture
def watcher(ros_domain: int) -> Iterator[Watcher]:
    """An in-test node that does not subscribe to world_model, so sim_node waits for the graph."""
    node = Watcher()
    yield node
    node.close()


@pytest.fixture
def ports(ros_domain: int) -> tuple[int, int]:
    """(bridge port, robot port) of this test's own, next to its ROS domain."""
    base = 24000 + 10 * ros_domain
    return base, base + 1


def bridge_ports_args() -> list[str]:
    """``-p`` arguments giving robot_bridge two free loopback UDP ports of its own."""
    ports = []
    for _ in range(2):
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
            probe.bind(('127.0.0.1', 0))
            ports.append(probe.getsockname()[1])
    return ['-p', f'local_port:={ports[0]}', '-p', f'robot_port:={ports[1]}']


@pytest.fixture
def in_process(ros_domain: int) -> Iterator[None]:
    """The default rclpy context, for the project's nodes built in the test (quiet logs)."""
    rclpy.init(args=['--ros-args', '--log-level', 'fatal', *bridge_ports_args()])
    yield
    rclpy.try_shutdown()
