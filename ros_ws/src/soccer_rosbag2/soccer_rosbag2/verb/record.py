"""``ros2 bag record``: Jazzy's options (ros2bag/verb/record.py), into an MCAP bag.

The options, their checks and their messages are Jazzy's; left out are those of features this
recorder does not have (splitting, snapshots, QoS override files, other storages and
serialization formats, file compression). ``--compression-mode message`` compresses messages
only together with ``--compression-format zstd``, as in Jazzy (whose writer ignores the mode
without a format); Jazzy's MCAP storage would refuse the mode, but it compares against
``message`` while the compression writer stores ``MESSAGE``, so Jazzy records such bags, and so
does this.
"""

from __future__ import annotations

import argparse
import datetime
import time
from pathlib import Path

from soccer_ros2cli.api.graph import CliNode, absolute_name, cli_node
from soccer_rosbag2.console import logger
from soccer_rosbag2.keyboard import SPACE, Keyboard
from soccer_rosbag2.recorder import Recorder
from soccer_rosbag2.service_events import event_topics
from soccer_rosbag2.topic_filter import RecordFilter
from soccer_rosbag2.verb import StopRequest, print_error, print_warn
from soccer_rosbag2.writer import BagWriter

HELP = 'Record ROS data to a bag'
log = logger('rosbag2_recorder')
FLUSH_PERIOD = 1.0
"""Seconds between closing the open chunk and pushing it to disk (the most a kill loses)."""
SPIN_TIMEOUT = 0.05
"""Seconds a wait for messages lasts at most (how often keys and the clock are looked at)."""
PRESET_PROFILES = {'none': 'none', 'zstd_fast': 'zstd'}
"""MCAP storage presets -> chunk compression (ros2bag_mcap_cli's presets that are supported)."""
PAUSE_KEY = SPACE
"""Jazzy's ``Recorder::kPauseResumeToggleKey``."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """ros2bag's record options that this recorder supports, with their help."""
    parser.add_argument('-o', '--output', help='Destination of the bagfile to create, defaults '
                        'to a timestamped folder in the current directory.')
    parser.add_argument('-s', '--storage', default='mcap', choices=['mcap'],
                        help="Storage identifier to be used, defaults to '%(default)s'.")
    topics = parser.add_mutually_exclusive_group()
    topics.add_argument('topics_positional', type=str, default=[], metavar='[Topic ...]',
                        nargs='*', help='Space-delimited list of topics to record. (deprecated)')
    topics.add_argument('--topics', type=str, default=[], metavar='Topic', nargs='+',
                        help='Space-delimited list of topics to record.')
    parser.add_argument('--services', type=str, metavar='ServiceName', nargs='+',
                        help='Space-delimited list of services to record.')
    parser.add_argument('--topic-types', nargs='+', default=[], metavar='TopicType',
                        help='Space-delimited list of topic types to record.')
    parser.add_argument('-a', '--all', action='store_true',
                        help='Record all topics and services (Exclude hidden topic).')
    parser.add_argument('--all-topics', action='store_true',
                        help='Record all topics (Exclude hidden topic).')
    parser.add_argument('--all-services', action='store_true',
                        help='Record all services via service event topics.')
    parser.add_argument('-e', '--regex', default='',
                        help='Record only topics and services containing provided regular '
                             'expression. Note: --all, --all-topics or --all-services will '
                             'override --regex.')
    parser.add_argument('--exclude-regex', default='',
                        help='Exclude topics and services containing provided regular '
                             'expression. Works on top of --all, --all-topics, --all-services, '
                             '--topics, --services or --regex.')
    parser.add_argument('--exclude-topic-types', type=str, default=[],
                        metavar='ExcludeTopicTypes', nargs='+',
                        help='Space-delimited list of topic types not being recorded. Works on '
                             'top of --all, --all-topics, --topics or --regex.')
    parser.add_argument('--exclude-topics', type=str, metavar='Topic', nargs='+',
                        help='Space-delimited list of topics not being recorded. Works on top '
                             'of --all, --all-topics, --topics or --regex.')
    parser.add_argument('--exclude-services', type=str, metavar='ServiceName', nargs='+',
                        help='Space-delimited list of services not being recorded. Works on '
                             'top of --all, --all-services, --services or --regex.')
    parser.add_argument('--include-unpublished-topics', action='store_true',
                        help='Discover and record topics which have no publisher. '
                             'Subscriptions on such topics will be made with default QoS.')
    parser.add_argument('--include-hidden-topics', action='store_true',
                        help='Discover and record hidden topics as well. These are topics used '
                             'internally by ROS 2 implementation.')
    parser.add_argument('--no-discovery', action='store_true',
                        help='Disables topic auto discovery during recording: only topics '
                             'present at startup will be recorded.')
    parser.add_argument('-p', '--polling-interval', type=int, default=100,
                        help='Time in ms to wait between querying available topics for '
                             'recording. It has no effect if --no-discovery is enabled.')
    parser.add_argument('--ignore-leaf-topics', action='store_true',
                        help='Ignore topics without a subscription.')
    parser.add_argument('--disable-keyboard-controls', action='store_true', default=False,
                        help='disables keyboard controls for recorder')
    parser.add_argument('--start-paused', action='store_true', default=False,
                        help='Start the recorder in a paused state.')
    parser.add_argument('--use-sim-time', action='store_true', default=False,
                        help='Use simulation time for message timestamps by subscribing to the '
                             '/clock topic. Until first /clock message is received, no messages '
                             'will be written to bag.')
    parser.add_argument('--custom-data', type=str, metavar='KEY=VALUE', nargs='*',
                        help='Space-delimited list of key=value pairs. Store the custom data in '
                             'metadata under the "rosbag2_bagfile_information/custom_data". '
                             'The key=value pair can appear more than once. The last value will '
                             'override the former ones.')
    parser.add_argument('--storage-preset-profile', type=str, default='none',
                        choices=list(PRESET_PROFILES),
                        help='Select a preset configuration for storage plugin "mcap". '
                             'Profiles: none: Default profile, no special settings. '
                             'zstd_fast: Use Zstd chunk compression on Fastest level.')
    parser.add_argument('--compression-mode', type=str, default='none',
                        choices=['none', 'file', 'message'],
                        help='Choose mode of compression for the storage. Default: '
                             '%(default)s. (file is not supported)')
    parser.add_argument('--compression-format', type=str, default='', choices=['zstd'],
                        help='Choose the compression format/algorithm. Has no effect if no '
                             'compression mode is chosen. Default: %(default)s.')


