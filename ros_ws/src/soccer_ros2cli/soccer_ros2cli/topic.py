"""``ros2 topic list | echo | hz | pub``: look at and feed topics like the real tool."""

from __future__ import annotations

import argparse
import itertools
import math
import sys
import time
from collections import deque

from rclpy.duration import Duration
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from soccer_ros2cli.api.graph import (
    DEFAULT_DISCOVERY_TIMEOUT,
    DEFAULT_LIST_SPIN_TIME,
    CliNode,
    absolute_name,
    cli_node,
)
from soccer_ros2cli.api.message import MessageError, fill, import_type, parse_values, to_yaml

HELP = 'Various topic related sub-commands'
"""What ``ros2 -h`` says of this command."""


def _add_qos_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument('--qos-reliability', choices=['reliable', 'best_effort'],
                        help='Quality of service reliability setting (default: match publishers)')
    parser.add_argument('--qos-durability', choices=['volatile', 'transient_local'],
                        help='Quality of service durability setting (default: match publishers)')
    parser.add_argument('--qos-depth', type=int, help='Queue size setting')


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Verbs of ``ros2 topic``."""
    verbs = parser.add_subparsers(dest='verb', metavar='verb')
    verbs.required = True

    list_ = verbs.add_parser('list', help='Output a list of available topics')
    list_.add_argument('-t', '--show-types', action='store_true',
                       help='Additionally show the topic type')
    list_.add_argument('-c', '--count-topics', action='store_true',
                       help='Only display the number of topics discovered')
    list_.add_argument('--include-hidden-topics', action='store_true',
                       help='Consider hidden topics as well')
    list_.add_argument('--spin-time', type=float, default=DEFAULT_LIST_SPIN_TIME,
                       help='Spin time in seconds to wait for discovery (default %(default)s)')

    echo = verbs.add_parser('echo', help='Output messages from a topic')
    echo.add_argument('topic_name', help="Name of the ROS topic to listen to (e.g. '/chatter')")
    echo.add_argument('message_type', nargs='?',
                      help="Type of the ROS message (e.g. 'std_msgs/msg/String')")
    echo.add_argument('--once', action='store_true',
                      help='Print the first message received and then exit')
    echo.add_argument('--field', help='Echo a selected field of a message (e.g. header.stamp)')
    echo.add_argument('--truncate-length', '-l', type=int, default=128,
                      help='The length to truncate arrays, bytes, and string to (default: 128)')
    echo.add_argument('--no-arr', action='store_true', help="Don't print array fields of messages")
    echo.add_argument('--no-str', action='store_true',
                      help="Don't print string fields of messages")
    echo.add_argument('--flow-style', action='store_true',
                      help='Print collections in the block style')
    echo.add_argument('--spin-time', type=float, default=DEFAULT_DISCOVERY_TIMEOUT,
                      help='Seconds to wait for the topic to be discovered (default %(default)s)')
    _add_qos_arguments(echo)

    hz = verbs.add_parser('hz', help='Print the average publishing rate to screen')
    hz.add_argument('topic_name', help="Name of the ROS topic to listen to (e.g. '/chatter')")
    hz.add_argument('--window', '-w', type=int, default=10000,
                    help='Window size, in # of messages, for calculating rate (default: 10000)')
    hz.add_argument('--spin-time', type=float, default=DEFAULT_DISCOVERY_TIMEOUT,
                    help='Seconds to wait for the topic to be discovered (default %(default)s)')

    pub = verbs.add_parser('pub', help='Publish a message to a topic')
    pub.add_argument('topic_name', help="Name of the ROS topic to publish to (e.g. '/chatter')")
    pub.add_argument('message_type', help="Type of the ROS message (e.g. 'std_msgs/String')")
    pub.add_argument('values', nargs='?', default='{}',
                     help='Values to fill the message with in YAML format')
    pub.add_argument('-r', '--rate', type=float, default=1.0,
                     help='Publishing rate in Hz (default: 1)')
    pub.add_argument('-p', '--print', type=int, default=1, dest='print_nth',
                     help='Only print every N-th published message (0 disables printing)')
    pub.add_argument('-1', '--once', action='store_true', help='Publish one message and exit')
    pub.add_argument('-t', '--times', type=int, default=0,
                     help='Publish this number of times and then exit')
    pub.add_argument('-w', '--wait-matching-subscriptions', type=int, default=None,
                     help='Wait until finding the specified number of matching subscriptions '
                          '(defaults to 1 when using "-1"/"--once"/"--times", otherwise to 0)')
    _add_qos_arguments(pub)


def main(args: argparse.Namespace) -> int:
    """Run the verb; errors give a message on stderr and exit status 1."""
    verb = {'list': _list, 'echo': _echo, 'hz': _hz, 'pub': _pub}[args.verb]
    try:
        return verb(args)
    except MessageError as exc:
        print(exc, file=sys.stderr)
        return 1


def _list(args: argparse.Namespace) -> int:
    with cli_node() as cli:
        cli.spin_for(args.spin_time)
        topics = sorted(cli.node.get_topic_names_and_types())
    if not args.include_hidden_topics:
        topics = [(n, t) for n, t in topics if '/_' not in n]
    if args.count_topics:
        print(len(topics))
        return 0
    for name, types in topics:
        print(f'{name} [{", ".join(types)}]' if args.show_types else name)
    return 0


def _resolve_type(cli: CliNode, topic: str, given: str | None, wait: float) -> type:
    """The message class of a topic: the given type, or the one the graph reports."""
    if given:
        return import_type(given)
    if not cli.wait_for(lambda: bool(cli.topic_types(topic)), wait):
        raise MessageError(f'WARNING: topic [{topic}] does not appear to be published yet\n'
                           'Could not determine the type for the passed topic')
    types = cli.topic_types(topic)
    if len(types) > 1:
        raise MessageError(f'The passed topic [{topic}] has more than one type: {types}')
    return import_type(types[0])


def _qos(cli: CliNode, topic: str, args: argparse.Namespace) -> QoSProfile:
    """The publishers' QoS, with the user's --qos-* overrides."""
    qos = cli.qos_for_publishers(topic)
    if args.qos_reliability:
        qos.reliability = (ReliabilityPolicy.RELIABLE if args.qos_reliability == 'reliable'
                           else ReliabilityPolicy.BEST_EFFORT)
    if args.qos_durability:
        qos.durability = (DurabilityPolicy.TRANSIENT_LOCAL
                          if args.qos_durability == 'transient_local'
                          else DurabilityPolicy.VOLATILE)
    if args.qos_depth:
        qos.depth = args.qos_depth
    return qos


def _select_field(msg: object, path: str | None) -> object:
    """The message itself, or the field at a dotted path of it."""
    if not path:
        return msg
    value = msg
    for part in path.split('.'):
        if not hasattr(value, part):
            raise MessageError(f"Invalid field value '{path}'")
        value = getattr(value, part)
    return value


def _echo(args: argparse.Namespace) -> int:
    topic = absolute_name(args.topic_name)
    with cli_node() as cli:
        msg_type = _resolve_type(cli, topic, args.message_type, args.spin_time)
        if args.qos_reliability is None and args.message_type:
            cli.wait_for(lambda: bool(cli.node.get_publishers_info_by_topic(topic)),
                         args.spin_time)
        received: list[object] = []
        cli.node.create_subscription(msg_type, topic, received.append, _qos(cli, topic, args))
        while True:
            cli.wait_for(lambda: bool(received), math.inf)
            for msg in received:
                value = _select_field(msg, args.field)
                if hasattr(value, 'get_fields_and_field_types'):
                    text = to_yaml(value, args.truncate_length, args.no_arr, args.no_str,
                                   args.flow_style)
                else:
                    text = f'{value}\n'
                sys.stdout.write(text + '---\n')
                sys.stdout.flush()
                if args.once:
                    return 0
            received.clear()


def _hz(args: argparse.Namespace) -> int:
    topic = absolute_name(args.topic_name)
    with cli_node() as cli:
        msg_type = _resolve_type(cli, topic, None, args.spin_time)
        arrivals: deque[float] = deque(maxlen=args.window + 1)
        cli.node.create_subscription(
            msg_type, topic, lambda _raw: arrivals.append(time.monotonic()),
            cli.qos_for_publishers(topic), raw=True)
        while True:
            cli.spin_for(1.0)
            if len(arrivals) < 2:
                print('no new messages')
                continue
            stamps = list(arrivals)
            gaps = [b - a for a, b in itertools.pairwise(stamps)]
            mean = sum(gaps) / len(gaps)
            std = math.sqrt(sum((g - mean) ** 2 for g in gaps) / len(gaps))
            print(f'average rate: {1.0 / mean:.3f}\n\tmin: {min(gaps):.3f}s max: {max(gaps):.3f}s '
                  f'std dev: {std:.5f}s window: {len(stamps)}', flush=True)


def _pub(args: argparse.Namespace) -> int:
    topic = absolute_name(args.topic_name)
    msg_type = import_type(args.message_type)
    values = parse_values(args.values)
    times = 1 if args.once else args.times
    wait_subs = args.wait_matching_subscriptions
    if wait_subs is None:
        wait_subs = 1 if times else 0
    if args.rate <= 0:
        raise MessageError('rate must be greater than zero')
    with cli_node() as cli:
        qos = QoSProfile(depth=args.qos_depth or 10)
        if args.qos_reliability == 'best_effort':
            qos.reliability = ReliabilityPolicy.BEST_EFFORT
        if args.qos_durability == 'transient_local':
            qos.durability = DurabilityPolicy.TRANSIENT_LOCAL
        publisher = cli.node.create_publisher(msg_type, topic, qos)
        if wait_subs:
            print(f'Waiting for at least {wait_subs} matching subscription(s)...', flush=True)
            cli.wait_for(lambda: publisher.get_subscription_count() >= wait_subs, math.inf)
        print('publisher: beginning loop', flush=True)
        period = 1.0 / args.rate
        count = 0
        next_time = time.monotonic()
        while not times or count < times:
            msg = msg_type()
            fill(msg, values, now=cli.node.get_clock().now().to_msg())
            publisher.publish(msg)
            count += 1
            if args.print_nth and count % args.print_nth == 0:
                print(f'publishing #{count}: {msg}\n', flush=True)
            next_time += period
            cli.spin_for(max(0.0, next_time - time.monotonic()))
        if times and qos.reliability == ReliabilityPolicy.RELIABLE:
            publisher.wait_for_all_acked(Duration(seconds=1.0))
    return 0
