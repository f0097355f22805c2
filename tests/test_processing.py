"""The world-model node's logic: validation, source following, tracking, events, staleness."""

from __future__ import annotations

import math
import re
from dataclasses import replace

import numpy as np
import pytest

from sim_node.scenarios import SCENARIOS, reset
from sim_node.world import World
from soccer_interfaces.msg import WorldState
from worldmodel_node import bounds
from worldmodel_node import processing as p
from worldmodel_node.features import compute_features
from worldmodel_node.model import EpisodeEnd, Opponent, WorldModel


def model(**fields: object) -> WorldModel:
    base = {'stamp': 1.0, 'source': 'sim/a', 'cycle': 10, 'episode': 1, 'x': -1.0,
            'ball_visible': True, 'ball_x': 1.0, 'ball_y': 0.5}
    base.update(fields)
    return WorldModel(**base)


def test_event_bits_are_those_of_the_message() -> None:
    assert (p.EVENT_GOAL_FOR, p.EVENT_GOAL_AGAINST, p.EVENT_EPISODE_START,
            p.EVENT_SOURCE_CHANGED, p.EVENT_TIMEOUT, p.EVENT_STALE_END) == (
        WorldState.EVENT_GOAL_FOR, WorldState.EVENT_GOAL_AGAINST,
        WorldState.EVENT_EPISODE_START, WorldState.EVENT_SOURCE_CHANGED,
        WorldState.EVENT_TIMEOUT, WorldState.EVENT_STALE_END)


@pytest.mark.parametrize(('bad', 'reason'), [
    ({'x': math.nan}, p.NON_FINITE), ({'ball_vy': math.inf}, p.NON_FINITE),
    ({'opponents': [Opponent(x=math.nan)]}, p.NON_FINITE),
    ({'x': 7.0}, p.OUT_OF_FIELD), ({'ball_y': -4.0}, p.OUT_OF_FIELD),
    ({'opponents': [Opponent(x=0.0, y=9.0)]}, p.OUT_OF_FIELD),
    ({'v': 100.0}, p.BAD_VALUE), ({'stamp': -1.0}, p.BAD_VALUE),
    # Finite values whose sum overflows to infinity (a sum of them once decided finiteness).
    ({'x': 1e308, 'y': 1e308}, p.OUT_OF_FIELD),
    ({'opponents': [Opponent(x=1e308, vx=1e308)]}, p.OUT_OF_FIELD),
])
def test_bad_world_models_are_rejected_with_a_counted_reason(bad: dict, reason: str) -> None:
    proc = p.WorldModelProcessor()
    result = proc.process(model(**bad), now=0.0)
    assert isinstance(result, p.Rejected) and result.reason == reason
    assert proc.rejections == {reason: 1}
    assert isinstance(proc.process(model(), now=0.0), p.WorldStateData)


ABSURD = (math.nan, math.inf, -math.inf, 1e308, -1e308)
"""What every field of a world model is set to in turn: none of it may pass."""
FLOAT_FIELDS = ('stamp', 'x', 'y', 'theta', 'v', 'omega', 'ball_x', 'ball_y', 'ball_vx', 'ball_vy')
_COUNTER_BITS = {'cycle': 64, 'episode': 32, 'goals_for': 16, 'goals_against': 16}
_OPPONENT_FLOATS = ('x', 'y', 'theta', 'vx', 'vy')


