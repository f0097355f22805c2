"""``robot_bridge``: a real robot (or the emulator) in the graph, over UDP.

Publishes the robot's world models on ``world_model`` (source ``robot/<robot_name>``) exactly
like sim_node publishes the simulator's, stamped on the host's wall clock (``HostClock``);
forwards ``command`` messages answering this source (and those naming no source, as generic
tools send them) to the robot, and reports the link on
``/diagnostics`` (packets per second, loss, latency, drops by reason). Watchdogs: when no
command came for ``command_timeout`` seconds the robot gets stop commands, ten per second; when
no world model came for ``link_timeout`` seconds the link is reported stale, and nothing old is
ever republished (worldmodel_node then marks the world state stale and the learner stops).

Datagrams are received on a thread of their own, so a world model reaches ROS as soon as it
arrives.
"""

from __future__ import annotations

import contextlib
import math
import sys
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.node import Node
from rclpy.parameter import Parameter

from robot_bridge.host_clock import HostClock
from robot_bridge.link import RobotLink
from robot_bridge.protocol import REASONS, RobotCommand
from soccer_interfaces.msg import Command, WorldModel
from worldmodel_node.msgconv import world_model_to_msg
from worldmodel_node.node_support import (
    declare,
    diagnostics,
    diagnostics_timer,
    run_node,
    wall_timer,
)
from worldmodel_node.topics import (
    COMMAND,
    COMMAND_QOS,
    DIAGNOSTICS,
    STREAM_PUBLISHER_QOS,
    WORLD_MODEL,
)

STOP_PERIOD = 0.1
"""Seconds between stop commands while the command watchdog has fired."""
WATCHDOG_PERIOD = 0.02
"""Seconds between watchdog checks (bounds how late the first stop goes out)."""


