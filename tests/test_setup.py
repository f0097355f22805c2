"""``make setup`` from nothing: a fresh clone sets itself up, and a second run does no work.

CI runs on exactly such a clone; this test makes a clone of the committed HEAD beside it.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest
from conftest import ROOT

pytestmark = [pytest.mark.slow, pytest.mark.timeout(1500)]


def _clean_env() -> dict[str, str]:
    """The environment of a new shell: nothing of this venv or of ROS set."""
    drop = {'VIRTUAL_ENV', 'PYTHONPATH', 'LD_LIBRARY_PATH', 'AMENT_PREFIX_PATH',
            'CMAKE_PREFIX_PATH', '_ROS_WHEELS_BOOTSTRAP_COMPLETE', 'PYTHONHOME'}
    env = {k: v for k, v in os.environ.items() if k not in drop}
    venv_bin = str(Path(ROOT, '.venv', 'bin'))
    env['PATH'] = os.pathsep.join(p for p in env.get('PATH', '').split(os.pathsep)
                                  if p != venv_bin)
    return env


@pytest.fixture(scope='module')
def fresh_clone(tmp_path_factory: pytest.TempPathFactory) -> Path:
    if not (ROOT / '.git').exists():
        pytest.skip('not a git checkout')
    clone = tmp_path_factory.mktemp('fresh') / 'clone'
    subprocess.run(['git', 'clone', '-q', str(ROOT), str(clone)], check=True, timeout=120)
    yield clone
    shutil.rmtree(clone, ignore_errors=True)


def test_make_setup_from_nothing_then_nothing_to_do(fresh_clone: Path) -> None:
    env = _clean_env()
    env['PYTHONDONTWRITEBYTECODE'] = '1'  # as on the CI machines: the build still leaves .pyc
    first = subprocess.run(['make', 'setup'], cwd=fresh_clone, env=env, capture_output=True,
                           text=True, timeout=1200)
    assert first.returncode == 0, first.stdout[-3000:] + first.stderr[-3000:]
    assert '[setup] set up in' in first.stdout

    second = subprocess.run(['make', 'setup'], cwd=fresh_clone, env=env, capture_output=True,
                            text=True, timeout=120)
    assert second.returncode == 0, second.stderr
    assert '[setup] up to date in' in second.stdout
    assert '[setup] build:' not in second.stdout and '[setup] deps:' not in second.stdout

    # With nothing sourced, from anywhere: the ros2 command and plain imports work.
    venv = fresh_clone / '.venv'
    site = next(venv.glob('lib/python3.*/site-packages'))
    for package in ('setuptools', 'colcon_core', 'numpy', 'rclpy'):
        assert list((site / package / '__pycache__').glob('*.pyc')), f'{package}: no bytecode'
    exes = subprocess.run([str(venv / 'bin/ros2'), 'pkg', 'executables', 'sim_node'], cwd='/',
                          env=env, capture_output=True, text=True, timeout=60)
    assert 'sim_node sim_node' in exes.stdout.splitlines(), exes.stderr
    code = ('import soccer_interfaces.msg as m, sim_node.node, soccer_ros2cli.main, '
            'soccer_rosbag2.command, soccer_bringup.launcher, worldmodel_node.msgconv, '
            'learner_node, robot_bridge; '
            'print(m.WorldModel.__module__, sim_node.node.__file__)')
    imported = subprocess.run([str(venv / 'bin/python'), '-c', code], cwd='/', env=env,
                              capture_output=True, text=True, timeout=60)
    assert imported.returncode == 0, imported.stderr
    assert str(fresh_clone) in imported.stdout


def test_a_failing_step_stops_with_its_own_error(fresh_clone: Path) -> None:
    """A broken message definition stops the build step, naming it; later steps do not run."""
    msg = fresh_clone / 'ros_ws/src/soccer_interfaces/msg/Command.msg'
    original = msg.read_text()
    msg.write_text(original + 'not_a_type field_name\n')
    try:
        result = subprocess.run(['make', 'setup'], cwd=fresh_clone, env=_clean_env(),
                                capture_output=True, text=True, timeout=600)
    finally:
        msg.write_text(original)
    assert result.returncode != 0
    assert '[setup] FAILED in step build:' in result.stderr
    assert 'not_a_type' in result.stdout + result.stderr
    assert '[setup] ros2:' not in result.stdout
