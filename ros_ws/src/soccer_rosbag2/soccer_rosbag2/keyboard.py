"""Keys pressed on the terminal, read without Enter, as Jazzy's ``keyboard_handler`` reads them.

Only when stdin is a terminal: it is switched to non-canonical mode without echo (Ctrl-C still
interrupts) for as long as the controls are open, and restored on closing. When stdin is not a
terminal (a script, a launcher, a test), there are no keys and nothing is said (where
``keyboard_handler`` prints a notice on stderr), so that errors stay the first thing on stderr.
Key names are ``keyboard_handler``'s (``enum_key_code_to_str``); the byte sequences are those of
its default Unix key map (xterm).
"""

from __future__ import annotations

import os
import select
import sys
import termios
import time
from types import TracebackType

SPACE = 'SPACE'
CURSOR_UP = 'CURSOR_UP'
CURSOR_DOWN = 'CURSOR_DOWN'
CURSOR_RIGHT = 'CURSOR_RIGHT'
CURSOR_LEFT = 'CURSOR_LEFT'
SEQUENCES = {b' ': SPACE, b'\x1b[A': CURSOR_UP, b'\x1b[B': CURSOR_DOWN,
             b'\x1b[C': CURSOR_RIGHT, b'\x1b[D': CURSOR_LEFT}
"""Terminal byte sequences -> key names."""
READ_SIZE = 10
"""Bytes read at a time (keyboard_handler's buffer)."""


def split_keys(data: bytes) -> list[str]:
    """The known keys in bytes read from the terminal, in order (others are ignored)."""
    keys, pos = [], 0
    while pos < len(data):
        size = 3 if data[pos:pos + 2] == b'\x1b[' else 1
        key = SEQUENCES.get(data[pos:pos + size])
        if key is not None:
            keys.append(key)
        pos += size
    return keys


class Keyboard:
    """The terminal's keys while open (a context manager); nothing when stdin is no terminal."""

    def __init__(self, enabled: bool = True, stdin: int | None = None) -> None:
        self.enabled = enabled
        """False: no keys (``--disable-keyboard-controls``)."""
        self.fd = stdin
        """The terminal's file descriptor (stdin's when not given), once open."""
        self.active = False
        """Whether keys are read (stdin is a terminal and the controls are open)."""
        self._saved: list | None = None

    def __enter__(self) -> Keyboard:
        if not self.enabled:
            return self
        if self.fd is None:
            try:
                self.fd = sys.stdin.fileno()
            except (AttributeError, ValueError, OSError):  # no stdin, or not a real one
                return self
        if not os.isatty(self.fd):
            return self
        self._saved = termios.tcgetattr(self.fd)
        mode = termios.tcgetattr(self.fd)
        mode[3] &= ~(termios.ICANON | termios.ECHO)
        mode[6][termios.VMIN] = 0
        mode[6][termios.VTIME] = 0
        termios.tcsetattr(self.fd, termios.TCSANOW, mode)
        self.active = True
        return self

    def __exit__(self, kind: type[BaseException] | None, error: BaseException | None,
                 trace: TracebackType | None) -> None:
        if self._saved is not None:
            termios.tcsetattr(self.fd, termios.TCSANOW, self._saved)
            self._saved = None
        self.active = False

    def keys(self, timeout: float) -> list[str]:
        """Wait up to ``timeout`` seconds for keys; those pressed (at the first ones, at once)."""
        if not self.active:
            time.sleep(max(0.0, timeout))
            return []
        ready, _, _ = select.select([self.fd], [], [], max(0.0, timeout))
        if not ready:
            return []
        try:
            data = os.read(self.fd, READ_SIZE)
        except OSError:
            data = b''
        if not data:  # the terminal went away: no more keys
            self.active = False
        return split_keys(data)
