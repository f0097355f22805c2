"""``ros2 run soccer_bringup soccer``: start the graph, watch it, stop it cleanly.

Starts the processes of ``graph.describe`` (and the bag recorder when asked), each with its
name as a coloured prefix on its output. The simulator starts once the learner and the
world-model node are connected, so that no first cycle is lost. Ctrl-C or SIGTERM stops every
child; when a child dies by itself the others are stopped too and the launcher exits 1, naming
the child and how it ended.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import signal
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import TextIO

from soccer_bringup.graph import (
    CHOICES,
    GraphOptions,
    describe,
    parse_value,
    record_arguments,
    recorded_topics,
    world_model_readers,
)
from soccer_bringup.processes import Child, stop_all
from soccer_ros2cli.api.ament import apply_graph_defaults
from soccer_ros2cli.api.graph import CliNode, cli_node

CONNECT_TIMEOUT = 30.0
"""Seconds to wait for the learner and the world-model node to find each other."""
RECORDER = 'recorder'
"""Name of the bag recorder among the children."""
SETTLE_TIME = 1.0
"""Seconds given to the started nodes to discover each other once the launcher sees them."""


def exit_reason(code: int) -> str:
    """How a process ended, in words ('exit code 3', 'killed by SIGKILL')."""
    if code < 0:
        try:
            return f'killed by {signal.Signals(-code).name}'
        except ValueError:
            return f'killed by signal {-code}'
    return f'exit code {code}'


class Launcher:
    """The graph's child processes: started in order, watched, stopped together."""

    def __init__(self, options: GraphOptions, env: dict[str, str] | None = None,
                 out: TextIO | None = sys.stdout, colour: bool | None = None) -> None:
        self.options = options
        self.env = dict(os.environ if env is None else env)
        apply_graph_defaults(self.env)
        self.out = out
        self.colour = colour
        self.children: list[Child] = []
        self.ros2 = str(Path(sys.executable).parent / 'ros2')

    def _start(self, name: str, cmd: list[str]) -> Child:
        child = Child(name, cmd, env=self.env, out=self.out, colour=self.colour)
        self.children.append(child)
        return child

    def start(self, graph: CliNode | None = None) -> None:
        """Start every process; RuntimeError when the graph does not connect in time."""
        record = record_arguments(self.options)
        if record is not None:
            self._start(RECORDER, [self.ros2, *record])
        specs = describe(self.options)
        first = [s for s in specs if not s.after_graph]
        for spec in first:
            self._start(spec.name, spec.command(self.ros2))
        if graph is None:
            with cli_node() as own:
                self._wait_connected(own)
        else:
            self._wait_connected(graph)
        if self.failed() is not None:
            return
        for spec in specs:
            if spec.after_graph:
                self._start(spec.name, spec.command(self.ros2))

    def _wait_connected(self, graph: CliNode) -> None:
        """Wait until the learner and world-model node (and view and recorder) are on the graph.

        world_state has its publisher and its subscribers, world_model its subscribers and
        command its publisher (and every recorded topic its recorder), so that the simulator's
        first cycle reaches everyone.
        """
        recording = self.options.record != ''
        readers = world_model_readers(self.options)
        # every recorded topic the recorder has subscribed: it subscribes a named topic once it
        # sees the publisher, which on a loaded machine came after the first cycle's answer
        recorded = ['/' + t.lstrip('/') for t in recorded_topics(self.options)] if (
            recording) else []
        node = graph.node

        def connected() -> bool:
            return self.failed() is not None or (
                node.count_publishers('/world_state') >= 1
                and node.count_subscribers('/world_state') >= 1 + int(recording)
                and node.count_subscribers('/world_model') >= readers
                and node.count_publishers('/command') >= 1
                and all(node.count_subscribers(topic) >= 1 for topic in recorded))

        if not graph.wait_for(connected, CONNECT_TIMEOUT):
            raise RuntimeError(f'the graph did not connect within {CONNECT_TIMEOUT:.0f} s')
        if self.failed() is None:
            graph.spin_for(SETTLE_TIME)

    def failed(self) -> Child | None:
        """The first child that has exited by itself, or None while all run."""
        return next((c for c in self.children if c.poll() is not None), None)

    def stop(self) -> dict[str, int]:
        """Stop every child (SIGINT, then SIGTERM, then SIGKILL); name -> exit code.

        One at a time (see ``stop_all``): the nodes the last started first, so the source
        (started once the graph is connected) before the nodes it feeds; the recorder once
        they are gone, so that it takes everything they sent.
        """
        nodes = [c for c in reversed(self.children) if c.name != RECORDER]
        return stop_all([*nodes, *(c for c in self.children if c.name == RECORDER)])

    def watch(self, until: Callable[[], bool] = lambda: False, interval: float = 0.1) -> None:
        """Return when a child has exited or ``until()`` holds."""
        while self.failed() is None and not until():
            time.sleep(interval)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='ros2 run soccer_bringup soccer',
        description='Start sim_node, worldmodel_node, learner_node and field_view (and a bag '
                    'recorder, a Foxglove bridge).')
    for f in dataclasses.fields(GraphOptions):
        # A switch alone (--foxglove) means true, as --foxglove true does.
        switch = {'nargs': '?', 'const': True} if f.type == 'bool' else {}
        parser.add_argument('--' + f.name.replace('_', '-'), dest=f.name, default=f.default,
                            metavar=f.type.upper(), type=_converter(f.name, f.type),
                            choices=CHOICES.get(f.name), **switch,
                            help=f"{f.metadata['help']} (default: {f.default!r})")
    return parser


