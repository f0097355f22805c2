"""``worldmodel_node``: turns ``world_model`` into the learner's ``world_state``.

Every incoming world model goes through ``processing.WorldModelProcessor``: rejected ones are
counted by reason (published on ``/diagnostics`` as ``diagnostic_msgs/DiagnosticArray``) and
never reach the learner; accepted ones become a ``WorldState`` with the learner's features and
events. When no world model was accepted for ``stale_timeout`` seconds of wall-clock time, one
``WorldState`` with ``valid=false, stale=true`` is published so that the learner stops the robot.
Parameter ``source``: ``auto`` follows the first live source, a source id pins one.
"""

from __future__ import annotations

import sys
import time
from dataclasses import replace

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter

from soccer_interfaces.msg import WorldModel, WorldState
from worldmodel_node.msgconv import world_model_from_msg, world_state_to_msg
from worldmodel_node.node_support import (
    declare,
    diagnostics,
    diagnostics_timer,
    run_node,
    wall_timer,
)
from worldmodel_node.processing import (
    AUTO,
    BAD_VALUE,
    EVENT_SOURCE_CHANGED,
    REASONS,
    ProcessingConfig,
    Rejected,
    WorldModelProcessor,
)
from worldmodel_node.topics import (
    DIAGNOSTICS,
    STREAM_PUBLISHER_QOS,
    STREAM_QOS,
    WORLD_MODEL,
    WORLD_STATE,
)

STALE_POLL = 0.02
"""Seconds between checks for a silent input (bounds how late the stale state can be)."""


class WorldModelNode(Node):
    """The thin ROS adapter around WorldModelProcessor."""

    def __init__(self) -> None:
        super().__init__('worldmodel_node')
        source = declare(self, 'source', AUTO,
                         "Source to follow: 'auto' (the first live one) or a source id.")
        stale = declare(self, 'stale_timeout', 0.3,
                        'Seconds without an accepted world model before the state is stale.',
                        low=0.05, high=10.0)
        margin = declare(self, 'field_margin', 0.3,
                         'Metres outside the walls still accepted (localisation noise).',
                         low=0.0, high=5.0)
        memory = declare(self, 'ball_memory', 1.0,
                         'Seconds an unseen ball is remembered.', low=0.0, high=10.0)
        self._config = ProcessingConfig(stale_timeout=stale, field_margin=margin,
                                        ball_memory=memory)
        self.processor = WorldModelProcessor(self._config, source=source)
        self.accepted = 0
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._on_parameters_set)
        self._pub = self.create_publisher(WorldState, WORLD_STATE, STREAM_PUBLISHER_QOS)
        self._diagnostics = self.create_publisher(DiagnosticArray, DIAGNOSTICS, 10)
        self.create_subscription(WorldModel, WORLD_MODEL, self._on_world_model, STREAM_QOS)
        wall_timer(self, STALE_POLL, self._on_stale_check)
        self._diagnostics_timer = diagnostics_timer(self, self._publish_diagnostics)
        self.get_logger().info(f'following source {source!r}')

    def _check_parameters(self, params: list[Parameter]) -> SetParametersResult:
        for p in params:
            if p.name == 'source' and not p.value.strip():
                return SetParametersResult(successful=False,
                                           reason="source must be 'auto' or a source id")
        return SetParametersResult(successful=True)

    def _on_parameters_set(self, params: list[Parameter]) -> None:
        for p in params:
            if p.name == 'source':
                self.processor.set_source(p.value)
                self.get_logger().info(f'following source {p.value!r}')
            elif p.name in {'stale_timeout', 'field_margin', 'ball_memory'}:
                self._config = replace(self._config, **{p.name: p.value})
                self.processor.configure(self._config)

    def _on_world_model(self, msg: WorldModel) -> None:
        now = time.monotonic()
        try:
            model = world_model_from_msg(msg)
        except ValueError as exc:
            result = Rejected(BAD_VALUE, str(exc))
            self.processor.rejections[BAD_VALUE] += 1
        else:
            result = self.processor.process(model, now)
        if isinstance(result, Rejected):
            self.get_logger().warning(
                f'rejected a world model from {msg.source!r}: {result.reason} ({result.detail}); '
                f'{sum(self.processor.rejections.values())} so far', throttle_duration_sec=2.0)
            return
        self.accepted += 1
        if result.events & EVENT_SOURCE_CHANGED:
            self.get_logger().info(f'world models from {result.source!r}: a new run '
                                   'of the source (changed or restarted)')
        self._pub.publish(world_state_to_msg(result))

    def _on_stale_check(self) -> None:
        state = self.processor.check_stale(time.monotonic())
        if state is not None:
            self.get_logger().warning(f'no world model for {self._config.stale_timeout:g} s: '
                                      'world state is stale')
            self._pub.publish(world_state_to_msg(state))

    def _publish_diagnostics(self) -> None:
        p = self.processor
        rejected = sum(p.rejections.values())
        values = [('followed_source', p.followed or ''), ('accepted', self.accepted),
                  ('source_restarts', p.restarts),
                  *((f'rejected_{reason}', p.rejections[reason]) for reason in REASONS),
                  *((f'other_source {name}', n) for name, n in sorted(p.other_sources.items()))]
        self._diagnostics.publish(diagnostics(
            self, DiagnosticStatus.WARN if rejected else DiagnosticStatus.OK,
            'worldmodel_node: input', p.followed or '',
            f'{self.accepted} accepted, {rejected} rejected', values))


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run worldmodel_node worldmodel_node``."""
    return run_node(WorldModelNode, args if args is not None else sys.argv)


if __name__ == '__main__':
    sys.exit(main())
