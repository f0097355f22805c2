"""The learner's design as the paper asks for it.

Each skill's terminal states from its natural goal, features that generalise, a time limit
learned as a truncation, own goals that never pay.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from test_learners import ScriptedRng, at, tabular, tile

from learner_node.driver import DriverCommand
from learner_node.hierarchy import (
    SELECTION_STEP_REWARD,
    SELECTOR_DIMS,
    SELECTOR_GROUPS,
    HierarchicalAgent,
    cycle_reward,
)
from learner_node.linear import LearningParams, SmdpQLambda
from learner_node.skill_variants import SHOOT_AWAY_FACING_ANYWHERE
from learner_node.skills import (
    CLEAR_ARC,
    FREED,
    SETTLE,
    SKILLS,
    Progress,
    pinned,
    way_blocked,
)
from learner_node.tilecoding import TileCoder, TileGroups
from learner_node.trainer import HeadlessGame
from sim_node.config import CYCLE_DT
from sim_node.handcoded import select_skill
from sim_node.scenarios import SCENARIOS, reset
from sim_node.world import World
from worldmodel_node.features import Features
from worldmodel_node.geometry import wrap_angle
from worldmodel_node.processing import WorldStateData


def game_situations(episodes: int = 6, seed: int = 2) -> list[Features]:
    """Features of every cycle of a few goalkeeper games played by a fresh learner."""
    seen: list[Features] = []
    game = HeadlessGame(World(seed=seed), HierarchicalAgent(seed=seed), 'goalkeeper')
    on_state = game.driver.on_state

    def record(state: WorldStateData) -> DriverCommand:
        seen.append(state.features)
        return on_state(state)

    game.driver.on_state = record
    game.play(episodes)
    return seen


@pytest.mark.parametrize('terminal', ['success', 'failure'])
def test_no_skill_applies_inside_its_own_terminal_states(terminal: str) -> None:
    """A skill chosen where it has already ended would end on its first cycle.

    Inside its success state that was a free success (dribbleBall, turnBall did); inside its
    failure state a one-cycle failure that taught it nothing (approachBall while stalled).
    """
    situations = game_situations()
    assert sum(f.ball_in_fingers for f in situations) > 20  # the ball was held now and then
    assert sum(f.stalled for f in situations) > 5  # and the robot stalled
    for f in situations:
        for skill in SKILLS.values():
            if skill.applicable(f):
                fresh = Progress(goals_for=f.goals_for, goals_against=f.goals_against,
                                 start=(f.x, f.y))
                assert not getattr(skill, terminal)(f, fresh), (skill.name, f)
    assert not SKILLS['approachBall'].applicable(Features(ball_visible=True, stalled=True))


def test_a_slow_shot_that_scores_late_is_a_success() -> None:
    """A shot rolling for 3 s before it crosses the line still counts (no fixed window)."""
    shoot = SKILLS['shootGoal']
    p = Progress(kicked=True, since_release=30)
    rolling = Features(ball_visible=True, ball_dist=2.0, ball_vx=1.0, goals_for=0)
    assert not shoot.failure(rolling, p) and not shoot.success(rolling, p)
    assert shoot.success(Features(goals_for=1), p)
    stopped = Features(ball_visible=True, ball_dist=2.0, ball_vx=0.05)
    assert shoot.failure(stopped, p)
    assert shoot.failure(Features(ball_in_fingers=False), Progress(kicked=False))


@pytest.mark.parametrize('name', ['shootGoal', 'shootAway'])
def test_a_kick_that_leaves_the_ball_pinned_in_the_fingers_is_decided(name: str) -> None:
    """Pressed into the keeper, a shot kicked again and again ran on to its 150-cycle limit."""
    skill = SKILLS[name]
    pinned = Features(ball_in_fingers=True, ball_visible=True, own_goal_dist=2.0,
                      own_goal_angle=math.pi)
    kicked = Progress(kicked=True, kicked_at=4, cycles=4 + SETTLE)
    assert not skill.failure(pinned, kicked)  # the kick's first cycles: not yet believed
    kicked.cycles += 1
    assert skill.failure(pinned, kicked)
    uncharged = Progress(kicked=True, kicked_at=-1, cycles=40)  # commanded, nothing released
    assert not skill.failure(pinned, uncharged)


def test_only_a_charged_kick_with_the_ball_held_counts_as_released() -> None:
    runner = HierarchicalAgent(seed=0).skills['shootGoal']
    held = Features(ball_in_fingers=True, ball_visible=True, goal_dist=2.0, kick_ready=False)
    runner.reset_progress(held)
    runner.judge(replace(held, kick_ready=True), kicked=True)  # commanded while recharging
    assert runner.progress.kicked and runner.progress.kicked_at == -1
    runner.judge(held, kicked=True)  # commanded charged
    assert runner.progress.kicked_at == 2


def test_a_clearance_into_the_own_goal_never_succeeds() -> None:
    away = SKILLS['shootAway']
    p = Progress(kicked=True, since_release=10)
    # Far from the own goal but rolling back towards it (-x): not yet out of danger.
    back = Features(ball_visible=True, ball_dist=1.0, ball_angle=math.pi, own_goal_dist=5.0,
                    own_goal_angle=0.0, ball_vx=-2.0)
    assert not away.success(back, p)
    assert away.failure(Features(goals_against=1), p) and not away.success(
        Features(goals_against=1), p)
    cleared = Features(ball_visible=True, ball_dist=2.0, ball_angle=0.0, own_goal_dist=2.0,
                       own_goal_angle=math.pi, ball_vx=1.5)
    assert away.success(cleared, p)
    # It applies only near the own goal: in midfield a clearance is no option.
    assert not away.applicable(Features(ball_in_fingers=True, own_goal_dist=4.5,
                                        own_goal_angle=math.pi))
    assert away.applicable(Features(ball_in_fingers=True, own_goal_dist=1.5,
                                    own_goal_angle=math.pi))


def test_a_clearance_applies_only_with_the_own_goal_behind() -> None:
    """Facing the own goal a kick is no clearance: turnBall turns round.

    The hand-coded choice with a learned shootAway passes over it to the turn.
    """
    away = SKILLS['shootAway']
    for angle, applies in ((0.0, False), (1.5, False), (-1.5, False), (1.6, True),
                           (-1.6, True), (math.pi, True)):
        f = Features(ball_in_fingers=True, ball_visible=True, own_goal_dist=1.5,
                     own_goal_angle=angle, goal_dist=7.5, goal_angle=angle + math.pi,
                     goal_left_angle=angle + math.pi + 0.1,
                     goal_right_angle=angle + math.pi - 0.1)
        assert away.applicable(f) == applies, angle
        assert select_skill(f) == 'shootAway'
        learned = select_skill(f, lambda name, g: name != 'shootAway' or away.applicable(g))
        assert learned == ('shootAway' if applies else 'turnBall'), angle
        assert SHOOT_AWAY_FACING_ANYWHERE.applicable(f)  # the ablation's design before


def test_the_old_clearance_scenario_faces_anywhere_with_the_same_draws() -> None:
    """The ablation's old clearance starts where the sound one does, at any heading."""
    old, new = World(seed=3), World(seed=3)
    facing_own_goal = 0
    for _ in range(60):
        reset(old, 'shootAwayFacingAnywhere')
        reset(new, 'shootAway')
        assert old.learner.pose[:2] == new.learner.pose[:2]
        x, y, heading = old.learner.pose
        own_goal = math.atan2(-y, -old.config.field.half_length - x)
        facing_own_goal += abs(wrap_angle(own_goal - heading)) < CLEAR_ARC
    assert 10 < facing_own_goal < 50


