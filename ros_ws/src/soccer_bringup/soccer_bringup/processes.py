"""Child processes of a launcher, demo or test, always stopped in the end.

Each starts in its own process group with SIGINT's default action, its output copied with its
name as a prefix, and is stopped with SIGINT, then SIGTERM, then SIGKILL. On Linux each child
also gets SIGTERM when the process that started it dies (even by SIGKILL), so no child outlives
its launcher.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import signal
import subprocess
import sys
import threading
from collections.abc import Sequence
from typing import TextIO

_COLOURS = ('36', '33', '35', '32', '34', '31')
_PR_SET_PDEATHSIG = 1
_LIBC = ctypes.CDLL(None)
_PRCTL = _LIBC.prctl if sys.platform.startswith('linux') else None
_SIGNAL = _LIBC.signal
_SIGNAL.argtypes, _SIGNAL.restype = (ctypes.c_int, ctypes.c_void_p), ctypes.c_void_p
"""Resolved here, in the parent, so that the forked child only calls into C before exec."""


def _prepare_child() -> None:
    """In the child before exec: SIGINT's default action, and SIGTERM when the parent dies.

    A process started with SIGINT ignored (a background job of a non-interactive shell, as
    ``cmd &`` in a script or CI) passes that on through exec, and a Python child then never
    sees Ctrl-C: its ``stop`` would wait out SIGINT's grace for nothing. A shell gives a
    foreground job the default action; so does this. The parent-death signal is Linux's.
    """
    _SIGNAL(int(signal.SIGINT), int(signal.SIG_DFL))
    if _PRCTL is not None:
        _PRCTL(_PR_SET_PDEATHSIG, int(signal.SIGTERM), 0, 0, 0)


class Child:
    """One started process, its output copied line by line to a stream with a prefix."""

    def __init__(self, name: str, cmd: Sequence[str], env: dict[str, str] | None = None,
                 out: TextIO | None = sys.stdout, colour: bool | None = None,
                 cwd: str | None = None) -> None:
        self.name = name
        self.cmd = list(cmd)
        self.lines: list[str] = []
        """Every line the process printed, kept for tests and failure reports."""
        self._out = out
        colour = out is not None and out.isatty() if colour is None else colour
        code = _COLOURS[sum(name.encode()) % len(_COLOURS)]
        self._prefix = f'\033[{code}m[{name}]\033[0m ' if colour else f'[{name}] '
        self._lock = threading.Lock()
        self.process = subprocess.Popen(
            self.cmd, env=env, cwd=cwd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT, text=True, bufsize=1, start_new_session=True,
            preexec_fn=_prepare_child)  # noqa: PLW1509 - two C calls, no locks
        self._reader = threading.Thread(target=self._copy_output, daemon=True)
        self._reader.start()

    def _copy_output(self) -> None:
        assert self.process.stdout is not None
        for line in self.process.stdout:
            with self._lock:
                self.lines.append(line.rstrip('\n'))
            if self._out is not None:
                self._out.write(self._prefix + line)
                self._out.flush()

    def output(self) -> str:
        """Everything printed so far, as one string."""
        with self._lock:
            return '\n'.join(self.lines)

    def poll(self) -> int | None:
        """The exit code, or None while it runs."""
        return self.process.poll()

    def signal(self, sig: int) -> None:
        """Send a signal to the child's whole process group (if it still runs)."""
        with contextlib.suppress(ProcessLookupError):
            os.killpg(self.process.pid, sig)

    def stop(self, timeout: float = 5.0) -> int:
        """Stop the process group: SIGINT, then SIGTERM, then SIGKILL; return the exit code."""
        for sig in (signal.SIGINT, signal.SIGTERM):
            if self.process.poll() is not None:
                break
            self.signal(sig)
            try:
                self.process.wait(timeout)
            except subprocess.TimeoutExpired:
                continue
        if self.process.poll() is None:
            self.signal(signal.SIGKILL)
            self.process.wait()
        else:
            # The leader is gone; make sure nothing it started outlives it.
            self.signal(signal.SIGKILL)
        self._reader.join(timeout=2.0)
        return self.process.returncode


def stop_all(children: Sequence[Child], timeout: float = 5.0) -> dict[str, int]:
    """Stop the children one after the other, in their order; name -> exit code.

    Not all at once: Fast DDS (2.14) can deadlock deleting a node's participant while its
    discovery takes in a peer's endpoints going away. gdb on a graph stopped all at once: the
    main thread waiting in ``DomainParticipant::set_listener`` (rmw's ``destroy_participant``),
    a receive thread blocked in ``onReaderDiscovery`` from ``removeReaderProxyData``, both for
    good; the node ignores SIGINT and SIGTERM and only SIGKILL ends it (1 of 40 stops, loaded).
    """
    return {child.name: child.stop(timeout) for child in children}
