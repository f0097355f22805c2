"""The four nodes answer --help, refuse bad arguments in one line, and end cleanly on Ctrl-C."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from collections.abc import Callable

import pytest
import rclpy
from conftest import ROS2, bridge_ports_args, wait_until
from diagnostic_msgs.msg import DiagnosticArray
from listeners import Watcher
from rclpy.node import Node
from rclpy.task import Task

from soccer_bringup.processes import Child
from worldmodel_node.node_support import _unraisable, run_node
from worldmodel_node.topics import DIAGNOSTICS

pytestmark = [pytest.mark.ros, pytest.mark.timeout(120)]

NODES = {('sim_node', 'sim_node'): ('min_subscribers', '0'),
         ('worldmodel_node', 'worldmodel_node'): ('stale_timeout', 'notafloat'),
         ('learner_node', 'learner_node'): ('seed', 'notanint'),
         ('robot_bridge', 'robot_bridge'): ('robot_port', '70000'),
         ('worldmodel_node', 'field_view'): ('ball_memory', 'notafloat')}


def run(env: dict[str, str], package: str, executable: str,
        *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([ROS2, 'run', package, executable, *args], capture_output=True,
                          text=True, env=env, timeout=60, cwd='/')


@pytest.mark.parametrize(('package', 'executable'), list(NODES))
def test_help_lists_the_parameters_and_starts_nothing(package: str, executable: str,
                                                      ros_env: dict[str, str]) -> None:
    result = run(ros_env, package, executable, '--help')
    parameter, _ = NODES[package, executable]
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith(f'usage: {executable} ')
    assert f'\n  {parameter} (' in result.stdout
    assert result.stderr == ''


@pytest.mark.parametrize(('package', 'executable'), list(NODES))
def test_unknown_arguments_and_bad_parameters_are_one_line_errors(
        package: str, executable: str, ros_env: dict[str, str]) -> None:
    nonsense = run(ros_env, package, executable, 'nonsense', '--fast')
    assert nonsense.returncode == 2
    assert nonsense.stderr == (f'{executable}: unknown arguments nonsense --fast (parameters '
                               'go after --ros-args -p name:=value; see --help)\n')
    parameter, value = NODES[package, executable]
    bad = run(ros_env, package, executable, '--ros-args', '-p', f'{parameter}:={value}')
    assert bad.returncode == 2, bad.stderr
    assert 'Traceback' not in bad.stderr and bad.stderr.startswith(f'{executable}: ')
    assert parameter in bad.stderr and len(bad.stderr.strip().splitlines()) == 1


READY = {'sim_node': 'simulating', 'worldmodel_node': 'following source',
         'learner_node': 'learning:', 'robot_bridge': 'bridging', 'field_view': 'drawing'}
"""What each executable logs once it runs."""


@pytest.mark.parametrize(('package', 'executable', 'times'),
                         [(p, e, 5 if p == 'robot_bridge' else 1) for p, e in NODES])
def test_ctrl_c_ends_every_node_cleanly(package: str, executable: str, times: int,
                                        spawn: Callable[..., Child]) -> None:
    """SIGINT at any moment of spinning: exit 0, no traceback (it once raced in rclpy.spin)."""
    for attempt in range(times):
        ports = ['--ros-args', *bridge_ports_args()] if package == 'robot_bridge' else []
        node = spawn(f'{executable}{attempt}', ROS2, 'run', package, executable, *ports)
        assert wait_until(lambda node=node: READY[executable] in node.output(), 30.0), (
            node.output())
        time.sleep(0.1 * attempt)  # a different moment of the spin each time
        assert node.stop() == 0, node.output()
        assert 'Traceback' not in node.output() and 'RCLError' not in node.output()


@pytest.mark.parametrize(('package', 'executable', 'status'), [
    ('worldmodel_node', 'worldmodel_node', 'worldmodel_node: input'),
    ('learner_node', 'learner_node', 'learner_node: input'),
    ('robot_bridge', 'robot_bridge', 'robot_bridge: link')])
def test_diagnostics_period_set_at_run_time_takes_effect(
        package: str, executable: str, status: str, spawn: Callable[..., Child],
        watcher: Watcher, ros_env: dict[str, str]) -> None:
    arrivals: list[float] = []
    watcher.node.create_subscription(
        DiagnosticArray, DIAGNOSTICS,
        lambda m: arrivals.extend(time.monotonic() for s in m.status if s.name == status), 10)
    ports = ['--ros-args', *bridge_ports_args()] if package == 'robot_bridge' else []
    node = spawn(executable, ROS2, 'run', package, executable, *ports)
    assert watcher.spin_until(lambda: len(arrivals) >= 2, 30.0), node.output()
    result = subprocess.run([ROS2, 'param', 'set', f'/{executable}', 'diagnostics_period',
                             '0.1'], capture_output=True, text=True, env=ros_env, timeout=60)
    assert result.returncode == 0, result.stderr
    count = len(arrivals)
    assert watcher.spin_until(lambda: len(arrivals) >= count + 12, 5.0), arrivals[-5:]
    fast = arrivals[-10:]
    assert (fast[-1] - fast[0]) / 9 < 0.4  # every 0.1 s now, not every 1 s


def test_a_failure_while_shutting_down_is_a_clean_stop(ros_domain: int,
                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    """Ctrl-C can close the context under a subscription being taken: not an error."""
    def spin(node: Node, executor: object = None) -> None:
        rclpy.shutdown()
        raise RuntimeError('Unable to convert call argument 0 to Python object')

    monkeypatch.setattr(rclpy, 'spin', spin)
    assert run_node(lambda: Node('probe'), ['probe']) == 0


def test_a_ctrl_c_inside_a_message_s_conversion_is_a_clean_stop(
        ros_domain: int, monkeypatch: pytest.MonkeyPatch) -> None:
    """pybind11 turns a Ctrl-C inside take_message into a RuntimeError, context still open."""
    def spin(node: Node, executor: object = None) -> None:
        try:
            signal.raise_signal(signal.SIGINT)
        except KeyboardInterrupt:
            raise RuntimeError("Unable to convert call argument '0' to Python object") from None

    monkeypatch.setattr(rclpy, 'spin', spin)
    monkeypatch.setattr(rclpy, 'ok', lambda **kwargs: True)  # rclpy's thread has not run yet
    before = signal.getsignal(signal.SIGINT)
    assert run_node(lambda: Node('probe'), ['probe']) == 0
    assert signal.getsignal(signal.SIGINT) is before


def test_a_failure_while_running_is_raised(ros_domain: int,
                                           monkeypatch: pytest.MonkeyPatch) -> None:
    def spin(node: Node, executor: object = None) -> None:
        raise RuntimeError('a real failure')

    monkeypatch.setattr(rclpy, 'spin', spin)
    with pytest.raises(RuntimeError, match='a real failure'):
        run_node(lambda: Node('probe'), ['probe'])
    assert not rclpy.ok()


PROBE = """
import json, os, signal, threading
from rclpy.node import Node
from rclpy.signals import get_current_signal_handlers_options
from worldmodel_node.node_support import run_node
seen = {}
class Probe(Node):
    def __init__(self):
        super().__init__('probe')
        seen['running'] = get_current_signal_handlers_options().name
        threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT)).start()
    def destroy_node(self):
        seen['cleaning up'] = get_current_signal_handlers_options().name
        seen['sigterm while cleaning up'] = signal.getsignal(signal.SIGTERM).name
        super().destroy_node()