def test_the_hand_coded_choice_always_has_an_applicable_skill_with_the_ball() -> None:
    """With the ball held some skill applies wherever the robot stands and looks."""
    for x in np.linspace(-4.4, 4.4, 9):
        for heading in np.linspace(-math.pi, math.pi, 13):
            goal_dist = math.hypot(4.5 - x, 0.0)
            f = Features(ball_in_fingers=True, ball_visible=True, goal_dist=goal_dist,
                         goal_angle=heading, goal_left_angle=heading + 0.2,
                         goal_right_angle=heading - 0.2, own_goal_dist=9.0 - goal_dist,
                         own_goal_angle=heading + math.pi)
            assert any(s.applicable(f) for s in SKILLS.values()), (x, heading)
            assert select_skill(f) in SKILLS


def test_freeing_sees_what_stopped_it_not_where_on_the_field() -> None:
    """A stall at either side wall is one situation, the keeper ahead and behind two others."""
    skill = SKILLS['freeFromStall']
    coder = TileCoder(skill.dims, skill.tilings, skill.table_size)

    def tiles(f: Features) -> set[int]:
        return set(coder.indices(np.array(skill.state(f))))

    north = Features(x=-1.0, y=2.2, theta=math.pi / 2, opp_visible=True, opp_dist=4.0,
                     opp_angle=-1.0)  # the keeper far off: no obstacle
    south = Features(x=2.0, y=-2.2, theta=-math.pi / 2)  # the other wall, no keeper seen
    assert tiles(north) == tiles(south)
    ahead = Features(x=3.4, y=0.0, theta=0.0, opp_visible=True, opp_dist=0.6, opp_angle=0.1)
    behind = Features(x=3.4, y=0.0, theta=math.pi, opp_visible=True, opp_dist=0.6,
                      opp_angle=math.pi - 0.1)
    assert not tiles(ahead) & tiles(behind)
    assert not tiles(ahead) & tiles(north) and not tiles(behind) & tiles(north)


