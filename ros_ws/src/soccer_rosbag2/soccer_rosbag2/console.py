"""Lines of the recorder's, player's and reindexer's log, as the real tool prints them.

``[INFO] [rosbag2_player]: Pausing play.``: level, logger, text (without rcutils' timestamp);
warnings and errors on stderr, the rest on stdout, each flushed at once.
"""

from __future__ import annotations

import sys
from collections.abc import Callable

Log = Callable[[str, str], None]
"""``log(level, text)``: one line of a logger's log."""


def log(logger: str, level: str, message: str) -> None:
    """One line of ``logger``'s log at ``level`` ('INFO', 'WARN', 'ERROR')."""
    stream = sys.stderr if level in ('WARN', 'ERROR') else sys.stdout
    print(f'[{level}] [{logger}]: {message}', file=stream, flush=True)


def logger(name: str) -> Log:
    """The log of one logger: ``logger('rosbag2_player')('INFO', 'Pausing play.')``."""
    return lambda level, message: log(name, level, message)