def _refusal(args: argparse.Namespace, uri: str) -> str | None:
    """Why Jazzy would refuse these arguments (its checks, in its order); None when fine."""
    if args.topics_positional:
        args.topics = args.topics_positional
    if not (args.all or args.all_topics or args.all_services or args.services or args.topics
            or args.topic_types or args.regex):
        return ('Need to specify at least one option out of --all, --all-topics, '
                '--all-services, --services, --topics, --topic-types or --regex')
    if args.exclude_regex and not (args.all or args.all_topics or args.topic_types
                                   or args.all_services or args.regex):
        return ('--exclude-regex argument requires either --all, --all-topics, --topic-types, '
                '--all-services or --regex')
    if args.exclude_topics and not (args.all or args.all_topics or args.topic_types
                                    or args.regex):
        return ('--exclude-topics argument requires either --all, --all-topics, '
                '--topic-types or --regex')
    if args.exclude_topic_types and not (args.all or args.all_topics or args.topic_types
                                         or args.regex):
        return '--exclude-topic-types argument requires either --all, --all-topics or --regex'
    if args.exclude_services and not (args.all or args.all_services or args.regex):
        return '--exclude-services argument requires either --all, --all-services or --regex'
    if (args.all or args.all_services) and args.services:
        print_warn('--all or --all-services will override --services')
    if (args.all or args.all_topics) and args.topics:
        print_warn('--all or --all-topics will override --topics')
    if (args.all or args.all_topics or args.all_services) and args.regex:
        print_warn('--all, --all-topics or --all-services will override --regex')
    if Path(uri).is_dir():
        return f"Output folder '{uri}' already exists."
    if args.use_sim_time and args.no_discovery:
        return ('--use-sim-time and --no-discovery both set, but are incompatible settings. '
                'The /clock topic needs to be discovered to record with sim time.')
    if args.compression_format and args.compression_mode == 'none':
        return 'Invalid choice: Cannot specify compression format without a compression mode.'
    if args.compression_mode == 'file':  # not Jazzy's: its file mode is not implemented here
        return ('--compression-mode file is not supported (it writes .mcap.zstd files that MCAP '
                'readers cannot open); use --storage-preset-profile zstd_fast for compressed '
                'MCAP chunks')
    if args.polling_interval <= 0:
        return '--polling-interval must be a positive number of milliseconds'
    return None


