"""Replaying a bag: each message republished as its recorded bytes, with its recorded timing.

As Jazzy's player (``rosbag2_transport/src/rosbag2_transport/player.cpp``): a ``PlayerClock``
starts at the bag's start plus the start offset, runs at the rate, and each message goes out
when the clock reaches its log time (messages before the offset are skipped). The replay can
start paused, be paused and resumed, stepped one message at a time while paused, and its rate
changed (by 0.1 a key press): the keys of Jazzy's keyboard controls, on a terminal. Which topics
are replayed is a ``PlayFilter``; a topic can be remapped to another name. Each publisher has
the QoS its recorded publishers offered (reliable unless they were best effort; transient local
only when they were) and a deep queue, so a fast replay loses nothing. With a clock rate,
``/clock`` carries the bag's time (and a ``/clock`` topic in the bag is not replayed), so nodes
with ``use_sim_time`` follow the replay. How late each message went out is kept, for the
benchmark.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace

from builtin_interfaces.msg import Time
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

from soccer_ros2cli.api.graph import CliNode
from soccer_ros2cli.api.message import MessageError, import_type
from soccer_rosbag2.clock import NS, PlayerClock
from soccer_rosbag2.console import Log, logger
from soccer_rosbag2.keyboard import CURSOR_DOWN, CURSOR_RIGHT, CURSOR_UP, SPACE, Keyboard
from soccer_rosbag2.metadata import qos_profile
from soccer_rosbag2.reader import BagError, BagMessage, BagReader
from soccer_rosbag2.topic_filter import PlayFilter

QUEUE_DEPTH = 1000
"""Messages a replay publisher keeps for slow subscribers."""
CLOCK = '/clock'
"""Where ``--clock`` publishes the bag's time (ROS 2's simulated-time topic)."""
CLOCK_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
"""The latest time only, reliably."""
KEYS = ((SPACE, 'Pause/Resume'), (CURSOR_RIGHT, 'Play Next Message'),
        (CURSOR_UP, 'Increase Rate 10%'), (CURSOR_DOWN, 'Decrease Rate 10%'))
"""Jazzy's default key bindings (PlayOptions) and what the player says they do."""
RATE_STEP = 0.1
"""What a rate key adds or takes (Jazzy adds 0.1, whatever its help says)."""
KEY_POLL = 0.1
"""Seconds between looks at the keys and at a stop request while waiting."""
LOG = logger('rosbag2_player')


@dataclass
class PlayOptions:
    """How to replay (``ros2 bag play``'s options)."""

    rate: float = 1.0
    selection: PlayFilter = field(default_factory=PlayFilter)
    clock_hz: float | None = None
    """``--clock`` rate in Hz; None: no /clock."""
    remap: dict[str, str] = field(default_factory=dict)
    """Recorded topic -> the topic it is published on."""
    start_offset: float = 0.0
    """Seconds into the bag to start at."""
    start_paused: bool = False


@dataclass
class PlayStats:
    """What a replay did."""

    published: int = 0
    lateness: list[float] = field(default_factory=list)
    """Seconds each message went out after its due time (wall clock, at the rate then)."""


