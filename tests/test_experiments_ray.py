"""Experiments on Ray: the pool's CSVs, a worker killed mid-task, ``--ray``'s address checked.

Each Ray instance is the test's own (its own temp directory, no dashboard) and is shut down
even when the test fails; then no process of it may be left.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from functools import partial
from pathlib import Path

import pytest
import ray
from conftest import wait_until

from learner_node.experiments import ExperimentError, Task, run_experiment
from learner_node.experiments.cli import main
from learner_node.experiments.executors import LOCAL, RayExecutor, ray_address
from learner_node.experiments.runner import run_task

pytestmark = [pytest.mark.slow, pytest.mark.timeout(900)]

COMMAND_TIMEOUT = 600.0
"""Seconds for ``experiment fig1 --ray`` of ``SMALL``: about 60-130 s here, and it ran past 400 s
once in a CI run beside two experiment workers."""

SMALL = ['--seeds', '2', '--episodes', '4', '--pretrain', '10', '--workers', '2']
"""A small fig1: 2 seeds of its 3 variants, 4 episodes, 10 pre-training executions a skill."""
VICTIM = ('handcoded', 1)
"""The (variant, seed) whose worker ``dying_task`` kills."""


def _ray_processes(temp_dir: Path) -> dict[int, str]:
    """The Ray instance's processes in ``temp_dir`` and Ray workers: pid -> command line."""
    found = {}
    for proc in Path('/proc').iterdir():
        try:
            cmdline = (proc / 'cmdline').read_bytes().replace(b'\0', b' ').decode()
        except (OSError, ValueError):
            continue
        if str(temp_dir) in cmdline or cmdline.startswith('ray::'):
            found[int(proc.name)] = cmdline[:120]
    return found


def _started_by_the_test(pid: int, temp_dir: Path) -> bool:
    """Whether a process belongs to the test's Ray: it holds a file open in ``temp_dir``.

    A Ray agent's command line (``ray::DashboardAgent``) does not name the directory, nor does
    its environment, but its logs are there; a ``ray::`` process of another Ray on the machine
    is not the test's to kill.
    """
    try:
        opened = [os.readlink(fd) for fd in (Path('/proc') / str(pid) / 'fd').iterdir()]
    except OSError:
        return False
    return any(path.startswith(f'{temp_dir}/') for path in opened)


@pytest.fixture
def ray_dir(monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    """A temp directory for the test's Ray (short: Ray's socket paths are limited in length).

    Ray started in this process is shut down afterwards, even on failure; then no process of
    it may be left.
    """
    temp_dir = Path(tempfile.mkdtemp(prefix='ray', dir='/tmp'))
    monkeypatch.setenv('RAY_TMPDIR', str(temp_dir))
    try:
        yield temp_dir
    finally:
        ray.shutdown()
        left = not wait_until(lambda: not _ray_processes(temp_dir), timeout=60.0, interval=0.5)
        processes = _ray_processes(temp_dir)
        for pid in processes:  # reported below, but not left running
            if _started_by_the_test(pid, temp_dir):
                with contextlib.suppress(ProcessLookupError):
                    os.kill(pid, signal.SIGKILL)
        shutil.rmtree(temp_dir, ignore_errors=True)
    assert not left, f'Ray processes left: {processes}'


@pytest.fixture
def local_ray(ray_dir: Path) -> Iterator[None]:
    """A real Ray instance of 2 CPUs in this process, for executors that use it as it is."""
    ray.init(num_cpus=2, include_dashboard=False, _temp_dir=str(ray_dir / 'ray'),
             logging_level='warning')
    # The test-only task function below must reach the workers, which cannot import tests/.
    ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])
    try:
        yield
    finally:
        ray.cloudpickle.unregister_pickle_by_value(sys.modules[__name__])


def dying_task(attempts: Path, deaths: int, task: Task) -> list[list]:
    """``run_task``, except that ``VICTIM``'s worker kills itself mid-task at first.

    It dies (SIGKILL, as when its process or node is lost) at its first ``deaths`` attempts;
    each attempt writes its worker's pid as a line of ``attempts``.
    """
    if (task.variant, task.seed) == VICTIM:
        with attempts.open('a') as f:
            f.write(f'{os.getpid()}\n')
        if len(attempts.read_text().splitlines()) <= deaths:
            time.sleep(0.5)
            os.kill(os.getpid(), signal.SIGKILL)
    return run_task(task)


def _csvs(directory: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(directory.glob('*.csv'))}


