"""What every node of the graph does the same way: declaring parameters and running ``main``.

Parameters are declared with a description and, for numbers, a range that rclpy enforces on
``ros2 param set``. ``run_node`` is the Jazzy main loop: spin until Ctrl-C or SIGTERM, then
destroy the node and shut down, exiting 0.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence

import rclpy
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node


def declare(node: Node, name: str, default: bool | int | float | str, description: str, *,
            low: float | None = None, high: float | None = None,
            read_only: bool = False) -> bool | int | float | str:
    """Declare one parameter with its description and optional range; return its value."""
    descriptor = ParameterDescriptor(description=description, read_only=read_only)
    if low is not None and high is not None:
        if isinstance(default, bool) or not isinstance(default, int | float):
            raise TypeError(f'parameter {name}: a range needs a numeric default')
        if isinstance(default, int):
            descriptor.integer_range = [IntegerRange(from_value=int(low), to_value=int(high))]
        else:
            descriptor.floating_point_range = [
                FloatingPointRange(from_value=float(low), to_value=float(high))]
    return node.declare_parameter(name, default, descriptor).value


def run_node(make_node: Callable[[], Node], args: Sequence[str] | None = None) -> int:
    """Initialise rclpy, build the node, spin until Ctrl-C/SIGTERM, clean up; exit status 0."""
    rclpy.init(args=list(args) if args is not None else sys.argv)
    node = None
    try:
        node = make_node()
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
