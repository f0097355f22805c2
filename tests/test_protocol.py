"""The robot link protocol: exact round trips, and nothing malformed gets through."""

from __future__ import annotations

import math
import socket
import struct
import time
import zlib
from collections import Counter

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robot_bridge.link import RobotLink
from robot_bridge.protocol import (
    HEADER,
    KIND_COMMAND,
    KIND_WORLD_MODEL,
    MAX_OPPONENTS,
    REASONS,
    ProtocolError,
    RobotCommand,
    SequenceFilter,
    decode,
    encode_command,
    encode_world_model,
)
from worldmodel_node.model import EpisodeEnd, Opponent, OpponentRole, WorldModel

finite = st.floats(allow_nan=False, allow_infinity=False, width=64)
opponents = st.builds(Opponent, id=st.integers(0, 255), role=st.sampled_from(OpponentRole),
                      x=finite, y=finite, theta=finite, vx=finite, vy=finite)
models = st.builds(
    WorldModel, stamp=st.floats(0.0, 2.0**31, exclude_max=True),
    cycle=st.integers(0, 2**64 - 1), episode=st.integers(0, 2**32 - 1),
    last_episode_end=st.sampled_from(EpisodeEnd), x=finite, y=finite, theta=finite, v=finite,
    omega=finite, stalled=st.booleans(), ball_in_fingers=st.booleans(), kick_ready=st.booleans(),
    ball_visible=st.booleans(), ball_x=finite, ball_y=finite, ball_vx=finite, ball_vy=finite,
    opponents=st.lists(opponents, max_size=MAX_OPPONENTS), goals_for=st.integers(0, 65535),
    goals_against=st.integers(0, 65535))
commands = st.builds(RobotCommand, cycle=st.integers(0, 2**64 - 1), v=finite, omega=finite,
                     kick=st.booleans(), safety_stop=st.booleans())


@settings(max_examples=300, deadline=None)
@given(model=models, sequence=st.integers(0, 2**32 - 1), sent=st.integers(0, 2**64 - 1))
def test_world_models_round_trip_exactly(model: WorldModel, sequence: int, sent: int) -> None:
    datagram = decode(encode_world_model(model, sequence, sent))
    assert (datagram.kind, datagram.sequence, datagram.sent_ns) == (KIND_WORLD_MODEL, sequence,
                                                                    sent)
    assert datagram.content == model


@settings(max_examples=300, deadline=None)
@given(command=commands, sequence=st.integers(0, 2**32 - 1))
def test_commands_round_trip_exactly(command: RobotCommand, sequence: int) -> None:
    datagram = decode(encode_command(command, sequence))
    assert datagram.kind == KIND_COMMAND and datagram.content == command


def test_the_documented_layout() -> None:
    """Offsets of PROTOCOL.md: sizes, magic, where the CRC sits, a known CRC value."""
    data = encode_world_model(WorldModel(cycle=7, x=1.5, ball_visible=True), 3, 99)
    assert len(data) == 320 and data[:4] == b'SOCR'
    assert struct.unpack_from('<BBHIIQ', data, 4) == (1, 1, 0, 3, 292, 99)
    assert struct.unpack_from('<Q', data, 24 + 8)[0] == 7
    assert struct.unpack_from('<B', data, 24 + 21)[0] == 8  # ball visible: bit 3
    assert struct.unpack_from('<d', data, 24 + 28)[0] == 1.5
    assert struct.unpack_from('<I', data, 316)[0] == zlib.crc32(data[:316])
    assert zlib.crc32(b'123456789') == 0xCBF43926
    assert len(encode_command(RobotCommand(1, 0.0, 0.0, False), 1)) == 60
    with pytest.raises(ValueError, match='slots'):
        encode_world_model(WorldModel(opponents=[Opponent()] * 5), 1)


def _reframe(data: bytes, payload: bytes) -> bytes:
    """The same header around another payload, with a correct CRC (to reach deeper checks)."""
    head = bytearray(data[:HEADER.size])
    body = bytes(head) + payload
    return body + struct.pack('<I', zlib.crc32(body))


def test_each_kind_of_bad_datagram_is_refused_with_its_reason() -> None:
    good = encode_world_model(WorldModel(cycle=1), 1)
    payload = bytearray(good[HEADER.size:-4])
    cases = {
        'size': good[:20],
        'magic': b'XXXX' + good[4:],
        'version': good[:4] + b'\x02' + good[5:],
        'kind': good[:5] + b'\x07' + good[6:],
        'length': good + b'\x00',
        'crc': good[:-1] + bytes([good[-1] ^ 1]),
    }
    nan = bytearray(payload)
    struct.pack_into('<d', nan, 28, math.nan)
    cases['non_finite'] = _reframe(good, bytes(nan))
    bad_end = bytearray(payload)
    bad_end[20] = 9
    cases['bad_value_end'] = _reframe(good, bytes(bad_end))
    future = bytearray(payload)
    struct.pack_into('<d', future, 0, 2.0**31)  # a stamp no ROS time can carry
    cases['bad_value'] = _reframe(good, bytes(future))
    for reason, data in cases.items():
        with pytest.raises(ProtocolError) as caught:
            decode(data, KIND_WORLD_MODEL)
        assert caught.value.reason == reason.removesuffix('_end'), (reason, caught.value)
    with pytest.raises(ProtocolError, match='kind'):  # a command where a model is expected
        decode(encode_command(RobotCommand(1, 0.0, 0.0, False), 1), KIND_WORLD_MODEL)


