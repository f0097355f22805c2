"""``ros2 run soccer_bringup bench``: the graph's speed through its three processes.

Lockstep: cycles per second the simulator, world-model node and learner sustain together, alone
and with the view (``field_view``) beside them. The rate is read off the simulator's cycle
counter at the start and the end, not by a probe taking every message: on a 2-core machine a
probe is one more Python process sharing the cores, and it slowed the graph it measured.
Realtime: the rates of ``world_model``, ``world_state``, ``command`` and the view's
``field_markers`` (10 Hz expected) and how long the learner takes to answer a world state, from
the DDS source timestamps of the world state (sent by worldmodel_node) and of the command
answering it (sent by learner_node), both taken from the machine's clock. The Foxglove bridge:
the lockstep world_model -> command latency without it and with it serving a client subscribed
to every channel, and its share of a core.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import socket
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from visualization_msgs.msg import MarkerArray

from soccer_bringup.foxglove_channels import websocket_url
from soccer_bringup.foxglove_client import FoxgloveClient
from soccer_bringup.graph import GraphOptions
from soccer_bringup.launcher import Launcher
from soccer_interfaces.msg import Command, WorldModel, WorldState
from soccer_ros2cli.api.graph import CliNode, cli_node
from worldmodel_node.topics import (
    COMMAND,
    COMMAND_QOS,
    FIELD_MARKERS,
    STREAM_QOS,
    WORLD_MODEL,
    WORLD_STATE,
)


@dataclass
class Arrival:
    """One message seen by the probe."""

    cycle: int
    """The cycle it answers or carries (0 for field_markers, which has none)."""
    sent_ns: int
    """DDS source timestamp: when the publisher sent it (system clock, ns)."""
    received: float
    """When the probe took it (monotonic seconds)."""


class GraphProbe:
    """Watches world_model, world_state, command (and field_markers); rates, answer latencies."""

    def __init__(self, cli: CliNode, view: bool = True) -> None:
        streams = [(WORLD_MODEL, WorldModel, STREAM_QOS), (WORLD_STATE, WorldState, STREAM_QOS),
                   (COMMAND, Command, COMMAND_QOS)]
        if view:
            streams.append((FIELD_MARKERS, MarkerArray, STREAM_QOS))
        self.arrivals: dict[str, list[Arrival]] = {topic: [] for topic, _, _ in streams}
        for topic, kind, qos in streams:
            cli.node.create_subscription(kind, topic, self._keeper(topic), qos)
        self.bridge_cpu = 0.0
        """Share of one core the Foxglove bridge used while measured (0 without it)."""
        self.viewed = 0
        """Messages the Foxglove viewer received (0 without the bridge)."""

    def _keeper(self, topic: str) -> Callable[[object, dict], None]:
        kept = self.arrivals[topic]

        def keep(msg: WorldModel | WorldState | Command | MarkerArray, info: dict) -> None:
            if topic == WORLD_STATE and not msg.valid:
                return
            kept.append(Arrival(getattr(msg, 'cycle', 0), int(info['source_timestamp']),
                                time.monotonic()))
        return keep

    def clear(self) -> None:
        """Forget everything seen so far (the start-up)."""
        for kept in self.arrivals.values():
            kept.clear()

    def rate(self, topic: str) -> float:
        """Messages per second of a topic between its first and last arrival."""
        kept = self.arrivals[topic]
        if len(kept) < 2:
            return 0.0
        return (len(kept) - 1) / max(1e-9, kept[-1].received - kept[0].received)

    def latencies_ms(self, since: str = WORLD_STATE) -> np.ndarray:
        """For each answered cycle: command sent minus ``since`` sent, milliseconds."""
        states = {a.cycle: a.sent_ns for a in self.arrivals[since]}
        return np.array([(c.sent_ns - states[c.cycle]) / 1e6
                         for c in self.arrivals[COMMAND] if c.cycle in states])

    def cycles(self) -> int:
        """World models seen."""
        return len(self.arrivals[WORLD_MODEL])


def spread_ms(values: np.ndarray) -> str:
    """Median, 99th percentile and maximum of times in milliseconds, as one phrase."""
    p50, p99 = np.percentile(values, [50, 99])
    return f'p50 {p50:.3f} ms, p99 {p99:.3f} ms, max {values.max():.3f} ms'


class Viewer(threading.Thread):
    """A Foxglove client subscribed to every channel of the bridge, reading until stopped."""

    def __init__(self, port: int) -> None:
        super().__init__(name='viewer')
        self.url = websocket_url('127.0.0.1', port)
        self.done = threading.Event()
        self.ready = threading.Event()
        self.received = 0

    def run(self) -> None:
        """Connect, subscribe to every channel once the graph's are advertised, then read."""
        with FoxgloveClient(self.url, timeout=30.0) as client:
            client.wait_for(lambda: {'/' + WORLD_MODEL, '/' + FIELD_MARKERS,
                                     '/' + COMMAND} <= set(client.topics()), 30.0)
            client.subscribe(channel['id'] for channel in client.topics().values())
            self.ready.set()
            while not self.done.is_set():
                client.receive(0.05)
            self.received = len(client.messages)