def stuck_behind_keeper(opp_angle: float, opp_dist: float = 0.6, **kw: object) -> Features:
    """The robot stalled in front of the goal, the ball 1.2 m straight ahead, a keeper near."""
    situation = dict(x=3.0, y=0.0, theta=0.0, stalled=True, ball_visible=True, ball_dist=1.2,
                     ball_angle=0.0, opp_visible=True, opp_dist=opp_dist, opp_angle=opp_angle)
    return Features(**{**situation, **kw})


def test_the_way_to_the_ball_is_blocked_by_an_opponent_between_them_or_just_beyond() -> None:
    assert way_blocked(stuck_behind_keeper(0.1))  # straight in the way
    assert way_blocked(stuck_behind_keeper(0.1, opp_dist=1.5, ball_dist=2.0))  # backed off
    assert not way_blocked(stuck_behind_keeper(1.2))  # beside the robot: the way is clear
    assert way_blocked(stuck_behind_keeper(0.0, opp_dist=1.6))  # the ball against it
    assert not way_blocked(stuck_behind_keeper(0.3, opp_dist=1.6))  # beside: pushed past it
    assert not way_blocked(stuck_behind_keeper(0.0, opp_dist=1.8))  # clear of the ball
    assert not way_blocked(stuck_behind_keeper(0.1, opp_dist=2.1, ball_dist=2.6))  # too far
    assert not way_blocked(stuck_behind_keeper(0.1, ball_in_fingers=True))
    assert not way_blocked(stuck_behind_keeper(0.1, ball_visible=False))  # nothing to go to


def test_freeing_ends_when_the_robot_is_free_to_go_on_to_the_ball() -> None:
    """Loose is not enough with the keeper still in the way: the approach would stall again."""
    skill = SKILLS['freeFromStall']
    loose = Progress(cycles=8, free_cycles=6, start=(3.0 + FREED + 0.1, 0.0))
    assert not skill.success(stuck_behind_keeper(0.1, opp_dist=1.1, stalled=False,
                                                 ball_dist=1.6), loose)
    assert skill.success(stuck_behind_keeper(1.0, opp_dist=1.1, stalled=False), loose)
    assert skill.success(Features(x=3.0, stalled=False), loose)  # at a wall: loose is free
    assert not skill.success(Features(x=3.0, stalled=False),
                             Progress(cycles=8, free_cycles=4, start=(2.0, 0.0)))
    assert not skill.success(Features(x=3.0, stalled=False),
                             Progress(cycles=8, free_cycles=6, start=(3.1, 0.0)))


def holding_at_keeper(opp_dist: float, opp_angle: float = 0.0) -> Features:
    """The ball held 1.2 m in front of the goal, facing it, the keeper ahead."""
    return Features(x=3.3, y=0.0, theta=0.0, ball_visible=True, ball_in_fingers=True,
                    ball_dist=0.33, goal_dist=1.2, goal_left_angle=0.7, goal_right_angle=-0.7,
                    own_goal_dist=7.8, own_goal_angle=math.pi, opp_visible=True,
                    opp_dist=opp_dist, opp_angle=opp_angle)


def test_a_ball_held_against_the_keeper_ahead_is_pinned_and_only_freeing_applies() -> None:
    against = holding_at_keeper(0.7, 0.1)
    assert pinned(against) and not against.stalled
    assert [n for n, s in SKILLS.items() if s.applicable(against)] == ['freeFromStall']
    for free in (holding_at_keeper(1.0), holding_at_keeper(0.7, 0.7),
                 holding_at_keeper(0.7, math.pi)):
        assert not pinned(free)  # a kick's length off, beside, behind
        assert SKILLS['shootGoal'].applicable(free)
        assert not SKILLS['freeFromStall'].applicable(free)
    assert not pinned(Features(ball_in_fingers=False, opp_visible=True, opp_dist=0.7))
    # The hand-coded choice over the learned domains picks it too, stalled or not.
    learned = select_skill(against, lambda name, g: SKILLS[name].applicable(g))
    assert learned == 'freeFromStall' and select_skill(against) == 'shootGoal'


