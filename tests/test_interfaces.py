"""The interfaces are the project's public contract: complete, documented, and round-tripping."""

from __future__ import annotations

import math
import re
from collections import Counter
from pathlib import Path

import pytest
from rclpy.serialization import deserialize_message, serialize_message

from learner_node.driver import EpisodeSummary as EpisodeSummaryData
from learner_node.msgconv import summary_from_msg, summary_to_msg
from learner_node.skills import SKILL_NAMES
from soccer_interfaces.msg import (
    Command,
    EpisodeSummary,
    LearnerStatus,
    WorldModel,
    WorldState,
)
from soccer_interfaces.srv import ResetEpisode, SaveCheckpoint
from worldmodel_node.model import EpisodeEnd, Opponent, OpponentRole
from worldmodel_node.model import WorldModel as WorldModelData
from worldmodel_node.msgconv import (
    seconds_to_time,
    time_to_seconds,
    world_model_from_msg,
    world_model_to_msg,
)

MSG_DIR = Path(__file__).resolve().parent.parent / 'ros_ws/src/soccer_interfaces/msg'
UNIT = re.compile(r'metres|radians|seconds|per second')


@pytest.mark.parametrize('name', ['WorldModel', 'WorldState', 'Command', 'Opponent'])
def test_every_physical_field_states_its_unit(name: str) -> None:
    """Each float64 field of the motion messages says its unit in its own comment."""
    missing = []
    for line in (MSG_DIR / f'{name}.msg').read_text().splitlines():
        match = re.match(r'\s*float64\s+(\w+)\s*(#.*)?$', line)
        if match and not (match.group(2) and UNIT.search(match.group(2))):
            missing.append(match.group(1))
    assert missing == []


def test_world_model_carries_the_contract() -> None:
    fields = WorldModel.get_fields_and_field_types()
    for name in ('source', 'cycle', 'episode', 'last_episode_end', 'stalled', 'ball_in_fingers',
                 'ball_visible', 'opponents', 'goals_for', 'goals_against', 'kick_ready'):
        assert name in fields
    assert fields['opponents'] == 'sequence<soccer_interfaces/Opponent>'
    assert [e.value for e in EpisodeEnd] == [
        WorldModel.END_NONE, WorldModel.END_GOAL_FOR, WorldModel.END_GOAL_AGAINST,
        WorldModel.END_TIMEOUT, WorldModel.END_RESET]


def test_event_constants_are_distinct_bits() -> None:
    bits = [getattr(WorldState, n) for n in dir(WorldState) if n.startswith('EVENT_')
            and n != 'EVENT_NONE']
    assert len(bits) >= 5
    assert all(b & (b - 1) == 0 and b > 0 for b in bits)
    assert len(set(bits)) == len(bits)


def test_services_have_documented_defaults() -> None:
    assert ResetEpisode.Request().seed == -1
    assert ResetEpisode.Request().scenario == ''
    assert SaveCheckpoint.Request().path == ''
    assert 'episode' in SaveCheckpoint.Response.get_fields_and_field_types()


@pytest.mark.parametrize('msg_type',
                         [WorldModel, WorldState, Command, LearnerStatus, EpisodeSummary])
def test_messages_round_trip_through_cdr(msg_type: type) -> None:
    msg = msg_type()
    msg.header.frame_id = 'field'
    if hasattr(msg, 'cycle'):
        msg.cycle = 2**40 + 7
    assert deserialize_message(serialize_message(msg), msg_type) == msg


def test_world_model_dataclass_round_trips_exactly() -> None:
    model = WorldModelData(
        stamp=12.3, source='sim/learner', cycle=123, episode=4,
        last_episode_end=EpisodeEnd.GOAL_FOR, x=-1.25, y=0.5, theta=math.pi, v=0.3,
        omega=-1.1, stalled=True, ball_in_fingers=True, kick_ready=True, ball_visible=True,
        ball_x=1.0 / 3.0, ball_y=-2.0, ball_vx=0.1, ball_vy=0.2,
        opponents=[Opponent(id=3, role=OpponentRole.GOALKEEPER, x=4.0, y=0.1, theta=-3.0,
                            vx=0.0, vy=0.0)],
        goals_for=2, goals_against=1)
    wire = serialize_message(world_model_to_msg(model))
    back = world_model_from_msg(deserialize_message(wire, WorldModel))
    assert back.stamp == pytest.approx(model.stamp, abs=1e-9)
    back.stamp = model.stamp
    assert back == model


def test_unknown_enum_value_from_outside_is_a_clear_error() -> None:
    msg = WorldModel(last_episode_end=9)
    with pytest.raises(ValueError, match='9'):
        world_model_from_msg(msg)


@pytest.mark.parametrize('seconds', [0.0, 0.1, 1.999999999, 1e6 + 0.5])
def test_time_conversion(seconds: float) -> None:
    stamp = seconds_to_time(seconds)
    assert 0 <= stamp.nanosec < 1_000_000_000
    assert time_to_seconds(stamp) == pytest.approx(seconds, abs=1e-9)


def test_episode_summaries_cross_as_messages() -> None:
    summary = EpisodeSummaryData(7, -42.5, 120, 'GOAL_FOR', 1, 0,
                                 Counter({'approachBall': 2, 'shootGoal': 1}))
    ending = WorldState(source='sim/learner', cycle=999)
    message = summary_to_msg(summary, ending)
    assert message.source == 'sim/learner' and list(message.skill_names) == list(SKILL_NAMES)
    back = summary_from_msg(deserialize_message(serialize_message(message), EpisodeSummary))
    assert back == EpisodeSummaryData(7, -42.5, 120, 'GOAL_FOR', 1, 0, Counter(
        {name: summary.skill_use[name] for name in SKILL_NAMES}))
    message.skill_executions = [1, 2]
    with pytest.raises(ValueError, match='7 skill names but 2'):
        summary_from_msg(message)