def cpu_seconds(pid: int) -> float:
    """CPU time (user and system) a process has used so far, seconds (Linux /proc)."""
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def free_port() -> int:
    """A TCP port on the loopback interface that nothing listens on now."""
    with socket.socket() as probe:
        probe.bind(('127.0.0.1', 0))
        return probe.getsockname()[1]


def still_running(launcher: Launcher) -> None:
    """RuntimeError naming the first of the graph's processes that stopped, with its output."""
    failed = launcher.failed()
    if failed is not None:
        raise RuntimeError(f'{failed.name} stopped: {failed.output()[-500:]}')


def measure(options: GraphOptions, seconds: float, out: object = None) -> GraphProbe:
    """Run the graph for ``seconds`` after its first world model; the probe with what it saw.

    With the Foxglove bridge, a ``Viewer`` reads it all the while; the probe then also has the
    bridge's share of a core (``bridge_cpu``) and the messages the viewer got (``viewed``).
    """
    with cli_node() as cli:
        probe = GraphProbe(cli, options.view)
        launcher = Launcher(options, out=out, colour=False)
        viewer = Viewer(options.foxglove_port) if options.foxglove else None
        try:
            launcher.start(cli)
            if not cli.wait_for(lambda: probe.cycles() > 0 or launcher.failed(), 60.0):
                raise RuntimeError('no world model within 60 s')
            if viewer is not None:
                viewer.start()
                if not cli.wait_for(viewer.ready.is_set, 60.0):
                    raise RuntimeError('the Foxglove viewer did not subscribe within 60 s')
            cli.spin_for(1.0)  # let discovery and the first episode settle
            probe.clear()
            bridge = next((c for c in launcher.children if c.name == 'foxglove_bridge'), None)
            used = cpu_seconds(bridge.process.pid) if bridge else 0.0
            cli.spin_for(seconds)
            if bridge is not None:
                probe.bridge_cpu = (cpu_seconds(bridge.process.pid) - used) / seconds
            still_running(launcher)
        finally:
            if viewer is not None:
                viewer.done.set()
                viewer.join(30.0)
                probe.viewed = viewer.received
            launcher.stop()
    return probe


def next_cycle(cli: CliNode, launcher: Launcher, timeout: float) -> tuple[int, float]:
    """The cycle of the next world model and when it came (monotonic s).

    Subscribed for that one message only, so that the graph is not slowed by being watched.
    """
    seen: list[tuple[int, float]] = []
    subscription = cli.node.create_subscription(
        WorldModel, WORLD_MODEL, lambda msg: seen.append((msg.cycle, time.monotonic())),
        STREAM_QOS)
    try:
        if not cli.wait_for(lambda: bool(seen) or launcher.failed() is not None, timeout):
            raise RuntimeError(f'no world model within {timeout:g} s')
    finally:
        cli.node.destroy_subscription(subscription)
    still_running(launcher)
    return seen[0]


