"""Replacing a file atomically: readers (and a crash) see the old file or the new, never half.

The new content goes to a hidden temporary file beside the target, is flushed to disk, and is
renamed over the target; on any failure the temporary file is removed and the target is as it
was.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO


def write_atomically(target: Path, write: Callable[[BinaryIO], None]) -> Path:
    """Replace ``target`` with what ``write`` writes to the stream it is given; the target."""
    target = Path(target)
    tmp = target.with_name(f'.{target.name}.tmp')
    try:
        with tmp.open('wb') as stream:
            write(stream)
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(tmp, target)
    finally:
        tmp.unlink(missing_ok=True)
    directory = os.open(target.parent, os.O_RDONLY)
    try:
        os.fsync(directory)  # the rename itself survives a power cut
    finally:
        os.close(directory)
    return target