def test_a_freed_robot_goes_on_only_where_the_ball_is_not_pushed_into_the_keeper() -> None:
    skill, loose = SKILLS['freeFromStall'], Progress(cycles=8, free_cycles=6, start=(3.6, 0.0))
    left_at_keeper = stuck_behind_keeper(0.0, opp_dist=1.6, stalled=False)
    assert not skill.success(left_at_keeper, loose)
    assert skill.success(stuck_behind_keeper(0.35, opp_dist=1.6, stalled=False), loose)


def test_freeing_tells_which_way_round_the_keeper_the_ball_lies() -> None:
    skill = SKILLS['freeFromStall']
    coder = TileCoder(skill.dims, skill.tilings, skill.table_size)

    def tiles(f: Features) -> set[int]:
        return set(coder.indices(np.array(skill.state(f))))

    left, right = stuck_behind_keeper(0.0, ball_angle=0.6), stuck_behind_keeper(0.0,
                                                                                 ball_angle=-0.6)
    assert not tiles(left) & tiles(right)


def test_the_selector_generalises_over_one_object_when_another_moves() -> None:
    coder = TileGroups(SELECTOR_DIMS, SELECTOR_GROUPS, 8, 2**15)
    assert coder.tilings == 8 * len(SELECTOR_GROUPS)
    names = [d.name for d in SELECTOR_DIMS]
    base = np.array([1.0, 0.2, 3.0, 0.5, 5.0, -0.3, 1.0, 1.0])
    moved = base.copy()
    moved[names.index('opp_dist')], moved[names.index('opp_angle')] = 8.0, -2.5
    shared = len(set(coder.indices(base)) & set(coder.indices(moved)))
    assert shared == 8 * (len(SELECTOR_GROUPS) - 1)  # all but the opponent's own tiles
    joint = TileCoder(SELECTOR_DIMS, 8, 2**15)
    assert not set(joint.indices(base)) & set(joint.indices(moved))
    with pytest.raises(ValueError, match='unknown'):
        TileGroups(SELECTOR_DIMS, [('ball_dist', 'no_such_feature')])


def test_the_hash_collides_near_the_ideal_rate() -> None:
    """Distinct tiles hashed into a table collide about as often as random placement."""
    coder = TileGroups(SELECTOR_DIMS, SELECTOR_GROUPS, 8, 2**12)
    coder.track_collisions()
    rng = np.random.default_rng(3)
    low = np.array([d.low for d in SELECTOR_DIMS])
    high = np.array([d.high for d in SELECTOR_DIMS])
    for state in rng.uniform(low, high, (400, len(SELECTOR_DIMS))):
        coder.indices(state)
    n, m = coder.tiles_seen(), coder.size
    ideal = 1.0 - m * (1.0 - (1.0 - 1.0 / m) ** n) / n
    assert 0.3 < ideal < 0.8
    assert coder.collision_rate() < 1.1 * ideal


def test_a_time_limit_is_learned_as_a_truncation_by_hand() -> None:
    coder = tabular(2)
    q = SmdpQLambda(coder, 2, LearningParams(alpha=0.5, gamma=0.9, lam=0.8, epsilon=0.0),
                    ScriptedRng([0.9], []))
    q.weights[:, tile(coder, 0)] = (1.0, 0.0)
    q.weights[:, tile(coder, 1)] = (4.0, 2.0)
    assert q.begin(at(0)) == 0
    # Cut after 2 cycles with -2: delta = -2 - 1 + 0.9^2 * 4 = 0.24; w = 1 + 0.5 * 0.24.
    q.truncate(-2.0, 2, at(1))
    assert q.weights[0, tile(coder, 0)] == pytest.approx(1.12)
    assert not q.active and q.traces.keys.size == 0


def test_an_own_goal_never_pays_more_than_playing_on() -> None:
    longest = max(s.timeout for s in SCENARIOS.values() if s.name in {'goalkeeper',
                                                                       'handcoded'})
    cycles = round(longest / CYCLE_DT)
    play_on = cycles * cycle_reward((0, 0), (0, 0))
    assert cycle_reward((0, 0), (0, 0)) == SELECTION_STEP_REWARD
    concede_at_once = cycle_reward((0, 0), (0, 1))
    assert concede_at_once < play_on
    assert cycle_reward((0, 0), (1, 0)) + cycles * SELECTION_STEP_REWARD > play_on
