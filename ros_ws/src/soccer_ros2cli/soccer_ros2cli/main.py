"""Entry point of the project's ``ros2`` command.

Dispatches ``ros2 COMMAND [VERB] ...`` to the command modules: this package's own and those
other packages register under the entry-point group ``soccer_ros2cli.command`` (as ros2cli
finds ``ros2cli.command`` extensions; ``ros2 bag`` comes from soccer_rosbag2 this way). When a
real ROS 2 installation is sourced (``ROS_DISTRO`` set and another ``ros2`` on PATH), it hands
over to that one, unless ``SOCCER_ROS2_SUBSET=1`` asks for this subset.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
from collections.abc import Sequence
from importlib.metadata import entry_points
from pathlib import Path
from types import ModuleType

from rclpy.exceptions import NameValidationException

from soccer_ros2cli import interface, node, param, pkg, run, service, topic
from soccer_ros2cli.api import ament
from soccer_ros2cli.api.errors import CliError

COMMANDS: dict[str, ModuleType] = {
    'run': run, 'pkg': pkg, 'node': node, 'topic': topic, 'service': service, 'param': param,
    'interface': interface}
"""This package's commands. A command module has ``HELP``, ``add_arguments(parser)`` and
``main(args) -> int``; one with verbs leaves ``args.verb`` None when none is given, and then
its help is printed (exit 0), as ros2cli does."""
EXTENSIONS = 'soccer_ros2cli.command'
"""The entry-point group through which other packages add commands (name = module)."""
_MARKER = 'soccer_ros2cli.main'


def commands() -> dict[str, ModuleType]:
    """Every command: this package's, then the registered ones in the order of their names.

    One that fails to load is left out with a warning, as ros2cli's ``load_entry_points`` does,
    so that a broken extension does not take the other commands down with it.
    """
    found = dict(COMMANDS)
    for entry in sorted(entry_points(group=EXTENSIONS), key=lambda e: e.name):
        if entry.name in found:
            continue
        try:
            found[entry.name] = entry.load()
        except Exception as exc:  # any error of another package's import
            print(f"Failed to load entry point '{entry.name}': {exc}", file=sys.stderr)
    return found


class _Parser(argparse.ArgumentParser):
    """argparse, but an unknown command names what this subset supports."""

    supported: Sequence[str] = ()
    command_parsers: dict[str, argparse.ArgumentParser]

    def error(self, message: str) -> None:
        if 'invalid choice' in message and self.prog == 'ros2':
            message = (f"{message}\nThis is the soccer project's subset of ros2 (ROS 2 from PyPI "
                       f'wheels has no ros2cli); it supports: {", ".join(self.supported)} '
                       '(see ros2 COMMAND -h).')
        super().error(message)


def build_parser(found: dict[str, ModuleType]) -> argparse.ArgumentParser:
    """The argument parser of every command in ``found`` and its verbs."""
    parser = _Parser(prog='ros2', description='ros2 is an extensible command-line tool for ROS 2. '
                     "(The soccer project's subset of it.)")
    parser.add_argument('--use-python-default-buffering', action='store_true',
                        help='Do not force line buffering in stdout and instead use the python '
                             'default buffering')
    commands = parser.add_subparsers(dest='command', metavar='Commands', parser_class=_Parser)
    parser.supported = list(found)
    parser.command_parsers = {}
    for name, module in found.items():
        sub = commands.add_parser(name, help=module.HELP, description=module.HELP)
        module.add_arguments(sub)
        parser.command_parsers[name] = sub
    return parser


def real_ros2() -> str | None:
    """A sourced ROS 2 installation's own ``ros2`` on PATH, if there is one."""
    if not os.environ.get('ROS_DISTRO') or os.environ.get('SOCCER_ROS2_SUBSET') == '1':
        return None
    me = Path(sys.argv[0]).resolve() if sys.argv and sys.argv[0] else None
    for directory in os.environ.get('PATH', '').split(os.pathsep):
        candidate = Path(directory or '.') / 'ros2'
        if not (candidate.is_file() and os.access(candidate, os.X_OK)):
            continue
        if me is not None and candidate.resolve() == me:
            continue
        try:
            head = candidate.read_bytes()[:4096]
        except OSError:
            continue
        if _MARKER.encode() not in head:
            return str(candidate)
    return None


def main(argv: list[str] | None = None) -> int:
    """Parse and run one command; return its exit code."""
    argv = sys.argv[1:] if argv is None else argv
    real = real_ros2()
    if real is not None:
        os.execv(real, [real, *argv])
    found = commands()
    parser = build_parser(found)
    args = parser.parse_args(argv)
    if not args.use_python_default_buffering:
        sys.stdout.reconfigure(line_buffering=True)  # as ros2cli: each line as it is printed
    if args.command is None:
        parser.print_help()
        return 0
    if getattr(args, 'verb', ...) is None:
        parser.command_parsers[args.command].print_help()
        return 0
    ament.apply_graph_defaults(os.environ)
    try:
        return found[args.command].main(args)
    except (CliError, NameValidationException) as exc:
        print(exc, file=sys.stderr)
        return 1
    except BrokenPipeError:  # the reader went away (`ros2 interface list | head`)
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except KeyboardInterrupt:
        return int(signal.SIGINT)  # ros2cli's exit status after Ctrl-C: 2


if __name__ == '__main__':
    sys.exit(main())
