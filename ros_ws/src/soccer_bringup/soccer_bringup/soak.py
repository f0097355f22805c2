"""``ros2 run soccer_bringup soak``: the realtime graph for minutes, and what it cost.

Starts the graph as ``soccer`` does (realtime, the simulator as source) and watches it for
``--minutes``: each process's resident memory at the start, its peak and at the end (sampled
from /proc every ``--sample`` seconds, the first sample once the graph runs), the rates of
world_model, world_state and command, and the longest gap between two world models. A process
that exits during the soak fails it (exit status 1), as does a stream that stops.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from soccer_bringup.bench import GraphProbe
from soccer_bringup.graph import GraphOptions
from soccer_bringup.launcher import Launcher
from soccer_ros2cli.api.graph import cli_node
from worldmodel_node.topics import WORLD_MODEL

PAGE_BYTES = 4096
"""Bytes per page of /proc/<pid>/statm (x86-64 and arm64 Linux)."""
SETTLE = 5.0
"""Seconds the graph runs before the first memory sample (imports, discovery, first episode)."""


def resident_mb(pid: int) -> float | None:
    """Resident set size of a process in MB, or None when it is gone."""
    try:
        pages = int(Path(f'/proc/{pid}/statm').read_text().split()[1])
    except (OSError, IndexError, ValueError):
        return None
    return pages * PAGE_BYTES / 1e6


@dataclass
class MemoryTrace:
    """One process's resident memory over the soak, MB."""

    samples: list[float] = field(default_factory=list)

    def summary(self) -> str:
        """Start, end, change and peak, as one phrase."""
        if not self.samples:
            return 'no sample'
        start, end, peak = self.samples[0], self.samples[-1], max(self.samples)
        return (f'{start:6.1f} MB at the start, {end:6.1f} MB at the end '
                f'({end - start:+.1f}), peak {peak:.1f}')


def longest_gap(received: list[float]) -> float:
    """Longest time between two consecutive arrivals, seconds (0 with fewer than two)."""
    return float(np.diff(received).max()) if len(received) >= 2 else 0.0


def soak(minutes: float, sample_every: float, out: object = None) -> tuple[int, str]:
    """Run the graph for ``minutes``; (exit status, report)."""
    memory: dict[str, MemoryTrace] = {}
    with cli_node() as cli:
        probe = GraphProbe(cli)
        launcher = Launcher(GraphOptions(mode='realtime'), out=out, colour=False)
        try:
            launcher.start(cli)
            if not cli.wait_for(lambda: probe.cycles() > 0 or launcher.failed(), 60.0):
                return 1, 'soak: no world model within 60 s'
            cli.spin_for(SETTLE)
            probe.clear()
            memory = {c.name: MemoryTrace() for c in launcher.children}
            end = time.monotonic() + 60.0 * minutes
            while launcher.failed() is None:
                for child in launcher.children:
                    rss = resident_mb(child.process.pid)
                    if rss is not None:
                        memory[child.name].samples.append(rss)
                if time.monotonic() >= end:
                    break
                cli.spin_for(min(sample_every, max(0.0, end - time.monotonic())))
            failed = launcher.failed()
        finally:
            launcher.stop()
    lines = [f'soak: {minutes:g} min of the realtime graph']
    lines += [f'  {name:16s} {trace.summary()}' for name, trace in memory.items()]
    lines.append('  rates: ' + ', '.join(f'{topic} {probe.rate(topic):.2f} Hz'
                                         for topic in probe.arrivals))
    gap = longest_gap([a.received for a in probe.arrivals[WORLD_MODEL]])
    lines.append(f'  longest gap between world models: {1000 * gap:.0f} ms over '
                 f'{probe.cycles()} world models')
    if failed is not None:
        lines.append(f'soak: FAILED: {failed.name} stopped: {failed.output()[-500:]}')
        return 1, '\n'.join(lines)
    if min(probe.rate(topic) for topic in probe.arrivals) == 0.0:
        lines.append('soak: FAILED: a stream carried nothing')
        return 1, '\n'.join(lines)
    return 0, '\n'.join(lines)


def _positive(text: str) -> float:
    value = float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f'must be positive, got {text}')
    return value


def main(argv: list[str] | None = None) -> int:
    """Soak the graph and print the report."""
    parser = argparse.ArgumentParser(prog='ros2 run soccer_bringup soak',
                                     description=__doc__.split('\n')[0])
    parser.add_argument('--minutes', type=_positive, default=10.0,
                        help='how long to run the graph (default 10)')
    parser.add_argument('--sample', type=_positive, default=10.0,
                        help='seconds between memory samples (default 10)')
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    status, report = soak(args.minutes, args.sample)
    print(report)
    return status


if __name__ == '__main__':
    sys.exit(main())