def test_sequence_numbers_must_rise_and_may_wrap() -> None:
    f = SequenceFilter()
    assert f.accept(10) and f.accept(11) and not f.accept(11) and not f.accept(5)
    assert f.accept(14) and f.lost == 2
    assert not f.accept(14 + 2**31)  # more than half the space ahead counts as behind
    g = SequenceFilter()
    assert g.accept(2**32 - 2) and g.accept(2**32 - 1) and g.accept(0) and g.accept(1)
    assert g.lost == 0


def _mutations(rng: np.random.Generator, good: list[bytes], count: int) -> list[bytes]:
    """Random bytes and mutated valid datagrams: flips, cuts, extensions, splices."""
    out = []
    for i in range(count):
        base = bytearray(good[i % len(good)])
        kind = i % 5
        if kind == 0:
            out.append(rng.bytes(int(rng.integers(0, 400))))
        elif kind == 1:
            for bit in rng.choice(len(base) * 8, size=int(rng.integers(1, 4)), replace=False):
                base[bit // 8] ^= 1 << (bit % 8)
            out.append(bytes(base))
        elif kind == 2:
            out.append(bytes(base[:int(rng.integers(0, len(base)))]))
        elif kind == 3:
            out.append(bytes(base) + rng.bytes(int(rng.integers(1, 16))))
        else:  # a valid frame around a random payload: passes the CRC, fails deeper down
            payload = bytearray(base[HEADER.size:-4])
            payload[int(rng.integers(0, len(payload)))] = int(rng.integers(0, 256))
            struct.pack_into('<d', payload, 28 + 8 * int(rng.integers(0, 9)),
                             float(rng.choice([math.nan, math.inf, -math.inf])))
            out.append(_reframe(bytes(base), bytes(payload)))
    return out


def test_the_decoder_refuses_100000_random_and_mutated_datagrams() -> None:
    rng = np.random.default_rng(0)
    good = [encode_world_model(WorldModel(cycle=i, x=0.1 * i, opponents=[Opponent(1)]), i)
            for i in range(50)]
    reasons: Counter = Counter()
    for data in _mutations(rng, good, 100_000):
        try:
            decode(data, KIND_WORLD_MODEL)
        except ProtocolError as exc:
            assert exc.reason in REASONS
            reasons[exc.reason] += 1
        else:
            reasons['accepted'] += 1
    # A flipped bit can turn a valid datagram into another valid one only with a CRC
    # collision; at this count none is expected.
    assert reasons['accepted'] == 0
    assert {'size', 'magic', 'crc', 'length', 'non_finite'} <= set(reasons)


def test_the_link_drops_strangers_and_counts_every_reason() -> None:
    robot = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    robot.bind(('127.0.0.1', 0))
    stranger = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    stranger.bind(('127.0.0.1', 0))
    link = RobotLink(robot.getsockname(), ('127.0.0.1', 0))
    try:
        target = ('127.0.0.1', link.port)
        stranger.sendto(encode_world_model(WorldModel(cycle=1), 1), target)
        robot.sendto(encode_world_model(WorldModel(cycle=2), 2), target)
        robot.sendto(encode_world_model(WorldModel(cycle=3), 2), target)  # duplicate
        robot.sendto(b'garbage', target)
        robot.sendto(encode_world_model(WorldModel(cycle=5), 5), target)  # 3 and 4 lost
        got = []
        for _ in range(20):
            got += link.receive(0.05)
            if link.received >= 5:
                break
        assert [m.cycle for m in got] == [2, 5]
        assert link.drops == Counter({'sender': 1, 'sequence': 1, 'size': 1})
        assert link.sequence.lost == 2
        link.send(RobotCommand(5, 0.3, 0.0, False))
        data, _ = robot.recvfrom(2048)
        assert decode(data, KIND_COMMAND).content == RobotCommand(5, 0.3, 0.0, False)
        assert len(link.answer_latencies) == 1
    finally:
        link.close()
        robot.close()
        stranger.close()


def test_a_restarted_robot_is_heard_again_after_a_silence() -> None:
    robot = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    robot.bind(('127.0.0.1', 0))
    link = RobotLink(robot.getsockname(), ('127.0.0.1', 0), restart_after=0.2)
    try:
        target = ('127.0.0.1', link.port)

        def send_and_take(cycle: int, sequence: int) -> list[int]:
            robot.sendto(encode_world_model(WorldModel(cycle=cycle), sequence), target)
            return [m.cycle for m in link.receive(0.5)]

        assert send_and_take(1, 5000) == [1]
        assert send_and_take(2, 1) == []  # looks like an old datagram: dropped
        time.sleep(0.3)  # the robot was away (restarting) longer than restart_after
        assert send_and_take(3, 1) == [3]
        assert send_and_take(4, 2) == [4]
    finally:
        link.close()
        robot.close()
