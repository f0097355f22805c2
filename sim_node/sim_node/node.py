"""``sim_node``: the simulated robot's side of the graph.

Publishes ``world_model`` (soccer_interfaces/WorldModel), one per 10 Hz cycle of simulated time,
and ``/clock`` with its stamp; subscribes ``command`` (soccer_interfaces/Command) and drives the
learner's robot with it (and ``cmd_vel`` only when ``use_cmd_vel`` is set). Two modes:

- ``realtime``: a cycle every 0.1 s of wall-clock time (scaled by ``real_time_factor``), with
  the newest command; without a command for ``command_timeout`` the robot stops. World models
  are stamped with the wall-clock time they are sent at, the time every node runs on then.
- ``lockstep``: each cycle waits for the command that answers it (``Command.cycle``), so the
  graph runs as fast as it can and deterministically for a seed; after ``lockstep_timeout``
  seconds without an answer it proceeds with a stop. World models are stamped with the
  simulated time (s since the simulation began), which the graph runs on through ``/clock``.

Commands that are NaN or infinite are rejected, commands beyond the robot's limits clamped, both
counted and warned about at a throttled rate; neither reaches pymunk or crashes the node.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import replace

from geometry_msgs.msg import Twist
from rcl_interfaces.msg import SetParametersResult
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock

from sim_node.config import CYCLE_DT, KICKERS, WorldConfig
from sim_node.drive import clamp_command
from sim_node.scenarios import SCENARIOS, reset
from sim_node.world import World
from soccer_interfaces.msg import Command, WorldModel
from soccer_interfaces.srv import ResetEpisode
from worldmodel_node.model import EpisodeEnd
from worldmodel_node.model import WorldModel as WorldModelData
from worldmodel_node.msgconv import seconds_to_time, world_model_to_msg
from worldmodel_node.node_support import declare, run_node, wall_timer
from worldmodel_node.topics import (
    CLOCK,
    CLOCK_QOS,
    CMD_VEL,
    COMMAND,
    COMMAND_QOS,
    STREAM_PUBLISHER_QOS,
    WORLD_MODEL,
)

MODES = ('realtime', 'lockstep')
ACK_TIMEOUT = 10.0
"""Wall-clock seconds the first cycle sent to a recorder waits for every reader to have it
before the graph goes on regardless (a reader that never answers must not stall it)."""
WALL_STAMP_STEP = 1e-3
"""Realtime: seconds a world model's stamp at least follows the one before, so that stamps keep
rising while the wall clock is set back."""
_CHOICES = {'scenario': tuple(SCENARIOS), 'kicker': tuple(KICKERS), 'mode': MODES}


class SimNode(Node):
    """Runs the simulated world and connects it to the graph."""

    def __init__(self) -> None:
        super().__init__('sim_node')
        seed = declare(self, 'seed', 0, 'Seed of the world (placements, noise, kicks).',
                       read_only=True)
        robot_name = declare(self, 'robot_name', 'learner',
                             'Name of the simulated robot; the source id is sim/<robot_name>.',
                             read_only=True)
        self._frame_id = declare(self, 'frame_id', 'field',
                                 'frame_id of the published world models.', read_only=True)
        self._scenario = declare(self, 'scenario', 'goalkeeper',
                                 f'Scenario of the next episodes: {", ".join(SCENARIOS)}.')
        kicker = declare(self, 'kicker', 'normal',
                         f'Kicker of the learner robot: {", ".join(KICKERS)}.')
        speed = declare(self, 'opponent_speed_factor', 1.0 / 3.0,
                        'Speed of the hand-coded opponent relative to the robot limits.',
                        low=0.05, high=1.0)
        self._episode_timeout = declare(
            self, 'episode_timeout', 0.0,
            'Simulated seconds until an episode times out; 0 uses the scenario default.',
            low=0.0, high=3600.0)
        self._auto_reset = declare(self, 'auto_reset', True,
                                   'Start a new episode by itself when one ends.')
        self._mode = declare(self, 'mode', 'realtime',
                             'realtime (10 Hz wall clock) or lockstep (wait for each answer).')
        self._rtf = declare(self, 'real_time_factor', 1.0,
                            'Simulated seconds per wall-clock second in realtime mode.',
                            low=0.1, high=20.0)
        self._command_timeout = declare(
            self, 'command_timeout', 0.3,
            'Realtime: seconds of simulated time without a command before the robot stops.',
            low=0.05, high=10.0)
        self._lockstep_timeout = declare(
            self, 'lockstep_timeout', 1.0,
            "Lockstep: wall-clock seconds to wait for a cycle's command before stopping.",
            low=0.01, high=60.0)
        self._min_subscribers = declare(
            self, 'min_subscribers', 1,
            'world_model subscribers to wait for before the first cycle, and in lockstep '
            'before every cycle (the world-model node; 2 with a recorder that must see all).',
            low=1, high=100)
        use_cmd_vel = declare(self, 'use_cmd_vel', False,
                              'Also drive the robot from geometry_msgs/Twist on cmd_vel.',
                              read_only=True)
        for name, value in (('scenario', self._scenario), ('kicker', kicker),
                            ('mode', self._mode)):
            if value not in _CHOICES[name]:
                raise ValueError(f'parameter {name}={value!r}: one of {", ".join(_CHOICES[name])}')
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._on_parameters_set)

        config = WorldConfig(kicker=KICKERS[kicker])
        config = replace(config, opponents=replace(config.opponents, player_speed_factor=speed))
        self._world = World(config, seed=int(seed), source=f'sim/{robot_name}')
        self._command = (0.0, 0.0, False)
        self._command_time = -math.inf
        self._waiting_since = time.monotonic()
        self.rejected_commands = 0
        self.clamped_commands = 0
        self.ignored_commands = 0
        self.lockstep_timeouts = 0
        self._listeners_at_publish = 0
        self._started = False
        """Realtime: whether the first cycle has gone out to its readers."""
        self._unacked_since: float | None = None
        """Since when (monotonic s) the first cycle sent to the readers waits for all of them
        to acknowledge it; None when not waiting."""
        self._answered = False
        """Lockstep: the current cycle's command came while its acknowledgement was awaited."""
        self._last_wall_stamp = 0.0

        self._pub = self.create_publisher(WorldModel, WORLD_MODEL, STREAM_PUBLISHER_QOS)
        self._clock_pub = self.create_publisher(Clock, CLOCK, CLOCK_QOS)
        self._command_sub = self.create_subscription(Command, COMMAND, self._on_command,
                                                     COMMAND_QOS)
        if use_cmd_vel:
            self.create_subscription(Twist, CMD_VEL, self._on_cmd_vel, COMMAND_QOS)
        self.create_service(ResetEpisode, '~/reset', self._on_reset)
        self._timer = wall_timer(self, self._period(), self._on_timer)
        # Not sent yet: the first cycle goes out once its readers are there (_send_first). Sent
        # now it could reach the world-model node before this node hears the learner; the
        # learner's answer was then lost, the resend refused as a duplicate, and the graph
        # stalled until the timeouts (seen once in a lockstep = headless test under load).
        self._reset_world(EpisodeEnd.NONE)
        self.get_logger().info(
            f'simulating {self._world.source}: scenario {self._scenario}, {kicker} kicker, '
            f'seed {seed}, {self._mode} mode')

    # --- parameters ---------------------------------------------------------------------

    def _period(self) -> float:
        """Wall-clock seconds between timer ticks: a cycle in realtime, a poll in lockstep."""
        return CYCLE_DT / self._rtf if self._mode == 'realtime' else 0.01

    def _check_parameters(self, params: list[Parameter]) -> SetParametersResult:
        """Refuse values no scenario, kicker or mode has (ranges are checked by rclpy)."""
        for p in params:
            if p.name in _CHOICES and p.value not in _CHOICES[p.name]:
                return SetParametersResult(
                    successful=False,
                    reason=f'{p.name} must be one of {", ".join(_CHOICES[p.name])}')
        return SetParametersResult(successful=True)

    def _on_parameters_set(self, params: list[Parameter]) -> None:
        """Apply changed parameters; scenario and speed factor take effect at the next episode."""
        for p in params:
            if p.name == 'scenario':
                self._scenario = p.value
            elif p.name == 'kicker':
                self._world.learner.kicker = KICKERS[p.value]
            elif p.name == 'opponent_speed_factor':
                c = self._world.config
                self._world.config = replace(
                    c, opponents=replace(c.opponents, player_speed_factor=p.value))
            elif p.name == 'episode_timeout':
                self._episode_timeout = p.value
            elif p.name == 'auto_reset':
                self._auto_reset = p.value
            elif p.name in {'mode', 'real_time_factor'}:
                if p.name == 'mode':
                    self._mode = p.value
                else:
                    self._rtf = p.value
                self._timer.timer_period_ns = int(self._period() * 1e9)
            elif p.name == 'command_timeout':
                self._command_timeout = p.value
            elif p.name == 'lockstep_timeout':
                self._lockstep_timeout = p.value
            elif p.name == 'min_subscribers':
                self._min_subscribers = p.value

    # --- inputs ---------------------------------------------------------------------------

    def _accept(self, v: float, omega: float) -> tuple[float, float] | None:
        """A command's velocities if finite (clamped to the limits), None when rejected."""
        if not (math.isfinite(v) and math.isfinite(omega)):
            self.rejected_commands += 1
            self.get_logger().warning(
                f'rejected a non-finite command (v={v}, omega={omega}); '
                f'{self.rejected_commands} so far', throttle_duration_sec=2.0)
            return None
        clamped = clamp_command(v, omega, self._world.config.robot)
        if clamped != (v, omega):
            self.clamped_commands += 1
            self.get_logger().warning(
                f'clamped a command beyond the robot limits (v={v}, omega={omega}); '
                f'{self.clamped_commands} so far', throttle_duration_sec=2.0)
        return clamped

    def _on_command(self, msg: Command) -> None:
        """Keep the newest valid command; in lockstep, the answer to this cycle runs it."""
        if msg.source and msg.source != self._world.source:
            self.ignored_commands += 1
            self.get_logger().warning(
                f'ignoring commands for source {msg.source!r} (this is {self._world.source!r}); '
                f'{self.ignored_commands} so far', throttle_duration_sec=2.0)
            return
        velocities = self._accept(msg.v, msg.omega)
        if velocities is None:
            return
        self._command = (*velocities, bool(msg.kick))
        self._command_time = self._world.time
        if self._mode == 'lockstep' and msg.cycle == self._world.cycle:
            if self._unacked_since is None:
                self._cycle()
            else:
                self._answered = True

    def _on_cmd_vel(self, msg: Twist) -> None:
        """The generic-tool mirror: linear.x and angular.z, no kick (realtime use)."""
        velocities = self._accept(msg.linear.x, msg.angular.z)
        if velocities is not None:
            self._command = (*velocities, False)
            self._command_time = self._world.time

    def _on_reset(self, request: ResetEpisode.Request,
                  response: ResetEpisode.Response) -> ResetEpisode.Response:
        """Start a new episode now, optionally of another scenario and re-seeded."""
        if request.scenario and request.scenario not in SCENARIOS:
            response.success = False
            response.message = (f'unknown scenario {request.scenario!r}; known: '
                                f'{", ".join(SCENARIOS)}')
            return response
        if request.scenario:
            self._scenario = request.scenario
        if request.seed >= 0:
            self._world.reseed(request.seed)
        self._start_episode(EpisodeEnd.RESET)
        response.success = True
        response.episode = self._world.episode
        response.message = f'episode {response.episode} of {self._scenario} started'
        return response

    # --- cycles ---------------------------------------------------------------------------

    def _wall_stamp(self) -> float:
        """Realtime: the wall-clock time now (s since the epoch), rising even if it steps back."""
        self._last_wall_stamp = max(time.time(), self._last_wall_stamp + WALL_STAMP_STEP)
        return self._last_wall_stamp

    def _on_timer(self) -> None:
        """Realtime: run a cycle. Lockstep: proceed with a stop when the answer is overdue."""
        if self._mode == 'realtime' and not self._started:
            # Hold the first cycle until its readers are there, then send it again for them.
            if self._unacked_since is not None:
                self._started = self._acknowledged()
            elif self._readers_ready():
                self._send_first()
                self._started = self._unacked_since is None
        elif self._mode == 'realtime':
            if self._world.time - self._command_time > self._command_timeout:
                self._command = (0.0, 0.0, False)
            self._cycle()
        elif not self._connected():
            # Nobody listens or answers yet (or any more): hold the cycle, do not step blindly.
            self._listeners_at_publish = 0
            self._unacked_since = None
        elif self._listeners_at_publish == 0:
            # The graph has just connected: give it the cycle it missed.
            self._send_first()
        elif self._unacked_since is not None:
            if self._acknowledged() and self._answered:
                self._cycle()
        elif time.monotonic() - self._waiting_since > self._lockstep_timeout:
            self.lockstep_timeouts += 1
            self.get_logger().warning(
                f'no command for cycle {self._world.cycle} within {self._lockstep_timeout:g} s; '
                f'stopping the robot ({self.lockstep_timeouts} so far)',
                throttle_duration_sec=5.0)
            self._command = (0.0, 0.0, False)
            self._cycle()

    def _readers_ready(self) -> bool:
        """world_model has its ``min_subscribers`` readers (the world-model node, a recorder)."""
        return self._pub.get_subscription_count() >= self._min_subscribers

    def _send_first(self) -> None:
        """Send the current cycle to new readers; in lockstep or to a recorder, hold till acked.

        A recorder is among the readers when ``min_subscribers`` is 2 or more.

        This side counts a reader once it knows of it, which can be before the reader knows of
        this publisher. What is sent in between is dropped there, and a volatile reader that
        then first hears a newer cycle starts from it: a recorder lost the first 16 to 60
        cycles of a fast lockstep graph on a loaded machine, even after 2 s of settling. In
        lockstep a lost first cycle is never answered, and the graph stood still for a whole
        ``lockstep_timeout`` (seen in a fresh-clone CI run). Holding the graph until every
        reader has acknowledged this cycle (it is sent again on the writer's heartbeat once
        the reader matches) leaves no such gap.
        """
        self._publish(self._world.observe())
        if self._mode == 'lockstep' or self._min_subscribers >= 2:
            self._unacked_since = time.monotonic()

    def _acknowledged(self) -> bool:
        """Whether every reader now has the cycle ``_send_first`` sent (or ACK_TIMEOUT passed)."""
        waited = time.monotonic() - self._unacked_since
        if not self._pub.wait_for_all_acked(Duration()) and waited < ACK_TIMEOUT:
            return False
        if waited >= ACK_TIMEOUT:
            self.get_logger().warning(
                f'the first cycle was not acknowledged by every world_model reader within '
                f'{ACK_TIMEOUT:g} s; going on')
        self._unacked_since = None
        self._waiting_since = time.monotonic()
        return True

    def _connected(self) -> bool:
        """Lockstep: world_model has its subscribers and someone publishes commands."""
        return self._readers_ready() and self._command_sub.get_publisher_count() > 0

    def _cycle(self) -> None:
        """One cycle: a new episode if the last one ended, else a step; then publish."""
        if self._world.done is not None and self._auto_reset:
            self._start_episode(self._world.done)
            return
        v, omega, kick = self._command
        if self._mode == 'lockstep':
            self._command = (0.0, 0.0, False)
        self._publish(self._world.step(v, omega, kick))

    def _start_episode(self, reason: EpisodeEnd) -> None:
        self._reset_world(reason)
        self._publish(self._world.observe())

    def _reset_world(self, reason: EpisodeEnd) -> None:
        reset(self._world, self._scenario, reason)
        if self._episode_timeout > 0:
            self._world.episode_timeout = self._episode_timeout

    def _publish(self, model: WorldModelData) -> None:
        if self._mode == 'realtime':
            model = replace(model, stamp=self._wall_stamp())
        self._pub.publish(world_model_to_msg(model, self._frame_id))
        self._clock_pub.publish(Clock(clock=seconds_to_time(model.stamp)))
        self._waiting_since = time.monotonic()
        self._listeners_at_publish = int(self._connected())
        self._answered = False


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run sim_node sim_node``."""
    return run_node(SimNode, args if args is not None else sys.argv)


if __name__ == '__main__':
    sys.exit(main())
