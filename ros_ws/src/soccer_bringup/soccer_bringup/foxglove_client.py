"""A small client of the Foxglove WebSocket protocol, for the tests and ``bench``.

Written from the published protocol (foxglove/ws-protocol, docs/spec.md) on ``websockets``, so
that the bridge is checked by something other than the SDK that serves it: the server's JSON
``serverInfo``, ``advertise`` and ``unadvertise`` messages, the client's ``subscribe`` and
``unsubscribe``, and the binary Message Data frames (opcode 0x01, uint32 subscription id,
uint64 receive time in ns, the payload; little-endian). The spec names the subprotocol
``foxglove.websocket.v1``; the Foxglove SDK's server (and the foxglove_bridge built on it)
speaks the same messages as ``foxglove.sdk.v1`` and refuses a handshake without that name, so
the client offers both names.

The SDK's server (0.30.3, and its main branch as of this writing) sends a new channel's
advertisement before it records the channel as advertised to the client, so a subscription sent
at once can be refused with an "Unknown channel ID" status; the client subscribes again then.
"""

from __future__ import annotations

import itertools
import json
import re
import socket
import struct
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass

from websockets.exceptions import ConnectionClosed
from websockets.sync.client import ClientConnection, connect

SUBPROTOCOLS = ('foxglove.sdk.v1', 'foxglove.websocket.v1')
MESSAGE_DATA = 0x01
_MESSAGE_HEADER = struct.Struct('<BIQ')
_UNKNOWN_CHANNEL = re.compile(r'Unknown channel ID: (\d+)')
CLOSE_QUIET = 0.1
"""Seconds without a frame after which a closing client believes the flow has ended."""
CLOSE_DRAIN = 2.0
"""Seconds a closing client takes frames at most before it sends its closing frame."""


@dataclass(frozen=True)
class Message:
    """One Message Data frame, with the channel of its subscription."""

    subscription: int
    channel: int
    log_time: int
    """Receive timestamp (ns)."""
    payload: bytes


class FoxgloveClient:
    """One connection: the advertised channels, subscriptions and the messages received."""

    def __init__(self, url: str, timeout: float = 10.0,
                 sock: socket.socket | None = None) -> None:
        self._ws: ClientConnection = connect(url, subprotocols=list(SUBPROTOCOLS), legacy=True,
                                             open_timeout=timeout, max_size=None, sock=sock)
        self.channels: dict[int, dict] = {}
        """Channel id -> the channel as advertised (id, topic, encoding, schemaName, ...)."""
        self.messages: list[Message] = []
        self.statuses: list[dict] = []
        self._subscriptions: dict[int, int] = {}
        """Subscription id -> channel id, of every subscription made (ended ones too)."""
        self._active: set[int] = set()
        self._ids = itertools.count()
        first = json.loads(self._ws.recv(timeout))
        if first.get('op') != 'serverInfo':
            raise ConnectionError(f'{url}: the first message is not serverInfo: {first}')
        self.server_info: dict = first

    @property
    def subprotocol(self) -> str | None:
        """The subprotocol the server chose."""
        return self._ws.subprotocol

    def topics(self) -> dict[str, dict]:
        """Topic -> its advertised channel."""
        return {c['topic']: c for c in self.channels.values()}

    def receive(self, timeout: float) -> bool:
        """Handle one frame arriving within ``timeout`` seconds; whether one came."""
        try:
            frame = self._ws.recv(timeout)
        except TimeoutError:
            return False
        if isinstance(frame, bytes):
            opcode, subscription, log_time = _MESSAGE_HEADER.unpack_from(frame)
            if opcode == MESSAGE_DATA:
                self.messages.append(Message(subscription, self._subscriptions[subscription],
                                             log_time, frame[_MESSAGE_HEADER.size:]))
            return True
        message = json.loads(frame)
        if message['op'] == 'advertise':
            self.channels.update((c['id'], c) for c in message['channels'])
        elif message['op'] == 'unadvertise':
            for channel in message['channelIds']:
                self.channels.pop(channel, None)
        elif message['op'] == 'status':
            self.statuses.append(message)
            refused = _UNKNOWN_CHANNEL.search(message.get('message', ''))
            if refused and int(refused.group(1)) in self.channels:
                self._send_subscribe([s for s in self._active
                                      if self._subscriptions[s] == int(refused.group(1))])
        return True

    def wait_for(self, condition: Callable[[], bool], timeout: float) -> bool:
        """Receive until ``condition()`` holds or ``timeout`` seconds pass; whether it held."""
        deadline = time.monotonic() + timeout
        while not condition():
            left = deadline - time.monotonic()
            if left <= 0:
                return False
            self.receive(min(left, 0.1))
        return True

    def subscribe(self, channels: Iterable[int]) -> list[int]:
        """Subscribe to channels; the subscription ids, in the same order."""
        ids = []
        for channel in channels:
            ids.append(next(self._ids))
            self._subscriptions[ids[-1]] = channel
        self._active.update(ids)
        self._send_subscribe(ids)
        return ids

    def _send_subscribe(self, subscriptions: list[int]) -> None:
        self._ws.send(json.dumps({'op': 'subscribe', 'subscriptions': [
            {'id': s, 'channelId': self._subscriptions[s]} for s in subscriptions]}))

    def unsubscribe(self, subscriptions: Iterable[int]) -> None:
        """End subscriptions (messages already on the way may still come)."""
        subscriptions = list(subscriptions)
        self._active.difference_update(subscriptions)
        self._ws.send(json.dumps({'op': 'unsubscribe',
                                  'subscriptionIds': list(subscriptions)}))

    def on(self, topic: str) -> list[Message]:
        """The messages received on a topic's channel."""
        channel = self.topics()[topic]['id']
        return [m for m in self.messages if m.channel == channel]

    def close(self) -> None:
        """Unsubscribe, take what came, then close with the closing handshake.

        websockets stops reading once 16 frames wait unread, so a subscribed client that
        closed at once never read the server's closing frame and waited out websockets' 10 s
        close timeout. What was on the way when it unsubscribed is taken until none comes for
        ``CLOSE_QUIET`` s (at most ``CLOSE_DRAIN`` s). Nothing happens if already closed.
        """
        try:
            if self._active:
                self.unsubscribe(self._active)
            deadline = time.monotonic() + CLOSE_DRAIN
            while self.receive(CLOSE_QUIET) and time.monotonic() < deadline:
                pass
        except ConnectionClosed:
            pass
        self._ws.close()

    def drop(self) -> None:
        """End the connection without the closing handshake, as a killed viewer's does."""
        self._ws.socket.shutdown(socket.SHUT_RDWR)

    def __enter__(self) -> FoxgloveClient:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
