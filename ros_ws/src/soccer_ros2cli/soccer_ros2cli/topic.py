"""``ros2 topic list | info | type | echo | hz | pub``: look at and feed topics like the real tool.

Syntax and output as ros2topic's (jazzy: ros2topic/verb/*.py, ros2topic/api/__init__.py).
"""

from __future__ import annotations

import argparse
import copy
import itertools
import math
import time
from collections import deque
from collections.abc import Callable
from typing import Any

import yaml
from rclpy.duration import Duration
from rclpy.event_handler import SubscriptionEventCallbacks, UnsupportedEventTypeError
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    LivelinessPolicy,
    QoSPresetProfiles,
    QoSProfile,
    ReliabilityPolicy,
)

from soccer_ros2cli.api.arguments import (
    add_graph_arguments,
    add_hidden_option,
    add_list_verb,
    positive_float,
    unsigned_int,
)
from soccer_ros2cli.api.defaults import DISCOVERY_TIMEOUT, ECHO_QOS_PROFILE, TRUNCATE_LENGTH
from soccer_ros2cli.api.errors import CliError
from soccer_ros2cli.api.graph import CliNode, cli_node
from soccer_ros2cli.api.message import (
    MessageError,
    fill,
    import_type,
    parse_values,
    to_csv,
    to_yaml,
)

HELP = 'Various topic related sub-commands'
"""What ``ros2 -h`` says of this command."""


def _add_qos_arguments(parser: argparse.ArgumentParser, action: str, profile: str) -> None:
    """ros2topic's QoS options: a preset and the policies that override it."""
    parser.add_argument('--qos-profile', choices=QoSPresetProfiles.short_keys(), default=profile,
                        help=f'Quality of service preset profile to {action} with '
                             f'(default: {profile})')
    parser.add_argument('--qos-depth', metavar='N', type=int,
                        help=f'Queue size setting to {action} with '
                             '(overrides depth value of --qos-profile option)')
    parser.add_argument('--qos-history', choices=HistoryPolicy.short_keys(),
                        help=f'History of samples setting to {action} with '
                             '(overrides history value of --qos-profile option)')
    parser.add_argument('--qos-reliability', choices=ReliabilityPolicy.short_keys(),
                        help=f'Quality of service reliability setting to {action} with '
                             '(overrides reliability value of --qos-profile option, default: '
                             'Compatible profile with running endpoints )')
    parser.add_argument('--qos-durability', choices=DurabilityPolicy.short_keys(),
                        help=f'Quality of service durability setting to {action} with '
                             '(overrides durability value of --qos-profile option, default: '
                             'Compatible profile with running endpoints )')
    parser.add_argument('--qos-liveliness', choices=LivelinessPolicy.short_keys(),
                        help=f'Quality of service liveliness setting to {action} with '
                             '(overrides liveliness value of --qos-profile option')
    parser.add_argument('--qos-liveliness-lease-duration-seconds', type=float,
                        help=f'Quality of service liveliness lease duration setting to {action} '
                             'with (overrides liveliness lease duration value of --qos-profile '
                             'option')


_QOS_OVERRIDES = ('qos_reliability', 'qos_durability', 'qos_depth', 'qos_history',
                  'qos_liveliness', 'qos_liveliness_lease_duration_seconds')
"""The options that override the preset profile."""


def _qos_given(args: argparse.Namespace) -> bool:
    """Whether a QoS policy is given on the command line (then echo matches no publisher)."""
    return any(getattr(args, name) is not None for name in _QOS_OVERRIDES)


