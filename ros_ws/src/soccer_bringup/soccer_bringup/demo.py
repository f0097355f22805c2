"""``make demo`` until the learner's graph lands: the hand-coded player plays over ROS.

It drives the simulated robot against the static goalkeeper, one line per episode.

``sim_node`` runs in a process of its own (lockstep mode); this process answers each of its
world models with the hand-coded player's command for that cycle, so world models and commands
cross between the two processes at the graph's pace.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections import Counter

import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

from sim_node.config import CYCLE_DT, RobotConfig
from sim_node.handcoded import HandCodedPlayer
from soccer_bringup.processes import Child
from soccer_interfaces.msg import Command, WorldModel
from worldmodel_node.field import FieldConfig
from worldmodel_node.model import EpisodeEnd
from worldmodel_node.msgconv import world_model_from_msg
from worldmodel_node.topics import COMMAND, COMMAND_QOS, STREAM_QOS, WORLD_MODEL


class Driver:
    """Answers each world model with the hand-coded player's command; keeps episode results."""

    def __init__(self, node: Node) -> None:
        self.player = HandCodedPlayer(FieldConfig(), RobotConfig())
        self.cycles = 0
        self.first_arrival: float | None = None
        self.episodes: list[tuple[int, str, int, Counter]] = []
        """Finished episodes: (episode, how it ended, cycles, skill counts)."""
        self._episode = 0
        self._cycles_in_episode = 0
        self._skills: Counter = Counter()
        self._pub = node.create_publisher(Command, COMMAND, COMMAND_QOS)
        node.create_subscription(WorldModel, WORLD_MODEL, self._on_world_model, STREAM_QOS)

    def _on_world_model(self, msg: WorldModel) -> None:
        self.cycles += 1
        self.first_arrival = self.first_arrival or time.monotonic()
        if msg.episode != self._episode:
            if self._episode and msg.last_episode_end != EpisodeEnd.NONE:
                self.episodes.append((self._episode, EpisodeEnd(msg.last_episode_end).name,
                                      self._cycles_in_episode, self._skills))
            self._episode, self._cycles_in_episode, self._skills = msg.episode, 0, Counter()
        v, omega, kick = self.player(world_model_from_msg(msg))
        self._skills[self.player.skill] += 1
        self._cycles_in_episode += 1
        self._pub.publish(Command(header=msg.header, source=msg.source, cycle=msg.cycle,
                                  v=v, omega=omega, kick=kick))


def _episode_line(episode: int, end: str, cycles: int, skills: Counter) -> str:
    total = max(1, sum(skills.values()))
    shares = '  '.join(f'{name} {100 * n / total:3.0f}%' for name, n in skills.most_common(3))
    return f'episode {episode:3d}  {end:12s} after {cycles * CYCLE_DT:5.1f} s   {shares}'


def main(argv: list[str] | None = None) -> int:
    """Run the demo for a number of episodes; exit 1 when the simulator failed or never spoke."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--episodes', type=int, default=10, help='episodes to play')
    parser.add_argument('--seed', type=int, default=1, help='seed of the simulated world')
    parser.add_argument('--scenario', default='goalkeeper', help='sim_node scenario')
    parser.add_argument('--timeout', type=float, default=300.0,
                        help='give up after this many wall-clock seconds')
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    if args.episodes <= 0:
        parser.error('--episodes must be positive')

    ros2 = os.path.join(os.path.dirname(sys.executable), 'ros2')
    sim = Child('sim_node', [ros2, 'run', 'sim_node', 'sim_node', '--ros-args',
                             '-p', f'seed:={args.seed}', '-p', 'mode:=lockstep',
                             '-p', f'scenario:={args.scenario}'])
    context = Context()
    rclpy.init(args=[], context=context)
    node = Node('demo_driver', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    driver = Driver(node)
    print(f'demo: the hand-coded player drives sim_node ({args.scenario}, seed {args.seed}, '
          f'lockstep) over ROS for {args.episodes} episodes; Ctrl-C stops it', flush=True)
    start = time.monotonic()
    printed = 0
    try:
        while (len(driver.episodes) < args.episodes and sim.poll() is None
               and time.monotonic() - start < args.timeout):
            executor.spin_once(timeout_sec=0.05)
            for result in driver.episodes[printed:]:
                print(_episode_line(*result), flush=True)
            printed = len(driver.episodes)
    except KeyboardInterrupt:
        pass
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
        failed = sim.poll() is not None
        code = sim.stop()
    if failed or driver.first_arrival is None:
        print(f'demo: FAILED: sim_node exited with {code}' if failed
              else 'demo: FAILED: no world_model arrived', file=sys.stderr)
        return 1
    wall = max(1e-9, time.monotonic() - driver.first_arrival)
    goals = sum(1 for e in driver.episodes if e[1] == 'GOAL_FOR')
    print(f'demo: {len(driver.episodes)} episodes, {goals} goals; {driver.cycles} world models '
          f'answered at {driver.cycles / wall:.0f} cycles/s '
          f'({driver.cycles * CYCLE_DT / wall:.0f}x real time); '
          f'sim_node stopped cleanly (exit {code})')
    return 0


if __name__ == '__main__':
    sys.exit(main())
