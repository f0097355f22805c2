"""Service introspection events as topics: how rosbag2 names, recognises and counts them.

A service (or client) with introspection on publishes each request and response it sends or
receives on ``/<service>/_service_event``, of type ``<pkg>/srv/<Service>_Event``. rosbag2
records these topics like any other and tells them apart by name and type together, as
``rosbag2_cpp/service_utils.cpp`` does (Jazzy).
"""

from __future__ import annotations

from collections.abc import Iterable

from rclpy.serialization import deserialize_message
from service_msgs.msg import ServiceEventInfo

EVENT_TOPIC_SUFFIX = '/_service_event'
"""What rcl appends to a service's name for its events
(``RCL_SERVICE_INTROSPECTION_TOPIC_POSTFIX``)."""
EVENT_TYPE_SUFFIX = '_Event'
EVENT_TYPE_MIDDLE = '/srv/'


def is_service_event(topic: str, type_name: str) -> bool:
    """Whether a topic carries a service's introspection events (by its name and type)."""
    return (len(topic) > len(EVENT_TOPIC_SUFFIX) and topic.endswith(EVENT_TOPIC_SUFFIX)
            and len(type_name) > len(EVENT_TYPE_SUFFIX) and EVENT_TYPE_MIDDLE in type_name
            and type_name.endswith(EVENT_TYPE_SUFFIX))


def is_event_topic_name(topic: str) -> bool:
    """Whether a topic is named like a service event topic (what storage filters look at)."""
    return len(topic) > len(EVENT_TOPIC_SUFFIX) and topic.endswith(EVENT_TOPIC_SUFFIX)


def service_name(event_topic: str) -> str:
    """'/add/_service_event' -> '/add'."""
    return event_topic[:-len(EVENT_TOPIC_SUFFIX)]


def service_type(event_type: str) -> str:
    """'example_interfaces/srv/AddTwoInts_Event' -> 'example_interfaces/srv/AddTwoInts'."""
    return event_type[:-len(EVENT_TYPE_SUFFIX)]


def event_topics(services: Iterable[str] | None) -> list[str]:
    """Service names as the topics of their events ('/add' -> '/add/_service_event')."""
    return [s if is_event_topic_name(s) else s + EVENT_TOPIC_SUFFIX for s in services or ()]


def count_calls(events: Iterable[tuple[str, bytes]]) -> dict[str, tuple[int, int]]:
    """Requests and responses per event topic, from (topic, CDR event) pairs.

    As Jazzy's ``rosbag2_cpp::Info::read_service_info``: each event's leading
    ``service_msgs/ServiceEventInfo`` says whether it is a request (sent or received) or a
    response, and from which client with which sequence number; a call seen twice (by the
    client and by the service) counts once.
    """
    requests = (ServiceEventInfo.REQUEST_SENT, ServiceEventInfo.REQUEST_RECEIVED)
    calls: dict[str, tuple[set, set]] = {}
    for topic, data in events:
        info = deserialize_message(data, ServiceEventInfo)
        seen = calls.setdefault(topic, (set(), set()))
        seen[0 if info.event_type in requests else 1].add(
            (bytes(info.client_gid), info.sequence_number))
    return {topic: (len(asked), len(answered)) for topic, (asked, answered) in calls.items()}
