"""An experiment's progress on stderr: tasks done, running and failed, and the time left (tqdm).

On a terminal a bar redrawn in place; into a file or pipe a status line at most every
``PIPE_INTERVAL`` seconds, so logs stay short. Each task's end is a line of its own either way.
"""

from __future__ import annotations

import sys
import time
from typing import TextIO

from tqdm import tqdm

from learner_node.progress import bar

TTY_INTERVAL = 0.5
"""Least seconds between two redraws of the bar on a terminal."""
PIPE_INTERVAL = 60.0
"""Least seconds between two status lines into a file or pipe."""
TTY_FORMAT = ('{desc}: {percentage:3.0f}%|{bar}| {n_fmt}/{total_fmt} tasks{postfix} '
              '[{elapsed} elapsed, {remaining} left]')
PIPE_FORMAT = '{desc}: {n_fmt}/{total_fmt} tasks{postfix} [{elapsed} elapsed, {remaining} left]'
"""tqdm's bar formats; the time left is the tasks left at the mean rate so far (smoothing 0)."""


class Progress:
    """The progress of ``total`` tasks of which ``done`` are already done, ``slots`` at a time."""

    def __init__(self, name: str, total: int, done: int, slots: int,
                 file: TextIO | None = None) -> None:
        self._name, self._total, self._slots = name, total, slots
        self._file = sys.stderr if file is None else file
        self._tty = self._file.isatty()
        self._start = time.monotonic()
        self._done, self._failed = done, 0
        self._bar = bar(self._file, total=total, initial=done, desc=name, unit='task',
                        leave=True, mininterval=TTY_INTERVAL if self._tty else PIPE_INTERVAL,
                        miniters=1, smoothing=0,
                        bar_format=TTY_FORMAT if self._tty else PIPE_FORMAT,
                        postfix=self._status())

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self._bar.close()

    def _status(self) -> str:
        left = self._total - self._done - self._failed
        return f'{min(self._slots, left)} running, {self._failed} failed'

    def finished(self, label: str, seconds: float, error: str | None) -> None:
        """A task ended after ``seconds``: done, or failed with ``error`` (its traceback)."""
        if error is None:
            self._done += 1
            line = (f'{self._name}: {label} done in {seconds:.0f} s ({self._done}/{self._total}, '
                    f'{time.monotonic() - self._start:.0f} s)')
        else:
            self._failed += 1
            line = f'{self._name}: {label} FAILED after {seconds:.0f} s:\n{error}'
        tqdm.write(line, file=self._file)
        self._bar.set_postfix_str(self._status(), refresh=False)
        self._bar.update(1)
        if self._tty:
            self._bar.refresh()