seen['sigterm before'] = signal.getsignal(signal.SIGTERM).name
seen['exit'] = run_node(Probe, ['probe'])
seen['sigterm after'] = signal.getsignal(signal.SIGTERM).name
print(json.dumps(seen))
"""
"""A node run by ``run_node`` in a fresh interpreter, Ctrl-C'd by itself; what it saw, JSON."""


def test_the_clean_up_runs_after_rclpys_signal_handling_has_ended(
        ros_env: dict[str, str]) -> None:
    """A Ctrl-C'd node is destroyed with rclpy's signal handling ended and SIGTERM held off.

    rclpy's signal thread, still triggering guard conditions the executor's shutdown had freed,
    killed the Foxglove bridge with SIGSEGV in CI. In a process of its own: what other tests
    did to pytest's signal handlers would change what rclpy reports.
    """
    result = subprocess.run([sys.executable, '-c', PROBE], capture_output=True, text=True,
                            env=ros_env, timeout=60, cwd='/')
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout) == {
        'sigterm before': 'SIG_DFL', 'running': 'ALL', 'cleaning up': 'NO',
        'sigterm while cleaning up': 'SIG_IGN', 'exit': 0, 'sigterm after': 'SIG_DFL'}


def test_only_rclpy_s_half_built_task_is_kept_quiet(monkeypatch: pytest.MonkeyPatch) -> None:
    """A Task left without attributes by a Ctrl-C in its __init__ is dropped; others reported."""
    reported: list[object] = []
    monkeypatch.setattr(sys, '__unraisablehook__', reported.append)
    with pytest.raises(AttributeError):
        Task.__new__(Task).__del__()
    half_built = type('Report', (), {'object': Task.__del__, 'exc_value': AttributeError('x')})
    other = type('Report', (), {'object': print, 'exc_value': AttributeError('y')})
    _unraisable(half_built)
    _unraisable(other)
    assert reported == [other]