def _selection(args: argparse.Namespace) -> RecordFilter:
    """What to record, with topic names made absolute as the recorder node expands them."""
    def names(values: list[str] | None) -> list[str]:
        return [absolute_name(v) for v in values or ()]
    return RecordFilter(
        all_topics=args.all or args.all_topics, all_services=args.all or args.all_services,
        topics=names(args.topics), topic_types=list(args.topic_types),
        services=event_topics(names(args.services)), regex=args.regex,
        exclude_regex=args.exclude_regex, exclude_topics=names(args.exclude_topics),
        exclude_topic_types=list(args.exclude_topic_types),
        exclude_services=event_topics(names(args.exclude_services)),
        include_hidden=args.include_hidden_topics,
        include_unpublished=args.include_unpublished_topics,
        ignore_leaf=args.ignore_leaf_topics)


def _custom_data(pairs: list[str] | None) -> dict[str, str]:
    """KEY=VALUE pairs as a mapping (the last value of a key wins); ValueError when malformed."""
    data = {}
    for pair in pairs or ():
        key, sep, value = pair.partition('=')
        if not sep or not key:
            raise ValueError(f'--custom-data {pair!r}: not of the form KEY=VALUE')
        data[key] = value
    return data


def main(args: argparse.Namespace) -> int:
    """Record until SIGINT or SIGTERM; metadata.yaml is written on the way out."""
    uri = args.output or datetime.datetime.now().strftime('rosbag2_%Y_%m_%d-%H_%M_%S')
    refusal = _refusal(args, uri)
    if refusal is not None:
        return print_error(refusal)
    try:
        custom = _custom_data(args.custom_data)
    except ValueError as exc:
        return print_error(str(exc))
    compress = args.compression_mode == 'message' and args.compression_format == 'zstd'
    if args.compression_mode == 'message' and not compress:
        print_warn('--compression-mode message without --compression-format zstd: messages '
                   'are not compressed (as in Jazzy)')
    try:
        writer = BagWriter(uri, chunk_compression=PRESET_PROFILES[args.storage_preset_profile],
                           compress_messages=compress, custom_data=custom)
    except OSError as exc:
        return print_error(f"Could not create bag folder '{uri}': {exc.strerror or exc}")
    with StopRequest() as stop, Keyboard(not args.disable_keyboard_controls) as keyboard:
        try:
            with cli_node() as cli:
                recorder = Recorder(cli, writer, _selection(args), args.use_sim_time,
                                    paused=args.start_paused)
                try:
                    _record(cli, recorder, writer, stop, keyboard, args)
                finally:
                    recorder.finish()
        finally:
            writer.close()
    log('INFO', f'Recording stopped; {writer.info.message_count} messages in {uri}')
    return 0


def _record(cli: CliNode, recorder: Recorder, writer: BagWriter, stop: StopRequest,
            keyboard: Keyboard, args: argparse.Namespace) -> None:
    """Discover, take messages, flush and answer keys until asked to stop."""
    if keyboard.active:
        log('INFO', f'Press {PAUSE_KEY} for pausing/resuming')
    log('INFO', 'Listening for topics...')
    waiting_for_clock = args.use_sim_time
    if waiting_for_clock:
        log('INFO', 'use_sim_time set, waiting for /clock before starting recording...')
    else:
        _discover(recorder)
    log('INFO', f'Wait for recording: Press {PAUSE_KEY} to start.'
        if args.start_paused else 'Recording...')
    discovering = not args.no_discovery
    period = args.polling_interval / 1000.0
    next_discovery = time.monotonic() + period
    next_flush = 0.0
    while not stop.requested:
        now = time.monotonic()
        if waiting_for_clock and recorder.clock_started:
            waiting_for_clock = False
            log('INFO', 'Sim time /clock found, starting recording.')
        if discovering and not waiting_for_clock and now >= next_discovery:
            _discover(recorder)
            next_discovery = now + period
            if recorder.all_requested_subscribed:
                log('INFO', 'All requested topics are subscribed. Stopping discovery...')
                discovering = False
        if now >= next_flush:
            writer.flush()
            next_flush = now + FLUSH_PERIOD
        cli.executor.spin_once(timeout_sec=SPIN_TIMEOUT)
        for key in keyboard.keys(0.0):
            if key == PAUSE_KEY:
                recorder.paused = not recorder.paused
                log('INFO', 'Pausing recording.' if recorder.paused
                    else 'Resuming recording.')
        recorder.drain()


def _discover(recorder: Recorder) -> None:
    subscribed, refused = recorder.discover()
    for topic in subscribed:
        log('INFO', f"Subscribed to topic '{topic}'")
    for topic in refused:
        log('WARN', f"not recording '{topic}': {recorder.refused[topic]}")
