"""The bag's time during a replay: running at a rate, paused, resumed, jumped.

As Jazzy's ``rosbag2_cpp::TimeControllerClock``: bag time advances with the steady (monotonic)
wall clock times the rate from the last point it was set at; pausing freezes it, resuming goes
on from there, a new rate or a jump starts a new stretch from the current point.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

NS = 1_000_000_000


class PlayerClock:
    """Bag time in nanoseconds, driven by a steady clock in seconds."""

    def __init__(self, start_ns: int, rate: float = 1.0, paused: bool = False,
                 steady: Callable[[], float] = time.monotonic) -> None:
        if not rate > 0:
            raise ValueError(f'rate {rate}: must be positive')
        self._steady = steady
        self._anchor_ns = start_ns
        self._anchor_s = steady()
        self.rate = rate
        self.paused = paused

    def now(self) -> int:
        """The bag time now."""
        if self.paused:
            return self._anchor_ns
        return self._anchor_ns + int((self._steady() - self._anchor_s) * self.rate * NS)

    def _restart(self) -> None:
        self._anchor_ns, self._anchor_s = self.now(), self._steady()

    def pause(self) -> None:
        """Freeze bag time."""
        self._restart()
        self.paused = True

    def resume(self) -> None:
        """Let bag time run again from where it stood."""
        self._restart()
        self.paused = False

    def set_rate(self, rate: float) -> bool:
        """A new rate from now on; False (and nothing changed) unless it is positive."""
        if not rate > 0:
            return False
        self._restart()
        self.rate = rate
        return True

    def jump(self, bag_ns: int) -> None:
        """Set bag time to ``bag_ns``, running on from there (unless paused)."""
        self._anchor_ns, self._anchor_s = bag_ns, self._steady()

    def seconds_until(self, bag_ns: int) -> float:
        """Wall seconds until bag time reaches ``bag_ns``: 0 when reached, infinite while paused.

        While paused nothing is due, even at the very time the clock stands at (as Jazzy's
        ``TimeControllerClock::sleep_until`` publishes nothing while paused).
        """
        if self.paused:
            return math.inf
        return max(0.0, (bag_ns - self.now()) / NS / self.rate)
