"""``ros2 node list | info``: the nodes of the graph and what each publishes, serves and uses.

Output as ros2node's (jazzy: ros2node/verb/list.py, ros2node/verb/info.py).
"""

from __future__ import annotations

import argparse
import sys

from rclpy.action import (
    get_action_client_names_and_types_by_node,
    get_action_server_names_and_types_by_node,
)

from soccer_ros2cli.api.arguments import add_graph_arguments
from soccer_ros2cli.api.errors import CliError
from soccer_ros2cli.api.graph import CliNode, cli_node, is_hidden

HELP = 'Various node related sub-commands'
"""What ``ros2 -h`` says of this command."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Verbs of ``ros2 node``."""
    verbs = parser.add_subparsers(dest='verb', metavar='verb')
    list_ = verbs.add_parser('list', help='Output a list of available nodes')
    add_graph_arguments(list_)
    list_.add_argument('-a', '--all', action='store_true',
                       help='Display all nodes even hidden ones')
    list_.add_argument('-c', '--count-nodes', action='store_true',
                       help='Only display the number of nodes discovered')
    info = verbs.add_parser('info', help='Output information about a node')
    add_graph_arguments(info)
    info.add_argument('node_name', help='Node name to request information')
    info.add_argument('--include-hidden', action='store_true',
                      help='Display hidden topics, services, and actions as well')


def main(args: argparse.Namespace) -> int:
    """Run the verb."""
    with cli_node(args.use_sim_time) as cli:
        cli.spin_for(args.spin_time)
        return _list(cli, args) if args.verb == 'list' else _info(cli, args)


def _list(cli: CliNode, args: argparse.Namespace) -> int:
    """Print the nodes found, one full name a line, or their count."""
    names = cli.node_names(include_hidden=args.all)
    if args.count_nodes:
        print(len(names))
        return 0
    if len(set(names)) < len(names):
        print('WARNING: Be aware that there are nodes in the graph that share an exact name, '
              'which can have unintended side effects.', file=sys.stderr)
    for name in names:
        print(name)
    return 0


def _info(cli: CliNode, args: argparse.Namespace) -> int:
    r"""Print a node's endpoints by kind, as ros2node does.

    The name is taken as given (ros2node does not make it absolute), and an empty section is
    an empty line, as ros2node's ``print(*[], sep='\\n')`` prints it.
    """
    name = args.node_name
    count = cli.node_names(include_hidden=args.include_hidden).count(name)
    if count == 0:
        raise CliError(f"Unable to find node '{name}'")
    if count > 1:
        print(f'There are {count} nodes in the graph with the exact name "{name}". '
              'You are seeing information about only one of them.', file=sys.stderr)
    namespace, base = name.rsplit('/', 1)
    namespace = namespace or '/'
    node = cli.node
    sections = [
        ('Subscribers', node.get_subscriber_names_and_types_by_node(base, namespace)),
        ('Publishers', node.get_publisher_names_and_types_by_node(base, namespace)),
        ('Service Servers', node.get_service_names_and_types_by_node(base, namespace)),
        ('Service Clients', node.get_client_names_and_types_by_node(base, namespace)),
        ('Action Servers', get_action_server_names_and_types_by_node(node, base, namespace)),
        ('Action Clients', get_action_client_names_and_types_by_node(node, base, namespace)),
    ]
    print(name)
    for title, names_and_types in sections:
        print(f'  {title}:')
        shown = [f'    {endpoint}: {", ".join(types)}' for endpoint, types in names_and_types
                 if args.include_hidden or not is_hidden(endpoint)]
        print('\n'.join(shown))
    return 0
