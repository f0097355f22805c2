"""The text of ``ros2 bag info``, laid out as the real tool lays it out.

Times are local, with nanoseconds (``Apr  9 2020 04:27:36.763032325 (1586406456.763032325)``),
sizes in binary units with one decimal, topics one per line under ``Topic information:``.
A bag read without its metadata.yaml says so, and whether a file was cut off or damaged; each
damaged file gets a line of what is wrong with it and how many messages were recovered and lost.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

from soccer_rosbag2.damage import Damage
from soccer_rosbag2.metadata import BagInfo

SERVICE_EVENT_SUFFIX = '/_service_event'
"""Topics of service introspection events: ``/<service>/_service_event``."""
INDENT = ' ' * 19
"""The real tool's indentation: the longest label ('Topic information: ') wide."""


def is_service_event(topic: str, type_name: str) -> bool:
    """Whether a recorded topic carries a service's introspection events."""
    return topic.endswith(SERVICE_EVENT_SUFFIX) and '/srv/' in type_name \
        and type_name.endswith('_Event')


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


def format_info(info: BagInfo, size: int, has_metadata: bool = True,
                damage: Sequence[Damage] = ()) -> str:
    """The whole ``ros2 bag info`` text, with the damage found in the bag's files."""
    lines = ['', 'Files:             ' + (info.files[0] if info.files else '')]
    lines += [INDENT + f for f in info.files[1:]]
    lines += [
        f'Bag size:          {format_size(size)}',
        f'Storage id:        {info.storage_identifier or "mcap"}',
        f'ROS Distro:        {info.ros_distro or "unknown"}',
        f'Duration:          {format_seconds(max(0, info.end_ns - info.start_ns))}s',
        f'Start:             {format_time(info.start_ns)}',
        f'End:               {format_time(info.end_ns)}',
        f'Messages:          {info.message_count}',
    ]
    services = [t for t in info.topics if is_service_event(t.name, t.type)]
    topics = [f'Topic: {t.name} | Type: {t.type} | Count: {t.message_count} | '
              f'Serialization Format: {t.serialization_format}'
              for t in info.topics if t not in services]
    lines.append('Topic information: ' + (topics[0] if topics else ''))
    lines += [INDENT + t for t in topics[1:]]
    events = [f'Service: {t.name[:-len(SERVICE_EVENT_SUFFIX)]} | '
              f'Type: {t.type[:-len("_Event")]} | Event Count: {t.message_count} | '
              f'Serialization Format: {t.serialization_format}' for t in services]
    lines.append(f'Service:           {len(services)}')
    lines.append('Service information: ' + (events[0] if events else ''))
    lines += [INDENT + e for e in events[1:]]
    if not has_metadata:
        lines.append('Recovered:         ' + (
            'yes: no metadata.yaml and the recording was cut off or damaged; counted from what '
            'could be read' if damage else 'no metadata.yaml; counted from the MCAP files'))
    damaged = [d.describe() for d in damage]
    if damaged:
        lines.append('Damaged:           ' + damaged[0])
        lines += [INDENT + d for d in damaged[1:]]
    return '\n'.join(lines) + '\n'