class RobotBridge(Node):
    """The thin ROS adapter around RobotLink."""

    def __init__(self) -> None:
        super().__init__('robot_bridge')
        address = declare(self, 'robot_address', '127.0.0.1',
                          "The robot's IP address or host name.", read_only=True)
        port = declare(self, 'robot_port', 7401, "The robot's UDP port.", low=1, high=65535,
                       read_only=True)
        local_address = declare(self, 'local_address', '127.0.0.1',
                                'Local address to listen on (0.0.0.0: every interface).',
                                read_only=True)
        local_port = declare(self, 'local_port', 7400, 'Local UDP port the robot sends to.',
                             low=1, high=65535, read_only=True)
        name = declare(self, 'robot_name', 'learner',
                       'Name of the robot; the source id is robot/<robot_name>.', read_only=True)
        self._frame_id = declare(self, 'frame_id', 'field', 'frame_id of the world models.',
                                 read_only=True)
        self._command_timeout = declare(
            self, 'command_timeout', 0.3,
            'Seconds without a command before the robot is sent stop commands.',
            low=0.05, high=10.0)
        self._link_timeout = declare(
            self, 'link_timeout', 0.5,
            'Seconds without a world model before the link is reported stale.',
            low=0.05, high=10.0)
        self.source = f'robot/{name}'
        try:
            self.link = RobotLink((address, port), (local_address, local_port),
                                  restart_after=self._link_timeout)
        except (OSError, ValueError) as exc:
            raise SystemExit(f'robot_bridge: cannot open the link to {address}:{port} '
                             f'from {local_address}:{local_port}: {exc}') from exc
        self.foreign_commands = 0
        self.bad_commands = 0
        self.reader_errors = 0
        self.stop_commands = 0
        self._last_cycle = 0
        self._host_clock = HostClock()
        self._last_command = time.monotonic()
        self._last_stop = 0.0
        self._stale_reported = False
        self._pub = self.create_publisher(WorldModel, WORLD_MODEL, STREAM_PUBLISHER_QOS)
        self._diagnostics = self.create_publisher(DiagnosticArray, DIAGNOSTICS, 10)
        self.create_subscription(Command, COMMAND, self._on_command, COMMAND_QOS)
        wall_timer(self, WATCHDOG_PERIOD, self._watchdog)
        self._diagnostics_timer = diagnostics_timer(self, self._publish_diagnostics)
        self.add_post_set_parameters_callback(self._on_parameters_set)
        self._running = True
        self._reader = threading.Thread(target=self._receive, daemon=True)
        self._reader.start()
        self.get_logger().info(f'bridging {self.source}: robot {self.link.robot[0]}:'
                               f'{self.link.robot[1]}, listening on {local_address}:'
                               f'{local_port}')

    def _on_parameters_set(self, params: list[Parameter]) -> None:
        """The watchdogs follow their timeouts at once; the link forgets after link_timeout."""
        for p in params:
            if p.name == 'command_timeout':
                self._command_timeout = p.value
            elif p.name == 'link_timeout':
                self._link_timeout = self.link.restart_after = p.value

    def _receive(self) -> None:
        """Reader thread: publish each accepted world model as it arrives."""
        while self._running:
            try:
                for model in self.link.receive(0.1):
                    model.source = self.source
                    model.stamp = self._host_clock.stamp(model.stamp)
                    self._last_cycle = model.cycle
                    self._pub.publish(world_model_to_msg(model, self._frame_id))
            except Exception as exc:  # the reader must outlive any one datagram
                if not self._running:
                    return
                self.reader_errors += 1
                self.get_logger().error(f'dropped a world model that could not be published: '
                                        f'{type(exc).__name__}: {exc}',
                                        throttle_duration_sec=2.0)

    def _on_command(self, msg: Command) -> None:
        if msg.source and msg.source != self.source:
            self.foreign_commands += 1  # it answers another source's world state
            return
        self._last_command = time.monotonic()
        if not (math.isfinite(msg.v) and math.isfinite(msg.omega)):
            self.bad_commands += 1  # never forward NaN; stop instead, as sim_node does
            self.link.send(RobotCommand(msg.cycle, 0.0, 0.0, False, safety_stop=True))
            return
        self.link.send(RobotCommand(msg.cycle, msg.v, msg.omega, msg.kick, msg.safety_stop))

    def _watchdog(self) -> None:
        now = time.monotonic()
        if (now - self._last_command > self._command_timeout
                and now - self._last_stop >= STOP_PERIOD):
            self.link.send(RobotCommand(self._last_cycle, 0.0, 0.0, False, safety_stop=True))
            self.stop_commands += 1
            self._last_stop = now
        stale = self.link.silent_for() > self._link_timeout
        if stale and not self._stale_reported:
            self.get_logger().warning(f'no world model from the robot for '
                                      f'{self._link_timeout:g} s: link stale')
        self._stale_reported = stale

    def _publish_diagnostics(self) -> None:
        link = self.link
        p50, p99 = link.latency_ms()
        answer50, answer99 = link.answer_ms()
        stale = link.silent_for() > self._link_timeout
        dropped = sum(link.drops.values())
        level = (DiagnosticStatus.ERROR if stale
                 else DiagnosticStatus.WARN if dropped else DiagnosticStatus.OK)
        message = ('stale: no world model' if stale
                   else f'{link.packets_per_second():.1f} packets/s')
        sent = link.accepted + link.sequence.lost
        values = [('packets_per_second', f'{link.packets_per_second():.2f}'),
                  ('received', link.received), ('accepted', link.accepted),
                  ('lost', link.sequence.lost),
                  ('loss_percent', f'{100 * link.sequence.lost / sent:.2f}' if sent else '0'),
                  ('latency_ms_p50', f'{p50:.3f}'), ('latency_ms_p99', f'{p99:.3f}'),
                  ('answer_ms_p50', f'{answer50:.3f}'), ('answer_ms_p99', f'{answer99:.3f}'),
                  ('commands_sent', link.commands_sent), ('stop_commands', self.stop_commands),
                  ('foreign_commands', self.foreign_commands),
                  ('bad_commands', self.bad_commands), ('reader_errors', self.reader_errors),
                  *((f'dropped_{reason}', link.drops[reason]) for reason in REASONS)]
        self._diagnostics.publish(diagnostics(self, level, 'robot_bridge: link', self.source,
                                              message, values))

    def destroy_node(self) -> None:
        """Stop the reader, tell the robot to stop, close the socket."""
        self._running = False
        self._reader.join(timeout=1.0)
        with contextlib.suppress(OSError):
            self.link.send(RobotCommand(self._last_cycle, 0.0, 0.0, False, safety_stop=True))
        self.link.close()
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run robot_bridge robot_bridge``."""
    return run_node(RobotBridge, args if args is not None else sys.argv)


if __name__ == '__main__':
    sys.exit(main())
