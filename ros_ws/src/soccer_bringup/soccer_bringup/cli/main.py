"""Entry point of the project's ``ros2`` command.

Dispatches ``ros2 COMMAND [VERB] ...`` to the command modules. When a real ROS 2 installation
is sourced (``ROS_DISTRO`` set and another ``ros2`` on PATH), it hands over to that one, unless
``SOCCER_ROS2_SUBSET=1`` asks for this subset.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from types import ModuleType

from soccer_bringup.cli import bag, node, param, pkg, run, topic
from soccer_bringup.cli.api import ament

COMMANDS: dict[str, tuple[ModuleType, str]] = {
    'run': (run, 'Run a package specific executable'),
    'pkg': (pkg, 'Various package related sub-commands'),
    'node': (node, 'Various node related sub-commands'),
    'topic': (topic, 'Various topic related sub-commands'),
    'param': (param, 'Various param related sub-commands'),
    'bag': (bag, 'Various rosbag related sub-commands'),
}
_MARKER = 'soccer_bringup.cli.main'


class _Parser(argparse.ArgumentParser):
    """argparse, but an unknown command names what this subset supports."""

    def error(self, message: str) -> None:
        if 'invalid choice' in message and self.prog == 'ros2':
            message = (f"{message}\nThis is the soccer project's subset of ros2 (ROS 2 from PyPI "
                       f'wheels has no ros2cli); it supports: {", ".join(COMMANDS)} '
                       '(see ros2 COMMAND -h).')
        super().error(message)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every supported command and verb."""
    parser = _Parser(prog='ros2', description='ros2 is an extensible command-line tool for ROS 2. '
                     "(The soccer project's subset of it.)")
    commands = parser.add_subparsers(dest='command', metavar='Commands', parser_class=_Parser)
    commands.required = True
    for name, (module, help_text) in COMMANDS.items():
        sub = commands.add_parser(name, help=help_text, description=help_text)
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
    args = build_parser().parse_args(argv)
    ament.apply_graph_defaults(os.environ)
    module = COMMANDS[args.command][0]
    try:
        return module.main(args)
    except KeyboardInterrupt:
        return 0


if __name__ == '__main__':
    sys.exit(main())
