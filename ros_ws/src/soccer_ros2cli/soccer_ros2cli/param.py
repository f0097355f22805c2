"""``ros2 param list | get | set | describe | dump | load``: a running node's parameters.

Through the node's parameter services, with ros2param's syntax, output and exit statuses
(jazzy: ros2param/verb/*.py, ros2param/api/__init__.py). As there, a value the node refuses
is reported on stderr ("Setting parameter failed: ...") and the exit status stays 0.
"""

from __future__ import annotations

import argparse
import re
import sys
from typing import Any

import yaml
from rcl_interfaces.msg import Parameter, ParameterType
from rcl_interfaces.srv import DescribeParameters, GetParameters, ListParameters, SetParameters
from rclpy.parameter import (
    PARAMETER_SEPARATOR_STRING,
    get_parameter_value,
    parameter_dict_from_yaml_file,
    parameter_value_to_python,
)

from soccer_ros2cli.api.arguments import add_graph_arguments
from soccer_ros2cli.api.defaults import NODE_TIMEOUT, PARAMETER_SERVICE_TIMEOUT
from soccer_ros2cli.api.errors import CliError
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
"""``param get``'s words for each type, and the ParameterValue field that holds it."""
_TYPE_NAMES = {
    ParameterType.PARAMETER_BOOL: 'boolean',
    ParameterType.PARAMETER_INTEGER: 'integer',
    ParameterType.PARAMETER_DOUBLE: 'double',
    ParameterType.PARAMETER_STRING: 'string',
    ParameterType.PARAMETER_BYTE_ARRAY: 'byte array',
    ParameterType.PARAMETER_BOOL_ARRAY: 'boolean array',
    ParameterType.PARAMETER_INTEGER_ARRAY: 'integer array',
    ParameterType.PARAMETER_DOUBLE_ARRAY: 'double array',
    ParameterType.PARAMETER_STRING_ARRAY: 'string array',
    ParameterType.PARAMETER_NOT_SET: 'not set',
}
"""Type names of ``describe`` and ``list --param-type`` (ros2param.api)."""
INT64_MIN, INT64_MAX = -2**63, 2**63 - 1
"""An integer parameter is a 64-bit signed integer (rcl_interfaces/ParameterValue)."""
HELP = 'Various param related sub-commands'
"""What ``ros2 -h`` says of this command."""


class _UnavailableError(CliError):
    """A node's parameter services did not show up in time."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Verbs of ``ros2 param``."""
    verbs = parser.add_subparsers(dest='verb', metavar='verb')
    list_ = verbs.add_parser('list', help='Output a list of available parameters')
    list_.add_argument('node_name', nargs='?', help='Name of the ROS node')
    list_.add_argument('--filter', help='Only parameters matching the regex expression will be '
                                        'showed. Supports `re` regex syntax.')
    list_.add_argument('--param-prefixes', nargs='+', default=[],
                       help='Only list parameters with the provided prefixes')
    list_.add_argument('--param-type', action='store_true',
                       help='Print parameter types with parameter names')
    get = verbs.add_parser('get', help='Get parameter')
    get.add_argument('node_name', help='Name of the ROS node')
    get.add_argument('parameter_name', help='Name of the parameter')
    get.add_argument('--hide-type', action='store_true', help='Hide the type information')
    set_ = verbs.add_parser('set', help='Set parameter')
    set_.add_argument('node_name', help='Name of the ROS node')
    set_.add_argument('parameter_name', help='Name of the parameter')
    set_.add_argument('value', help='Value of the parameter (YAML: true, 3, 2.5, text, [1, 2])')
    describe = verbs.add_parser('describe',
                                help='Show descriptive information about declared parameters')
    describe.add_argument('node_name', help='Name of the ROS node')
    describe.add_argument('parameter_names', nargs='+', help='Names of the parameters')
    dump = verbs.add_parser('dump',
                            help='Show all of the parameters of a node in a YAML file format')
    dump.add_argument('node_name', help='Name of the ROS node')
    load = verbs.add_parser('load', help='Load parameter file for a node')
    load.add_argument('node_name', help='Name of the ROS node')
    load.add_argument('parameter_file', help='Parameter file')
    load.add_argument('--no-use-wildcard', action='store_true',
                      help="Do not load parameters in the '/**' namespace into the node")
    for verb in (list_, get, set_, describe, dump, load):
        add_graph_arguments(verb)
        verb.add_argument('--include-hidden-nodes', action='store_true',
                          help='Consider hidden nodes as well')
        if verb is not list_:
            verb.add_argument('--timeout', metavar='N', type=int, default=NODE_TIMEOUT,
                              help='Wait for N seconds until node becomes available '
                                   '(default %(default)s sec, after discovery)')


