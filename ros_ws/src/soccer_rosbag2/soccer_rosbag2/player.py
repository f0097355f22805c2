"""Replaying a bag: each message republished as its recorded bytes, with its recorded timing.

Message i is sent ``(log_time_i - log_time_0) / rate`` seconds after the start, on a publisher
with the QoS its recorded publishers offered (reliable unless they were best effort; transient
local only when they were) and a deep queue, so a fast replay loses nothing. With a clock rate,
``/clock`` carries the bag's time (``log_time_0`` plus the elapsed wall time times the rate), so
nodes with ``use_sim_time`` follow the replay. How late each message went out is kept, for the
benchmark.
"""

from __future__ import annotations

import time
from collections.abc import Iterable
from dataclasses import dataclass, field

from builtin_interfaces.msg import Time
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

from soccer_ros2cli.api.graph import CliNode
from soccer_ros2cli.api.message import MessageError, import_type
from soccer_rosbag2.metadata import qos_profile
from soccer_rosbag2.reader import BagError, BagReader

QUEUE_DEPTH = 1000
"""Messages a replay publisher keeps for slow subscribers."""
CLOCK = '/clock'
"""Where ``--clock`` publishes the bag's time (ROS 2's simulated-time topic)."""
CLOCK_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
"""The latest time only, reliably."""


@dataclass
class PlayStats:
    """What a replay did."""

    published: int = 0
    lateness: list[float] = field(default_factory=list)
    """Seconds each message went out after its due time (wall clock)."""


class Player:
    """Republishes one bag's messages on a CLI node."""

    def __init__(self, cli: CliNode, reader: BagReader, rate: float = 1.0,
                 topics: Iterable[str] | None = None, clock_hz: float | None = None) -> None:
        if not rate > 0:
            raise ValueError(f'rate {rate}: must be positive')
        if clock_hz is not None and not clock_hz > 0:
            raise ValueError(f'clock rate {clock_hz}: must be positive')
        self.cli, self.reader, self.rate, self.clock_hz = cli, reader, rate, clock_hz
        info = reader.info()
        self.topics = [t for t in info.topics if topics is None or t.name in set(topics)]
        if topics is not None:
            missing = set(topics) - {t.name for t in self.topics}
            if missing:
                raise BagError(f'{reader.path}: no topic {", ".join(sorted(missing))} in the bag')
        self._publishers = {}
        for topic in self.topics:
            try:
                kind = import_type(topic.type)
            except MessageError as exc:
                raise BagError(f'topic {topic.name}: {exc}') from None
            self._publishers[topic.name] = cli.node.create_publisher(
                kind, topic.name, qos_profile(topic.offered_qos, QUEUE_DEPTH))
        self._clock = (cli.node.create_publisher(Clock, CLOCK, CLOCK_QOS)
                       if clock_hz is not None else None)

    def play(self, stats: PlayStats | None = None) -> PlayStats:
        """Replay the bag once, in real time scaled by the rate; the stats."""
        stats = stats if stats is not None else PlayStats()
        wanted = set(self._publishers)
        start = time.monotonic()
        first: int | None = None
        next_tick = start
        for message in self.reader.messages(wanted):
            first = message.log_time if first is None else first
            due = start + (message.log_time - first) / 1e9 / self.rate
            next_tick = self._wait(due, next_tick, start, first)
            self._publishers[message.topic].publish(message.data)
            stats.published += 1
            stats.lateness.append(time.monotonic() - due)
        return stats

    def _wait(self, due: float, next_tick: float, start: float, first: int) -> float:
        """Sleep until ``due``, sending /clock ticks on the way; the next tick's time."""
        while True:
            now = time.monotonic()
            if self._clock is not None and next_tick <= due:
                if next_tick > now:
                    time.sleep(next_tick - now)
                bag_ns = first + int((time.monotonic() - start) * self.rate * 1e9)
                self._clock.publish(Clock(clock=Time(sec=bag_ns // 1_000_000_000,
                                                     nanosec=bag_ns % 1_000_000_000)))
                next_tick += 1.0 / self.clock_hz
                continue
            if due > now:
                time.sleep(due - now)
            return next_tick
