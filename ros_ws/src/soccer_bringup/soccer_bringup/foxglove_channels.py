"""The Foxglove side of ``foxglove_bridge``, without ROS: which topics, their channels, the server.

Each forwarded ROS topic is one channel of a Foxglove context, as the real foxglove_bridge
(foxglove/ros-foxglove-bridge, now in foxglove/foxglove-sdk) advertises it: message encoding
``cdr``, schema name the ROS type (``pkg/msg/Type``), schema encoding ``ros2msg`` and the schema
text a bag stores for the type (``soccer_rosbag2.definitions.message_definition``).
``FoxgloveChannels`` takes the place of the bag writer under ``soccer_rosbag2.recorder.Recorder``:
the recorder's ``add_topic`` makes a channel, its ``write`` logs the CDR bytes as received,
stamped with the receive time. The WebSocket server sends a channel's messages only to the
clients subscribed to it; with none, logging costs next to nothing.
"""

from __future__ import annotations

import re
from collections.abc import Sequence

import foxglove
from foxglove.websocket import WebSocketServer

from soccer_rosbag2.definitions import message_definition
from soccer_rosbag2.topic_filter import RecordFilter

MESSAGE_ENCODING = 'cdr'
SCHEMA_ENCODING = 'ros2msg'
EVERY_TOPIC = '.*'
"""The whitelist pattern that lets every topic through (the real bridge's default)."""


class BridgeError(Exception):
    """A setting the bridge cannot work with; the message says which and why."""


def ros2_schema(type_name: str) -> foxglove.Schema:
    """The Foxglove schema of a ROS message type: its name and its definition as bags store it."""
    return foxglove.Schema(name=type_name, encoding=SCHEMA_ENCODING,
                           data=message_definition(type_name).encode())


def topic_selection(topics: Sequence[str], whitelist: Sequence[str]) -> RecordFilter:
    """The topics to forward: those named (none named: every one) matching a whitelist pattern.

    Topic names are absolute; a pattern must match a whole name (``/world_.*``), as in the real
    bridge. Hidden topics and service events are left out, as ``ros2 bag record --all-topics``
    does.
    """
    for pattern in whitelist:
        try:
            re.compile(pattern)
        except re.error as exc:
            raise BridgeError(f'topic_whitelist: {pattern!r} is not a regular expression: '
                              f'{exc}') from None
    exclude = ''
    if EVERY_TOPIC not in whitelist:
        alternatives = '|'.join(f'(?:{pattern})' for pattern in whitelist)
        exclude = rf'^(?!(?:{alternatives})\Z)'  # found in every name no pattern matches whole
    return RecordFilter(all_topics=not topics, topics=list(topics), exclude_regex=exclude)


def websocket_url(address: str, port: int) -> str:
    """The ws:// URL of an address and port (an IPv6 address in brackets)."""
    host = f'[{address}]' if ':' in address else address
    return f'ws://{host}:{port}'


def serve(name: str, address: str, port: int, context: foxglove.Context) -> WebSocketServer:
    """Start the WebSocket server of a context; BridgeError in one line when it cannot listen."""
    try:
        return foxglove.start_server(name=name, host=address, port=port, context=context)
    except RuntimeError as exc:
        reason = str(exc).removeprefix('FoxgloveError: ')
        raise BridgeError(f'cannot serve on {websocket_url(address, port)}: {reason}') from None


class FoxgloveChannels:
    """The channels of the forwarded topics in one Foxglove context, written as a bag is."""

    def __init__(self, context: foxglove.Context) -> None:
        self.context = context
        self._channels: list[foxglove.Channel] = []

    def add_topic(self, name: str, type_name: str, offered: object = None) -> int:
        """Make the channel of a topic (the publishers' QoS is not needed); its index."""
        self._channels.append(foxglove.Channel(
            name, message_encoding=MESSAGE_ENCODING, schema=ros2_schema(type_name),
            context=self.context))
        return len(self._channels) - 1

    def write(self, channel: int, data: bytes, log_time: int, publish_time: int) -> None:
        """Send one serialized message to the clients subscribed to its channel."""
        self._channels[channel].log(data, log_time=log_time)

    def close(self) -> None:
        """Close every channel, so that none is left for the interpreter's exit to drop."""
        for channel in self._channels:
            channel.close()
        self._channels.clear()

