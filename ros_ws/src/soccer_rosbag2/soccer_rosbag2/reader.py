"""Reading rosbag2 MCAP bags: ours, and those real ROS 2 writes.

A bag is a directory with metadata.yaml and its MCAP files, a directory without metadata.yaml
(a recording that was killed: its MCAP files are read as they are), or a single ``.mcap`` file.
Chunks may be uncompressed, zstd or lz4; messages compressed one by one by rosbag2
(``compression_mode: message``, zstd) are decompressed. A file that ends early (no summary, a
cut chunk) is read up to its last complete record and the bag is marked ``recovered``.
Anything that is not a rosbag2 MCAP bag gives a ``BagError`` that says what and where;
messages that cannot be decoded (an unknown serialization format, message encoding or schema
encoding) name their topic when they are read, while the summary (``info``) still reads.
"""

from __future__ import annotations

import struct
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

import zstandard
from mcap.exceptions import McapError
from mcap.reader import NonSeekingReader, make_reader
from mcap.records import Channel, Message, Schema
from zstandard import ZstdError

from soccer_rosbag2.metadata import BagInfo, MetadataError, TopicInfo, parse_metadata

SCHEMA_ENCODINGS = ('ros2msg', 'ros2idl', '')
"""'' is what rosbag2 writes when it found no definition for a type (the CDR still plays)."""
MCAP_MAGIC = b'\x89MCAP0\r\n'
"""The first (and last) eight bytes of every MCAP file."""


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
        self.recovered = False
        """True when a file ended early and was read up to its last complete record."""
        if self.has_metadata:
            where = str(self.path / 'metadata.yaml')
            try:
                self.metadata: BagInfo | None = parse_metadata(
                    (self.path / 'metadata.yaml').read_text(), where)
            except (MetadataError, OSError, UnicodeDecodeError) as exc:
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

    def messages(self, topics: Iterable[str] | None = None) -> Iterator[BagMessage]:
        """Every message (of the given topics), file after file, in each file's time order."""
        wanted = None if topics is None else set(topics)
        if self.metadata is not None:
            self._check_formats(t for t in self.metadata.topics
                                if wanted is None or t.name in wanted)
        for file in self.files:
            yield from self._file_messages(file, wanted)

    def _file_messages(self, file: Path, wanted: set[str] | None) -> Iterator[BagMessage]:
        with file.open('rb') as stream:
            head = stream.read(len(MCAP_MAGIC))
            if head != MCAP_MAGIC:
                if MCAP_MAGIC.startswith(head):  # cut off before its first record
                    self.recovered = True
                    return
                raise BagError(f'{file}: not an MCAP file (it does not start with the MCAP '
                               'magic bytes)')
            stream.seek(0)
            try:
                summary = make_reader(stream).get_summary()
            except (McapError, EOFError, ValueError, OSError, struct.error):
                summary = None  # no footer: the file was cut off
            stream.seek(0)
            if summary is not None:
                try:
                    records = make_reader(stream).iter_messages(log_time_order=True)
                    yield from self._decode(file, records, wanted)
                except (McapError, EOFError, ValueError, OSError, struct.error,
                        ZstdError) as exc:
                    if isinstance(exc, BagError):
                        raise
                    raise BagError(f'{file}: damaged: {exc}') from None
                return
            try:  # no summary: stream the records from the start
                records = NonSeekingReader(stream).iter_messages(log_time_order=False)
                yield from self._decode(file, records, wanted)
            except BagError:
                raise
            except (McapError, EOFError, ValueError, OSError, struct.error, ZstdError):
                self.recovered = True  # the cut: everything before it has been read

    def _decode(self, file: Path, records: Iterator[tuple[Schema | None, Channel, Message]],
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
        """The bag's summary: from metadata.yaml, or counted from the files when it has none."""
        if self.metadata is not None and not self.recovered:
            return self.metadata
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


def _split_index(path: Path) -> tuple[str, int]:
    """Sort key of a bag's files: ``name_2.mcap`` before ``name_10.mcap``."""
    stem, _, index = path.stem.rpartition('_')
    return (stem, int(index)) if index.isdigit() else (path.stem, -1)
