"""``ros2 param list | get | set``: a running node's parameters, through its parameter services."""

from __future__ import annotations

import argparse
import sys

from rcl_interfaces.msg import Parameter, ParameterType
from rcl_interfaces.srv import GetParameters, ListParameters, SetParameters
from rclpy.parameter import get_parameter_value

from soccer_ros2cli.api.graph import CliNode, absolute_name, cli_node

_LABELS = {
    ParameterType.PARAMETER_BOOL: ('Boolean value is:', 'bool_value'),
    ParameterType.PARAMETER_INTEGER: ('Integer value is:', 'integer_value'),
    ParameterType.PARAMETER_DOUBLE: ('Double value is:', 'double_value'),
    ParameterType.PARAMETER_STRING: ('String value is:', 'string_value'),
    ParameterType.PARAMETER_BYTE_ARRAY: ('Byte values are:', 'byte_array_value'),
    ParameterType.PARAMETER_BOOL_ARRAY: ('Boolean values are:', 'bool_array_value'),
    ParameterType.PARAMETER_INTEGER_ARRAY: ('Integer values are:', 'integer_array_value'),
    ParameterType.PARAMETER_DOUBLE_ARRAY: ('Double values are:', 'double_array_value'),
    ParameterType.PARAMETER_STRING_ARRAY: ('String values are:', 'string_array_value'),
}

INT64_MIN, INT64_MAX = -2**63, 2**63 - 1
"""An integer parameter is a 64-bit signed integer (rcl_interfaces/ParameterValue)."""
HELP = 'Various param related sub-commands'
"""What ``ros2 -h`` says of this command."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Verbs of ``ros2 param``."""
    verbs = parser.add_subparsers(dest='verb', metavar='verb')
    verbs.required = True
    list_ = verbs.add_parser('list', help='Output a list of available parameters')
    list_.add_argument('node_name', help='Name of the ROS node')
    get = verbs.add_parser('get', help='Get parameter')
    get.add_argument('node_name', help='Name of the ROS node')
    get.add_argument('parameter_name', help='Name of the parameter')
    get.add_argument('--hide-type', action='store_true', help='Hide the type information')
    set_ = verbs.add_parser('set', help='Set parameter')
    set_.add_argument('node_name', help='Name of the ROS node')
    set_.add_argument('parameter_name', help='Name of the parameter')
    set_.add_argument('value', help='Value of the parameter (YAML: true, 3, 2.5, text, [1, 2])')
    for verb in (list_, get, set_):
        verb.add_argument('--timeout', type=float, default=5.0,
                          help='Wait for N seconds until node becomes available '
                               '(default %(default)s sec)')


def main(args: argparse.Namespace) -> int:
    """Run the verb; a missing node or service prints the reason and exits 1."""
    node_name = absolute_name(args.node_name)
    with cli_node() as cli:
        if not cli.wait_for(lambda: node_name in cli.node_names(include_hidden=True),
                            args.timeout):
            print('Node not found', file=sys.stderr)
            return 1
        verb = {'list': _list, 'get': _get, 'set': _set}[args.verb]
        return verb(cli, node_name, args)


def _call(cli: CliNode, service_type: type, node_name: str, service: str, request: object,
          timeout: float) -> object | None:
    """Call one of a node's parameter services; None (after printing why) on failure."""
    client = cli.node.create_client(service_type, f'{node_name}/{service}')
    if not client.wait_for_service(timeout_sec=timeout):
        print(f'Parameter service {node_name}/{service} not available', file=sys.stderr)
        return None
    future = client.call_async(request)
    if not cli.wait_for(future.done, timeout):
        print(f'No answer from {node_name}/{service} within {timeout:g} s', file=sys.stderr)
        return None
    return future.result()


def _list(cli: CliNode, node_name: str, args: argparse.Namespace) -> int:
    response = _call(cli, ListParameters, node_name, 'list_parameters',
                     ListParameters.Request(), args.timeout)
    if response is None:
        return 1
    print(f'{node_name}:')
    for name in sorted(response.result.names):
        print(f'  {name}')
    return 0


def _get(cli: CliNode, node_name: str, args: argparse.Namespace) -> int:
    response = _call(cli, GetParameters, node_name, 'get_parameters',
                     GetParameters.Request(names=[args.parameter_name]), args.timeout)
    if response is None:
        return 1
    if not response.values or response.values[0].type == ParameterType.PARAMETER_NOT_SET:
        print('Parameter not set.' if response.values else 'Parameter not set')
        return 0 if response.values else 1
    value = response.values[0]
    if value.type not in _LABELS:
        print(f"Unknown parameter type '{value.type}'", file=sys.stderr)
        return 1
    label, attribute = _LABELS[value.type]
    shown = getattr(value, attribute)
    if not isinstance(shown, bool | int | float | str):
        shown = list(shown)
    print(shown if args.hide_type else f'{label} {shown}')
    return 0


def _set(cli: CliNode, node_name: str, args: argparse.Namespace) -> int:
    value = get_parameter_value(string_value=args.value)
    integers = ([value.integer_value] if value.type == ParameterType.PARAMETER_INTEGER
                else list(value.integer_array_value))
    if any(not INT64_MIN <= i <= INT64_MAX for i in integers):
        print(f'Setting parameter failed: {args.value} does not fit a 64-bit integer',
              file=sys.stderr)
        return 1
    parameter = Parameter(name=args.parameter_name, value=value)
    response = _call(cli, SetParameters, node_name, 'set_parameters',
                     SetParameters.Request(parameters=[parameter]), args.timeout)
    if response is None:
        return 1
    result = response.results[0]
    if result.successful:
        print('Set parameter successful' + (f': {result.reason}' if result.reason else ''))
        return 0
    print('Setting parameter failed' + (f': {result.reason}' if result.reason else ''),
          file=sys.stderr)
    return 1