def _qos_from_arguments(args: argparse.Namespace) -> QoSProfile:
    """The preset profile with the policies given on the command line.

    As ros2topic's ``qos_profile_from_short_keys``.
    """
    qos = copy.copy(QoSPresetProfiles.get_from_short_key(args.qos_profile))
    if args.qos_history:
        qos.history = HistoryPolicy.get_from_short_key(args.qos_history)
    if args.qos_durability:
        qos.durability = DurabilityPolicy.get_from_short_key(args.qos_durability)
    if args.qos_reliability:
        qos.reliability = ReliabilityPolicy.get_from_short_key(args.qos_reliability)
    if args.qos_liveliness:
        qos.liveliness = LivelinessPolicy.get_from_short_key(args.qos_liveliness)
    lease = args.qos_liveliness_lease_duration_seconds
    if lease and lease >= 0:
        qos.liveliness_lease_duration = Duration(seconds=lease)
    if args.qos_depth and args.qos_depth >= 0:
        qos.depth = args.qos_depth
    elif qos.durability == DurabilityPolicy.TRANSIENT_LOCAL and qos.depth == 0:
        qos.depth = 1
    return qos


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Verbs of ``ros2 topic``."""
    add_hidden_option(parser, 'topic')
    verbs = parser.add_subparsers(dest='verb', metavar='verb')

    list_ = add_list_verb(verbs, 'topic')
    list_.add_argument('-v', '--verbose', action='store_true',
                       help='List full details about each topic')

    info = verbs.add_parser('info', help='Print information about a topic')
    add_graph_arguments(info)
    info.add_argument('topic_name', help="Name of the ROS topic to get info (e.g. '/chatter')")
    info.add_argument('--verbose', '-v', action='store_true',
                      help='Prints detailed information like the node name, node namespace, '
                           'topic type, topic type hash, GUID, and QoS Profile of the '
                           'publishers and subscribers to this topic')

    type_ = verbs.add_parser('type', help="Print a topic's type")
    add_graph_arguments(type_)
    type_.add_argument('topic_name', help="Name of the ROS topic to get type (e.g. '/chatter')")

    echo = verbs.add_parser('echo', help='Output messages from a topic')
    add_graph_arguments(echo, spin_time=DISCOVERY_TIMEOUT)
    echo.add_argument('topic_name', help="Name of the ROS topic to listen to (e.g. '/chatter')")
    echo.add_argument('message_type', nargs='?',
                      help="Type of the ROS message (e.g. 'std_msgs/msg/String')")
    _add_qos_arguments(echo, 'subscribe', ECHO_QOS_PROFILE)
    echo.add_argument('--csv', action='store_true',
                      help='Output all recursive fields separated by commas (e.g. for '
                           'plotting). If --include-message-info is also passed, the following '
                           'fields are prepended: source_timestamp, received_timestamp, '
                           'publication_sequence_number, reception_sequence_number.')
    echo.add_argument('--field', help="Echo a selected field of a message. Use '.' to select "
                                      "sub-fields (e.g. 'pose.pose.position')")
    echo.add_argument('--full-length', '-f', action='store_true',
                      help='Output all elements for arrays, bytes, and string with a length > '
                           "'--truncate-length', by default they are truncated after "
                           "'--truncate-length' elements with '...'")
    echo.add_argument('--truncate-length', '-l', type=unsigned_int, default=TRUNCATE_LENGTH,
                      help='The length to truncate arrays, bytes, and string to '
                           f'(default: {TRUNCATE_LENGTH})')
    echo.add_argument('--no-arr', action='store_true', help="Don't print array fields of messages")
    echo.add_argument('--no-str', action='store_true',
                      help="Don't print string fields of messages")
    echo.add_argument('--flow-style', action='store_true',
                      help='Print collections in the block style (not available with csv format)')
    echo.add_argument('--no-lost-messages', action='store_true',
                      help="Don't report when a message is lost")
    echo.add_argument('--raw', action='store_true', help='Echo the raw binary representation')
    echo.add_argument('--filter', dest='filter_expr',
                      help='Python expression to filter messages that are printed. Expression '
                           'can use Python builtins as well as m (the message).')
    echo.add_argument('--once', action='store_true',
                      help='Print the first message received and then exit.')
    echo.add_argument('--timeout', metavar='N', type=positive_float,
                      help='Set a timeout in seconds for waiting')
    echo.add_argument('--include-message-info', '-i', action='store_true',
                      help='Shows the associated message info.')

    hz = verbs.add_parser('hz', help='Print the average publishing rate to screen')
    hz.add_argument('topic_name', help="Name of the ROS topic to listen to (e.g. '/chatter')")
    hz.add_argument('--window', '-w', type=int, default=10000,
                    help='Window size, in # of messages, for calculating rate (default: 10000)')
    hz.add_argument('--spin-time', type=float, default=DISCOVERY_TIMEOUT,
                    help='Seconds to wait for the topic to be discovered (default %(default)s)')

    pub = verbs.add_parser('pub', help='Publish a message to a topic')
    pub.add_argument('topic_name', help="Name of the ROS topic to publish to (e.g. '/chatter')")
    pub.add_argument('message_type', help="Type of the ROS message (e.g. 'std_msgs/String')")
    pub.add_argument('values', nargs='?', default='{}',
                     help='Values to fill the message with in YAML format')
    pub.add_argument('-r', '--rate', metavar='N', type=positive_float, default=1.0,
                     help='Publishing rate in Hz (default: 1)')
    pub.add_argument('-p', '--print', type=int, default=1, dest='print_nth',
                     help='Only print every N-th published message (0 disables printing)')
    pub.add_argument('-1', '--once', action='store_true', help='Publish one message and exit')
    pub.add_argument('-t', '--times', type=int, default=0,
                     help='Publish this number of times and then exit')
    pub.add_argument('-w', '--wait-matching-subscriptions', type=int, default=None,
                     help='Wait until finding the specified number of matching subscriptions '
                          '(defaults to 1 when using "-1"/"--once"/"--times", otherwise to 0)')
    _add_qos_arguments(pub, 'publish', 'default')


def main(args: argparse.Namespace) -> int:
    """Run the verb; a refusal raises CliError (printed on stderr, exit status 1)."""
    verbs: dict[str, Callable[[argparse.Namespace], int]] = {
        'list': _list, 'info': _info, 'type': _type, 'echo': _echo, 'hz': _hz, 'pub': _pub}
    return verbs[args.verb](args)


def _list(args: argparse.Namespace) -> int:
    with cli_node(args.use_sim_time) as cli:
        cli.spin_for(args.spin_time)
        topics = cli.topics(args.include_hidden_topics)
        counts = {name: (cli.node.count_publishers(name), cli.node.count_subscribers(name))
                  for name, _ in topics} if args.verbose else {}
    if args.count_topics:
        print(len(topics))
    elif args.verbose and topics:
        for title, index, role in (('Published', 0, 'publisher'),
                                   ('Subscribed', 1, 'subscriber')):
            print(f'{title} topics:')
            for name, types in topics:
                if count := counts[name][index]:
                    print(f' * {name} [{", ".join(types)}] {count} {role}'
                          + ('s' if count > 1 else ''))
            print()
    else:
        for name, types in topics:
            print(f'{name} [{", ".join(types)}]' if args.show_types else name)
    return 0


def _info(args: argparse.Namespace) -> int:
    """Type and endpoint counts of a topic named as given (ros2topic does not expand it)."""
    topic = args.topic_name
    with cli_node(args.use_sim_time) as cli:
        cli.spin_for(args.spin_time)
        types = cli.topic_types(topic)
        if not types:
            raise CliError(f"Unknown topic '{topic}'")
        end = '\n\n' if args.verbose else '\n'
        print(f'Type: {types[0] if len(types) == 1 else types}', end=end)
        print(f'Publisher count: {cli.node.count_publishers(topic)}', end=end)
        if args.verbose:
            for info in cli.node.get_publishers_info_by_topic(topic):
                print(info, end=end)
        print(f'Subscription count: {cli.node.count_subscribers(topic)}', end=end)
        if args.verbose:
            for info in cli.node.get_subscriptions_info_by_topic(topic):
                print(info, end=end)
    return 0


def _type(args: argparse.Namespace) -> int:
    """The types of a topic named as given; exit 1 and no output when there is none."""
    with cli_node(args.use_sim_time) as cli:
        def known() -> list[str]:
            return dict(cli.topics(args.include_hidden_topics)).get(args.topic_name, [])

        cli.wait_for(lambda: bool(known()), args.spin_time)
        types = known()
    for name in types:
        print(name)
    return 0 if types else 1


def _resolve_type(cli: CliNode, topic: str, given: str | None, wait: float) -> type:
    """The message class of a topic: the given type, or the one the graph reports."""
    if given:
        try:
            return import_type(given)
        except MessageError:
            raise CliError('The passed message type is invalid') from None
    if not cli.wait_for(lambda: bool(cli.topic_types(topic)), wait):
        print(f'WARNING: topic [{topic}] does not appear to be published yet')
        raise CliError('Could not determine the type for the passed topic')
    types = cli.topic_types(topic)
    if len(types) > 1:
        raise CliError(f"Cannot echo topic '{topic}', as it contains more than one type: "
                       f'[{", ".join(types)}]')
    try:
        return import_type(types[0])
    except MessageError:
        raise CliError(f"The message type '{types[0]}' is invalid") from None


def _echo_qos(cli: CliNode, topic: str, args: argparse.Namespace) -> QoSProfile:
    """The given QoS, or the preset made compatible with every publisher.

    As ros2topic's ``choose_qos``, saying so when only some publishers offer reliable or
    transient local.
    """
    if _qos_given(args):
        return _qos_from_arguments(args)
    qos = copy.copy(QoSPresetProfiles.get_from_short_key(args.qos_profile))
    infos = cli.node.get_publishers_info_by_topic(topic)
    if not infos:
        return qos
    for policy, wanted, fallback, name in (
            ('reliability', ReliabilityPolicy.RELIABLE, ReliabilityPolicy.BEST_EFFORT,
             'QoSReliabilityPolicy'),
            ('durability', DurabilityPolicy.TRANSIENT_LOCAL, DurabilityPolicy.VOLATILE,
             'QoSDurabilityPolicy')):
        offering = sum(getattr(info.qos_profile, policy) == wanted for info in infos)
        if 0 < offering < len(infos):
            print(f'Some, but not all, publishers are offering {name}.{wanted.name}. Falling '
                  f'back to {name}.{fallback.name} as it will connect to all publishers')
        setattr(qos, policy, wanted if offering == len(infos) else fallback)
    return qos


def _message_lost(status: Any) -> None:
    """Say that the middleware lost messages, in ros2topic's words."""
    print(f'A message was lost!!!\n\ttotal count change:{status.total_count_change}'
          f'\n\ttotal count: {status.total_count}', end='---\n')


