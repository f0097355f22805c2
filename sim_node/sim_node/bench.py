"""Benchmark of the world alone: world-model cycles per second (physics + perception), one core.

``ros2 run sim_node bench [--cycles N] [--repeats R] [--scenario S] [--profile]``. Each repeat
runs N cycles of a scenario under a fixed, varied command sequence (episodes reset as they end)
and the median rate is reported, since the machines are shared and noisy. Beside it, the rate
pymunk's own step would allow (the seconds spent inside Chipmunk's ``cpSpaceStep`` over the
same cycles), so the distance to the physics limit is visible. ``--profile`` prints where the
time goes.
"""

from __future__ import annotations

import argparse
import cProfile
import math
import pstats
import statistics
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager

import pymunk

from sim_node import bodies
from sim_node.scenarios import SCENARIOS, reset
from sim_node.world import World


def run(world: World, scenario: str, cycles: int) -> float:
    """Run ``cycles`` cycles; return the rate in cycles per second."""
    reset(world, scenario)
    start = time.perf_counter()
    for i in range(cycles):
        if world.done is not None:
            reset(world, scenario, world.done)
        world.step(0.6, 1.5 * math.sin(i / 25), i % 30 == 0)
    return cycles / (time.perf_counter() - start)


@contextmanager
def physics_clock() -> Iterator[list[float]]:
    """Seconds spent in the physics step while the block runs (the one-element list's value)."""
    spent = [0.0]
    step = bodies.step

    def timed(space: pymunk.Space, dt: float) -> None:
        start = time.perf_counter()
        step(space, dt)
        spent[0] += time.perf_counter() - start

    bodies.step = timed
    try:
        yield spent
    finally:
        bodies.step = step


def physics_rate(world: World, scenario: str, cycles: int) -> float:
    """Cycles per second if a cycle cost only its physics steps (pymunk's own step time)."""
    with physics_clock() as spent:
        run(world, scenario, cycles)
    return cycles / spent[0]


def main(argv: list[str] | None = None) -> int:
    """Print the median rate over the repeats, the physics limit (and a profile when asked)."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--cycles', type=int, default=20000, help='cycles per repeat')
    parser.add_argument('--repeats', type=int, default=5, help='repeats; the median is reported')
    parser.add_argument('--scenario', default='goalkeeper', choices=list(SCENARIOS))
    parser.add_argument('--profile', action='store_true', help='print the 15 costliest functions')
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    if args.cycles <= 0 or args.repeats <= 0:
        parser.error('--cycles and --repeats must be positive')
    world = World(seed=0)
    rates, limits = [], []
    for _ in range(args.repeats):
        rates.append(run(world, args.scenario, args.cycles))
        limits.append(physics_rate(world, args.scenario, args.cycles))
    rate, limit = statistics.median(rates), statistics.median(limits)
    print(f'world alone, scenario {args.scenario}: median {rate:,.0f} cycles/s over '
          f'{args.repeats} x {args.cycles} cycles (min {min(rates):,.0f}, max {max(rates):,.0f}); '
          f"pymunk's step alone would allow {limit:,.0f} cycles/s: the world runs at "
          f'{rate / limit:.2f} of the physics limit')
    if args.profile:
        profiler = cProfile.Profile()
        profiler.runcall(run, world, args.scenario, args.cycles)
        pstats.Stats(profiler).sort_stats('tottime').print_stats(15)
    return 0


if __name__ == '__main__':
    sys.exit(main())