def _converter(name: str, kind: str) -> Callable[[str], object]:
    """An argparse type that parses an option the way launch arguments are parsed."""
    def convert(text: str) -> object:
        try:
            return parse_value(name, kind, text)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None
    convert.__name__ = kind
    return convert


def stop_uninterrupted(launcher: Launcher) -> dict[str, int]:
    """Stop the launcher's children with Ctrl-C and SIGTERM held off until they are down.

    A second Ctrl-C must not break into the stopping and leave a child behind; the stopping
    itself ends in SIGKILL, so it cannot hang.
    """
    previous = {sig: signal.signal(sig, signal.SIG_IGN) for sig in (signal.SIGINT,
                                                                     signal.SIGTERM)}
    try:
        return launcher.stop()
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def report(stopped: dict[str, int], culprit: Child | None, out: TextIO) -> int:
    """Say how the graph ended; the launcher's exit code (1 when a child failed)."""
    if culprit is not None:
        print(f'soccer: {culprit.name} stopped by itself ({exit_reason(stopped[culprit.name])}); '
              'stopped the others', file=out, flush=True)
        return 1
    bad = {n: c for n, c in stopped.items() if c not in (0, -signal.SIGINT)}
    for name, code in bad.items():
        print(f'soccer: {name} did not stop cleanly ({exit_reason(code)})', file=out, flush=True)
    return 1 if bad else 0


def main(argv: list[str] | None = None) -> int:
    """Run the graph until Ctrl-C, SIGTERM or a child's death."""
    args = _parser().parse_args(sys.argv[1:] if argv is None else argv)
    try:
        options = GraphOptions(**vars(args))
    except ValueError as exc:
        print(f'soccer: {exc}', file=sys.stderr)
        return 2
    signal.signal(signal.SIGTERM, signal.default_int_handler)  # stops the graph like Ctrl-C
    launcher = Launcher(options)
    culprit, failure = None, None
    try:
        launcher.start()
        print(f'soccer: running {", ".join(c.name for c in launcher.children)}; Ctrl-C stops',
              flush=True)
        launcher.watch()
        culprit = launcher.failed()
    except KeyboardInterrupt:
        pass
    except (RuntimeError, OSError) as exc:
        failure = exc
    finally:
        stopped = stop_uninterrupted(launcher)
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if failure is not None:
        print(f'soccer: {failure}; stopped what had started', file=sys.stderr, flush=True)
        return 1
    return report(stopped, culprit, sys.stderr)


if __name__ == '__main__':
    sys.exit(main())