def absurd_models() -> list[tuple[str, WorldModel]]:
    """(field, world model): a sound model with one field absurd, for every field in turn.

    Floats get NaN, +-inf and +-1e308; counters and enums those, a wrong-signed value and the
    first value beyond their message field; the second opponent's fields likewise.
    """
    def counter(bits: int) -> tuple[float, ...]:
        return (*ABSURD, -1, 2**bits)

    cases = [(name, {name: value}) for name in FLOAT_FIELDS for value in ABSURD]
    cases += [(name, {name: value}) for name, bits in _COUNTER_BITS.items()
              for value in counter(bits)]
    cases += [('last_episode_end', {'last_episode_end': value}) for value in counter(8)]
    cases += [(name, {name: value}) for name, value in (
        ('theta', math.pi + 1e-3), ('theta', -math.pi - 1e-3),
        ('omega', bounds.MAX_OMEGA + 0.1), ('v', -bounds.MAX_SPEED - 0.1))]
    seen = Opponent(id=3, x=2.0, y=1.0)
    for name in (*_OPPONENT_FLOATS, 'id', 'role'):
        values = ABSURD if name in _OPPONENT_FLOATS else counter(8)
        cases += [(f'opponents[1].{name}', {'opponents': [seen, replace(seen, **{name: v})]})
                  for v in values]
    cases.append(('opponents[1].theta', {'opponents': [seen, replace(seen, theta=4.0)]}))
    cases.append(('opponents', {'opponents': [seen] * (bounds.MAX_OPPONENTS + 1)}))
    return [(name, model(**{'opponents': [seen], **fields})) for name, fields in cases]


def names(field: str, detail: str) -> bool:
    """Whether ``detail`` names ``field`` itself (not ball_x for x, not opponents[1].x)."""
    return re.search(rf'(?<![\w.]){re.escape(field)}(?![\w\[])', detail) is not None


def test_every_field_has_a_bound_and_an_absurd_value_is_refused_naming_it() -> None:
    assert p.validate(model(opponents=[Opponent(id=3, x=2.0, y=1.0)]), p.ProcessingConfig()) \
        is None
    cases = absurd_models()
    covered = {name for name, _ in cases}
    flags = {'source', 'stalled', 'ball_in_fingers', 'kick_ready', 'ball_visible'}
    assert covered >= set(WorldModel.__dataclass_fields__) - flags  # nothing left out
    assert covered >= {f'opponents[1].{name}' for name in Opponent.__dataclass_fields__}
    for name, bad in cases:
        problem = p.validate(bad, p.ProcessingConfig())
        assert problem is not None, (name, bad)
        assert problem.reason in (p.NON_FINITE, p.OUT_OF_FIELD, p.BAD_VALUE), problem
        assert names(name, problem.detail), (name, problem)


def test_headings_are_refused_beyond_pi_and_never_wrapped() -> None:
    """+-pi and float32's pi (8.7e-8 rad beyond) pass unchanged; a hair more does not."""
    config = p.ProcessingConfig()
    float32_pi = float(np.float32(math.pi))
    for theta in (math.pi, -math.pi, float32_pi, -float32_pi):
        good = model(theta=theta, opponents=[Opponent(theta=theta)])
        assert p.validate(good, config) is None and good.theta == theta
    assert p.validate(model(theta=math.pi + 2 * bounds.ANGLE_TOLERANCE), config).reason == (
        p.BAD_VALUE)
    assert p.validate(model(omega=-bounds.MAX_OMEGA), config) is None


def test_every_simulated_world_model_keeps_the_bounds() -> None:
    """Random commands beyond the drive's limits, kicks and collisions in every scenario."""
    rng = np.random.default_rng(0)
    config = p.ProcessingConfig()
    for seed in range(2):
        world = World(seed=seed)
        for name in SCENARIOS:
            m = reset(world, name)
            for _ in range(60):
                assert p.validate(m, config) is None, (name, m)
                m = world.step(rng.uniform(-3, 3), rng.uniform(-10, 10), rng.random() < 0.2)
                if world.done is not None:
                    m = reset(world, name, world.done)


def test_an_unseen_ball_may_be_anywhere_and_a_goal_box_is_inside() -> None:
    proc = p.WorldModelProcessor()
    assert isinstance(proc.process(model(ball_visible=False, ball_x=99.0), 0.0), p.WorldStateData)
    assert isinstance(proc.process(model(stamp=1.1, ball_x=4.8, ball_y=0.0), 0.1),
                      p.WorldStateData)


