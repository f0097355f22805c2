"""``ros2 bag info``: Jazzy's options and text (ros2bag/verb/info.py, rosbag2_py's formatting).

Beyond Jazzy, a bag directory without metadata.yaml (a killed recording) is counted from its
files instead of refused, and damaged files are reported (``summary.format_recovery``).
"""

from __future__ import annotations

import argparse

from soccer_rosbag2.reader import BagError, BagReader
from soccer_rosbag2.service_events import count_calls
from soccer_rosbag2.summary import (
    format_bag_metadata,
    format_info,
    format_recovery,
    format_service_info,
    services_of,
)
from soccer_rosbag2.verb import add_standard_reader_args

HELP = 'Print information about a bag to the screen'


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """ros2bag's info options."""
    add_standard_reader_args(parser)
    parser.add_argument('-t', '--topic-name', action='store_true',
                        help='Only display topic names.')
    parser.add_argument('-v', '--verbose', action='store_true',
                        help='Display request/response information for services')


def main(args: argparse.Namespace) -> int:
    """Print the bag's summary (or its topic names, or its service calls)."""
    if args.topic_name and args.verbose:
        print("Warning! You have set both the '-t' and '-v' parameters. The '-t' parameter "
              'will be ignored.')
    reader = BagReader(args.bag_path, args.storage)
    info = reader.info()
    if args.verbose:
        services = [s.name for s in services_of(info)]
        try:
            calls = count_calls((m.topic, m.data) for m in reader.messages(services)) \
                if services else {}
        except RuntimeError as exc:  # rclpy's deserialization raises RMWError
            raise BagError(f'{reader.path}: a service event cannot be read: {exc}') from None
        print(format_bag_metadata(info, reader.size(), only_topic=True)
              + format_service_info(info, calls) + '\n'
              + format_recovery(reader.has_metadata, reader.damage), end='')
    elif args.topic_name:
        service_topics = {s.name for s in services_of(info)}
        for topic in info.topics:
            if topic.name not in service_topics:
                print(topic.name)
    else:
        print(format_info(info, reader.size(), reader.has_metadata, reader.damage), end='')
    return 0