def main(args: argparse.Namespace) -> int:
    """Run the verb; a node not found or a failed call raises CliError (exit status 1)."""
    with cli_node(args.use_sim_time) as cli:
        if args.verb == 'list':
            return _list(cli, args)
        node_name = absolute_name(args.node_name)
        if not cli.wait_for_node(node_name, args.include_hidden_nodes, args.spin_time,
                                 args.timeout):
            raise CliError('Node not found')
        verbs = {'get': _get, 'set': _set, 'describe': _describe, 'dump': _dump,
                 'load': _load}
        return verbs[args.verb](cli, node_name, args)


def _call(cli: CliNode, service_type: type, node_name: str, service: str,
          request: Any) -> Any:
    """Call one of a node's parameter services and return the response.

    As ros2param.api: waits PARAMETER_SERVICE_TIMEOUT for the service (else _UnavailableError),
    then as long as the node takes to answer.
    """
    client = cli.node.create_client(service_type, f'{node_name}/{service}')
    try:
        if not cli.wait_for(client.service_is_ready, PARAMETER_SERVICE_TIMEOUT):
            raise _UnavailableError('Wait for service timed out waiting for parameter services '
                                    f'for node {node_name}')
        future = client.call_async(request)
        cli.wait_for(future.done, float('inf'))
        if future.result() is None:
            raise CliError(f'Exception while calling service of node {node_name}: '
                           f'{future.exception()}')
        return future.result()
    finally:
        cli.node.destroy_client(client)


def _describe_types(cli: CliNode, node_name: str, names: list[str]) -> dict[str, str]:
    """Parameter name -> its type's name, from the node's descriptors."""
    response = _call(cli, DescribeParameters, node_name, 'describe_parameters',
                     DescribeParameters.Request(names=names))
    return {d.name: _TYPE_NAMES[d.type] for d in response.descriptors}


def _list(cli: CliNode, args: argparse.Namespace) -> int:
    """Parameter names of one node, or of every node under a 'node:' line each."""
    if args.node_name:
        node_name = absolute_name(args.node_name)
        if not cli.wait_for(lambda: node_name in cli.node_names(args.include_hidden_nodes),
                            args.spin_time):
            raise CliError('Node not found')
        nodes = [node_name]
    else:
        cli.spin_for(args.spin_time)
        nodes = cli.node_names(args.include_hidden_nodes)
    pattern = re.compile(args.filter) if args.filter is not None else None
    for node in nodes:
        try:
            response = _call(cli, ListParameters, node, 'list_parameters',
                             ListParameters.Request(prefixes=args.param_prefixes))
        except _UnavailableError as exc:
            print(exc)
            continue
        except CliError as exc:
            print(exc, file=sys.stderr)
            continue
        names = sorted(response.result.names)
        if pattern is not None:
            names = [name for name in names if pattern.match(name)]
        if not args.node_name and names:
            print(f'{node}:')
        types = _describe_types(cli, node, names) if args.param_type else {}
        for name in names:
            print(f'  {name} (type: {types[name]})' if args.param_type else f'  {name}')
    return 0


def _get(cli: CliNode, node_name: str, args: argparse.Namespace) -> int:
    response = _call(cli, GetParameters, node_name, 'get_parameters',
                     GetParameters.Request(names=[args.parameter_name]))
    if not response.values:
        raise CliError('Parameter not set')
    value = response.values[0]
    if value.type == ParameterType.PARAMETER_NOT_SET:
        print(None if args.hide_type else 'Parameter not set.')
        return 0
    if value.type not in _LABELS:
        raise CliError(f"Unknown parameter type '{value.type}'")
    label, attribute = _LABELS[value.type]
    shown = getattr(value, attribute)
    if not isinstance(shown, bool | int | float | str):
        shown = list(shown)
    print(shown if args.hide_type else f'{label} {shown}')
    return 0