def test_stamps_must_rise() -> None:
    proc = p.WorldModelProcessor()
    proc.process(model(stamp=2.0), 0.0)
    assert proc.process(model(stamp=2.0), 0.1).reason == p.STAMP_NOT_RISING
    assert proc.process(model(stamp=1.5), 0.1).reason == p.STAMP_NOT_RISING
    assert isinstance(proc.process(model(stamp=2.1), 0.1), p.WorldStateData)


def test_a_restarted_source_is_a_new_run_heard_at_once() -> None:
    proc = p.WorldModelProcessor()
    proc.process(model(stamp=53.2, episode=9, goals_for=3), 0.0)
    # Within the stale timeout earlier stamps are a clock going back, and refused.
    assert proc.process(model(stamp=16.3), 0.2).reason == p.STAMP_NOT_RISING
    # Silent past the timeout, the same world model sent again is still refused ...
    assert proc.process(model(stamp=53.2, episode=9, goals_for=3), 5.0).reason == (
        p.STAMP_NOT_RISING)
    # ... and the same source with earlier stamps is a restart of it.
    restarted = proc.process(model(stamp=0.1, episode=0), 6.0)
    assert isinstance(restarted, p.WorldStateData)
    assert restarted.events & p.EVENT_SOURCE_CHANGED and restarted.events & p.EVENT_EPISODE_START
    assert not restarted.events & (p.EVENT_GOAL_FOR | p.EVENT_GOAL_AGAINST)
    assert proc.restarts == 1
    assert proc.process(model(stamp=0.2, episode=0), 6.1).events == 0


def test_a_restarted_wall_clock_source_is_told_by_its_cycles() -> None:
    """Realtime stamps are wall time and keep rising over a restart; the cycles start again."""
    proc = p.WorldModelProcessor()
    wall = 1_797_000_000.0
    proc.process(model(stamp=wall, cycle=412, episode=3), 0.0)
    # Within the stale timeout a cycle going back is no restart ...
    assert proc.process(model(stamp=wall + 0.1, cycle=2, episode=3), 0.1).events == 0
    # ... after a silence the same run coming back counts on and is no restart either ...
    back = proc.process(model(stamp=wall + 5.0, cycle=420, episode=3), 5.0)
    assert not back.events & p.EVENT_SOURCE_CHANGED
    assert proc.restarts == 0
    # ... but one whose cycles began again is a new run.
    restarted = proc.process(model(stamp=wall + 9.0, cycle=1, episode=1), 9.0)
    assert restarted.events & p.EVENT_SOURCE_CHANGED and restarted.events & p.EVENT_EPISODE_START
    assert proc.restarts == 1


def test_one_absurd_stamp_locks_a_source_out_for_the_stale_timeout_only() -> None:
    proc = p.WorldModelProcessor()
    proc.process(model(stamp=10.0), 0.0)
    proc.process(model(stamp=2147483647.999), 0.1)
    refused = [proc.process(model(stamp=10.0 + k / 10), k / 10) for k in (2, 3)]
    assert all(r.reason == p.STAMP_NOT_RISING for r in refused)
    back = proc.process(model(stamp=10.5), 0.5)
    assert isinstance(back, p.WorldStateData) and back.events & p.EVENT_SOURCE_CHANGED


def test_auto_follows_the_first_live_source_and_never_mixes() -> None:
    proc = p.WorldModelProcessor()
    first = proc.process(model(source='sim/a'), 0.0)
    assert first.events & p.EVENT_EPISODE_START and proc.followed == 'sim/a'
    other = proc.process(model(source='robot/b', stamp=1.05), 0.05)
    assert other.reason == p.OTHER_SOURCE and proc.other_sources == {'robot/b': 1}
    assert isinstance(proc.process(model(stamp=1.1), 0.1), p.WorldStateData)
    # The followed source falls silent: after the stale timeout the other one takes over.
    switched = proc.process(model(source='robot/b', stamp=0.5, episode=7), 0.5)
    assert switched.events & p.EVENT_SOURCE_CHANGED and switched.events & p.EVENT_EPISODE_START
    assert proc.followed == 'robot/b'


