"""``sim_node``: the simulated robot's side of the graph.

Publishes ``world_model`` (soccer_interfaces/WorldModel) once per 10 Hz cycle of simulated time
and ``/clock``; subscribes ``command`` (soccer_interfaces/Command) and drives the simulated robot
with the newest valid one. Until the pymunk world lands it runs the kinematic world
(``sim_node.kinematic``). Commands that are NaN or infinite are rejected and counted; commands
beyond the robot's limits are clamped and counted; neither crashes the node.
"""

from __future__ import annotations

import math
import sys

from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock

from sim_node.config import CYCLE_DT
from sim_node.drive import clamp_command
from sim_node.kinematic import KinematicWorld
from soccer_interfaces.msg import Command, WorldModel
from soccer_interfaces.srv import ResetEpisode
from worldmodel_node.model import EpisodeEnd
from worldmodel_node.msgconv import seconds_to_time, world_model_to_msg
from worldmodel_node.node_support import declare, run_node
from worldmodel_node.topics import CLOCK, CLOCK_QOS, COMMAND, COMMAND_QOS, STREAM_QOS, WORLD_MODEL


class SimNode(Node):
    """Runs the simulated world in real time and connects it to the graph."""

    def __init__(self) -> None:
        super().__init__('sim_node')
        seed = declare(self, 'seed', 0, 'Seed of the world generator (placements, noise).',
                       read_only=True)
        robot_name = declare(self, 'robot_name', 'learner',
                             'Name of the simulated robot; the source id is sim/<robot_name>.',
                             read_only=True)
        self._frame_id = declare(self, 'frame_id', 'field',
                                 'frame_id of the published world models.', read_only=True)
        self._rtf = declare(self, 'real_time_factor', 1.0,
                            'Simulated seconds per wall-clock second (1.0 = 10 Hz real time).',
                            low=0.1, high=20.0)
        self._command_timeout = declare(
            self, 'command_timeout', 0.3,
            'Seconds of simulated time without a command after which the robot stops.',
            low=0.05, high=10.0)
        self.add_post_set_parameters_callback(self._on_parameters_set)
        self.add_on_set_parameters_callback(self._check_parameters)

        self._world = KinematicWorld(seed=int(seed), source=f'sim/{robot_name}')
        self._command = (0.0, 0.0)
        self._command_time = -math.inf
        self.rejected_commands = 0
        self.clamped_commands = 0
        self.ignored_commands = 0

        self._pub = self.create_publisher(WorldModel, WORLD_MODEL, STREAM_QOS)
        self._clock_pub = self.create_publisher(Clock, CLOCK, CLOCK_QOS)
        self.create_subscription(Command, COMMAND, self._on_command, COMMAND_QOS)
        self.create_service(ResetEpisode, '~/reset', self._on_reset)
        self._timer = self.create_timer(CYCLE_DT / self._rtf, self._on_cycle)
        self.get_logger().info(
            f'simulating {self._world.source} (kinematic world, seed {seed}) at '
            f'{1 / CYCLE_DT:.0f} Hz x {self._rtf:g}')

    def _check_parameters(self, params: list[Parameter]) -> SetParametersResult:
        """Refuse parameter values that would break the node (ranges are checked by rclpy)."""
        for p in params:
            if p.name in {'real_time_factor', 'command_timeout'} and not math.isfinite(p.value):
                return SetParametersResult(successful=False, reason=f'{p.name} must be finite')
        return SetParametersResult(successful=True)

    def _on_parameters_set(self, params: list[Parameter]) -> None:
        """Apply changed parameters: a new real-time factor changes the cycle's wall period."""
        for p in params:
            if p.name == 'real_time_factor':
                self._rtf = p.value
                self._timer.timer_period_ns = int(CYCLE_DT / self._rtf * 1e9)
                self.get_logger().info(f'real_time_factor now {self._rtf:g}')
            elif p.name == 'command_timeout':
                self._command_timeout = p.value

    def _on_command(self, msg: Command) -> None:
        """Keep the newest valid command; reject non-finite ones, clamp excessive ones."""
        if msg.source and msg.source != self._world.source:
            self.ignored_commands += 1
            self.get_logger().warning(
                f'ignoring commands for source {msg.source!r} (this is {self._world.source!r}); '
                f'{self.ignored_commands} so far', throttle_duration_sec=2.0)
            return
        if not (math.isfinite(msg.v) and math.isfinite(msg.omega)):
            self.rejected_commands += 1
            self.get_logger().warning(
                f'rejected a non-finite command (v={msg.v}, omega={msg.omega}); '
                f'{self.rejected_commands} so far', throttle_duration_sec=2.0)
            return
        clamped = clamp_command(msg.v, msg.omega, self._world.robot)
        if clamped != (msg.v, msg.omega):
            self.clamped_commands += 1
            self.get_logger().warning(
                f'clamped a command beyond the robot limits (v={msg.v}, omega={msg.omega}); '
                f'{self.clamped_commands} so far', throttle_duration_sec=2.0)
        self._command = clamped
        self._command_time = self._world.time

    def _on_cycle(self) -> None:
        """Advance the world one cycle under the newest command and publish what it sees."""
        if self._world.time - self._command_time > self._command_timeout:
            self._command = (0.0, 0.0)
        model = self._world.step(*self._command)
        self._pub.publish(world_model_to_msg(model, self._frame_id))
        self._clock_pub.publish(Clock(clock=seconds_to_time(model.stamp)))

    def _on_reset(self, request: ResetEpisode.Request,
                  response: ResetEpisode.Response) -> ResetEpisode.Response:
        """Start a new episode, optionally re-seeding the generator."""
        if request.scenario:
            response.success = False
            response.message = (f'scenario {request.scenario!r} unknown: the kinematic world '
                                'has no scenarios yet')
            return response
        if request.seed >= 0:
            self._world.reseed(request.seed)
        self._world.reset(EpisodeEnd.RESET)
        response.success = True
        response.episode = self._world.episode
        response.message = f'episode {response.episode} started'
        return response


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run sim_node sim_node``."""
    return run_node(SimNode, args if args is not None else sys.argv)


if __name__ == '__main__':
    sys.exit(main())
