"""``make demo`` until the learner's graph lands: sim_node driven over ROS by a ball chaser.

The simulator runs in a process of its own; this process answers its world models with
commands of a ball-chasing controller and prints one line per second.

It shows the foundation working end to end: ``ros2 run`` starts ``sim_node``, its
``world_model`` messages cross to this process at 10 Hz, each answered by a ``Command`` naming
the cycle it answers; each time the robot reaches the ball, the simulator's reset service starts
a new episode.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

from soccer_bringup.processes import Child
from soccer_interfaces.msg import Command, WorldModel
from soccer_interfaces.srv import ResetEpisode
from worldmodel_node.topics import COMMAND, COMMAND_QOS, STREAM_QOS, WORLD_MODEL

REACHED = 0.45
"""Centre distance at which the ball counts as reached, metres (robot radius + ball + margin)."""


GIVE_UP = 30.0
"""Simulated seconds after which an episode whose ball was not reached is reset."""


def chase(model: WorldModel) -> tuple[float, float]:
    """Command (m/s, rad/s) towards a seen ball.

    An unseen ball is searched for from the centre spot, where most of the field is in range:
    drive there, then turn on the spot.
    """
    if model.ball_visible:
        dx, dy = model.ball_x - model.x, model.ball_y - model.y
    else:
        dx, dy = -model.x, -model.y
        if math.hypot(dx, dy) < 1.0:
            return 0.0, 1.5
    angle = math.remainder(math.atan2(dy, dx) - model.theta, math.tau)
    v = 0.8 * max(0.0, math.cos(angle)) * min(1.0, math.hypot(dx, dy))
    return v, 2.5 * angle


class Driver:
    """Answers each world model with a command and counts the balls reached."""

    def __init__(self, node: Node) -> None:
        self.node = node
        self.cycles = 0
        self.reached = 0
        self.first_arrival: float | None = None
        self.last: WorldModel | None = None
        self._episode_start = 0.0
        self.episode_times: list[float] = []
        self._pub = node.create_publisher(Command, COMMAND, COMMAND_QOS)
        self._reset = node.create_client(ResetEpisode, '/sim_node/reset')
        self._resetting = False
        node.create_subscription(WorldModel, WORLD_MODEL, self._on_world_model, STREAM_QOS)

    def _on_world_model(self, model: WorldModel) -> None:
        self.cycles += 1
        self.first_arrival = self.first_arrival or time.monotonic()
        stamp = model.header.stamp.sec + model.header.stamp.nanosec * 1e-9
        if self.last is not None and model.episode != self.last.episode:
            self._episode_start = stamp
            self._resetting = False
        self.last = model
        v, omega = chase(model)
        self._pub.publish(Command(header=model.header, source=model.source, cycle=model.cycle,
                                  v=v, omega=omega))
        dist = math.hypot(model.ball_x - model.x, model.ball_y - model.y)
        if self._resetting:
            return
        if model.ball_visible and dist < REACHED:
            self.reached += 1
            self.episode_times.append(stamp - self._episode_start)
        elif stamp - self._episode_start < GIVE_UP:
            return
        self._resetting = True
        self._reset.call_async(ResetEpisode.Request())


def _status(driver: Driver) -> str:
    m = driver.last
    if m is None:
        return 'waiting for world_model ...'
    ball = (f'ball at {math.hypot(m.ball_x - m.x, m.ball_y - m.y):4.2f} m'
            if m.ball_visible else 'ball not in view  ')
    return (f't={m.header.stamp.sec:4d} s  episode {m.episode:3d}  robot ({m.x:+5.2f}, '
            f'{m.y:+5.2f}) {math.degrees(m.theta):+7.1f} deg  {ball}  '
            f'reached {driver.reached}')


def main(argv: list[str] | None = None) -> int:
    """Run the demo for a number of seconds; exit 1 when the simulator failed or never spoke."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--seconds', type=float, default=30.0, help='how long to run (wall clock)')
    parser.add_argument('--seed', type=int, default=1, help='seed of the simulated world')
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    if args.seconds <= 0:
        parser.error('--seconds must be positive')

    ros2 = os.path.join(os.path.dirname(sys.executable), 'ros2')
    sim = Child('sim_node', [ros2, 'run', 'sim_node', 'sim_node', '--ros-args',
                             '-p', f'seed:={args.seed}'])
    context = Context()
    rclpy.init(args=[], context=context)
    node = Node('demo_driver', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    driver = Driver(node)
    print(f'demo: sim_node (seed {args.seed}) driven by a ball-chasing controller for '
          f'{args.seconds:g} s; Ctrl-C stops it', flush=True)
    start = time.monotonic()
    next_print = start + 1.0
    try:
        while time.monotonic() - start < args.seconds and sim.poll() is None:
            executor.spin_once(timeout_sec=0.05)
            if time.monotonic() >= next_print:
                print(_status(driver), flush=True)
                next_print += 1.0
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
    rate = driver.cycles / max(1e-9, time.monotonic() - driver.first_arrival)
    mean = (f', {sum(driver.episode_times) / len(driver.episode_times):.1f} s of sim time each'
            if driver.episode_times else '')
    print(f'demo: {driver.cycles} world models answered at {rate:.1f} Hz; ball reached '
          f'{driver.reached} times{mean}; sim_node stopped cleanly (exit {code})')
    return 0


if __name__ == '__main__':
    sys.exit(main())
