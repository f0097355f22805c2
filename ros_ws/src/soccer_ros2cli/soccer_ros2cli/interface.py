"""``ros2 interface list | packages | package | show | proto``: the installed interfaces.

Syntax and output as ros2interface's (jazzy: ros2interface/verb/*.py): ``show`` prints the
definition with its comments and, one tab deeper each, the definitions of the message types
its fields use, those without comments unless ``--all-comments``.
"""

from __future__ import annotations

import argparse
import sys

from soccer_ros2cli.api.errors import CliError
from soccer_ros2cli.api.interfaces import DefinitionLine, interface_names, interface_path
from soccer_ros2cli.api.message import MessageError, import_type, to_yaml

HELP = 'Show information about ROS interfaces'
"""What ``ros2 -h`` says of this command."""
_TITLES = {'msg': 'Messages', 'srv': 'Services', 'action': 'Actions'}
"""``interface list``'s headings, in its order."""


def _add_kind_filters(parser: argparse.ArgumentParser, what: str) -> None:
    """The -m/-s/-a options of ``list``, ``package`` and ``packages``."""
    for short, long, kind in (('-m', '--only-msgs', 'message'), ('-s', '--only-srvs', 'service'),
                              ('-a', '--only-actions', 'action')):
        parser.add_argument(short, long, action='store_true', help=what.format(kind=kind))


class _ReadStdinPipe(argparse.Action):
    """``show -``: the type name is the first line of standard input (ros2interface)."""

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: object, option_string: str | None = None) -> None:
        if values == '-':
            if sys.stdin.isatty():
                parser.error('expected stdin pipe')
            values = sys.stdin.readline().strip()
        if not values:
            parser.error('the passed value is empty')
        setattr(namespace, self.dest, values)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Verbs of ``ros2 interface``."""
    verbs = parser.add_subparsers(dest='verb', metavar='verb')
    list_ = verbs.add_parser('list', help='List all interface types available')
    _add_kind_filters(list_, 'Print out only the {kind} types')
    packages = verbs.add_parser('packages', help='Output a list of packages that provide '
                                                 'interfaces')
    _add_kind_filters(packages, 'Only list packages that generate {kind}s')
    package = verbs.add_parser('package', help='Output a list of available interface types '
                                               'within one package')
    _add_kind_filters(package, 'Print out only the {kind} types')
    package.add_argument('package_name', help="Name of the ROS package (e.g. 'std_msgs')")
    show = verbs.add_parser('show', help='Output the interface definition')
    comments = show.add_mutually_exclusive_group()
    comments.add_argument('--all-comments', action='store_true',
                          help='Show all comments, including for nested interface definitions')
    comments.add_argument('--no-comments', action='store_true',
                          help='Show no comments or whitespace')
    show.add_argument('type', action=_ReadStdinPipe,
                      help="Show an interface definition (e.g. 'std_msgs/msg/String'). Passing "
                           "'-' reads the argument from stdin (e.g. 'ros2 topic type /chatter "
                           "| ros2 interface show -').")
    proto = verbs.add_parser('proto', help='Output an interface prototype')
    proto.add_argument('type', help="Show an interface prototype (e.g. 'std_msgs/msg/String')")
    proto.add_argument('--no-quotes', action='store_true',
                       help='if true output has no outer quotes.')


def main(args: argparse.Namespace) -> int:
    """Run the verb; a refusal raises CliError (printed on stderr, exit status 1)."""
    return {'list': _list, 'packages': _packages, 'package': _package, 'show': _show,
            'proto': _proto}[args.verb](args)


def _kinds(args: argparse.Namespace) -> list[str]:
    """The kinds asked for with -m/-s/-a, in list's order; all of them when none is."""
    chosen = [kind for kind, flag in (('msg', args.only_msgs), ('srv', args.only_srvs),
                                      ('action', args.only_actions)) if flag]
    return chosen or list(_TITLES)


def _list(args: argparse.Namespace) -> int:
    for kind in _kinds(args):
        print(f'{_TITLES[kind]}:')
        for package, names in sorted(interface_names(kind).items()):
            for name in names:
                print(f'    {package}/{name}')
    return 0


def _packages(args: argparse.Namespace) -> int:
    """Packages with interfaces; with filters, ros2interface takes the first one given only."""
    kind = _kinds(args)[0] if args.only_msgs or args.only_srvs or args.only_actions else None
    for package in sorted(interface_names(kind)):
        print(package)
    return 0


def _package(args: argparse.Namespace) -> int:
    for kind in _kinds(args):
        for name in interface_names(kind, [args.package_name]).get(args.package_name, []):
            print(f'{args.package_name}/{name}')
    return 0


def _show(args: argparse.Namespace) -> int:
    _print_definition(args.type, comments=not args.no_comments, nested_comments=args.all_comments,
                      depth=0)
    return 0


def _split(name: str) -> list[str]:
    """'pkg/kind/Type' as its three parts; CliError (ros2interface's message) otherwise."""
    parts = name.split('/')
    if len(parts) != 3:
        raise CliError(f"Invalid name '{name}'. Expected three parts separated by '/'")
    return parts


def _print_definition(name: str, comments: bool, nested_comments: bool, depth: int) -> None:
    """Print a definition, one tab a level deep, expanding the message types of its fields."""
    package, _, interface = _split(name)
    for raw in interface_path(name).read_text().splitlines():
        line = DefinitionLine.parse(package, interface, raw.rstrip())
        text: str | None = line.text
        if not comments:
            text = None if not text or line.comment else line.without_comment()
        if text is not None:
            print('\t' * depth + text if text else '')
        if line.nested_type:
            _print_definition(line.nested_type, nested_comments, nested_comments, depth + 1)


def _proto(args: argparse.Namespace) -> int:
    """The YAML of a default message, service request or action goal."""
    kind = _split(args.type)[1]
    try:
        interface = import_type(args.type, kind=kind)
    except MessageError as exc:
        raise CliError(f"The interface type '{args.type}' is invalid or not installed") from exc
    part = {'srv': 'Request', 'action': 'Goal'}.get(kind)
    text = to_yaml((getattr(interface, part) if part else interface)(), truncate_length=None)
    print(text if args.no_quotes else f'"{text}"')
    return 0
