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

from robot_bridge.host_clock import HostClock
from robot_bridge.link import RobotLink
from robot_bridge.protocol import (
    HEADER,
    KIND_COMMAND,
    KIND_WORLD_MODEL,
    MAX_GAP,
    MAX_OPPONENTS,
    REASONS,
    RESYNC,
    ProtocolError,
    RobotCommand,
    SequenceFilter,
    decode,
    encode_command,
    encode_world_model,
)
from worldmodel_node import bounds
from worldmodel_node import processing as wm
from worldmodel_node.model import EpisodeEnd, Opponent, OpponentRole, WorldModel

finite = st.floats(allow_nan=False, allow_infinity=False, width=64)
# Values within the world-model bounds (worldmodel_node.bounds): what the decoder lets through.
along, across = st.floats(-4.8, 4.8), st.floats(-2.8, 2.8)  # the field and its 0.3 m margin
heading = st.floats(-math.pi, math.pi)
speed = st.floats(-bounds.MAX_SPEED, bounds.MAX_SPEED)
velocity = st.floats(-bounds.MAX_SPEED / 1.5, bounds.MAX_SPEED / 1.5)  # a component of one
opponents = st.builds(Opponent, id=st.integers(0, 255), role=st.sampled_from(OpponentRole),
                      x=along, y=across, theta=heading, vx=velocity, vy=velocity)