class Player:
    """Republishes one bag's messages on a CLI node."""

    def __init__(self, cli: CliNode, reader: BagReader,
                 options: PlayOptions | None = None, log: Log = LOG) -> None:
        self.cli, self.reader = cli, reader
        self.options = options = options or PlayOptions()
        if not options.rate > 0:
            raise ValueError(f'rate {options.rate}: must be positive')
        if options.clock_hz is not None and not options.clock_hz > 0:
            raise ValueError(f'clock rate {options.clock_hz}: must be positive')
        self.log = log
        """Where the player says what it does: ``log(level, text)``."""
        info = reader.info()
        selection = options.selection
        if options.clock_hz is not None:
            selection = replace(selection, exclude_topics=[*selection.exclude_topics, CLOCK])
        self.topics = [t for t in info.topics if selection.allows(t.name)]
        for missing in sorted(set(selection.topics) - {t.name for t in info.topics}):
            log('WARN', f'topic {missing} is not in the bag')
        self.start_ns = info.start_ns + int(options.start_offset * NS)
        self._publishers = {}
        for topic in self.topics:
            try:
                kind = import_type(topic.type)
            except MessageError as exc:
                raise BagError(f'topic {topic.name}: {exc}') from None
            self._publishers[topic.name] = cli.node.create_publisher(
                kind, options.remap.get(topic.name, topic.name),
                qos_profile(topic.offered_qos, QUEUE_DEPTH))
        self.clock_publisher = (cli.node.create_publisher(Clock, CLOCK, CLOCK_QOS)
                                if options.clock_hz is not None else None)
        self.clock = PlayerClock(self.start_ns, options.rate, options.start_paused)
        """The bag's time; paused or not and its rate carry over from one loop to the next."""

    def play(self, stats: PlayStats | None = None, keyboard: Keyboard | None = None,
             should_stop: Callable[[], bool] = lambda: False) -> PlayStats:
        """Replay the bag once (until ``should_stop``), answering keys; the stats."""
        stats = stats if stats is not None else PlayStats()
        self.clock.jump(self.start_ns)
        run = _Run(self, keyboard or Keyboard(enabled=False), should_stop)
        for message in self.reader.messages(set(self._publishers)):
            if message.log_time < self.start_ns:
                continue
            if not run.wait_for(message):
                return stats
            self._publishers[message.topic].publish(message.data)
            stats.published += 1
            stats.lateness.append((run.clock.now() - message.log_time) / NS / run.clock.rate)
        run.wait_while_paused()
        return stats


class _Run:
    """One pass of a replay: its clock, its keys, its /clock ticks."""

    def __init__(self, player: Player, keyboard: Keyboard,
                 should_stop: Callable[[], bool]) -> None:
        self.player, self.clock, self.keyboard, self.should_stop = (
            player, player.clock, keyboard, should_stop)
        self.next_tick = time.monotonic()
        self.step = False
        """A step was asked for while paused: the next message goes out at once."""

    def wait_for(self, message: BagMessage) -> bool:
        """Wait until the message is due (or stepped to); False when asked to stop."""
        while True:
            if self.should_stop():
                return False
            if self.step:
                self.step = False
                self.clock.jump(message.log_time)
                return True
            left = self.clock.seconds_until(message.log_time)
            if left <= 0:
                return True
            self._idle(left)

    def wait_while_paused(self) -> None:
        """At the end of the bag: while paused, wait (Jazzy does not end a paused replay)."""
        while self.clock.paused and not self.should_stop():
            self._idle(math.inf)
            self.step = False  # nothing is left to step to

    def _idle(self, left: float) -> None:
        """Wait at most ``left`` seconds: /clock ticks, keys, stop requests."""
        hz = self.player.options.clock_hz
        if hz is not None and time.monotonic() >= self.next_tick:
            self._tick()
            self.next_tick = max(self.next_tick + 1.0 / hz, time.monotonic())  # none owed
        wait = min(left, KEY_POLL)
        if hz is not None:
            wait = min(wait, max(0.0, self.next_tick - time.monotonic()))
        for key in self.keyboard.keys(wait):
            self._key(key)

    def _tick(self) -> None:
        now = self.clock.now()
        self.player.clock_publisher.publish(Clock(clock=Time(sec=now // NS, nanosec=now % NS)))

    def _key(self, key: str) -> None:
        log, clock = self.player.log, self.clock
        if key == SPACE:
            if clock.paused:
                clock.resume()
                log('INFO', 'Resuming play.')
            else:
                clock.pause()
                log('INFO', 'Pausing play.')
        elif key == CURSOR_RIGHT:
            if clock.paused:
                self.step = True
            else:
                log('WARN', 'Called play next, but not in paused state.')
        elif key in (CURSOR_UP, CURSOR_DOWN):
            rate = clock.rate + (RATE_STEP if key == CURSOR_UP else -RATE_STEP)
            if clock.set_rate(rate):
                log('INFO', f'Set rate to {rate:g}')
            else:
                log('WARN', f'Failed to set rate to invalid value {rate:g}')
