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
import sys
from collections.abc import Sequence
from importlib.metadata import entry_points
from pathlib import Path
from types import ModuleType

from soccer_ros2cli import node, param, pkg, run, topic
from soccer_ros2cli.api import ament

COMMANDS: dict[str, ModuleType] = {
    'run': run, 'pkg': pkg, 'node': node, 'topic': topic, 'param': param}
"""This package's commands. A command module has ``HELP``, ``add_arguments(parser)`` and
``main(args) -> int``."""
EXTENSIONS = 'soccer_ros2cli.command'
"""The entry-point group through which other packages add commands (name = module)."""
_MARKER = 'soccer_ros2cli.main'


def commands() -> dict[str, ModuleType]:
    """Every command: this package's, then the registered ones in the order of their names."""
    found = dict(COMMANDS)
    for entry in sorted(entry_points(group=EXTENSIONS), key=lambda e: e.name):
        found.setdefault(entry.name, entry.load())
    return found


class _Parser(argparse.ArgumentParser):
    """argparse, but an unknown command names what this subset supports."""

    supported: Sequence[str] = ()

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
    commands = parser.add_subparsers(dest='command', metavar='Commands', parser_class=_Parser)
    commands.required = True
    parser.supported = list(found)
    for name, module in found.items():
        sub = commands.add_parser(name, help=module.HELP, description=module.HELP)
        module.add_arguments(sub)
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
    args = build_parser(found).parse_args(argv)
    ament.apply_graph_defaults(os.environ)
    module = found[args.command]
    try:
        return module.main(args)
    except KeyboardInterrupt:
        return 0


if __name__ == '__main__':
    sys.exit(main())