class _Echo:
    """What ``topic echo`` prints of each message it receives."""

    def __init__(self, args: argparse.Namespace) -> None:
        self.field = None
        if args.field is not None:
            self.field = [part for part in args.field.split('.') if part]
            if not self.field:
                raise CliError(f"Invalid field value '{args.field}'")
        self.truncate_length = None if args.full_length else args.truncate_length
        self.filter = _compile_filter(args.filter_expr) if args.filter_expr else None
        self.args = args

    def __call__(self, msg: Any, info: dict[str, int]) -> bool:
        """Print one message; return whether it counted (passed the filter)."""
        value = msg
        for part in self.field or ():
            try:
                value = getattr(value, part)
            except AttributeError as exc:
                raise CliError(f"Invalid field '{'.'.join(self.field)}': {exc}") from None
        if self.filter is not None and not self.filter(value):
            return False
        args = self.args
        if not hasattr(value, '__slots__'):
            if args.include_message_info:
                print(f'---Got new message, message info:---\n{info}\n---Message data:---')
            print(value, end='\n---\n')
        elif args.csv:
            text = to_csv(value, self.truncate_length, args.no_arr, args.no_str)
            if args.include_message_info:
                text = f'{",".join(str(x) for x in info.values())},{text}'
            print(text)
        else:
            if args.include_message_info:
                print(yaml.dump(info), end='---\n')
            print(to_yaml(value, self.truncate_length, args.no_arr, args.no_str,
                          args.flow_style), end='---\n')
        return True


