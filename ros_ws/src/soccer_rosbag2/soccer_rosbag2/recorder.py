"""Recording live topics into a bag: raw CDR bytes exactly as received, nothing lost.

Which topics: those a ``RecordFilter`` takes, looked for again every polling interval, as
Jazzy's recorder does; a topic is subscribed once it has a publisher (a named one once its type
is known). A subscribed topic is registered in the bag with the QoS its publishers offer: at
once, as Jazzy does, when it has publishers; else at its first message or, when none came, at
the end, so that it is in metadata.yaml with a count of 0 and a topic subscribed before its
publishers still keeps their QoS. The subscription matches the publishers
(``CliNode.qos_for_publishers``; reliable while none is known) with a deep queue (no loss at the
graph's rates). Times are the middleware's: log time when the message was received, publish
time when it was sent; with simulated time, the log time is the ``/clock`` time when it was
taken, and nothing is subscribed before the first ``/clock`` message (as in Jazzy). While paused,
messages are taken and dropped.
"""

from __future__ import annotations

import time
from collections.abc import Callable

from rclpy.parameter import Parameter
from rclpy.subscription import Subscription

from soccer_ros2cli.api.graph import CliNode
from soccer_ros2cli.api.message import MessageError, import_type
from soccer_rosbag2.definitions import UnknownTypeError, message_definition, type_hash
from soccer_rosbag2.topic_filter import RecordFilter
from soccer_rosbag2.writer import BagWriter

QUEUE_DEPTH = 1000
"""Messages a subscription holds before the recorder takes them (no loss below ~10 kHz)."""


class Recorder:
    """Subscribes the wanted topics on a CLI node and writes what arrives into a BagWriter."""

    def __init__(self, cli: CliNode, writer: BagWriter, selection: RecordFilter,
                 use_sim_time: bool = False, paused: bool = False) -> None:
        self.cli = cli
        self.writer = writer
        self.selection = selection
        self.paused = paused
        """While True, what arrives is dropped."""
        self.subscribed: dict[str, str] = {}
        """Topic -> type of every subscription made."""
        self.refused: dict[str, str] = {}
        """Topic -> why it is not recorded (its type is not installed, has no definition)."""
        self._subscriptions: list[tuple[Subscription, Callable[[bytes, dict], None]]] = []
        self._channels: dict[str, int] = {}
        """Topic -> its channel in the bag, once registered."""
        self.use_sim_time = use_sim_time
        if use_sim_time:
            cli.node.set_parameters([Parameter('use_sim_time', Parameter.Type.BOOL, True)])

    @property
    def clock_started(self) -> bool:
        """Whether there is a time to stamp messages with (simulated time: a /clock came)."""
        return not self.use_sim_time or self.cli.node.get_clock().now().nanoseconds > 0

    @property
    def all_requested_subscribed(self) -> bool:
        """Only named topics are wanted, and every one is subscribed: no need to look on.

        Jazzy stops looking when as many topics are subscribed as were named, which can stop
        too early when services, a regex or types are asked for as well; this does not.
        """
        selection = self.selection
        if (selection.all_topics or selection.all_services or selection.regex
                or selection.topic_types or not selection.topics):
            return False
        return all(t in self.subscribed for t in (*selection.topics, *selection.services))

    def discover(self) -> tuple[list[str], list[str]]:
        """Subscribe every wanted topic that can be subscribed now.

        Returns the newly subscribed topics and the newly refused ones (see ``refused``).
        """
        new, refused = [], []
        node = self.cli.node
        for topic, types in node.get_topic_names_and_types():
            if topic in self.subscribed or topic in self.refused:
                continue
            if not self.selection.takes(topic, types, node.count_publishers(topic),
                                        node.count_subscribers(topic)):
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
            self.subscribed[topic] = type_name
            if node.count_publishers(topic):
                self._channel(topic)
            record = self._callback(topic)
            self._subscriptions.append((node.create_subscription(
                kind, topic, record,
                self.cli.qos_for_publishers(topic, QUEUE_DEPTH, reliable_when_unknown=True),
                raw=True), record))
            new.append(topic)
        return new, refused

    def _channel(self, topic: str) -> int:
        """The topic's channel, registered the first time with its publishers' QoS."""
        channel = self._channels.get(topic)
        if channel is None:
            offered = [i.qos_profile for i in
                       self.cli.node.get_publishers_info_by_topic(topic)]
            channel = self._channels[topic] = self.writer.add_topic(
                topic, self.subscribed[topic], offered)
        return channel

    def finish(self) -> None:
        """Register the subscribed topics that got no message (before the writer closes)."""
        for topic in self.subscribed:
            self._channel(topic)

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

    def _callback(self, topic: str) -> Callable[[bytes, dict], None]:
        clock = self.cli.node.get_clock()

        def record(data: bytes, info: dict) -> None:
            if self.paused:
                return
            received = (clock.now().nanoseconds if self.use_sim_time
                        else int(info.get('received_timestamp') or time.time_ns()))
            self.writer.write(self._channel(topic), data, log_time=received,
                              publish_time=int(info.get('source_timestamp') or received))
        return record
