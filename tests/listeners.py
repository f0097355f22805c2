"""In-test ROS nodes that listen to the graph (the fixtures are in conftest)."""

from __future__ import annotations

import time
from collections.abc import Callable

import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

from soccer_interfaces.msg import WorldModel
from worldmodel_node.topics import STREAM_QOS, WORLD_MODEL


class Listener:
    """An in-test node that keeps every world model it receives."""

    def __init__(self) -> None:
        self.context = Context()
        rclpy.init(args=[], context=self.context)
        self.node = Node('test_listener', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.models: list[WorldModel] = []
        self._models_subscription = self.node.create_subscription(
            WorldModel, WORLD_MODEL, self.models.append, STREAM_QOS)

    def spin_until(self, condition: Callable[[], bool], timeout: float) -> bool:
        """Spin until ``condition()`` holds or ``timeout`` seconds pass."""
        deadline = time.monotonic() + timeout
        while not condition():
            if time.monotonic() > deadline:
                return False
            self.executor.spin_once(timeout_sec=0.05)
        return True

    def close(self) -> None:
        """Destroy the node and its context."""
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


class Watcher(Listener):
    """A test node that does not subscribe to world_model.

    So sim_node waits for the graph's own subscriber, worldmodel_node, before its first cycle.
    """

    def __init__(self) -> None:
        super().__init__()
        self.node.destroy_subscription(self._models_subscription)
