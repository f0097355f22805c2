"""``ros2 run soccer_bringup bag_bench``: recorder throughput and replay timing.

Throughput: this process publishes world models at a fixed rate to a live ``ros2 bag record``
in another process; the bag is then read back and every message must be there, in order. The
rates are raised until one loses messages. Timing: a bag of 10 Hz and of 1 kHz messages is
replayed and each message's lateness against its due time measured.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from rclpy.qos import QoSProfile
from rclpy.serialization import deserialize_message, serialize_message

from soccer_bringup.bench import spread_ms
from soccer_bringup.processes import Child
from soccer_interfaces.msg import WorldModel
from soccer_ros2cli.api.ament import apply_graph_defaults
from soccer_ros2cli.api.graph import cli_node
from soccer_rosbag2.player import Player
from soccer_rosbag2.reader import BagReader
from soccer_rosbag2.writer import BagWriter
from worldmodel_node.topics import STREAM_QOS

TOPIC = '/bag_bench'
RATES = (2000, 5000, 10000, 20000, 40000)
"""Messages per second tried, in order."""


def recorded_without_loss(rate: int, seconds: float, directory: Path) -> tuple[int, int, float]:
    """Publish at ``rate`` for ``seconds`` into a live recorder: (sent, recorded, achieved/s)."""
    ros2 = str(Path(sys.executable).parent / 'ros2')
    bag = directory / f'rate_{rate}'
    env = apply_graph_defaults(dict(os.environ))
    recorder = Child('recorder', [ros2, 'bag', 'record', '-o', str(bag), TOPIC], env=env,
                     out=None)
    sent, achieved = 0, 0.0
    try:
        with cli_node() as cli:
            publisher = cli.node.create_publisher(
                WorldModel, TOPIC, QoSProfile(depth=1000, reliability=STREAM_QOS.reliability))
            if not cli.wait_for(lambda: publisher.get_subscription_count() > 0, 20.0):
                raise RuntimeError(f'the recorder did not subscribe: {recorder.output()}')
            cli.spin_for(0.5)
            msg = WorldModel(source='bench')
            total = int(rate * seconds)
            start = time.monotonic()
            for i in range(total):
                due = start + i / rate
                while time.monotonic() < due:
                    pass
                msg.cycle = i + 1
                publisher.publish(msg)
            achieved = total / (time.monotonic() - start)
            sent = total
            cli.spin_for(1.0)  # let the recorder take the last ones
    finally:
        recorder.stop()
    cycles = [deserialize_message(m.data, WorldModel).cycle for m in BagReader(bag).messages()]
    in_order = cycles == list(range(1, len(cycles) + 1))
    return sent, len(cycles) if in_order else -1, achieved


def replay_lateness(hz: float, count: int, directory: Path) -> np.ndarray:
    """Milliseconds each message of a ``hz`` bag went out after its due time on replay."""
    bag = directory / f'play_{hz:g}'
    writer = BagWriter(bag)
    channel = writer.add_topic(TOPIC, 'soccer_interfaces/msg/WorldModel', [STREAM_QOS])
    data, t0 = serialize_message(WorldModel(source='bench')), time.time_ns()
    for i in range(count):
        writer.write(channel, data, t0 + int(i * 1e9 / hz), t0 + int(i * 1e9 / hz))
    writer.close()
    with cli_node() as cli:
        stats = Player(cli, BagReader(bag)).play()
    return np.array(stats.lateness) * 1e3


def main(argv: list[str] | None = None) -> int:
    """Print the recorder's lossless throughput and the replay's timing accuracy."""
    parser = argparse.ArgumentParser(prog='ros2 run soccer_bringup bag_bench',
                                     description=__doc__.split('\n')[0])
    parser.add_argument('--seconds', type=float, default=3.0,
                        help='seconds of publishing per rate (default 3)')
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    with tempfile.TemporaryDirectory() as tmp:
        best = 0
        for rate in RATES:
            sent, recorded, achieved = recorded_without_loss(rate, args.seconds, Path(tmp))
            lossless = recorded == sent
            print(f'record: {rate} msg/s asked, {achieved:.0f} msg/s sent, {recorded} of {sent} '
                  f'recorded in order' + ('' if lossless else ' -- LOSS'), flush=True)
            if not lossless:
                break
            best = int(achieved)
        print(f'record: lossless up to {best} msg/s live')
        for hz, count in ((10.0, 50), (1000.0, 2000)):
            late = replay_lateness(hz, count, Path(tmp))
            print(f'play: {hz:g} Hz bag, lateness {spread_ms(late)} over {count} messages')
    return 0


if __name__ == '__main__':
    sys.exit(main())
