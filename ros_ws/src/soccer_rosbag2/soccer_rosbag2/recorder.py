"""Recording live topics into a bag: raw CDR bytes exactly as received, nothing lost.

A topic is subscribed as soon as the graph reveals its type, from a publisher or a subscriber,
so a recorder started before the publisher misses none of its first messages. The subscription
matches the publishers (``CliNode.qos_for_publishers``; reliable while none is known yet), with
a deep queue (no loss at the graph's rates); the channel is registered with the offered QoS
profiles of the publishers at its first message.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable

from rclpy.subscription import Subscription

from soccer_ros2cli.api.graph import CliNode, absolute_name
from soccer_ros2cli.api.message import MessageError, import_type
from soccer_rosbag2.definitions import UnknownTypeError, message_definition, type_hash
from soccer_rosbag2.writer import BagWriter

QUEUE_DEPTH = 1000
"""Messages a subscription holds before the recorder takes them (no loss below ~10 kHz)."""
UNRECORDED = frozenset(('/rosout', '/parameter_events'))
"""Topics ``-a`` leaves out unless they are named."""


class Recorder:
    """Subscribes the wanted topics on a CLI node and writes what arrives into a BagWriter."""

    def __init__(self, cli: CliNode, writer: BagWriter, topics: Iterable[str] | None) -> None:
        self.cli = cli
        self.writer = writer
        self.wanted = None if topics is None else {absolute_name(t) for t in topics}
        self.subscribed: dict[str, str] = {}
        """Topic -> type of every subscription made."""
        self.refused: dict[str, str] = {}
        """Topic -> why it is not recorded (its type is not installed, has no definition)."""
        self._channels: dict[str, int] = {}
        self._subscriptions: list[tuple[Subscription, Callable[[bytes, dict], None]]] = []

    def _wants(self, topic: str) -> bool:
        if self.wanted is not None:
            return topic in self.wanted
        hidden = any(part.startswith('_') for part in topic.split('/'))
        return not hidden and topic not in UNRECORDED

    def discover(self) -> tuple[list[str], list[str]]:
        """Subscribe every wanted topic whose type is now known.

        Returns the newly subscribed topics and the newly refused ones (see ``refused``).
        """
        new, refused = [], []
        for topic, types in self.cli.node.get_topic_names_and_types():
            if (topic in self.subscribed or topic in self.refused or not types
                    or not self._wants(topic)):
                continue
            type_name = types[0]
            try:
                kind = import_type(type_name)
                message_definition(type_name)
                type_hash(type_name)
            except (MessageError, UnknownTypeError) as exc:
                self.refused[topic] = str(exc)
                refused.append(topic)
                continue
            record = self._callback(topic, type_name)
            self._subscriptions.append((self.cli.node.create_subscription(
                kind, topic, record,
                self.cli.qos_for_publishers(topic, QUEUE_DEPTH, reliable_when_unknown=True),
                raw=True), record))
            self.subscribed[topic] = type_name
            new.append(topic)
        return new, refused

    def drain(self) -> int:
        """Take every message already waiting on every subscription; how many.

        The executor takes one message per wait; at thousands of messages per second the
        waits cost more than the messages, so the recorder empties the queues itself between
        them (with the call rclpy's executor makes).
        """
        taken = 0
        for subscription, record in self._subscriptions:
            while True:
                with subscription.handle:
                    got = subscription.handle.take_message(subscription.msg_type, True)
                if got is None:
                    break
                record(*got)
                taken += 1
        return taken

    def _callback(self, topic: str, type_name: str) -> Callable[[bytes, dict], None]:
        def record(data: bytes, info: dict) -> None:
            received = time.time_ns()
            channel = self._channels.get(topic)
            if channel is None:
                offered = [i.qos_profile for i in
                           self.cli.node.get_publishers_info_by_topic(topic)]
                channel = self._channels[topic] = self.writer.add_topic(
                    topic, type_name, offered)
            self.writer.write(channel, data, log_time=received,
                              publish_time=int(info.get('source_timestamp') or received))
        return record
