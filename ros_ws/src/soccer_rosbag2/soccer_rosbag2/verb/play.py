"""``ros2 bag play``: Jazzy's options (ros2bag/verb/play.py) that this player supports.

Left out are those of features it does not have (QoS override files, service requests, clock
triggered by topics, playback until a time, loaned messages, waiting for acknowledgements).
On a terminal, the keys of Jazzy's keyboard controls pause, step and change the rate.
"""

from __future__ import annotations

import argparse
import time

from soccer_ros2cli.api.graph import absolute_name, cli_node
from soccer_rosbag2.console import logger
from soccer_rosbag2.keyboard import Keyboard
from soccer_rosbag2.player import KEYS, Player, PlayOptions
from soccer_rosbag2.reader import BagReader
from soccer_rosbag2.service_events import event_topics
from soccer_rosbag2.topic_filter import PlayFilter
from soccer_rosbag2.verb import (
    StopRequest,
    add_standard_reader_args,
    check_not_negative_float,
    check_positive_float,
    print_error,
)

HELP = 'Play back ROS data from a bag'
log = logger('rosbag2_player')
SETTLE = 0.5
"""Seconds the publishers stay after the last message, for reliable subscribers to take it."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """ros2bag's play options that this player supports, with their help."""
    add_standard_reader_args(parser)
    parser.add_argument('-r', '--rate', type=check_positive_float, default=1.0,
                        help='rate at which to play back messages. Valid range > 0.0.')
    parser.add_argument('--topics', type=str, default=[], metavar='topic', nargs='+',
                        help='Space-delimited list of topics to play.')
    parser.add_argument('--services', type=str, default=[], metavar='service', nargs='+',
                        help='Space-delimited list of services to play.')
    parser.add_argument('-e', '--regex', default='',
                        help='Play only topics and services matches with regular expression.')
    parser.add_argument('-x', '--exclude-regex', default='',
                        help='regular expressions to exclude topics and services from replay.')
    parser.add_argument('--exclude-topics', type=str, default=[], metavar='topic', nargs='+',
                        help='Space-delimited list of topics not to play.')
    parser.add_argument('--exclude-services', type=str, default=[], metavar='service',
                        nargs='+', help='Space-delimited list of services not to play.')
    parser.add_argument('-l', '--loop', action='store_true',
                        help='enables loop playback when playing a bagfile: it starts back at '
                             'the beginning on reaching the end and plays indefinitely.')
    parser.add_argument('--remap', '-m', default=[], nargs='+',
                        help='list of topics to be remapped: in the form '
                             '"old_topic1:=new_topic1 old_topic2:=new_topic2 etc." ')
    parser.add_argument('--clock', type=check_positive_float, nargs='?', const=40.0,
                        default=None,
                        help='Publish to /clock at a specific frequency in Hz, to act as a ROS '
                             'Time Source. Value must be positive. Defaults to not publishing. '
                             'If specified, /clock topic in the bag file is excluded to publish.')
    parser.add_argument('-d', '--delay', type=check_not_negative_float, default=0.0,
                        help='Sleep duration before play (each loop), in seconds. Negative '
                             'durations invalid.')
    parser.add_argument('--disable-keyboard-controls', action='store_true',
                        help='disables keyboard controls for playback')
    parser.add_argument('-p', '--start-paused', action='store_true', default=False,
                        help='Start the playback player in a paused state.')
    parser.add_argument('--start-offset', type=check_not_negative_float, default=0.0,
                        help='Start the playback player this many seconds into the bag file.')


def remappings(rules: list[str]) -> dict[str, str]:
    """``old:=new`` rules as absolute topic names; ValueError naming a malformed rule."""
    mapping = {}
    for rule in rules:
        old, sep, new = rule.partition(':=')
        if not sep or not old or not new or ':=' in new:
            raise ValueError(f'--remap {rule!r}: a remapping is of the form old_topic:=new_topic')
        mapping[absolute_name(old)] = absolute_name(new)
    return mapping


def options(args: argparse.Namespace) -> PlayOptions:
    """The play options of the command line (ValueError for a malformed remapping)."""
    def names(values: list[str]) -> list[str]:
        return [absolute_name(v) for v in values]
    return PlayOptions(
        rate=args.rate, clock_hz=args.clock, remap=remappings(args.remap),
        start_offset=args.start_offset, start_paused=args.start_paused,
        selection=PlayFilter(
            topics=names(args.topics), services=event_topics(names(args.services)),
            regex=args.regex, exclude_regex=args.exclude_regex,
            exclude_topics=names(args.exclude_topics),
            exclude_services=event_topics(names(args.exclude_services))))


def main(args: argparse.Namespace) -> int:
    """Replay the bag (again and again with ``--loop``) until its end or SIGINT/SIGTERM."""
    try:
        play_options = options(args)
    except ValueError as exc:
        return print_error(str(exc))
    reader = BagReader(args.bag_path, args.storage)
    with (StopRequest() as stop, Keyboard(not args.disable_keyboard_controls) as keyboard,
          cli_node() as cli):
        player = Player(cli, reader, play_options)
        if keyboard.active:
            for key, action in KEYS:
                log('INFO', f'Press {key} for {action}')
        while not stop.requested:
            deadline = time.monotonic() + args.delay
            while not stop.requested and time.monotonic() < deadline:
                time.sleep(min(0.1, deadline - time.monotonic()))
            stats = player.play(keyboard=keyboard, should_stop=lambda: stop.requested)
            log('INFO', f'played {stats.published} messages')
            if not args.loop:
                break
        cli.spin_for(SETTLE)
    for damage in reader.damage:  # played what could be read: exit 0, as rosbag2 does
        log('WARN', f'damaged: {damage.describe()}')
    return 0