def _set(cli: CliNode, node_name: str, args: argparse.Namespace) -> int:
    """Set one parameter; a refusal is reported on stderr with exit status 0.

    As ros2param reports the node's refusal; an integer beyond 64 bits, which rclpy cannot
    send, is refused the same way.
    """
    try:
        value = get_parameter_value(string_value=args.value)
    except AssertionError:  # rclpy checks the range when ROS_PYTHON_CHECK_FIELDS is set
        value = None
    integers = [] if value is None else (
        [value.integer_value] if value.type == ParameterType.PARAMETER_INTEGER
        else list(value.integer_array_value))
    if value is None or any(not INT64_MIN <= i <= INT64_MAX for i in integers):
        print(f'Setting parameter failed: {args.value} does not fit a 64-bit integer',
              file=sys.stderr)
        return 0
    parameter = Parameter(name=args.parameter_name, value=value)
    response = _call(cli, SetParameters, node_name, 'set_parameters',
                     SetParameters.Request(parameters=[parameter]))
    _report(response.results[0], 'Set parameter successful', 'Setting parameter failed')
    return 0


def _report(result: Any, success: str, failure: str) -> None:
    """Print a SetParametersResult: success on stdout, failure on stderr, with the reason."""
    reason = f': {result.reason}' if result.reason else ''
    if result.successful:
        print(success + reason)
    else:
        print(failure + reason, file=sys.stderr)


def _describe(cli: CliNode, node_name: str, args: argparse.Namespace) -> int:
    """Each declared parameter's descriptor; undeclared names give nothing (as rclpy answers)."""
    response = _call(cli, DescribeParameters, node_name, 'describe_parameters',
                     DescribeParameters.Request(names=args.parameter_names))
    for descriptor in response.descriptors:
        print(f'Parameter name: {descriptor.name}')
        print(f'  Type: {_TYPE_NAMES[descriptor.type]}')
        if descriptor.description:
            print(f'  Description: {descriptor.description}')
        print('  Constraints:')
        if descriptor.read_only:
            print('    Read only: true')
        ranges = [*descriptor.floating_point_range, *descriptor.integer_range]
        if ranges:
            print(f'    Min value: {ranges[0].from_value}')
            print(f'    Max value: {ranges[0].to_value}')
            if ranges[0].step:
                print(f'    Step: {ranges[0].step}')
        if descriptor.additional_constraints:
            print(f'    Additional constraints: {descriptor.additional_constraints}')
    return 0


def _dump(cli: CliNode, node_name: str, args: argparse.Namespace) -> int:
    """Every parameter as a parameter file; dotted names nest (ros2param's ``insert_dict``).

    A node that does not answer is reported on stderr with exit status 0, as ros2param does.
    """
    try:
        names = sorted(_call(cli, ListParameters, node_name, 'list_parameters',
                             ListParameters.Request()).result.names)
        values = _call(cli, GetParameters, node_name, 'get_parameters',
                       GetParameters.Request(names=names)).values
    except CliError as exc:
        print(exc, file=sys.stderr)
        return 0
    parameters: dict[str, Any] = {}
    for name, value in zip(names, values, strict=False):
        *groups, leaf = name.split(PARAMETER_SEPARATOR_STRING)
        place = parameters
        for group in groups:
            place = place.setdefault(group, {})
        place[leaf] = parameter_value_to_python(value)
    print(yaml.dump({node_name: {'ros__parameters': parameters}}, default_flow_style=False))
    return 0


def _load(cli: CliNode, node_name: str, args: argparse.Namespace) -> int:
    """Set the parameters of a parameter file, each reported as ros2param reports it.

    As there, every node's section of the file is loaded (and '/**' unless
    --no-use-wildcard); a value the node refuses leaves the exit status 0.
    """
    try:
        parameters = list(parameter_dict_from_yaml_file(args.parameter_file,
                                                        not args.no_use_wildcard).values())
    except (OSError, RuntimeError, yaml.YAMLError) as exc:
        raise CliError(str(exc)) from None
    response = _call(cli, SetParameters, node_name, 'set_parameters',
                     SetParameters.Request(parameters=parameters))
    for parameter, result in zip(parameters, response.results, strict=True):
        _report(result, f'Set parameter {parameter.name} successful',
                f'Set parameter {parameter.name} failed')
    return 0
