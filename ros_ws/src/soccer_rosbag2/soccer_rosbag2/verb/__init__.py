"""The ``ros2 bag`` verbs, one module each, and what they share (as ros2bag's ``api``).

A verb module has ``HELP`` (its line in ``ros2 bag -h``), ``add_arguments(parser)`` and
``main(args) -> int``. Messages are laid out as the real tool's: ``[ERROR] [ros2bag]: ...`` on
stderr for a refused command (exit 1), ``[INFO] [rosbag2_recorder]: ...`` and the like for
what the recorder and player do. Argument checks that argparse makes say what ros2bag's say.
"""

from __future__ import annotations

import argparse
import signal
import sys
from pathlib import Path

from soccer_rosbag2.reader import SUFFIXES


def print_error(message: str) -> int:
    """Say on stderr why a command is refused, as ros2bag does; the exit code (1)."""
    print(f'[ERROR] [ros2bag]: {message}', file=sys.stderr, flush=True)
    return 1


def print_warn(message: str) -> None:
    """A warning about the command line, on stdout as ros2bag prints it."""
    print(f'[WARN] [ros2bag]: {message}', flush=True)


def check_positive_float(value: str) -> float:
    """An argparse type: a float above 0 (ros2bag's check and message)."""
    try:
        number = float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f'{value} is not the valid type (float)') from None
    if not number > 0.0:
        raise argparse.ArgumentTypeError(f'{value} is not in the valid range (> 0.0)')
    return number


def check_not_negative_float(value: str) -> float:
    """An argparse type: a float of 0 or more (ros2bag's check and message)."""
    try:
        number = float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f'{value} is not the valid type (float)') from None
    if not number >= 0.0:
        raise argparse.ArgumentTypeError(f'Value {value} is less than zero.')
    return number


def check_path_exists(value: str) -> str:
    """An argparse type: a path that exists (ros2bag's check and message)."""
    if not Path(value).exists():
        raise argparse.ArgumentTypeError(f"Bag path '{value}' does not exist!")
    return value


def add_standard_reader_args(parser: argparse.ArgumentParser) -> None:
    """The bag to open and its storage, as every reading verb of ros2bag takes them."""
    parser.add_argument('bag_path', type=check_path_exists,
                        help='Bag to open (a bag directory, or an .mcap or .db3 file)')
    parser.add_argument('-s', '--storage', default='', choices=list(SUFFIXES),
                        help='Storage implementation of bag. By default attempts to detect '
                             'automatically - use this argument to override.')


class StopRequest:
    """SIGINT and SIGTERM ask a loop to stop between two of its steps (while in a ``with``).

    Raising from the handler could interrupt the writer half-way through a chunk; a flag
    cannot. It also works in a script's background, where SIGINT comes ignored.
    """

    def __init__(self) -> None:
        self.requested = False

    def __enter__(self) -> StopRequest:
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, self._request)
        return self

    def __exit__(self, *exc: object) -> None:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        signal.signal(signal.SIGINT, signal.default_int_handler)

    def _request(self, signum: int, frame: object) -> None:
        self.requested = True
