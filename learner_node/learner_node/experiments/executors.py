"""Where an experiment's tasks run: worker processes of this machine, or Ray (local or a cluster).

Both executors run one function over jobs and yield each job's ``Outcome`` as it finishes, so
the runner keeps the results, shows progress and reports failures the same way whatever runs
the tasks. Ray is imported only when an experiment runs on it (its import takes seconds).
"""

from __future__ import annotations

import logging
import multiprocessing
import re
import signal
import socket
import time
import traceback
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from functools import partial
from typing import Any, Generic, TypeVar

J = TypeVar('J')
R = TypeVar('R')

LOCAL = 'local'
"""``--ray`` alone (or ``--ray local``): a Ray instance of this machine's own, started and
stopped by the executor."""
RAY_RETRIES = 2
"""Times a task whose Ray worker died (its process or its node lost) is played again before it
is reported failed; safe, as a task's outcome depends on its seeds only."""
RAY_PROBE_SECONDS = 10.0
"""How long a cluster's address may take to accept a connection before it is called unreachable
(``ray.init`` itself would retry for minutes)."""
RAY_LOGGING = logging.WARNING
"""Ray's own log level in the driver: its warnings (a worker died, a node was lost), no chatter."""
_HOST_PORT = re.compile(r'(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9]([A-Za-z0-9.-]*[A-Za-z0-9])?):(\d{1,5})')
_CLIENT = 'ray://'


class ExperimentError(RuntimeError):
    """An experiment could not run all its tasks (the others' outputs are kept for ``--resume``).

    Its tasks failed, or the Ray cluster it was to run on could not be reached.
    """


def _probe(address: str) -> None:
    """ExperimentError unless a cluster's ``HOST:PORT`` accepts a connection soon.

    ``local`` and ``auto`` are left to Ray, which tells at once when it finds no cluster.
    """
    match = _HOST_PORT.fullmatch(address.removeprefix(_CLIENT))
    if match is None:
        return
    try:
        socket.create_connection((match[1].strip('[]'), int(match[3])),
                                 timeout=RAY_PROBE_SECONDS).close()
    except OSError as error:
        raise ExperimentError(f'nothing answers at {address} ({error}): is a Ray head running '
                              f'there (ray start --head --port=PORT)?') from None


@dataclass(frozen=True)
class Outcome(Generic[J, R]):
    """A finished job: its result, or the error (a traceback) that ended it; its seconds."""

    job: J
    result: R | None
    error: str | None
    seconds: float


def attempt(function: Callable[[J], R], job: J) -> Outcome[J, R]:
    """``function(job)`` in a worker, with its seconds; its failure returned, not raised.

    Returned, so that one job cannot take the others down.
    """
    start = time.monotonic()
    try:
        result = function(job)
    except Exception:  # any failure of a job: reported with its traceback
        return Outcome(job, None, traceback.format_exc(), time.monotonic() - start)
    return Outcome(job, result, None, time.monotonic() - start)


def ray_address(text: str) -> str:
    """``text`` if it says where Ray is, checked before anything runs.

    ``local`` (``LOCAL``: a Ray instance of this machine's own), ``auto`` (the cluster this
    machine is part of), ``HOST:PORT`` (the head's GCS, from ``ray start --head``) or
    ``ray://HOST:PORT`` (its client server); ValueError saying so otherwise.
    """
    match = _HOST_PORT.fullmatch(text.removeprefix(_CLIENT))
    if text in {LOCAL, 'auto'} or (match and 0 < int(match[3]) < 2 ** 16):
        return text
    raise ValueError(f'{text!r} is not a Ray address: give auto (the cluster this machine is '
                     'part of), HOST:PORT (its head, e.g. head:6379), ray://HOST:PORT (its '
                     'client server, e.g. ray://head:10001), or local or nothing for a Ray '
                     'instance of this machine (then give NAME before --ray)')


