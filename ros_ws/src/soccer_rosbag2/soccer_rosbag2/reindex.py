"""``ros2 bag reindex``: a bag's metadata.yaml rebuilt from its storage files.

As Jazzy's ``rosbag2_cpp/reindexer.cpp``: the bag's files are those named ``<name>_<N>.<ext>``
in its directory, in the order of N; each is opened for its own summary, and the summaries are
added up (the earliest start; the files' durations and counts summed; topics merged by name and
listed in name order; distribution and custom data from the file that starts last) into a new
metadata.yaml, which replaces any old one.

Beyond Jazzy, whose reindexer only writes metadata.yaml: an MCAP file that has no summary (a
recording killed with ``kill -9``) or is damaged is first written anew with every message that
can be read from it, in the same order with the same times and sequence numbers, its schemas,
channels (also those without messages) and metadata records, in chunks compressed as its own
were, and a full summary (chunk and message indexes, statistics), so that indexed readers (the
mcap library's, rosbags) open it. The new file replaces the old one atomically. The MCAP
``rosbag2`` record that the recorder writes when a bag opens says whether its messages are
compressed one by one (Jazzy's reindexer does not support such bags; this one keeps their
compression in metadata.yaml).

Each file's summary is read with rosbags (which reads MCAP and sqlite3 files alike); an MCAP
file's ``rosbag2`` record with the mcap library; only the scan of a damaged file is this
package's own (``damage``).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace
from itertools import chain
from pathlib import Path
from typing import BinaryIO

from mcap.reader import make_reader
from mcap.records import Channel, Schema
from mcap.writer import CompressionType, Writer
from rosbags.rosbag2 import Reader as RosbagsReader
from rosbags.rosbag2.errors import ReaderError
from rosbags.rosbag2.metadata import dump_qos_v9

from soccer_rosbag2.atomic import write_atomically
from soccer_rosbag2.damage import READ_ERRORS, Damage, Scan, check_file
from soccer_rosbag2.metadata import BagInfo, FileInfo, MetadataError, TopicInfo, parse_metadata
from soccer_rosbag2.reader import SUFFIXES, BagError
from soccer_rosbag2.writer import (
    CHUNK_COMPRESSIONS,
    METADATA_KEY,
    METADATA_RECORD,
    TYPE_HASH_KEY,
    start_mcap,
)

BAG_FILE = re.compile(r'.+_(\d+)\.([a-zA-Z0-9])+')
"""How a bag's storage files are named (``regex_bag_pattern_`` of Jazzy's reindexer)."""


@dataclass
class Reindexed:
    """What reindexing a bag did."""

    info: BagInfo
    """The new metadata.yaml's content."""
    rewritten: list[Path]
    """The MCAP files written anew (no summary, or damaged)."""
    damage: list[Damage]
    """What was wrong with those that were damaged, and what of them could not be kept."""


def bag_files(directory: Path) -> list[Path]:
    """The storage files of a bag directory, in the order of their numbers."""
    if not any(directory.iterdir()):
        raise BagError(f'{directory}: empty directory')
    found = [p for p in directory.iterdir() if p.is_file() and BAG_FILE.fullmatch(p.name)]
    if not found:
        raise BagError(f'{directory}: no storage files found for reindexing (files named '
                       '<name>_<N>.<ext>)')
    return sorted(found, key=lambda p: int(BAG_FILE.fullmatch(p.name).group(1)))


def storage_of(files: list[Path], storage_id: str = '') -> str:
    """The storage identifier of a bag's files: the one given, or the one their suffix names."""
    by_suffix = {suffix: storage for storage, suffix in SUFFIXES.items()}
    for file in files:
        storage = by_suffix.get(file.suffix)
        if storage is None or (storage_id and storage != storage_id):
            wanted = f'a {storage_id} file' if storage_id else 'an .mcap or .db3 file'
            raise BagError(f'{file}: not {wanted}, so it cannot be reindexed')
    return storage_id or by_suffix[files[0].suffix]


def reindex(directory: str | Path, storage_id: str = '') -> Reindexed:
    """Rebuild a bag directory's metadata.yaml (rewriting MCAP files that need a summary)."""
    directory = Path(directory)
    if not directory.is_dir():
        raise BagError(f'{directory}: must be a bag directory')
    files = bag_files(directory)
    storage = storage_of(files, storage_id)
    rewritten, damage = [], []
    if storage == 'mcap':
        for file in files:
            found = _index_mcap(file)
            if found is not None:
                rewritten.append(file)
                if found.problems:
                    damage.append(found)
    info = _aggregate([_file_info(f, storage) for f in files], storage)
    info.write(directory)
    return Reindexed(info, rewritten, damage)


def _index_mcap(file: Path) -> Damage | None:
    """Write an MCAP file anew, with a summary, unless it has an intact one; its damage."""
    with file.open('rb') as stream:
        try:
            found = check_file(file, stream)
        except READ_ERRORS as exc:
            raise BagError(f'{file}: cannot be read: {exc}') from None
        if found.intact:
            return None
        write_atomically(file, lambda out: _rewrite(Scan(stream, found), out))
    return found.damage


