"""Which topics ``ros2 bag record`` subscribes and ``ros2 bag play`` replays, as Jazzy chooses.

Recording follows ``rosbag2_transport/src/rosbag2_transport/topic_filter.cpp``: a topic is taken
when it has one type and is selected (``--all``/``--all-topics``, ``--topics``,
``--topic-types``, or ``--regex`` found anywhere in its name) and not excluded
(``--exclude-topics``, ``--exclude-topic-types``, ``--exclude-regex``), not hidden (a name part
starting with ``_``, unless ``--include-hidden-topics``), and has a publisher (unless
``--include-unpublished-topics``); a service's event topic likewise by ``--all``/
``--all-services``, ``--services`` or the regex, matched against the service's name.
``/rosout`` and ``/parameter_events`` are topics like any other.

One difference: a topic (or service) named on the command line is taken as soon as any
endpoint reveals its type, a subscriber too, where Jazzy waits for a publisher. A recorder
started before the publishers then misses none of their first messages, and the project's
launcher relies on it (it starts the recorder, waits for it to subscribe, then starts the
simulator that publishes).

Replay follows ``allow_topic`` of ``rosbag2_transport/src/rosbag2_transport/player.cpp`` and
the MCAP storage's read filter: excluded topics (``--exclude-topics``, services by
``--exclude-services``) and names matching ``--exclude-regex`` as a whole are left out; when
``--topics`` (for topics) or ``--services`` (for service events) or ``--regex`` is given, a
topic must be in that list or match the regex as a whole.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from soccer_rosbag2.service_events import is_event_topic_name, is_service_event, service_name


def is_hidden(topic: str) -> bool:
    """A hidden topic: one of its name's parts starts with '_' (rclpy's rule)."""
    return any(part.startswith('_') for part in topic.split('/') if part)


@dataclass
class RecordFilter:
    """What ``ros2 bag record`` was asked to record (topic names absolute)."""

    all_topics: bool = False
    all_services: bool = False
    topics: list[str] = field(default_factory=list)
    topic_types: list[str] = field(default_factory=list)
    services: list[str] = field(default_factory=list)
    """Event topics of the services to record ('/add/_service_event')."""
    regex: str = ''
    exclude_regex: str = ''
    exclude_topics: list[str] = field(default_factory=list)
    exclude_topic_types: list[str] = field(default_factory=list)
    exclude_services: list[str] = field(default_factory=list)
    """Event topics of the services not to record."""
    include_hidden: bool = False
    include_unpublished: bool = False
    ignore_leaf: bool = False

    def __post_init__(self) -> None:
        self._regex = re.compile(self.regex) if self.regex else None
        self._exclude = re.compile(self.exclude_regex) if self.exclude_regex else None

    def selects(self, topic: str, types: list[str]) -> bool:
        """Whether a topic with these types is wanted, before looking at its endpoints."""
        if not types or len(set(types)) != 1:
            return False
        kind = types[0]
        if is_service_event(topic, kind):
            return self._selects_service(topic)
        if not (self.all_topics or self.topics or self.topic_types or self._regex
                or self.include_hidden):
            return False
        if not (self.all_topics or topic in self.topics or kind in self.topic_types
                or (self._regex is not None and self._regex.search(topic))):
            return False
        if kind in self.exclude_topic_types or topic in self.exclude_topics:
            return False
        if self._exclude is not None and self._exclude.search(topic):
            return False
        return self.include_hidden or not is_hidden(topic)

    def _selects_service(self, topic: str) -> bool:
        if not (self.all_services or self.services or self._regex):
            return False
        name = service_name(topic)
        if not (self.all_services or topic in self.services
                or (self._regex is not None and self._regex.search(name))):
            return False
        if topic in self.exclude_services:
            return False
        return self._exclude is None or not self._exclude.search(name)

    def named(self, topic: str) -> bool:
        """Whether a topic, or the service of an event topic, was named to be recorded."""
        return topic in self.topics or topic in self.services

    def takes(self, topic: str, types: list[str], publishers: int, subscribers: int) -> bool:
        """Whether to subscribe a topic now, given how many publishers and subscribers it has."""
        if not self.selects(topic, types):
            return False
        if not (self.include_unpublished or publishers or self.named(topic)):
            return False
        return not (self.ignore_leaf and not subscribers)


@dataclass
class PlayFilter:
    """What ``ros2 bag play`` was asked to replay (topic names absolute)."""

    topics: list[str] = field(default_factory=list)
    services: list[str] = field(default_factory=list)
    """Event topics of the services to replay."""
    regex: str = ''
    exclude_regex: str = ''
    exclude_topics: list[str] = field(default_factory=list)
    exclude_services: list[str] = field(default_factory=list)
    """Event topics of the services not to replay."""

    def __post_init__(self) -> None:
        self._regex = re.compile(self.regex) if self.regex else None
        self._exclude = re.compile(self.exclude_regex) if self.exclude_regex else None

    def allows(self, topic: str) -> bool:
        """Whether a recorded topic is replayed."""
        service = is_event_topic_name(topic)
        if topic in (self.exclude_services if service else self.exclude_topics):
            return False
        if self._exclude is not None and self._exclude.fullmatch(topic):
            return False
        wanted = self.services if service else self.topics
        if not wanted and self._regex is None:
            return True
        return topic in wanted or (self._regex is not None
                                   and self._regex.fullmatch(topic) is not None)
