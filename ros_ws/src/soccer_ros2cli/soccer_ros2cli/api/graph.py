"""A short-lived, hidden node for the CLI verbs, and waiting on the ROS graph without sleeps."""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager

import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

DEFAULT_DISCOVERY_TIMEOUT = 5.0
"""How long a verb waits for the node or topic it names to be discovered, seconds."""
DEFAULT_LIST_SPIN_TIME = 1.5
"""How long the list verbs listen to the graph, seconds: there is no daemon that already knows
it. With this package's Fast DDS profile (config/fastdds.xml) peers announce themselves every
0.5 s and are found within 0.2 to 0.9 s here; without it, it can take up to 3 s."""


class CliNode:
    """A hidden node (name starting with '_') with its own context and executor."""

    def __init__(self, node: Node, executor: SingleThreadedExecutor) -> None:
        self.node = node
        self.executor = executor

    def spin_for(self, seconds: float) -> None:
        """Process callbacks for a while."""
        deadline = time.monotonic() + seconds
        while (left := deadline - time.monotonic()) > 0:
            self.executor.spin_once(timeout_sec=min(left, 0.05))

    def wait_for(self, condition: Callable[[], bool], timeout: float) -> bool:
        """Spin until ``condition()`` holds or ``timeout`` seconds pass; return whether it held."""
        deadline = time.monotonic() + timeout
        while not condition():
            left = deadline - time.monotonic()
            if left <= 0:
                return False
            self.executor.spin_once(timeout_sec=min(left, 0.05))
        return True

    def node_names(self, include_hidden: bool = False) -> list[str]:
        """Full names of the nodes in the graph (this one never included), sorted."""
        names = []
        for name, namespace in self.node.get_node_names_and_namespaces():
            full = f'{namespace.rstrip("/")}/{name}'
            if full == self.node.get_fully_qualified_name():
                continue
            if include_hidden or not name.startswith('_'):
                names.append(full)
        return sorted(names)

    def topic_types(self, topic: str) -> list[str]:
        """The types published or subscribed on a topic (empty while it is unknown)."""
        for name, types in self.node.get_topic_names_and_types():
            if name == topic:
                return list(types)
        return []

    def qos_for_publishers(self, topic: str, depth: int = 10,
                           reliable_when_unknown: bool = False) -> QoSProfile:
        """A subscription QoS that matches every current publisher of a topic (like ros2cli).

        Reliable and transient-local only when all publishers offer them; best effort and
        volatile otherwise, so that a subscriber never fails to match. With no publisher yet,
        reliable only when ``reliable_when_unknown`` (a recorder expecting this graph's
        reliable streams).
        """
        infos = self.node.get_publishers_info_by_topic(topic)
        reliable = all(i.qos_profile.reliability == ReliabilityPolicy.RELIABLE
                       for i in infos) and (bool(infos) or reliable_when_unknown)
        transient = bool(infos) and all(
            i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for i in infos)
        return QoSProfile(
            depth=depth,
            reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
            durability=(DurabilityPolicy.TRANSIENT_LOCAL if transient
                        else DurabilityPolicy.VOLATILE))


@contextmanager
def cli_node() -> Iterator[CliNode]:
    """A hidden node in a context of its own, destroyed and shut down on leaving."""
    context = Context()
    rclpy.init(args=[], context=context)
    node = Node(f'_ros2cli_soccer_{os.getpid()}', context=context,
                start_parameter_services=False, enable_rosout=False)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        yield CliNode(node, executor)
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)


def absolute_name(name: str) -> str:
    """A node or topic name made absolute ('talker' -> '/talker')."""
    return name if name.startswith('/') else f'/{name}'