def _rewrite(scan: Scan, out: BinaryIO) -> None:
    """Every record the scan finds, written as a new, indexed MCAP file.

    BagError, and nothing written, when the file is damaged and not one message could be read.
    """
    messages = scan.messages()
    first = next(messages, None)  # the first chunk read tells its compression
    mcap = start_mcap(out, CHUNK_COMPRESSIONS.get(scan.compression or 'none',
                                                  CompressionType.NONE))
    copy = _Copy(mcap)
    for schema, channel, message in messages if first is None else chain([first], messages):
        mcap.add_message(channel_id=copy.channel(schema, channel), log_time=message.log_time,
                         data=message.data, publish_time=message.publish_time,
                         sequence=message.sequence)
    if scan.damage.problems and not scan.damage.recovered:
        raise BagError(f'not one message can be read: {scan.damage.describe()}')
    for channel in scan.channels.values():  # those that had no message are still left
        copy.channel(scan.schemas.get(channel.schema_id), channel)
    for record in scan.metadata:
        mcap.add_metadata(record.name, record.metadata)
    mcap.finish()


class _Copy:
    """Schemas and channels of the old file registered in the new one, each once."""

    def __init__(self, mcap: Writer) -> None:
        self.mcap = mcap
        self.schemas: dict[int, int] = {}
        self.channels: dict[int, int] = {}

    def channel(self, schema: Schema | None, channel: Channel) -> int:
        """The new id of an old channel (and of its schema), registering them the first time."""
        new = self.channels.get(channel.id)
        if new is not None:
            return new
        schema_id = 0
        if schema is not None:
            schema_id = self.schemas.get(schema.id) or self.mcap.register_schema(
                schema.name, schema.encoding, schema.data)
            self.schemas[schema.id] = schema_id
        new = self.channels[channel.id] = self.mcap.register_channel(
            channel.topic, channel.message_encoding, schema_id, dict(channel.metadata))
        return new


def _file_info(file: Path, storage: str) -> BagInfo:
    """One storage file's summary, as a bag of one file (read with rosbags)."""
    recorded, hashes = _mcap_extras(file) if storage == 'mcap' else (None, {})
    try:
        with RosbagsReader(file) as reader:
            topics = [TopicInfo(c.topic, c.msgtype, c.digest or hashes.get(c.topic, ''),
                                dump_qos_v9(c.ext.offered_qos_profiles), c.msgcount,
                                c.ext.serialization_format) for c in reader.connections]
            count = reader.message_count
            start, end = (reader.start_time, reader.end_time - 1) if count else (0, 0)
    except (ReaderError, *READ_ERRORS) as exc:
        raise BagError(f'{file}: cannot be read: {exc}') from None
    info = BagInfo(files=[file.name], topics=topics, start_ns=start, end_ns=end,
                   message_count=count, storage_identifier=storage, ros_distro='',
                   file_details=[FileInfo(file.name, start, end - start, count)])
    if recorded is not None:
        info = replace(info, ros_distro=recorded.ros_distro, custom_data=recorded.custom_data,
                       compression_mode=recorded.compression_mode,
                       compression_format=recorded.compression_format)
    return info


def _mcap_extras(file: Path) -> tuple[BagInfo | None, dict[str, str]]:
    """What rosbags does not read of an MCAP file: its last ``rosbag2`` record, type hashes.

    The record (None when there is none) as a bag's metadata; the hashes by topic, from the
    channels' ``topic_type_hash``.
    """
    with file.open('rb') as stream:
        try:
            reader = make_reader(stream)
            records = [r for r in reader.iter_metadata()
                       if r.name == METADATA_RECORD and METADATA_KEY in r.metadata]
            summary = reader.get_summary()
        except READ_ERRORS as exc:
            raise BagError(f'{file}: its summary cannot be read: {exc}') from None
    hashes = {c.topic: c.metadata.get(TYPE_HASH_KEY, '')
              for c in (summary.channels.values() if summary else ())}
    if not records:
        return None, hashes
    try:
        return parse_metadata(records[-1].metadata[METADATA_KEY],
                              f'{file}: rosbag2 record'), hashes
    except MetadataError as exc:
        raise BagError(str(exc)) from None


def _aggregate(infos: list[BagInfo], storage: str) -> BagInfo:
    """The bag's metadata from its files', added up as Jazzy's reindexer adds them up."""
    topics: dict[str, TopicInfo] = {}
    for info in infos:
        for topic in info.topics:
            known = topics.get(topic.name)
            if known is None:
                topics[topic.name] = replace(topic)
                continue
            known.message_count += topic.message_count
            known.offered_qos = topic.offered_qos or known.offered_qos
            known.serialization_format = topic.serialization_format or known.serialization_format
            known.type = topic.type or known.type
    filled = [i for i in infos if i.message_count]
    start = min((i.start_ns for i in filled), default=0)
    latest = max(infos, key=lambda i: i.start_ns)
    return BagInfo(
        files=[i.files[0] for i in infos], topics=[topics[n] for n in sorted(topics)],
        start_ns=start, end_ns=start + sum(i.duration_ns for i in infos),  # durations summed
        message_count=sum(i.message_count for i in infos), storage_identifier=storage,
        ros_distro=latest.ros_distro, custom_data=latest.custom_data,
        compression_mode=latest.compression_mode, compression_format=latest.compression_format,
        file_details=[d for i in infos for d in i.file_details])