def test_a_pinned_source_is_the_only_one() -> None:
    proc = p.WorldModelProcessor(source='robot/b')
    assert proc.process(model(source='sim/a'), 0.0).reason == p.OTHER_SOURCE
    assert proc.process(model(source='sim/a'), 10.0).reason == p.OTHER_SOURCE  # even later
    assert isinstance(proc.process(model(source='robot/b'), 10.0), p.WorldStateData)


def test_episode_goal_and_timeout_events() -> None:
    proc = p.WorldModelProcessor()
    proc.process(model(), 0.0)
    assert proc.process(model(stamp=1.1), 0.1).events == 0
    goal = proc.process(model(stamp=1.2, goals_for=1), 0.2)
    assert goal.events == p.EVENT_GOAL_FOR
    new = proc.process(model(stamp=1.3, episode=2, goals_for=1,
                             last_episode_end=EpisodeEnd.TIMEOUT), 0.3)
    assert new.events == p.EVENT_EPISODE_START | p.EVENT_TIMEOUT
    assert proc.process(model(stamp=1.4, episode=2, goals_for=1, goals_against=1),
                        0.4).events == p.EVENT_GOAL_AGAINST


def test_silence_makes_one_stale_state_and_the_next_model_ends_it() -> None:
    proc = p.WorldModelProcessor()
    assert proc.check_stale(5.0) is None  # nothing to be stale about yet
    proc.process(model(), 0.0)
    assert proc.check_stale(0.25) is None
    stale = proc.check_stale(0.31)
    assert stale is not None and stale.stale and not stale.valid
    assert proc.check_stale(0.5) is None  # reported once
    back = proc.process(model(stamp=1.5), 0.6)
    assert back.valid and back.events & p.EVENT_STALE_END


def test_an_unseen_ball_is_remembered_for_a_while_then_forgotten() -> None:
    proc = p.WorldModelProcessor()
    proc.process(model(ball_vx=1.0), 0.0)
    gone = proc.process(model(stamp=1.5, ball_visible=False, ball_x=0.0), 0.5)
    f = gone.features
    assert f.ball_remembered and not f.ball_visible
    # Predicted on along its velocity: 1.5 m ahead of the robot plus 0.5 s at 1 m/s.
    assert f.ball_dist == pytest.approx(math.hypot(2.5, 0.5), abs=1e-6)
    forgotten = proc.process(model(stamp=2.6, ball_visible=False), 1.6)
    assert not forgotten.features.ball_remembered and forgotten.features.ball_dist == 0.0


def test_the_tracker_filters_noise_and_estimates_a_rolling_ball() -> None:
    rng = np.random.default_rng(0)
    proc = p.WorldModelProcessor()
    raw_err, tracked_err, raw_verr, tracked_verr = [], [], [], []
    for k in range(60):
        t = 1.0 + 0.1 * k
        true_x = -2.0 + 0.8 * (t - 1.0)
        m = model(stamp=t, ball_x=true_x + rng.normal(0, 0.1), ball_y=rng.normal(0, 0.1),
                  ball_vx=0.8 + rng.normal(0, 0.1), ball_vy=rng.normal(0, 0.1), x=-4.0)
        state = proc.process(m, t)
        f = state.features
        bx = m.x + f.ball_dist * math.cos(f.ball_angle)
        if k > 10:
            raw_err.append(abs(m.ball_x - true_x))
            tracked_err.append(abs(bx - true_x))
            raw_verr.append(abs(m.ball_vx - 0.8))
            tracked_verr.append(abs(f.ball_vx - 0.8))
    assert np.mean(tracked_err) < 0.85 * np.mean(raw_err)
    assert np.mean(tracked_verr) < 0.7 * np.mean(raw_verr)
    assert np.mean(tracked_verr) < 0.05


def test_features_of_a_clean_simulated_model_are_the_shared_ones() -> None:
    world = World(seed=3)
    m = reset(world, 'approachBall')
    state = p.WorldModelProcessor().process(m, 0.0)
    assert state.features == compute_features(m, world.config.field)
    assert replace(state, features=None).cycle == m.cycle
