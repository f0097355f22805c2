"""Reading rosbag2 MCAP bags: ours, and those real ROS 2 writes.

A bag is a directory with metadata.yaml and its MCAP files, a directory without metadata.yaml
(a recording that was killed: its MCAP files are read as they are), or a single ``.mcap`` file.
Chunks may be uncompressed, zstd or lz4; messages compressed one by one by rosbag2
(``compression_mode: message``, zstd) are decompressed. Each file is checked first (``damage``:
its footer, summary and chunk CRCs, no reading message by message); an intact one is read by its
summary in log-time order, and one that is damaged or cut off is read record by record past the
damage, with what was recovered and lost kept in ``damage`` and the bag marked ``recovered``.
A bag of which nothing at all can be read, or anything that is not a rosbag2 MCAP bag, gives a
``BagError`` that says what and where; messages that cannot be decoded (an unknown
serialization format, message encoding or schema encoding) name their topic when they are
read, while the summary (``info``) still reads.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass, replace
from pathlib import Path

import zstandard
from mcap.reader import make_reader
from mcap.records import Channel, Schema
from zstandard import ZstdError

from soccer_rosbag2.damage import (
    MCAP_MAGIC,
    READ_ERRORS,
    Damage,
    FileCheck,
    FoundMessage,
    check_file,
    salvage,
)
from soccer_rosbag2.metadata import BagInfo, MetadataError, TopicInfo, read_metadata

SCHEMA_ENCODINGS = ('ros2msg', 'ros2idl', '')
"""'' is what rosbag2 writes when it found no definition for a type (the CDR still plays)."""


class BagError(ValueError):
    """A bag that cannot be read, with what is wrong and where."""


@dataclass(frozen=True)
class BagMessage:
    """One recorded message: its topic, type, CDR bytes and times (ns since the epoch)."""

    topic: str
    type: str
    data: bytes
    log_time: int
    """When the recorder received it."""
    publish_time: int
    """When the publisher sent it."""


class BagReader:
    """The messages and the summary of one bag."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        if not self.path.exists():
            raise BagError(f'{self.path}: no such bag (directory or .mcap file)')
        self.directory = self.path if self.path.is_dir() else self.path.parent
        self.has_metadata = self.path.is_dir() and (self.path / 'metadata.yaml').is_file()
        self._checks: dict[Path, FileCheck] = {}
        if self.has_metadata:
            where = self.path / 'metadata.yaml'
            try:
                self.metadata: BagInfo | None = read_metadata(where)
            except MetadataError as exc:
                raise BagError(str(exc)) from None
            if self.metadata.storage_identifier not in ('mcap', ''):
                raise BagError(f'{where}: storage {self.metadata.storage_identifier!r}; '
                               'only mcap bags can be read')
            self.files = [self.directory / f for f in self.metadata.files]
        else:
            self.metadata = None
            self.files = ([self.path] if self.path.is_file()
                          else sorted(self.path.glob('*.mcap'), key=_split_index))
            if not self.files:
                raise BagError(f'{self.path}: no metadata.yaml and no .mcap file')
        self._decompressor = None
        if self.metadata is not None and self.metadata.compression_mode:
            mode, kind = self.metadata.compression_mode, self.metadata.compression_format
            if mode.lower() != 'message' or kind != 'zstd':
                raise BagError(f'{self.path}: compression {mode}/{kind}: only uncompressed, '
                               'zstd-chunked and zstd per-message bags are read')
            self._decompressor = zstandard.ZstdDecompressor()
        for file in self.files:
            if not file.is_file():
                raise BagError(f'{file}: listed in metadata.yaml but missing')
            if file.suffix != '.mcap':
                raise BagError(f'{file}: not an .mcap file (file-compressed bags are not read)')

    @staticmethod
    def _check_formats(topics: Iterable[TopicInfo]) -> None:
        for topic in topics:
            if topic.serialization_format != 'cdr':
                raise BagError(f'topic {topic.name}: serialization format '
                               f'{topic.serialization_format!r} is not cdr (the bag was '
                               'written by another middleware); it cannot be decoded')

    def _check_channel(self, file: Path, schema: Schema | None, channel: Channel) -> str:
        """The channel's message type; BagError when it is not a rosbag2 CDR channel."""
        if channel.message_encoding != 'cdr':
            raise BagError(f'{file}: topic {channel.topic}: message encoding '
                           f'{channel.message_encoding!r} is not cdr; it cannot be decoded')
        if schema is None or not schema.name:
            raise BagError(f'{file}: topic {channel.topic}: no schema names its message type')
        if schema.encoding not in SCHEMA_ENCODINGS:
            raise BagError(f'{file}: topic {channel.topic}: schema encoding '
                           f'{schema.encoding!r} is not one of {", ".join(SCHEMA_ENCODINGS)}')
        return schema.name

    @property
    def damage(self) -> list[Damage]:
        """What is wrong with each damaged file checked or read so far."""
        return [c.damage for c in self._checks.values() if c.damage.problems]

    @property
    def recovered(self) -> bool:
        """True when a file was damaged or cut off and is read past (or up to) the damage."""
        return bool(self.damage)

    def messages(self, topics: Iterable[str] | None = None) -> Iterator[BagMessage]:
        """Every message (of the given topics), file after file, in each file's time order.

        A damaged file's messages come in file order, as far as they can be read.
        """
        wanted = None if topics is None else set(topics)
        if self.metadata is not None:
            self._check_formats(t for t in self.metadata.topics
                                if wanted is None or t.name in wanted)
        for file in self.files:
            yield from self._file_messages(file, wanted)
        self._require_something_read()

    def _check(self, file: Path) -> FileCheck:
        """The file's check, done once: BagError when it is not an MCAP file at all."""
        found = self._checks.get(file)
        if found is not None:
            return found
        with file.open('rb') as stream:
            head = stream.read(len(MCAP_MAGIC))
            if not MCAP_MAGIC.startswith(head):  # a shorter head is a file cut off early
                raise BagError(f'{file}: not an MCAP file (it does not start with the MCAP '
                               'magic bytes)')
            found = check_file(file, stream)
        if found.damage.promised is None and self.metadata is not None and len(self.files) == 1:
            found.damage.promised = self.metadata.message_count
        self._checks[file] = found
        return found

    def _file_messages(self, file: Path, wanted: set[str] | None) -> Iterator[BagMessage]:
        """One file's messages: by its summary when intact, else salvaged record by record."""
        found = self._check(file)
        with file.open('rb') as stream:
            try:
                records: Iterator[FoundMessage] = (
                    make_reader(stream).iter_messages(log_time_order=True) if found.intact
                    else salvage(stream, found))
                yield from self._decode(file, records, wanted)
            except BagError:
                raise
            except READ_ERRORS as exc:
                raise BagError(f'{file}: damaged: {exc}') from None

    def _require_something_read(self) -> None:
        """BagError when the bag has damage and not one message could be read from it."""
        damage = self.damage
        readable = sum((c.damage.promised or 0) if c.intact else c.damage.recovered
                       for c in self._checks.values())
        if damage and not readable:
            raise BagError('nothing can be read from the bag: ' + '; '.join(
                f'damaged: {d.describe()}' for d in damage))

    def _decode(self, file: Path, records: Iterator[FoundMessage],
                wanted: set[str] | None) -> Iterator[BagMessage]:
        types: dict[int, str] = {}
        for schema, channel, message in records:
            if wanted is not None and channel.topic not in wanted:
                continue
            kind = types.get(channel.id)
            if kind is None:
                kind = types[channel.id] = self._check_channel(file, schema, channel)
            data = message.data
            if self._decompressor is not None:
                try:
                    data = self._decompressor.decompress(data)
                except ZstdError as exc:
                    raise BagError(f'{file}: topic {channel.topic}: a message does not '
                                   f'decompress: {exc}') from None
            yield BagMessage(channel.topic, kind, data, message.log_time, message.publish_time)

    def info(self) -> BagInfo:
        """The bag's summary: metadata.yaml's when every file is intact, else counted.

        Counted from what can be read of the files; a bag with metadata.yaml keeps its topics'
        types and QoS, with the counts and times of what was read.
        """
        if self.metadata is not None and all(self._check(f).intact for f in self.files):
            return self.metadata
        counted = self._count()
        return counted if self.metadata is None else _with_counts(self.metadata, counted)

    def _count(self) -> BagInfo:
        """The bag's summary, counted from its messages."""
        topics: dict[str, TopicInfo] = {}
        start = end = count = 0
        for message in self.messages():
            topic = topics.get(message.topic)
            if topic is None:
                topic = topics[message.topic] = TopicInfo(message.topic, message.type)
            topic.message_count += 1
            start = message.log_time if not count else min(start, message.log_time)
            end = max(end, message.log_time)
            count += 1
        return BagInfo(files=[f.name for f in self.files], topics=list(topics.values()),
                       start_ns=start, end_ns=end, message_count=count, ros_distro='')

    def size(self) -> int:
        """Bytes of the bag's storage files (what the real tool calls the bag size)."""
        return sum(f.stat().st_size for f in self.files)


def _with_counts(metadata: BagInfo, counted: BagInfo) -> BagInfo:
    """metadata.yaml's summary with the counts and times of what was actually read."""
    counts = {t.name: t.message_count for t in counted.topics}
    known = {t.name for t in metadata.topics}
    topics = [replace(t, message_count=counts.get(t.name, 0)) for t in metadata.topics]
    topics += [t for t in counted.topics if t.name not in known]
    return replace(metadata, topics=topics, start_ns=counted.start_ns, end_ns=counted.end_ns,
                   message_count=counted.message_count)


def _split_index(path: Path) -> tuple[str, int]:
    """Sort key of a bag's files: ``name_2.mcap`` before ``name_10.mcap``."""
    stem, _, index = path.stem.rpartition('_')
    return (stem, int(index)) if index.isdigit() else (path.stem, -1)
