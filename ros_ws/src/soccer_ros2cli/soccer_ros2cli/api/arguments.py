"""Command-line pieces the verbs share: ros2cli's graph options, list verbs, number types."""

from __future__ import annotations

import argparse

from soccer_ros2cli.api.defaults import LIST_SPIN_TIME


def add_graph_arguments(parser: argparse.ArgumentParser,
                        spin_time: float = LIST_SPIN_TIME) -> None:
    """The options ros2cli gives every verb that looks at the graph.

    ``--spin-time``, ``-s/--use-sim-time`` and ``--no-daemon`` (there is never a daemon here).
    """
    parser.add_argument('--spin-time', type=float, default=spin_time,
                        help='Spin time in seconds to wait for discovery (there is no daemon; '
                             'default %(default)s)')
    parser.add_argument('-s', '--use-sim-time', action='store_true',
                        help='Enable ROS simulation time')
    parser.add_argument('--no-daemon', action='store_true',
                        help='Do not spawn nor use an already running daemon (this subset '
                             'never has one)')


def add_hidden_option(parser: argparse.ArgumentParser, kind: str) -> None:
    """``--include-hidden-topics`` / ``--include-hidden-services`` (command and list verb)."""
    parser.add_argument(f'--include-hidden-{kind}s', action='store_true',
                        help=f'Consider hidden {kind}s as well')


def add_list_verb(verbs: argparse._SubParsersAction, kind: str) -> argparse.ArgumentParser:
    """The ``list`` verb of ``ros2 topic`` and ``ros2 service``: -t, -c and hidden ones."""
    list_ = verbs.add_parser('list', help=f'Output a list of available {kind}s')
    add_graph_arguments(list_)
    list_.add_argument('-t', '--show-types', action='store_true',
                       help=f'Additionally show the {kind} type')
    list_.add_argument('-c', f'--count-{kind}s', action='store_true',
                       help=f'Only display the number of {kind}s discovered')
    add_hidden_option(list_, kind)
    return list_


def positive_float(text: str) -> float:
    """An argparse type: a number above zero (ros2topic's ``positive_float``)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError('Expects a floating point number') from None
    if value <= 0.0:
        raise argparse.ArgumentTypeError('Value must be positive')
    return value


def unsigned_int(text: str) -> int:
    """An argparse type: a whole number, zero or more (ros2cli's ``unsigned_int``)."""
    try:
        value = int(text)
    except ValueError:
        value = -1
    if value < 0:
        raise argparse.ArgumentTypeError('value must be non-negative integer')
    return value
