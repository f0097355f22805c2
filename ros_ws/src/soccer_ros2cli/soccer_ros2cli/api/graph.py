"""A short-lived, hidden node for the CLI verbs, and waiting on the ROS graph without sleeps."""

from __future__ import annotations

import faulthandler
import math
import os
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import TextIO

import rclpy
from rclpy.context import Context
from rclpy.exceptions import InvalidTopicNameException
from rclpy.executors import SingleThreadedExecutor
from rclpy.expand_topic_name import expand_topic_name
from rclpy.node import HIDDEN_NODE_PREFIX, Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.topic_or_service_is_hidden import topic_or_service_is_hidden
from rclpy.validate_full_topic_name import validate_full_topic_name

from soccer_ros2cli.api.defaults import TEARDOWN_TIMEOUT
from soccer_ros2cli.api.errors import CliError


def is_hidden(name: str) -> bool:
    """Whether a node, topic or service name has a part starting with '_' (ros2node's rule)."""
    return any(part.startswith(HIDDEN_NODE_PREFIX) for part in name.split('/'))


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
            if include_hidden or (name and not name.startswith(HIDDEN_NODE_PREFIX)):
                names.append(full)
        return sorted(names)

    def wait_for_node(self, name: str, include_hidden: bool, spin_time: float,
                      timeout: float) -> bool:
        """Whether node ``name`` shows up within discovery plus ``timeout`` seconds.

        ros2node's ``wait_for_node`` after its direct node's spin time; a negative timeout
        waits for ever, as ros2cli's ``wait_for``.
        """
        wait = math.inf if timeout < 0 else spin_time + timeout
        return self.wait_for(lambda: name in self.node_names(include_hidden), wait)

    def expand_topic(self, name: str) -> str:
        """A topic name made fully qualified and checked; CliError with rcl's reason if invalid.

        As ros2topic's ``_get_msg_class`` does before it looks the topic up.
        """
        try:
            expanded = expand_topic_name(name, self.node.get_name(), self.node.get_namespace())
            validate_full_topic_name(expanded)
        except (ValueError, InvalidTopicNameException) as exc:
            raise CliError(str(exc)) from None
        return expanded

    def topic_types(self, topic: str) -> list[str]:
        """The types published or subscribed on a topic (empty while it is unknown)."""
        for name, types in self.node.get_topic_names_and_types():
            if name == topic:
                return list(types)
        return []

    def topics(self, include_hidden: bool) -> list[tuple[str, list[str]]]:
        """Every topic with its types, sorted by name; hidden ones only when asked."""
        return sorted((name, list(types)) for name, types in self.node.get_topic_names_and_types()
                      if include_hidden or not topic_or_service_is_hidden(name))

    def services(self, include_hidden: bool) -> list[tuple[str, list[str]]]:
        """Every service with its types, sorted by name; hidden ones only when asked."""
        return sorted((name, list(types))
                      for name, types in self.node.get_service_names_and_types()
                      if include_hidden or not topic_or_service_is_hidden(name))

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
def cli_node(use_sim_time: bool = False) -> Iterator[CliNode]:
    """A hidden node in a context of its own, destroyed and shut down on leaving.

    It offers no services (no parameter or type-description services), so that it adds
    nothing to what the verbs list. Its teardown is bounded (``TEARDOWN_TIMEOUT``).
    """
    context = Context()
    rclpy.init(args=[], context=context)
    node = Node(f'_ros2cli_soccer_{os.getpid()}', context=context,
                start_parameter_services=False, enable_rosout=False,
                parameter_overrides=[Parameter('use_sim_time', value=use_sim_time),
                                     Parameter('start_type_description_service', value=False)])
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        yield CliNode(node, executor)
    finally:
        executor.shutdown()
        with bounded_teardown():
            node.destroy_node()
            rclpy.try_shutdown(context=context)


@contextmanager
def bounded_teardown(timeout: float = TEARDOWN_TIMEOUT) -> Iterator[None]:
    """A DDS teardown that, if it hangs for ``timeout`` seconds, ends the process (status 1).

    rclpy's node teardown can hang in the middleware for ever holding the GIL (ros2/rclpy#1453,
    seen once here in ``rcl_node_fini``), where no Python thread or signal handler could end it;
    faulthandler's watchdog is a C thread that needs no GIL, and prints every thread's stack to
    stderr before it exits. The verb's output is flushed first, so that none of it is lost.
    Where stderr has no file descriptor (captured in memory, as by pytest's ``capsys``) the
    process's own stderr takes the stacks; where neither has one, the teardown is not bounded.
    """
    sys.stdout.flush()
    sys.stderr.flush()
    stacks = _with_descriptor(sys.stderr, sys.__stderr__)
    if stacks is None:
        yield
        return
    faulthandler.dump_traceback_later(timeout, exit=True, file=stacks)
    try:
        yield
    finally:
        faulthandler.cancel_dump_traceback_later()


def _with_descriptor(*streams: TextIO | None) -> TextIO | None:
    """The first stream that has a file descriptor (faulthandler writes to one), or None."""
    for stream in streams:
        try:
            if stream is not None and stream.fileno() >= 0:
                return stream
        except (AttributeError, OSError, ValueError):  # io.UnsupportedOperation is both
            continue
    return None


def absolute_name(name: str) -> str:
    """A node or topic name made absolute ('talker' -> '/talker')."""
    return name if name.startswith('/') else f'/{name}'
