"""Progress bars on stderr through tqdm: redrawn in place on a terminal, short lines in a log.

tqdm redraws its status line with carriage returns, which pile up in a file or a pipe; there
``Lines`` turns each redraw into a line of its own, and the callers redraw far less often.
``ProgressBar`` is the trainer's and the demo's (with a live figure); the experiments' task
progress (``experiments.progress``) is built on ``bar`` too.

Each process draws only its own bars, so tqdm gets a thread lock: its default also makes a
process-shared semaphore, which an experiment's pool workers (ended by the pool, not by an
exit) left behind, and the resource tracker then warned of a leaked semaphore at every
experiment's end (tqdm/tqdm#1677).
"""

from __future__ import annotations

import sys
import threading
from typing import Any, TextIO

from tqdm import tqdm

tqdm.set_lock(threading.RLock())


class Lines:
    """A file for tqdm that turns each redraw of its status line into a line of its own."""

    def __init__(self, file: TextIO) -> None:
        self._file = file

    def write(self, text: str) -> None:
        """Write a redraw as a line (nothing for an empty one)."""
        line = text.strip('\r\n ')
        if line:
            self._file.write(line + '\n')

    def flush(self) -> None:
        """Flush the file underneath."""
        self._file.flush()


def bar(file: TextIO, **options: Any) -> tqdm:
    """A tqdm bar on ``file``: redrawn in place on a terminal, as lines into anything else."""
    tty = file.isatty()
    return tqdm(file=file if tty else Lines(file), dynamic_ncols=tty, **options)


class ProgressBar:
    """A progress bar with a live figure, on stderr.

    On a terminal it is redrawn in place at most every REDRAW seconds; into a file or pipe it
    writes a line at every tenth of the way, so logs stay short.
    """

    REDRAW = 0.1
    FORMAT = '{desc} {percentage:3.0f}%|{bar}| {n_fmt}/{total_fmt}{postfix} ({rate_fmt}, ' \
             '{remaining} left)'

    def __init__(self, total: int, label: str, enabled: bool, unit: str = ' it') -> None:
        """``unit``: what is counted, as tqdm prints it after the rate (leading space)."""
        tty = sys.stderr.isatty()
        self._bar = bar(sys.stderr, total=total, desc=label, unit=unit,
                        disable=not enabled or total <= 0,
                        mininterval=self.REDRAW if tty else 0.0,
                        miniters=1 if tty else max(1, total // 10), smoothing=0.3,
                        bar_format=self.FORMAT)

    def update(self, done: int, text: str) -> None:
        """Show progress (``done`` of ``total``) with ``text`` when it is time to."""
        if self._bar.disable:
            return
        self._bar.set_postfix_str(text, refresh=False)
        self._bar.update(done - self._bar.n)
        if done >= self._bar.total:
            self._bar.close()
