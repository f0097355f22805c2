"""``ros2 node list [-a] [--spin-time S]``."""

from __future__ import annotations

import argparse

from soccer_ros2cli.api.graph import DEFAULT_LIST_SPIN_TIME, cli_node

HELP = 'Various node related sub-commands'
"""What ``ros2 -h`` says of this command."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Verbs of ``ros2 node``."""
    verbs = parser.add_subparsers(dest='verb', metavar='verb')
    verbs.required = True
    list_ = verbs.add_parser('list', help='Output a list of available nodes')
    list_.add_argument('-a', '--all', action='store_true',
                       help='Display all nodes even hidden ones')
    list_.add_argument('-c', '--count-nodes', action='store_true',
                       help='Only display the number of nodes discovered')
    list_.add_argument('--spin-time', type=float, default=DEFAULT_LIST_SPIN_TIME,
                       help='Spin time in seconds to wait for discovery (default %(default)s)')


def main(args: argparse.Namespace) -> int:
    """Print the nodes found, one full name a line."""
    with cli_node() as cli:
        cli.spin_for(args.spin_time)
        names = cli.node_names(include_hidden=args.all)
    if args.count_nodes:
        print(len(names))
    else:
        for name in names:
            print(name)
    return 0
