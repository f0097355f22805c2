"""The text of ``ros2 bag info``, laid out as Jazzy lays it out.

``format_bag_metadata`` is ``rosbag2_py/src/rosbag2_py/format_bag_metadata.cpp`` (what
``print(metadata)`` shows): times local with nanoseconds (``Apr  9 2020 04:27:36.763032325
(1586406456.763032325)``), sizes in binary units with one decimal, one line per topic under
``Topic information:`` indented 19 spaces, service event topics counted apart (not in
``Messages:``) and listed under ``Service information:`` indented 21. ``format_service_info``
is ``format_service_info.cpp`` (``--verbose``: requests and responses per service).
Beyond Jazzy, ``format_recovery`` says when a bag was read without its metadata.yaml and what
was wrong with each damaged file: how many messages were recovered and lost.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence

from soccer_rosbag2.damage import Damage
from soccer_rosbag2.metadata import BagInfo, TopicInfo
from soccer_rosbag2.service_events import is_service_event, service_name, service_type

INDENT = 19
"""The longest label ('Topic information: ') wide."""
SERVICE_INFORMATION = 'Service information: '
SERVICE_INDENT = len(SERVICE_INFORMATION)
"""Services are indented two more than topics (``indentation_spaces + 2``)."""


def format_size(size: int) -> str:
    """Bytes as the real tool shows them: '12.6 KiB', '797 B'."""
    value, units = float(size), ('B', 'KiB', 'MiB', 'GiB', 'TiB')
    index = 0
    while value >= 1024 and index < len(units) - 1:
        value /= 1024
        index += 1
    return f'{value:.0f} {units[index]}' if index == 0 else f'{value:.1f} {units[index]}'


def format_seconds(ns: int) -> str:
    """Nanoseconds as seconds with nine decimals: '1586406456.763032325'."""
    return f'{ns // 1_000_000_000}.{ns % 1_000_000_000:09d}'


def format_time(ns: int) -> str:
    """A time point: local date and time, then seconds since the epoch in brackets."""
    local = time.localtime(ns // 1_000_000_000)
    day = f'{local.tm_mday:2d}'
    return (f'{time.strftime("%b", local)} {day} {local.tm_year} '
            f'{time.strftime("%H:%M:%S", local)}.{ns % 1_000_000_000:09d} '
            f'({format_seconds(ns)})')


def _indented(label: str, lines: Sequence[str], indent: int) -> str:
    """``label`` then the first line, the others under it; just a newline when there is none."""
    if not lines:
        return label + '\n'
    return label + ''.join(line + '\n' if i == 0 else ' ' * indent + line + '\n'
                           for i, line in enumerate(lines))


def services_of(info: BagInfo) -> list[TopicInfo]:
    """The bag's service event topics, in its order."""
    return [t for t in info.topics if is_service_event(t.name, t.type)]


def format_bag_metadata(info: BagInfo, size: int, only_topic: bool = False) -> str:
    """What Jazzy's ``format_bag_meta_data`` makes of a bag's metadata and size."""
    services = services_of(info)
    topics = [f'Topic: {t.name} | Type: {t.type} | Count: {t.message_count} | '
              f'Serialization Format: {t.serialization_format}'
              for t in info.topics if t not in services]
    text = '\n' + _indented('Files:             ', info.files, INDENT)
    text += (f'Bag size:          {format_size(size)}\n'
             f'Storage id:        {info.storage_identifier}\n'
             f'ROS Distro:        {info.ros_distro or "unknown"}\n'
             f'Duration:          {format_seconds(info.duration_ns)}s\n'
             f'Start:             {format_time(info.start_ns)}\n'
             f'End:               {format_time(info.start_ns + info.duration_ns)}\n'
             f'Messages:          '
             f'{info.message_count - sum(s.message_count for s in services)}\n')
    text += _indented('Topic information: ', topics, INDENT)
    if not only_topic:
        text += f'Service:           {len(services)}\n{SERVICE_INFORMATION}'
        if services:
            text += _indented('', [
                f'Service: {service_name(s.name)} | Type: {service_type(s.type)} | '
                f'Event Count: {s.message_count} | '
                f'Serialization Format: {s.serialization_format}' for s in services],
                SERVICE_INDENT)
    return text


def format_service_info(info: BagInfo, calls: Mapping[str, tuple[int, int]]) -> str:
    """What Jazzy's ``format_service_info`` makes of the requests and responses per service.

    ``calls``: event topic -> (requests, responses), as ``service_events.count_calls`` counts.
    """
    services = services_of(info)
    text = f'Service:           {len(services)}\n{SERVICE_INFORMATION}'
    if not services:
        return text
    return text + _indented('', [
        f'Service: {service_name(s.name)} | Type: {service_type(s.type)} | '
        f'Request Count: {calls.get(s.name, (0, 0))[0]} | '
        f'Response Count: {calls.get(s.name, (0, 0))[1]} | '
        f'Serialization Format: {s.serialization_format}' for s in services], SERVICE_INDENT)


def format_recovery(has_metadata: bool, damage: Sequence[Damage] = ()) -> str:
    """Lines saying that a bag was counted from its files and what was wrong with them."""
    text = ''
    if not has_metadata:
        text += 'Recovered:         ' + (
            'yes: no metadata.yaml and the recording was cut off or damaged; counted from what '
            'could be read' if damage else 'no metadata.yaml; counted from its storage files'
        ) + ' (ros2 bag reindex writes one for a bag directory)\n'
    if damage:
        text += _indented('Damaged:           ', [d.describe() for d in damage], INDENT)
    return text


def format_info(info: BagInfo, size: int, has_metadata: bool = True,
                damage: Sequence[Damage] = ()) -> str:
    """All that ``ros2 bag info`` prints: Jazzy's text (and print's newline), then recovery."""
    return format_bag_metadata(info, size) + '\n' + format_recovery(has_metadata, damage)