models = st.builds(
    WorldModel, stamp=st.floats(0.0, 2.0**31, exclude_max=True),
    cycle=st.integers(0, 2**64 - 1), episode=st.integers(0, 2**32 - 1),
    last_episode_end=st.sampled_from(EpisodeEnd), x=along, y=across, theta=heading, v=speed,
    omega=st.floats(-bounds.MAX_OMEGA, bounds.MAX_OMEGA), stalled=st.booleans(),
    ball_in_fingers=st.booleans(), kick_ready=st.booleans(), ball_visible=st.booleans(),
    ball_x=along, ball_y=across, ball_vx=velocity, ball_vy=velocity,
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
    far = bytearray(payload)
    struct.pack_into('<d', far, 28, 1e308)  # x: finite, and nowhere near the field
    cases['out_of_field'] = _reframe(good, bytes(far))
    spinning = bytearray(payload)
    struct.pack_into('<d', spinning, 60, -1e308)  # omega
    cases['bad_value_omega'] = _reframe(good, bytes(spinning))
    for reason, data in cases.items():
        with pytest.raises(ProtocolError) as caught:
            decode(data, KIND_WORLD_MODEL)
        expected = reason.removesuffix('_end').removesuffix('_omega')
        assert caught.value.reason == expected, (reason, caught.value)
    with pytest.raises(ProtocolError, match='kind'):  # a command where a model is expected
        decode(encode_command(RobotCommand(1, 0.0, 0.0, False), 1), KIND_WORLD_MODEL)


def test_the_decoder_validates_a_world_model_as_the_world_model_node_does() -> None:
    """One validation: what it can refuse for is a reason the link counts."""
    assert {wm.NON_FINITE, wm.OUT_OF_FIELD, wm.BAD_VALUE} <= set(REASONS)
    assert MAX_OPPONENTS == bounds.MAX_OPPONENTS
    for data in (encode_world_model(WorldModel(theta=3.2), 1),
                 encode_world_model(WorldModel(opponents=[Opponent(theta=-1e308)]), 1),
                 encode_world_model(WorldModel(ball_visible=True, ball_vx=30.0), 1)):
        with pytest.raises(ProtocolError, match=r'theta|ball_v') as caught:
            decode(data, KIND_WORLD_MODEL)
        assert caught.value.reason == 'bad_value'


def test_sequence_numbers_must_rise_and_may_wrap() -> None:
    f = SequenceFilter()
    assert [f.check(n) for n in (10, 11, 11, 5, 14)] == [None, None, 'sequence', 'sequence',
                                                          None]
    assert f.lost == 2
    g = SequenceFilter()
    assert all(g.check(n) is None for n in (2**32 - 2, 2**32 - 1, 0, 1)) and g.lost == 0
    assert g.check(1 + MAX_GAP) is None and g.lost == MAX_GAP - 1  # a gap: datagrams lost


def test_a_jump_beyond_the_gap_is_refused_uncounted_until_datagrams_agree_with_it() -> None:
    """A robot restarted at once (no silence): its new numbers are taken on the RESYNC-th."""
    assert RESYNC <= 10  # picked up within 1 s at 10 Hz
    f = SequenceFilter()
    assert all(f.check(n) is None for n in range(5000, 5010))
    assert f.check(5009 + MAX_GAP + 1) == 'sequence_jump' and f.lost == 0
    assert f.check(5010) is None  # the sequence carries on, and the jump is forgotten
    # Numbers that follow on from each other (one of them lost), none of the old in between.
    restarted = [*range(1, RESYNC), RESYNC + 1, RESYNC + 2]
    assert [f.check(n) for n in restarted] == ['sequence_jump'] * (RESYNC - 1) + [None] * 2
    assert f.lost == 0  # a new sequence: the jump to it is no loss
    assert f.check(5011) == 'sequence_jump'  # the old sequence is the stranger now


def test_a_forged_sequence_jump_costs_no_genuine_datagram_and_no_loss() -> None:
    """Genuine 10 Hz datagrams, and a forged one every 0.5 s far from their numbers."""
    link = RobotLink(('127.0.0.1', 9), ('127.0.0.1', 0))
    forged_numbers = [
        lambda k: k + 2**30,  # far ahead, following on from the previous forged one
        lambda k: k + MAX_GAP + 1,  # just beyond the gap
        lambda k: k + 2**31 + 5,  # far behind, modulo 2^32
        lambda k: 7 + 2**30,  # the same datagram sent again and again
    ]
    try:
        got, forged = [], 0
        for k in range(1, 201):
            got.append(link.handle(encode_world_model(WorldModel(cycle=k), k), link.robot))
            if k % 5 == 0:
                number = forged_numbers[forged % len(forged_numbers)](k)
                got.append(link.handle(encode_world_model(WorldModel(cycle=10**6 + k), number),
                                       link.robot))
                forged += 1
        assert [m.cycle for m in got if m is not None] == list(range(1, 201))
        assert link.sequence.lost == 0  # the loss figure stays honest
        assert link.drops == Counter({'sequence_jump': forged}) and link.accepted == 200
    finally:
        link.close()


def test_an_absurd_value_is_refused_by_the_link_and_counted() -> None:
    link = RobotLink(('127.0.0.1', 9), ('127.0.0.1', 0))
    try:
        sent = [WorldModel(cycle=1), WorldModel(cycle=2, x=1e308),
                WorldModel(cycle=3, omega=1e308), WorldModel(cycle=4)]
        got = [link.handle(encode_world_model(m, i + 1), link.robot) for i, m in enumerate(sent)]
        assert [m.cycle for m in got if m is not None] == [1, 4]
        assert link.drops == Counter({'out_of_field': 1, 'bad_value': 1})
    finally:
        link.close()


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


def test_the_robots_stamps_go_on_the_host_clock_with_their_spacing_kept() -> None:
    host = iter([1_797_000_000.0, 1_797_000_500.0, 1_797_000_900.0])
    clock = HostClock(now=lambda: next(host))
    # One offset for the run: the robot's spacing kept, starting at the host's time.
    assert [clock.stamp(t) for t in (42.0, 42.1, 42.25)] == pytest.approx(
        [1_797_000_000.0, 1_797_000_000.1, 1_797_000_000.25], abs=1e-6)
    # The robot rebooted (its clock began again): a new offset, stamps still rising.
    assert clock.stamp(0.5) == 1_797_000_500.0
    assert clock.stamp(0.6) == pytest.approx(1_797_000_500.1, abs=1e-6)
    # A robot stamp too far ahead to shift into a message's stamp is put at the host's now.
    assert clock.stamp(bounds.MAX_STAMP - 1.0) == 1_797_000_900.0
