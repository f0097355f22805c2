"""Reading rosbag2 bags, MCAP and sqlite3: ours, and those real ROS 2 writes.

A bag is a directory with metadata.yaml and its storage files, a directory without
metadata.yaml (a recording that was killed: its files are read as they are), or a single
``.mcap`` or ``.db3`` file. Messages compressed one by one by rosbag2 (compression mode
``message``, zstd) are decompressed; file-compressed bags are refused.

Intact files are read with rosbags (both storages; MCAP chunks uncompressed, zstd or lz4, in
log-time order), whose reader trusts the file's summary, so each MCAP file is checked first
(``damage``: its footer, summary and chunk CRCs, no reading message by message). A damaged or
cut-off MCAP file, which rosbags refuses, is read record by record past the damage by this
package's own scan (``damage.salvage``, in file order), with what was recovered and lost kept in
``damage`` and the bag marked ``recovered``. rosbags 0.11 also refuses MCAP schemas of an
encoding it does not know, such as the ``unknown`` Jazzy writes for a service whose fields are
all primitive: such a file is read with the mcap library. metadata.yaml is read by
``metadata`` (any version, with errors that say where).

A bag of which nothing at all can be read, or anything that is not a rosbag2 bag, gives a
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
from rosbags.rosbag2 import Reader as RosbagsReader
from rosbags.rosbag2.errors import ReaderError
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

SCHEMA_ENCODINGS = ('ros2msg', 'ros2idl', '', 'unknown')
"""'' is what rosbag2 writes when it found no definition for a type, 'unknown' what Jazzy writes
for a service without message-typed fields (the CDR still plays)."""
SUFFIXES = {'mcap': '.mcap', 'sqlite3': '.db3'}
"""Storage identifier -> the suffix of its files."""


class BagError(ValueError):
    """A bag that cannot be read, with what is wrong and where."""


@dataclass(frozen=True)
class BagMessage:
    """One recorded message: its topic, type, CDR bytes and log time (ns since the epoch)."""

    topic: str
    type: str
    data: bytes
    log_time: int
    """When the recorder received it."""


class BagReader:
    """The messages and the summary of one bag."""

    def __init__(self, path: str | Path, storage_id: str = '') -> None:
        self.path = Path(path)
        if not self.path.exists():
            raise BagError(f'{self.path}: no such bag (directory, .mcap or .db3 file)')
        self.directory = self.path if self.path.is_dir() else self.path.parent
        self.has_metadata = self.path.is_dir() and (self.path / 'metadata.yaml').is_file()
        self._checks: dict[Path, FileCheck] = {}
        self.metadata: BagInfo | None = None
        if self.has_metadata:
            try:
                self.metadata = read_metadata(self.path / 'metadata.yaml')
            except MetadataError as exc:
                raise BagError(str(exc)) from None
        self.storage = self._storage(storage_id)
        if self.metadata is not None:
            self.files = [self.directory / f for f in self.metadata.files]
        elif self.path.is_file():
            self.files = [self.path]
        else:
            self.files = sorted(self.path.glob(f'*{SUFFIXES[self.storage]}'), key=_split_index)
            if not self.files:
                raise BagError(f'{self.path}: no metadata.yaml and no '
                               f'{SUFFIXES[self.storage]} file')
        self._decompressor = None
        if self.metadata is not None and self.metadata.compression_mode.lower() not in (
                '', 'none'):
            mode, kind = self.metadata.compression_mode, self.metadata.compression_format
            if mode.lower() != 'message' or kind != 'zstd':
                raise BagError(f'{self.path}: compression {mode}/{kind}: only uncompressed, '
                               'zstd-chunked and zstd per-message bags are read')
            self._decompressor = zstandard.ZstdDecompressor()
        for file in self.files:
            if not file.is_file():
                raise BagError(f'{file}: listed in metadata.yaml but missing')
            if file.suffix != SUFFIXES[self.storage]:
                raise BagError(f'{file}: not an {SUFFIXES[self.storage]} file of a '
                               f'{self.storage} bag (file-compressed bags are not read)')

    def _storage(self, given: str) -> str:
        """The bag's storage: metadata.yaml's, the one given, or guessed from the files."""
        where = self.path / 'metadata.yaml'
        if self.metadata is not None and self.metadata.storage_identifier:
            storage = self.metadata.storage_identifier
        elif given:
            storage = given
        elif self.path.is_file():
            storage = next((s for s, x in SUFFIXES.items() if x == self.path.suffix), 'mcap')
        else:
            storage = 'sqlite3' if not any(self.path.glob('*.mcap')) and any(
                self.path.glob('*.db3')) else 'mcap'
        if storage not in SUFFIXES:
            raise BagError(f'{where if self.has_metadata else self.path}: storage '
                           f'{storage!r}; only {" and ".join(SUFFIXES)} bags can be read')
        return storage

    @staticmethod
    def _check_formats(topics: Iterable[TopicInfo]) -> None:
        for topic in topics:
            if topic.serialization_format != 'cdr':
                raise BagError(f'topic {topic.name}: serialization format '
                               f'{topic.serialization_format!r} is not cdr (the bag was '
                               'written by another middleware); it cannot be decoded')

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
            if self.storage == 'mcap' and not self._check(file).intact:
                yield from self._mcap_messages(file, wanted, salvaged=True)
            else:
                yield from self._intact(file, wanted)
        self._require_something_read()

    def _check(self, file: Path) -> FileCheck:
        """An MCAP file's check, done once: BagError when it is not an MCAP file at all."""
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

    def _intact(self, file: Path, wanted: set[str] | None) -> Iterator[BagMessage]:
        """An intact file's messages in log-time order, read with rosbags."""
        try:
            reader = RosbagsReader(file)
            reader.open()
        except KeyError:  # a schema encoding rosbags does not know: the mcap library reads it
            yield from self._mcap_messages(file, wanted)
            return
        except (ReaderError, *READ_ERRORS) as exc:
            raise BagError(f'{file}: cannot be read: {exc}') from None
        try:
            connections = [c for c in reader.connections if wanted is None or c.topic in wanted]
            for connection in connections:
                self._check_topic(file, connection.topic, connection.ext.serialization_format,
                                  connection.msgtype)
            if connections:
                for connection, log_time, data in reader.messages(connections):
                    yield BagMessage(connection.topic, connection.msgtype,
                                     self._decompressed(file, connection.topic, data), log_time)
        except BagError:
            raise
        except (ReaderError, *READ_ERRORS) as exc:
            raise BagError(f'{file}: damaged: {exc}') from None
        finally:
            reader.close()

    def _mcap_messages(self, file: Path, wanted: set[str] | None,
                       salvaged: bool = False) -> Iterator[BagMessage]:
        """An MCAP file's messages, read with the mcap library in log-time order.

        ``salvaged``: a damaged file, read record by record past the damage, in file order.
        """
        with file.open('rb') as stream:
            try:
                records = (salvage(stream, self._check(file)) if salvaged
                           else make_reader(stream).iter_messages(log_time_order=True))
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

    @staticmethod
    def _check_topic(file: Path, topic: str, encoding: str, type_name: str,
                     schema_encoding: str = '') -> None:
        """BagError unless a topic's messages are rosbag2 CDR of a named type."""
        if encoding != 'cdr':
            raise BagError(f'{file}: topic {topic}: message encoding {encoding!r} is not cdr; '
                           'it cannot be decoded')
        if not type_name or type_name == '__schemaless__':
            raise BagError(f'{file}: topic {topic}: no schema names its message type')
        if schema_encoding not in SCHEMA_ENCODINGS:
            raise BagError(f'{file}: topic {topic}: schema encoding {schema_encoding!r} is '
                           f'not one of {", ".join(repr(e) for e in SCHEMA_ENCODINGS)}')

    def _decompressed(self, file: Path, topic: str, data: bytes) -> bytes:
        """A message's CDR bytes, decompressed when the bag compresses messages."""
        if self._decompressor is None:
            return data
        try:
            return self._decompressor.decompress(data)
        except ZstdError as exc:
            raise BagError(f'{file}: topic {topic}: a message does not decompress: '
                           f'{exc}') from None

    def _decode(self, file: Path, records: Iterator[FoundMessage],
                wanted: set[str] | None) -> Iterator[BagMessage]:
        """Messages of the mcap library's (or the scan's) records, each channel checked once."""
        checked: set[int] = set()
        for schema, channel, message in records:
            if wanted is not None and channel.topic not in wanted:
                continue
            type_name = schema.name if schema is not None else ''
            if channel.id not in checked:
                self._check_topic(file, channel.topic, channel.message_encoding, type_name,
                                  schema.encoding if schema is not None else '')
                checked.add(channel.id)
            yield BagMessage(channel.topic, type_name,
                             self._decompressed(file, channel.topic, message.data),
                             message.log_time)

    def info(self) -> BagInfo:
        """The bag's summary: metadata.yaml's when every file is intact, else counted.

        Counted from what can be read of the files; a bag with metadata.yaml keeps its topics'
        types and QoS, with the counts and times of what was read.
        """
        if self.metadata is not None and (self.storage != 'mcap' or all(
                self._check(f).intact for f in self.files)):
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
                       start_ns=start, end_ns=end, message_count=count, ros_distro='',
                       storage_identifier=self.storage)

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
