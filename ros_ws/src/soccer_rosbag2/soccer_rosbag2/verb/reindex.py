"""``ros2 bag reindex``: Jazzy's verb (ros2bag/verb/reindex.py) on this package's reindexer.

The log lines are those of Jazzy's ``rosbag2_cpp`` reindexer, with a line for each MCAP file
written anew and a warning for each damaged one (what of it was lost).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from soccer_rosbag2.console import logger
from soccer_rosbag2.reindex import reindex
from soccer_rosbag2.verb import add_standard_reader_args, print_error

HELP = 'Reconstruct metadata file for a bag'
log = logger('rosbag2_cpp')


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """ros2bag's reindex options: the bag directory and its storage."""
    add_standard_reader_args(parser)


def main(args: argparse.Namespace) -> int:
    """Write the bag's metadata.yaml anew (and MCAP files that need a summary)."""
    if not Path(args.bag_path).is_dir():
        return print_error('Must specify a bag directory')
    log('INFO', f'Beginning reindexing bag in directory: {args.bag_path}')
    done = reindex(args.bag_path, args.storage)
    for file in done.rewritten:
        log('INFO', f'Rewrote {file} with an index and summary')
    for damage in done.damage:
        log('WARN', f'damaged: {damage.describe()}')
    log('INFO', 'Reindexing complete.')
    return 0
