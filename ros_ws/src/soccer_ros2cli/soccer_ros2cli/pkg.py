"""``ros2 pkg list | prefix PKG | executables [PKG] [--full-path]``."""

from __future__ import annotations

import argparse
import sys

from soccer_ros2cli.api import ament

HELP = 'Various package related sub-commands'
"""What ``ros2 -h`` says of this command."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Verbs of ``ros2 pkg``."""
    verbs = parser.add_subparsers(dest='verb', metavar='verb')
    verbs.add_parser('list', help='Output a list of available packages')
    prefix = verbs.add_parser('prefix', help='Output the prefix path of a package')
    prefix.add_argument('package_name', help='The package name')
    exe = verbs.add_parser('executables', help='Output a list of package specific executables')
    exe.add_argument('package_name', nargs='?', help='The package name')
    exe.add_argument('--full-path', action='store_true',
                     help='Show the full path of each executable')


def main(args: argparse.Namespace) -> int:
    """Print what was asked; unknown packages give the real tool's message and exit 1."""
    if args.verb == 'list':
        for name in sorted(ament.packages()):
            print(name)
        return 0
    if args.package_name is not None and ament.package_prefix(args.package_name) is None:
        print('Package not found', file=sys.stderr)
        return 1
    if args.verb == 'prefix':
        print(ament.package_prefix(args.package_name))
        return 0
    names = [args.package_name] if args.package_name else sorted(ament.packages())
    for package in names:
        for path in ament.executables(package):
            print(path if args.full_path else f'{package} {path.name}')
    return 0
