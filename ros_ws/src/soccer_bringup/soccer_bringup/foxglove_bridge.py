"""``ros2 run soccer_bringup foxglove_bridge``: the graph live in Foxglove, over its WebSocket.

Serves ws://127.0.0.1:8765 (parameters ``address`` and ``port``) with the Foxglove SDK's server
and forwards the graph's topics to it as the real foxglove_bridge does: one channel per topic,
CDR bytes as received, ``ros2msg`` schemas as bags store them (``foxglove_channels``). Which
topics and how they are subscribed is the bag recorder's (``soccer_rosbag2.recorder.Recorder``
with a ``RecordFilter``): every topic with a publisher, or the ones named in ``topics``, each
matching a ``topic_whitelist`` pattern; new ones are looked for every second. A client sees
every channel and gets the messages of those it subscribes to; clients come and go as they
like, and with none the bridge only takes the messages.

The subscriptions live on a hidden node of their own that no executor waits on (the recorder
verb's ``cli_node``); a thread of the bridge's own takes all that arrived every 20 ms, as the
recorder does between its waits, and looks for new topics. Measured here under the lockstep
graph, an executor waking for each message cost 0.45 ms of CPU per message (rclpy builds a wait
set of every subscription and its event handlers each time), and one waking every 20 ms for a
timer still cost 1 ms per wake; the graph's processes on the same two cores felt both as
latency.
"""

from __future__ import annotations

import sys
import threading
import time
from contextlib import ExitStack

import foxglove
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.exceptions import InvalidTopicNameException
from rclpy.expand_topic_name import expand_topic_name
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.validate_full_topic_name import validate_full_topic_name

from soccer_bringup.foxglove_channels import (
    EVERY_TOPIC,
    BridgeError,
    FoxgloveChannels,
    serve,
    topic_selection,
    websocket_url,
)
from soccer_ros2cli.api.graph import cli_node
from soccer_rosbag2.recorder import Recorder
from worldmodel_node import node_support
from worldmodel_node.node_support import declare, run_node

NAME = 'foxglove_bridge'
DISCOVERY_PERIOD = 1.0
"""Seconds between looks for new topics."""
FORWARD_PERIOD = 0.02
"""Seconds between takes of what arrived (a viewer gets a message at most this much later)."""
STOP_TIMEOUT = 2.0
"""Seconds to wait for the server to close its connections. The SDK's ``stop`` waits until each
client has taken its closing frame, so a client that reads nothing (a suspended tab) would hold
the bridge up for ever."""


def declare_names(node: Node, name: str, default: list[str], description: str) -> list[str]:
    """Declare a read-only string-array parameter, listed by ``--help`` too; its value.

    ``node_support.declare`` takes single values only, and an empty list cannot be a default
    (rclpy would make it a byte array): the parameter is typed, and unset means the default.
    """
    node_support._declared.append(
        node_support.Declared(name, default, description, None, None, read_only=True))
    descriptor = ParameterDescriptor(description=description, read_only=True)
    value = node.declare_parameter(name, Parameter.Type.STRING_ARRAY, descriptor).value
    return list(default if value is None else value)


class FoxgloveBridge(Node):
    """Forwards the selected topics to the clients of a Foxglove WebSocket server."""

    def __init__(self) -> None:
        super().__init__(NAME)
        address = declare(self, 'address', '127.0.0.1',
                          'Address to listen on (0.0.0.0: every interface).', read_only=True)
        port = declare(self, 'port', 8765, 'TCP port of the WebSocket.', low=1, high=65535,
                       read_only=True)
        topics = declare_names(self, 'topics', [], 'Topics to forward; empty: every topic.')
        whitelist = declare_names(
            self, 'topic_whitelist', [EVERY_TOPIC],
            'Regular expressions; a forwarded topic matches one as a whole (absolute name).')
        context = foxglove.Context()
        try:
            selection = topic_selection([self._absolute(t) for t in topics], whitelist)
            self._server = serve(NAME, address, port, context)
        except (InvalidTopicNameException, ValueError, BridgeError) as exc:
            raise SystemExit(f'{NAME}: {exc}') from None
        self._subscriber = ExitStack()
        self._channels = FoxgloveChannels(context)
        self.recorder = Recorder(self._subscriber.enter_context(cli_node()), self._channels,
                                 selection)
        wanted = ', '.join(selection.topics) if topics else 'every topic'
        self.get_logger().info(f'serving {websocket_url(address, self._server.port)}: '
                               f'{wanted}')
        self._stop = threading.Event()
        self._forwarder = threading.Thread(target=self._forward, name='forwarder')
        self._forwarder.start()

    def _absolute(self, topic: str) -> str:
        """A topic name made absolute in this node's namespace and checked (rcl's reason)."""
        expanded = expand_topic_name(topic, self.get_name(), self.get_namespace())
        validate_full_topic_name(expanded)
        return expanded

    def _forward(self) -> None:
        """Forwarder thread: take what arrived and look for new topics until told to stop."""
        discovering, next_discovery = True, 0.0
        while not self._stop.wait(FORWARD_PERIOD):
            try:
                if discovering and time.monotonic() >= next_discovery:
                    discovering = self._discover()
                    next_discovery = time.monotonic() + DISCOVERY_PERIOD
                self.recorder.drain()
            except Exception as exc:  # the forwarder must outlive any one message
                if self._stop.is_set():
                    return  # the node is going: its subscriptions may be gone already
                self.get_logger().error(f'forwarding failed: {type(exc).__name__}: {exc}',
                                        throttle_duration_sec=2.0)

    def _discover(self) -> bool:
        """Subscribe the topics that appeared; whether to look again (not all named ones)."""
        new, refused = self.recorder.discover()
        for topic in new:
            self.get_logger().info(f'forwarding {topic} ({self.recorder.subscribed[topic]})')
        for topic in refused:
            self.get_logger().warning(f'not forwarding {topic}: {self.recorder.refused[topic]}')
        return not self.recorder.all_requested_subscribed

    def destroy_node(self) -> None:
        """Stop forwarding and the server (its clients are disconnected), then the node.

        Every SDK object is closed here, not left to the interpreter's exit: the SDK's threads
        outlive Python's teardown, and nothing of theirs should be dropped during it.
        """
        self._stop.set()
        self._forwarder.join()
        stopping = threading.Thread(target=self._server.stop, name='server stop', daemon=True)
        stopping.start()
        stopping.join(STOP_TIMEOUT)
        if stopping.is_alive():
            self.get_logger().warning('a client takes nothing, not even the closing of its '
                                      'connection; not waiting for it')
        self._channels.close()
        self._subscriber.close()
        super().destroy_node()
        self.get_logger().info('stopped')


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run soccer_bringup foxglove_bridge``."""
    return run_node(FoxgloveBridge, args if args is not None else sys.argv)


if __name__ == '__main__':
    sys.exit(main())