@dataclass
class LockstepRun:
    """A lockstep graph left to itself: its rate and each process's share of a core."""

    rate: float
    """World models (cycles) per second."""
    cycles: int
    """Cycles between the two readings of the counter."""
    cpu: dict[str, float]
    """Each node's CPU time over the same span, as a share of one core."""


def lockstep_rate(options: GraphOptions, seconds: float) -> LockstepRun:
    """Run a lockstep graph for ``seconds`` with nothing watching it; what it did.

    The simulator's cycle counter is read at the start and the end (after a second for
    discovery and the first episode to settle), and each process's CPU time beside it.
    """
    with cli_node() as cli:
        launcher = Launcher(options, out=None, colour=False)
        try:
            launcher.start(cli)
            next_cycle(cli, launcher, 60.0)
            cli.spin_for(1.0)
            used = {c.name: cpu_seconds(c.process.pid) for c in launcher.children}
            first, first_at = next_cycle(cli, launcher, 10.0)
            cli.spin_for(seconds)
            last, last_at = next_cycle(cli, launcher, 10.0)
            span = max(1e-9, last_at - first_at)
            cpu = {c.name: (cpu_seconds(c.process.pid) - used[c.name]) / span
                   for c in launcher.children}
        finally:
            launcher.stop()
    return LockstepRun((last - first) / span, last - first, cpu)


def main(argv: list[str] | None = None) -> int:
    """Measure lockstep throughput and realtime latency; print the figures."""
    parser = argparse.ArgumentParser(prog='ros2 run soccer_bringup bench',
                                     description=__doc__.split('\n')[0])
    parser.add_argument('--seconds', type=float, default=10.0,
                        help='seconds measured in each mode (default 10)')
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    for view, which in ((False, 'sim_node, worldmodel_node and learner_node'),
                        (True, 'the same and field_view')):
        run = lockstep_rate(
            GraphOptions(mode='lockstep', episode_timeout=20.0, view=view), args.seconds)
        shares = ', '.join(f'{name} {100 * share:.0f} %' for name, share in run.cpu.items())
        print(f'lockstep: {run.rate:.0f} cycles/s through {which} ({run.cycles} cycles in '
              f'{args.seconds:g} s, unobserved; of a core: {shares})')
    realtime = measure(GraphOptions(mode='realtime'), args.seconds)
    rates = ', '.join(f'{topic} {realtime.rate(topic):.2f} Hz' for topic in realtime.arrivals)
    latency = realtime.latencies_ms()
    print(f'realtime: {rates}')
    if latency.size:
        print(f'realtime: learner answer latency {spread_ms(latency)} '
              f'over {latency.size} world states')
    bridge_cost(args.seconds)
    return 0


def bridge_cost(seconds: float) -> None:
    """Print the lockstep world_model -> command latency without and with the Foxglove bridge."""
    options = GraphOptions(mode='lockstep', episode_timeout=20.0)
    without = measure(options, seconds)
    served = measure(dataclasses.replace(options, foxglove=True, foxglove_port=free_port()),
                     seconds)
    alone, with_bridge = without.latencies_ms(WORLD_MODEL), served.latencies_ms(WORLD_MODEL)
    if not (alone.size and with_bridge.size):
        counts = [{t: len(a) for t, a in probe.arrivals.items()} for probe in (without, served)]
        print(f'foxglove: no answered cycles to compare (seen without, with: {counts})')
        return
    added = np.median(with_bridge) - np.median(alone)
    print(f'foxglove: lockstep world_model -> command p50 {np.median(alone):.3f} ms without '
          f'the bridge, {np.median(with_bridge):.3f} ms with a viewer on every channel '
          f'({added:+.3f} ms); the bridge used {100 * served.bridge_cpu:.1f} % of a core '
          f'forwarding {served.viewed / seconds:.0f} messages/s')


if __name__ == '__main__':
    sys.exit(main())
