"""Ctrl-C and SIGTERM as a request to stop between two steps of a long run, not in the middle.

A learner stopped by an exception raised from a signal handler could be stopped half-way
through a weight update, and its checkpoint would hold half of it; a flag read between
episodes (or pre-training executions) cannot. The tools' ``ros2 bag`` verbs have one of their
own (``soccer_rosbag2.verb.StopRequest``): they import no soccer package.
"""

from __future__ import annotations

import signal
from types import FrameType

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)
INTERRUPTED = 130
"""Exit status of a run stopped before it did all it was asked (128 + SIGINT, as a shell's)."""


class StopRequest:
    """While in its ``with``, SIGINT and SIGTERM set ``requested`` instead of ending the run.

    The handlers in place before are put back at the end. A second signal after the first
    ends the run at once (Ctrl-C twice: the user does not want to wait).
    """

    def __init__(self) -> None:
        self.requested = False
        self._previous: dict[int, object] = {}

    def __enter__(self) -> StopRequest:
        for sig in STOP_SIGNALS:
            self._previous[sig] = signal.signal(sig, self._request)
        return self

    def __exit__(self, *exc_info: object) -> None:
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)
        self._previous.clear()

    def __call__(self) -> bool:
        """True once a stop was asked for (the trainer's loops poll it)."""
        return self.requested

    def _request(self, signum: int, frame: FrameType | None) -> None:
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True
