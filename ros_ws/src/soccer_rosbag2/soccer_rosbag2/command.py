"""``ros2 bag record | play | info``: rosbag2 MCAP bags, with the real tool's syntax.

The ``bag`` command of soccer_ros2cli's ``ros2``, which finds it through this package's
``soccer_ros2cli.command`` entry point, as ros2cli finds rosbag2's ros2bag.
"""

from __future__ import annotations

import argparse
import datetime
import signal
import sys
import time
from pathlib import Path

from soccer_ros2cli.api.graph import CliNode, cli_node
from soccer_rosbag2.player import Player
from soccer_rosbag2.reader import BagError, BagReader
from soccer_rosbag2.recorder import Recorder
from soccer_rosbag2.summary import format_info
from soccer_rosbag2.writer import BagWriter

HELP = 'Various rosbag related sub-commands'
"""What ``ros2 -h`` says of this command."""
DISCOVERY_PERIOD = 0.25
"""Seconds between looks at the graph for new topics."""
FLUSH_PERIOD = 1.0
"""Seconds between closing the open chunk and pushing it to disk (the most a kill loses)."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Verbs of ``ros2 bag``."""
    verbs = parser.add_subparsers(dest='verb', metavar='verb')
    verbs.required = True
    record = verbs.add_parser('record', help='Record ROS data to a bag')
    record.add_argument('topics', nargs='*', help='List of topics to record')
    record.add_argument('-a', '--all', action='store_true',
                        help='Record all topics (except /rosout, /parameter_events and hidden)')
    record.add_argument('-o', '--output', help='Destination of the bagfile to create, defaults '
                        'to a timestamped folder in the current directory')
    record.add_argument('-s', '--storage', default='mcap', choices=['mcap'],
                        help='Storage identifier (only mcap)')
    record.add_argument('--compression-mode', choices=['none', 'message'], default='none',
                        help="rosbag2's compression: 'message' compresses each message "
                             '(file compression is not supported)')
    record.add_argument('--compression-format', choices=['zstd'], default='zstd',
                        help='Compression format (only zstd)')
    record.add_argument('--storage-preset-profile', choices=['none', 'zstd_fast'],
                        default='none', help='MCAP storage preset: zstd_fast compresses chunks')


    play = verbs.add_parser('play', help='Play back ROS data from a bag')
    play.add_argument('bag_path', help='Bag to open (directory or .mcap file)')
    play.add_argument('-r', '--rate', type=float, default=1.0,
                      help='rate at which to play back messages; valid range > 0.0')
    play.add_argument('--topics', nargs='+', help='topics to replay (default: all)')
    play.add_argument('--clock', type=float, nargs='?', const=40.0, metavar='HZ',
                      help='publish /clock at this frequency in Hz (default 40 when given)')
    play.add_argument('-l', '--loop', action='store_true',
                      help='enables loop playback when playing a bagfile')
    play.add_argument('-d', '--delay', type=float, default=0.0,
                      help='sleep duration before play (each loop), in seconds')
    info = verbs.add_parser('info', help='Print information about a bag to the screen')
    info.add_argument('bag_path', help='Bag to open (directory or .mcap file)')


def main(args: argparse.Namespace) -> int:
    """Run the chosen verb."""
    verbs = {'record': _record, 'play': _play, 'info': _info}
    try:
        return verbs[args.verb](args)
    except BagError as exc:
        print(f'[ERROR] [ros2bag]: {exc}', file=sys.stderr)
        return 1


def _info(args: argparse.Namespace) -> int:
    reader = BagReader(args.bag_path)
    info = reader.info()
    print(format_info(info, reader.size(), reader.metadata is not None, reader.damage), end='')
    return 0


def _play(args: argparse.Namespace) -> int:
    if not args.rate > 0 or args.delay < 0 or (args.clock is not None and not args.clock > 0):
        print('[ERROR] [ros2bag]: --rate and --clock must be positive, --delay not negative',
              file=sys.stderr)
        return 2
    reader = BagReader(args.bag_path)
    _stop_on_signals()
    try:
        with cli_node() as cli:
            player = Player(cli, reader, args.rate, args.topics, args.clock)
            while True:
                time.sleep(args.delay)
                stats = player.play()
                print(f'[INFO] [rosbag2_player]: played {stats.published} messages',
                      flush=True)
                if not args.loop:
                    break
            cli.spin_for(0.5)  # let reliable subscribers take the last messages
    except KeyboardInterrupt:
        pass
    finally:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        signal.signal(signal.SIGINT, signal.default_int_handler)
    for damage in reader.damage:  # played what could be read: exit 0, as rosbag2 does
        print(f'[WARN] [rosbag2_player]: damaged: {damage.describe()}', file=sys.stderr)
    return 0


def _record(args: argparse.Namespace) -> int:
    if bool(args.topics) == args.all:
        print('Must specify only one option out of topics or --all', file=sys.stderr)
        return 2
    output = Path(args.output or datetime.datetime.now().strftime('rosbag2_%Y_%m_%d-%H_%M_%S'))
    try:
        writer = BagWriter(output, chunk_compression=(
            'zstd' if args.storage_preset_profile == 'zstd_fast' else 'none'),
            compress_messages=args.compression_mode == 'message')
    except (FileExistsError, OSError) as exc:
        print(f'[ERROR] [ros2bag]: {exc}', file=sys.stderr)
        return 1
    stop = _StopRequest()
    try:
        with cli_node() as cli:
            _spin(cli, Recorder(cli, writer, None if args.all else args.topics), writer, stop)
    finally:
        writer.close()
        stop.restore()
    print(f'[INFO] [rosbag2_recorder]: Recording stopped; {writer.info.message_count} messages '
          f'in {output}', flush=True)
    return 0


def _stop_on_signals() -> None:
    """Make SIGINT and SIGTERM end a recording or replay cleanly.

    Also when started in the background of a script, where SIGINT comes ignored.
    """
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGTERM, signal.default_int_handler)


class _StopRequest:
    """SIGINT and SIGTERM ask the recording loop to stop between two of its steps.

    Raising from the handler could interrupt the writer half-way through a chunk; a flag
    cannot. It also works in a script's background, where SIGINT comes ignored.
    """

    def __init__(self) -> None:
        self.requested = False
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, self._request)

    def _request(self, signum: int, frame: object) -> None:
        self.requested = True

    @staticmethod
    def restore() -> None:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        signal.signal(signal.SIGINT, signal.default_int_handler)


def _spin(cli: CliNode, recorder: Recorder, writer: BagWriter, stop: _StopRequest) -> None:
    print('[INFO] [rosbag2_recorder]: Listening for topics...', flush=True)
    next_discovery = next_flush = 0.0
    while not stop.requested:
        now = time.monotonic()
        if now >= next_discovery:
            subscribed, refused = recorder.discover()
            for topic in subscribed:
                print(f"[INFO] [rosbag2_recorder]: Subscribed to topic '{topic}'", flush=True)
            for topic in refused:
                print(f"[WARN] [rosbag2_recorder]: not recording '{topic}': "
                      f'{recorder.refused[topic]}', file=sys.stderr, flush=True)
            next_discovery = now + DISCOVERY_PERIOD
        if now >= next_flush:
            writer.flush()
            next_flush = now + FLUSH_PERIOD
        cli.executor.spin_once(timeout_sec=0.05)
        recorder.drain()
