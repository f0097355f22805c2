"""The four nodes answer --help, refuse unknown arguments and bad parameter values in one line."""

from __future__ import annotations

import subprocess

import pytest
from conftest import ROS2

pytestmark = [pytest.mark.ros, pytest.mark.timeout(120)]

NODES = {('sim_node', 'sim_node'): ('min_subscribers', '0'),
         ('worldmodel_node', 'worldmodel_node'): ('stale_timeout', 'notafloat'),
         ('learner_node', 'learner_node'): ('seed', 'notanint'),
         ('robot_bridge', 'robot_bridge'): ('robot_port', '70000')}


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
