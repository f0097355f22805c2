"""The bridge's end of the UDP link to one robot: world models in, commands out, drops counted.

Only datagrams from the configured robot address and port are looked at; every other datagram,
and every one that ``protocol.decode`` or the sequence check refuses, is dropped and counted by
reason. ``receive`` (one thread) and ``send`` (another) may run at the same time. The link also
keeps what the diagnostics report: packets per second, datagrams lost (gaps in the sequence; a
number far off it is refused, not counted as a gap), and the one-way latency from the robot's
send time (meaningful when the two clocks agree, as on one machine or with NTP/PTP).
"""

from __future__ import annotations

import socket
import threading
import time
from collections import Counter, deque
from collections.abc import Callable

import numpy as np

from robot_bridge.protocol import (
    KIND_WORLD_MODEL,
    ProtocolError,
    RobotCommand,
    SequenceFilter,
    decode,
    encode_command,
)
from worldmodel_node.model import WorldModel

MAX_DATAGRAM = 2048
"""Bytes read per datagram: larger ones are cut and then fail the length check."""
RATE_WINDOW = 5.0
"""Seconds over which packets per second are counted."""
ANSWER_WINDOW = 100
"""World-model cycles remembered for matching the commands that answer them."""


def resolve(host: str, port: int) -> tuple[str, int]:
    """An IPv4 address and port for ``host`` (a name or an address); ValueError when unknown.

    Port 0 (for binding) means any free port.
    """
    if not 0 <= port < 65536:
        raise ValueError(f'port {port}: 0 to 65535')
    try:
        return socket.gethostbyname(host), port
    except OSError as exc:
        raise ValueError(f'address {host!r}: {exc}') from None


class RobotLink:
    """A UDP socket bound locally, talking to one robot."""

    def __init__(self, robot: tuple[str, int], local: tuple[str, int],
                 clock: Callable[[], int] = time.time_ns, restart_after: float = 0.5) -> None:
        self.robot = resolve(*robot)
        self.restart_after = restart_after
        """Seconds without an accepted world model after which the robot may have restarted:
        its sequence numbers are then taken from wherever they start again."""
        self.clock = clock
        self.socket = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.socket.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
        self.socket.bind(resolve(*local))
        self.drops: Counter = Counter()
        """Dropped datagrams by reason (protocol.REASONS)."""
        self.received = 0
        self.accepted = 0
        self.commands_sent = 0
        self.sequence = SequenceFilter()
        self.last_accepted: float | None = None
        """Monotonic time of the last accepted world model."""
        self._out_sequence = 0
        self._arrivals: deque[float] = deque()
        self._latencies: deque[float] = deque(maxlen=200)
        self._cycle_arrivals: dict[int, float] = {}
        self._lock = threading.Lock()
        """Guards the cycle arrivals: the receiving thread adds, the sending one takes."""
        self.answer_latencies: deque[float] = deque(maxlen=1000)
        """Seconds from a world model's arrival to the command answering its cycle."""

    @property
    def port(self) -> int:
        """The local port (useful when bound to port 0)."""
        return self.socket.getsockname()[1]

    def handle(self, data: bytes, sender: tuple[str, int]) -> WorldModel | None:
        """One received datagram: the world model it carries, or None when dropped."""
        self.received += 1
        if sender[:2] != self.robot:
            self.drops['sender'] += 1
            return None
        try:
            datagram = decode(data, KIND_WORLD_MODEL)
        except ProtocolError as exc:
            self.drops[exc.reason] += 1
            return None
        if self.silent_for() > self.restart_after:
            self.sequence.reset()  # a restarted robot counts from 1 again
        refused = self.sequence.check(datagram.sequence)
        if refused is not None:
            self.drops[refused] += 1
            return None
        now = time.monotonic()
        self.accepted += 1
        self.last_accepted = now
        self._arrivals.append(now)
        with self._lock:
            self._cycle_arrivals[datagram.content.cycle] = now
            if len(self._cycle_arrivals) > ANSWER_WINDOW:
                del self._cycle_arrivals[next(iter(self._cycle_arrivals))]
        if datagram.sent_ns:
            self._latencies.append((self.clock() - datagram.sent_ns) / 1e6)
        return datagram.content

    def receive(self, timeout: float) -> list[WorldModel]:
        """Wait up to ``timeout`` seconds for datagrams; the accepted world models."""
        self.socket.settimeout(timeout)
        models = []
        try:
            data, sender = self.socket.recvfrom(MAX_DATAGRAM)
        except (TimeoutError, BlockingIOError):
            return models
        self.socket.settimeout(0.0)
        while True:
            model = self.handle(data, sender)
            if model is not None:
                models.append(model)
            try:
                data, sender = self.socket.recvfrom(MAX_DATAGRAM)
            except (BlockingIOError, TimeoutError):
                return models

    def send(self, command: RobotCommand) -> None:
        """Send one command datagram to the robot (noting how long its cycle waited)."""
        with self._lock:
            arrived = self._cycle_arrivals.pop(command.cycle, None)
        if arrived is not None and not command.safety_stop:
            self.answer_latencies.append(time.monotonic() - arrived)
        self._out_sequence = (self._out_sequence + 1) & 0xFFFFFFFF
        self.socket.sendto(encode_command(command, self._out_sequence, self.clock()), self.robot)
        self.commands_sent += 1

    def silent_for(self) -> float:
        """Seconds since the last accepted world model (infinite before the first)."""
        return float('inf') if self.last_accepted is None else time.monotonic() - \
            self.last_accepted

    def packets_per_second(self) -> float:
        """Accepted world models per second over the last RATE_WINDOW seconds."""
        now = time.monotonic()
        while self._arrivals and now - self._arrivals[0] > RATE_WINDOW:
            self._arrivals.popleft()
        return len(self._arrivals) / RATE_WINDOW

    def latency_ms(self) -> tuple[float, float]:
        """Median and 99th percentile of the recent one-way latencies, ms (NaN when none)."""
        return _p50_p99(self._latencies, 1.0)

    def answer_ms(self) -> tuple[float, float]:
        """Median and 99th percentile of world model in -> command out, ms (NaN when none)."""
        return _p50_p99(self.answer_latencies, 1e3)

    def close(self) -> None:
        """Close the socket."""
        self.socket.close()


def _p50_p99(values: deque[float], scale: float) -> tuple[float, float]:
    if not values:
        return float('nan'), float('nan')
    p50, p99 = np.percentile(np.fromiter(values, float), [50, 99]) * scale
    return float(p50), float(p99)