def test_local_ray_writes_the_pools_csvs(tmp_path: Path, ray_dir: Path) -> None:
    """``experiment fig1 --ray`` gives the pool's CSVs byte for byte.

    The command starts its own Ray and shuts it down; into a pipe its progress is short lines.
    """
    command = subprocess.Popen([sys.executable, '-m', 'learner_node.experiments.cli', 'fig1',
                                *SMALL, '--out', str(tmp_path / 'ray'), '--ray'],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               start_new_session=True)
    try:
        _, stderr = command.communicate(timeout=COMMAND_TIMEOUT)
    except BaseException:  # a timeout, the test's own timeout, Ctrl-C
        os.killpg(command.pid, signal.SIGKILL)  # the command and the Ray it started
        command.wait()
        raise
    assert command.returncode == 0, stderr
    assert 'fig1: 0/6 tasks, 2 running, 0 failed' in stderr
    assert 'fig1: 6/6 tasks, 0 running, 0 failed' in stderr
    assert stderr.count(' done in ') == 6 and '\r' not in stderr
    assert main(['fig1', *SMALL, '--out', str(tmp_path / 'pool')]) == 0
    pool, on_ray = _csvs(tmp_path / 'pool' / 'fig1'), _csvs(tmp_path / 'ray' / 'fig1')
    assert len(pool) == 6 and on_ray == pool
    assert not _ray_processes(ray_dir), 'the command left Ray running'


def test_a_killed_worker_is_retried(tmp_path: Path, local_ray: None) -> None:
    attempts = tmp_path / 'attempts'
    with RayExecutor(LOCAL, workers=2, retries=1) as executor:
        summary = run_experiment('fig1', seeds=2, episodes=4, workers=2, out=tmp_path,
                                 pretrain_executions=10, executor=executor,
                                 task_function=partial(dying_task, attempts, 1))
    assert ray.is_initialized(), 'an executor shut down a Ray it did not start'
    pids = attempts.read_text().split()
    assert len(pids) == 2 and pids[0] != pids[1]
    assert summary['resumed_tasks'] == 0 and 'Ray on this machine (2 CPUs)' in summary['executor']
    victim = tmp_path / 'fig1' / 'handcoded_seed1.csv'
    assert len(_csvs(tmp_path / 'fig1')) == 6 and len(victim.read_text().splitlines()) == 5


def test_a_worker_killed_every_time_is_reported_and_the_others_kept(
        tmp_path: Path, local_ray: None, capsys: pytest.CaptureFixture[str]) -> None:
    attempts = tmp_path / 'attempts'
    with RayExecutor(LOCAL, workers=2, retries=1) as executor, pytest.raises(
            ExperimentError, match=r'1 of 6 tasks failed \(handcoded_seed1\.csv\)'):
        run_experiment('fig1', seeds=2, episodes=4, workers=2, out=tmp_path,
                       pretrain_executions=10, executor=executor,
                       task_function=partial(dying_task, attempts, 99))
    assert len(attempts.read_text().split()) == 2  # the first attempt and its one retry
    assert 'fig1: handcoded seed 1 FAILED after' in capsys.readouterr().err
    kept = _csvs(tmp_path / 'fig1')
    assert len(kept) == 5 and 'handcoded_seed1.csv' not in kept


@pytest.mark.parametrize('address', ['auto', 'head:6379', 'ray://head.lan:10001',
                                     '10.1.2.3:6379', '[::1]:6379', LOCAL])
def test_good_ray_addresses_are_taken(address: str) -> None:
    assert ray_address(address) == address


@pytest.mark.parametrize('address', ['fig1', 'head', 'head:', ':6379', 'head:0', 'head:65536',
                                     'head:63a', 'http://head:6379', 'ray://head', 'a b:1', ''])
def test_bad_ray_addresses_are_refused_clearly(address: str,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exited:
        main(['fig1', '--ray', address])
    assert exited.value.code == 2
    error = capsys.readouterr().err
    assert f'argument --ray: {address!r} is not a Ray address: give auto' in error


def test_an_unreachable_cluster_is_named_at_once(tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    with socket.socket() as probe:  # a port nothing listens on
        probe.bind(('127.0.0.1', 0))
        port = probe.getsockname()[1]
    start = time.monotonic()
    assert main(['fig1', *SMALL, '--out', str(tmp_path), '--ray', f'127.0.0.1:{port}']) == 1
    assert time.monotonic() - start < 30.0
    assert f'nothing answers at 127.0.0.1:{port}' in capsys.readouterr().err
    assert not ray.is_initialized() and not (tmp_path / 'fig1').exists()


def test_ray_is_imported_only_for_ray(tmp_path: Path) -> None:
    arguments = ['fig1', '--seeds', '1', '--episodes', '2', '--pretrain', '2', '--workers', '1',
                 '--out', str(tmp_path)]
    code = ('import sys; from learner_node.experiments.cli import main; '
            f"main({arguments!r}); print('ray' in sys.modules)")
    run = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         timeout=300, check=True)
    assert run.stdout.splitlines()[-1] == 'False'
