"""``ros2 bag record``: record topics into a rosbag2 MCAP bag, like the real tool."""

from __future__ import annotations

import argparse
import datetime
import signal
import sys
import time
from pathlib import Path

from soccer_bringup.bag.definitions import UnknownTypeError
from soccer_bringup.bag.recorder import Recorder
from soccer_bringup.bag.writer import BagWriter
from soccer_bringup.cli.api.graph import CliNode, cli_node

DISCOVERY_PERIOD = 0.25
"""Seconds between looks at the graph for new topics."""
FLUSH_PERIOD = 1.0
"""Seconds between pushes of finished chunks to disk."""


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
                        help='Compress each chunk (message) or not')
    record.add_argument('--compression-format', choices=['zstd'], default='zstd',
                        help='Compression format (only zstd)')


def main(args: argparse.Namespace) -> int:
    """Run the chosen verb."""
    return _record(args)


def _record(args: argparse.Namespace) -> int:
    if bool(args.topics) == args.all:
        print('Must specify only one option out of topics or --all', file=sys.stderr)
        return 2
    output = Path(args.output or datetime.datetime.now().strftime('rosbag2_%Y_%m_%d-%H_%M_%S'))
    compression = 'zstd' if args.compression_mode == 'message' else 'none'
    try:
        writer = BagWriter(output, compression=compression)
    except (FileExistsError, OSError) as exc:
        print(f'[ERROR] [ros2bag]: {exc}', file=sys.stderr)
        return 1
    signal.signal(signal.SIGTERM, _interrupt)
    with cli_node() as cli:
        recorder = Recorder(cli, writer, None if args.all else args.topics)
        try:
            _spin(cli, recorder, writer)
        except KeyboardInterrupt:
            pass
        except UnknownTypeError as exc:
            print(f'[ERROR] [rosbag2_recorder]: {exc}', file=sys.stderr)
            writer.close()
            return 1
        finally:
            signal.signal(signal.SIGTERM, signal.SIG_DFL)
    writer.close()
    print(f'[INFO] [rosbag2_recorder]: Recording stopped; {writer.info.message_count} messages '
          f'in {output}', flush=True)
    return 0


def _interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


def _spin(cli: CliNode, recorder: Recorder, writer: BagWriter) -> None:
    print('[INFO] [rosbag2_recorder]: Listening for topics...', flush=True)
    next_discovery = next_flush = 0.0
    while True:
        now = time.monotonic()
        if now >= next_discovery:
            for topic in recorder.discover():
                print(f"[INFO] [rosbag2_recorder]: Subscribed to topic '{topic}'", flush=True)
            next_discovery = now + DISCOVERY_PERIOD
        if now >= next_flush:
            writer.flush()
            next_flush = now + FLUSH_PERIOD
        cli.executor.spin_once(timeout_sec=0.05)