def _compile_filter(expression: str) -> Callable[[Any], bool]:
    """The ``--filter`` expression as a function of the message ``m``.

    CliError when it does not compile or fails on a message.
    """
    try:
        code = compile(expression, '<filter>', 'eval')
    except SyntaxError as exc:
        raise CliError(f"Invalid filter expression '{expression}': {exc.msg}") from None

    def test(m: Any) -> bool:
        try:
            return bool(eval(code, {}, {'m': m}))  # the user's own expression
        except Exception as exc:
            raise CliError(f"Filter expression '{expression}' failed: {exc!r}") from None

    return test


def _echo(args: argparse.Namespace) -> int:
    printer = _Echo(args)
    with cli_node(args.use_sim_time) as cli:
        topic = cli.expand_topic(args.topic_name)
        msg_type = _resolve_type(cli, topic, args.message_type, args.spin_time)
        if args.message_type and not _qos_given(args):
            # No daemon knows the publishers yet: give discovery the time to find one.
            cli.wait_for(lambda: bool(cli.node.get_publishers_info_by_topic(topic)),
                         args.spin_time)
        received: deque[tuple[Any, dict[str, int]]] = deque()
        events = (None if args.no_lost_messages
                  else SubscriptionEventCallbacks(message_lost=_message_lost))
        qos = _echo_qos(cli, topic, args)

        def keep(msg: Any, info: dict[str, int]) -> None:
            received.append((msg, info))

        try:
            cli.node.create_subscription(msg_type, topic, keep, qos, event_callbacks=events,
                                         raw=args.raw)
        except UnsupportedEventTypeError:
            cli.node.create_subscription(msg_type, topic, keep, qos, raw=args.raw)
        deadline = time.monotonic() + (args.timeout or math.inf)
        while cli.wait_for(lambda: bool(received), deadline - time.monotonic()):
            while received:
                if printer(*received.popleft()) and args.once:
                    return 0
    return 0


def _hz(args: argparse.Namespace) -> int:
    with cli_node() as cli:
        topic = cli.expand_topic(args.topic_name)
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
    msg_type = import_type(args.message_type)
    values = parse_values(args.values)
    times = 1 if args.once else args.times
    wait_subs = args.wait_matching_subscriptions
    if wait_subs is None:
        wait_subs = 1 if times else 0
    with cli_node() as cli:
        topic = cli.expand_topic(args.topic_name)
        qos = _qos_from_arguments(args)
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
