"""``ros2 run PKG EXE [args] [--ros-args ...]``: run an installed executable.

The executable is found through the ament index (``<prefix>/lib/<pkg>/<exe>``) and replaces
this process, so signals, the exit code and ``--ros-args`` (remapping, ``-p`` parameters) reach
it unchanged.
"""

from __future__ import annotations

import argparse
import os
import shlex
import sys

from soccer_ros2cli.api import ament

HELP = 'Run a package specific executable'
"""What ``ros2 -h`` says of this command."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The real tool's arguments."""
    parser.add_argument('--prefix', metavar='PREFIX',
                        help="Prefix command, e.g. 'gdb -ex run --args' (split like a shell)")
    parser.add_argument('package_name', help='Name of the ROS package')
    parser.add_argument('executable_name', help='Name of the executable')
    parser.add_argument('argv', nargs=argparse.REMAINDER,
                        help='Pass arbitrary arguments to the executable')


def main(args: argparse.Namespace) -> int:
    """Exec the executable; on lookup failure print the real tool's messages and return 1."""
    if ament.package_prefix(args.package_name) is None:
        print(f"Package '{args.package_name}' not found", file=sys.stderr)
        return 1
    matches = [p for p in ament.executables(args.package_name) if p.name == args.executable_name]
    if not matches:
        print('No executable found', file=sys.stderr)
        return 1
    cmd = [str(matches[0]), *args.argv]
    if args.prefix:
        cmd = [*shlex.split(args.prefix), *cmd]
    sys.stdout.flush()
    sys.stderr.flush()
    try:
        os.execvpe(cmd[0], cmd, ament.child_environment())
    except OSError as exc:
        print(f'Failed to run {cmd[0]}: {exc}', file=sys.stderr)
        return 1
    return 0  # not reached: execvpe replaces this process
