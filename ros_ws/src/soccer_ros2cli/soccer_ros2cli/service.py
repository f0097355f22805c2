"""``ros2 service list | type | call``: the graph's services, and calling one from a shell.

Syntax and output as ros2service's (jazzy: ros2service/verb/{list,type,call}.py): a call prints
the request and the response as their Python representations.
"""

from __future__ import annotations

import argparse
import math
import sys
import time

from soccer_ros2cli.api.arguments import add_hidden_option, add_list_verb
from soccer_ros2cli.api.defaults import LIST_SPIN_TIME
from soccer_ros2cli.api.errors import CliError
from soccer_ros2cli.api.graph import cli_node
from soccer_ros2cli.api.message import MessageError, fill, import_type, parse_values

HELP = 'Various service related sub-commands'
"""What ``ros2 -h`` says of this command."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Verbs of ``ros2 service``."""
    add_hidden_option(parser, 'service')
    verbs = parser.add_subparsers(dest='verb', metavar='verb')
    add_list_verb(verbs, 'service')

    type_ = verbs.add_parser('type', help="Output a service's type")
    type_.add_argument('service_name', help='Name of the ROS service to get type '
                                            "(e.g. '/talker/list_parameters')")

    call = verbs.add_parser('call', help='Call a service')
    call.add_argument('service_name',
                      help="Name of the ROS service to call to (e.g. '/add_two_ints')")
    call.add_argument('service_type', help="Type of the ROS service (e.g. 'std_srvs/srv/Empty')")
    values = call.add_mutually_exclusive_group()
    values.add_argument('values', nargs='?', default='{}',
                        help="Values to fill the service request with in YAML format (e.g. "
                             "'{a: 1, b: 2}'), otherwise the service request will be published "
                             'with default values')
    values.add_argument('--stdin', action='store_true', help='Read values from standard input')
    call.add_argument('-r', '--rate', metavar='N', type=float,
                      help='Repeat the call at a specific rate in Hz')


def main(args: argparse.Namespace) -> int:
    """Run the verb; a refusal raises CliError (printed on stderr, exit status 1)."""
    return {'list': _list, 'type': _type, 'call': _call}[args.verb](args)


def _list(args: argparse.Namespace) -> int:
    with cli_node(args.use_sim_time) as cli:
        cli.spin_for(args.spin_time)
        services = cli.services(args.include_hidden_services)
    if args.count_services:
        print(len(services))
        return 0
    for name, types in services:
        print(f'{name} [{", ".join(types)}]' if args.show_types else name)
    return 0


def _type(args: argparse.Namespace) -> int:
    """The types of a service named as given; exit 1 and no output when there is none.

    ros2service's ``type`` has no --spin-time: it listens for LIST_SPIN_TIME at most.
    """
    with cli_node() as cli:
        def known() -> list[str]:
            return dict(cli.services(args.include_hidden_services)).get(args.service_name, [])

        cli.wait_for(lambda: bool(known()), LIST_SPIN_TIME)
        types = known()
    for name in types:
        print(name)
    return 0 if types else 1


def _call(args: argparse.Namespace) -> int:
    """Call a service once, or at ``--rate`` until interrupted, printing as ros2service does.

    Like the real tool it waits for the service as long as it takes, saying so first when it
    is not there yet.
    """
    if args.rate is not None and args.rate <= 0:
        raise CliError('rate must be greater than zero')
    try:
        srv_type = import_type(args.service_type, kind='srv')
    except MessageError:
        raise CliError('The passed service type is invalid') from None
    if not (hasattr(srv_type, 'Request') and hasattr(srv_type, 'Response')):
        raise CliError('The passed type is not a service')
    values = parse_values(sys.stdin.read() if args.stdin else args.values)
    request = srv_type.Request()
    fill(request, values)
    with cli_node() as cli:
        client = cli.node.create_client(srv_type, args.service_name)
        if not client.service_is_ready():
            print('waiting for service to become available...')
            cli.wait_for(client.service_is_ready, math.inf)
        while True:
            print(f'requester: making request: {request!r}\n')
            started = time.monotonic()
            future = client.call_async(request)
            cli.wait_for(future.done, math.inf)
            if future.result() is None:
                raise CliError(f'Exception while calling service: {future.exception()!r}')
            print(f'response:\n{future.result()!r}\n')
            if args.rate is None:
                return 0
            cli.spin_for(max(0.0, started + 1.0 / args.rate - time.monotonic()))