class Executor:
    """Runs jobs in workers, yielding their outcomes as they finish.

    A context manager around the workers' lifetime (a pool's are started at each run).
    """

    description = ''
    """What runs the jobs, for the summary."""
    slots = 1
    """Jobs that run at once."""
    local = False
    """The jobs run on this machine, so they can share files (pre-trained agents)."""

    def __enter__(self) -> Executor:
        return self

    def __exit__(self, *exc_info: object) -> None:
        return None

    def run(self, function: Callable[[J], R], jobs: Sequence[J]) -> Iterator[Outcome[J, R]]:
        """``function`` over ``jobs``: each job's outcome as it finishes (in any order)."""
        raise NotImplementedError


class PoolExecutor(Executor):
    """Worker processes of this machine, a pool of its own for each run."""

    local = True

    def __init__(self, workers: int) -> None:
        self.slots = workers
        self.description = f'{workers} local worker processes'

    def run(self, function: Callable[[J], R], jobs: Sequence[J]) -> Iterator[Outcome[J, R]]:
        """``function`` over ``jobs`` in up to ``slots`` processes."""
        if not jobs:
            return
        # forkserver: workers start from a clean process, not a fork of one whose DDS or other
        # threads hold locks (a forked worker of the test process hung at exit, CI under load).
        # Leaving the block in any way (a stop included) terminates the workers.
        with multiprocessing.get_context('forkserver').Pool(
                min(self.slots, len(jobs)), initializer=_leave_interrupts_to_driver) as pool:
            yield from pool.imap_unordered(partial(attempt, function), jobs)


def _leave_interrupts_to_driver() -> None:
    """Make a worker ignore Ctrl-C, which the driver gets too and ends the pool by.

    One message then, instead of a traceback from every worker.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class RayExecutor(Executor):
    """Ray tasks, on this machine's own Ray (``LOCAL``, ``workers`` CPUs) or a cluster's.

    ``address`` is checked by ``ray_address`` (ValueError); a Ray already initialised in this
    process is used as it is (and left running). A job is a Ray task of one CPU; one whose
    worker dies is retried ``retries`` times, then reported failed with Ray's error (its
    seconds counted from its submission). The function and the jobs are sent by reference to
    their modules, so every node must import the project (the same checkout, ``make setup``).
    """

    def __init__(self, address: str = LOCAL, workers: int = 1,
                 retries: int = RAY_RETRIES) -> None:
        self.address, self.workers, self.retries = ray_address(address), workers, retries
        self.local = self.address == LOCAL
        self._started = False
        self._entered = False

    def __enter__(self) -> RayExecutor:
        import ray
        if not ray.is_initialized():
            _probe(self.address)
            try:
                if self.address == LOCAL:
                    ray.init(num_cpus=self.workers, include_dashboard=False,
                             logging_level=RAY_LOGGING)
                else:
                    ray.init(address=self.address, logging_level=RAY_LOGGING)
            except (ConnectionError, RuntimeError, ValueError) as error:
                raise ExperimentError(f'cannot start or reach Ray at {self.address}: {error}'
                                      ) from None
            self._started = True
        self._entered = True
        self.slots = max(1, int(ray.cluster_resources().get('CPU', 1)))
        where = 'this machine' if self.address == LOCAL else self.address
        self.description = f'Ray on {where} ({self.slots} CPUs)'
        return self

    def __exit__(self, *exc_info: object) -> None:
        self._entered = False
        if self._started:
            import ray
            ray.shutdown()
            self._started = False

    def run(self, function: Callable[[J], R], jobs: Sequence[J]) -> Iterator[Outcome[J, R]]:
        """``function`` over ``jobs`` as Ray tasks; the ones left are cancelled if stopped."""
        if not self._entered:
            raise RuntimeError('RayExecutor.run outside its with block')
        import ray
        remote = ray.remote(num_cpus=1, max_retries=self.retries)(attempt)
        submitted = time.monotonic()
        pending: dict[Any, J] = {remote.remote(function, job): job for job in jobs}
        try:
            while pending:
                [ready], _ = ray.wait(list(pending), num_returns=1)
                job = pending.pop(ready)
                try:
                    outcome = ray.get(ready)
                except ray.exceptions.RayError as error:  # its worker or node died, retries spent
                    outcome = Outcome(job, None, f'{type(error).__name__}: {error}',
                                      time.monotonic() - submitted)
                yield outcome
        finally:
            for ref in pending:
                ray.cancel(ref, force=True)
