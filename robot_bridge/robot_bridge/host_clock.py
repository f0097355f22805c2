"""The robot's own stamps put on the host's wall clock, as a ROS driver stamps what it reads.

The robot stamps its world models with its own clock (seconds since it booted, say). The graph
runs on the host's wall clock in realtime, so the bridge shifts each stamp by one offset per run
of the robot: the time between the robot's world models stays the robot's own, and their stamps
are the host's time at which the run's first one arrived, counted on from there.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

from worldmodel_node.bounds import MAX_STAMP


class HostClock:
    """Maps a robot's stamps (s) onto the host's wall clock (s since the epoch)."""

    def __init__(self, now: Callable[[], float] = time.time) -> None:
        self._now = now
        self._offset = math.nan
        self._last = math.inf

    def stamp(self, robot_stamp: float) -> float:
        """The host time of a world model the robot stamped ``robot_stamp``.

        The offset is taken afresh at the first world model and whenever the robot's clock
        goes back (a rebooted robot) or the shifted stamp would not fit a message's stamp.
        """
        host = robot_stamp + self._offset
        if robot_stamp < self._last or not 0.0 <= host < MAX_STAMP:
            self._offset = self._now() - robot_stamp
            host = robot_stamp + self._offset
        self._last = robot_stamp
        return host
