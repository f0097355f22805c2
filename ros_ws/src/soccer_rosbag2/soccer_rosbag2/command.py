"""``ros2 bag record | play | info | reindex``: rosbag2 bags, with the real tool's syntax.

The ``bag`` command of soccer_ros2cli's ``ros2``, which finds it through this package's
``soccer_ros2cli.command`` entry point, as ros2cli finds rosbag2's ros2bag. Each verb is a
module of ``verb``; a bag that cannot be read is an error naming it, exit 1, no traceback.
"""

from __future__ import annotations

import argparse

from soccer_rosbag2.reader import BagError
from soccer_rosbag2.verb import info, play, print_error, record, reindex

HELP = 'Various rosbag related sub-commands'
"""What ``ros2 -h`` says of this command."""
VERBS = {'info': info, 'play': play, 'record': record, 'reindex': reindex}
"""Verb name -> its module (``HELP``, ``add_arguments``, ``main``)."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The verbs of ``ros2 bag`` and their arguments."""
    verbs = parser.add_subparsers(dest='verb', metavar='verb')
    for name, module in VERBS.items():
        module.add_arguments(verbs.add_parser(name, help=module.HELP,
                                              description=module.HELP))
    parser.set_defaults(bag_help=parser.print_help)


def main(args: argparse.Namespace) -> int:
    """Run the chosen verb; its exit code. No verb: the list of verbs, as ros2bag prints it."""
    if args.verb is None:
        args.bag_help()
        return 0
    try:
        return VERBS[args.verb].main(args)
    except BagError as exc:
        return print_error(str(exc))
