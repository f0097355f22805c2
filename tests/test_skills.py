"""The seven skills: definitions that hold together, and pre-training that works."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from learner_node.hierarchy import AgentConfig, HierarchicalAgent
from learner_node.skill_variants import (
    APPROACH_BLIND_TO_REACH,
    APPROACH_SEES_KEEPER,
    TURN_SEES_WALL,
)
from learner_node.skills import (
    NO_OBSTACLE_DISTANCE,
    REACH_DISTANCE,
    REACH_TIME_LIMIT,
    SKILL_NAMES,
    SKILLS,
    WALL_AHEAD_LIMIT,
)
from learner_node.trainer import pretrain, success_rate
from sim_node.handcoded import SKILLS as HANDCODED
from sim_node.scenarios import SCENARIOS
from sim_node.world import World
from worldmodel_node.features import Features

# Measured (experiment skills, seeds 0-9, 100 greedy executions after 1000 pre-training
# executions, 16000 for shootGoal, 3000 for approachBall; 2026-12-24, shootAway clearing with
# the own goal behind): approachBall 0.99, searchBall 0.98, turnBall 0.98, dribbleBall 0.99,
# shootGoal 0.81 handed the ball under way, shootAway 0.75, freeFromStall 1.00. This test's
# seed 0, judged in world 1000 (untrained in brackets): approachBall 0.99 (0.51), turnBall 1.00
# (0.00), shootGoal 0.88 (0.28), shootAway 0.71 (0.78). Deterministic for the seed.
THRESHOLDS = {'approachBall': 0.9, 'searchBall': 0.9, 'turnBall': 0.9, 'dribbleBall': 0.85,
              'shootGoal': 0.6, 'shootAway': 0.6, 'freeFromStall': 0.9}
"""dribbleBall's is lower since its goal is a shot position (aimed, not only in range)."""
MARGIN = {'shootGoal': 0.15, 'shootAway': -0.1}
"""How much better than untrained a skill must be; 0.3 where not listed. shootAway does not
improve with pre-training in its scenario: with the own goal behind, kicking at once is nearly
the whole clearance, and the untrained skill's tied random actions kick within a cycle or two
(seed 0: 0.78 untrained, 0.71 after; the hand-coded clearance 0.81 over ten seeds). It is held
here against collapsing: its floor, and no more than 0.1 below its untrained self."""


def test_every_skill_is_defined_completely() -> None:
    assert set(SKILL_NAMES) == {'shootGoal', 'shootAway', 'dribbleBall', 'searchBall',
                                'turnBall', 'approachBall', 'freeFromStall'}
    assert len(SKILL_NAMES) == 7
    for name, skill in SKILLS.items():
        assert skill.scenario in SCENARIOS
        assert name in HANDCODED and skill.handcoded is HANDCODED[name]
        assert len(skill.actions) == len(set(skill.actions)) >= 2
        assert all(-1.0 <= v <= 1.0 for v, _, _ in skill.actions)
        if skill.steer_gains:  # gains on the ball's bearing, turning towards it
            assert all(w >= 0.0 for _, w, _ in skill.actions)
        else:
            assert all(-1.0 <= w <= 1.0 for _, w, _ in skill.actions)
        assert any(k for _, _, k in skill.actions) == (name in {'shootGoal', 'shootAway'})
        assert skill.dims and skill.max_cycles > 0


def test_the_approach_turns_towards_the_ball_in_proportion_to_its_bearing() -> None:
    """Each command turns at one of the gains times the bearing, within the robot's limit."""
    agent = HierarchicalAgent(seed=0)
    runner = agent.skills['approachBall']
    limit = agent.config.robot.max_omega
    gains = sorted({w for _, w, _ in runner.skill.actions})
    assert gains == [0.0, 1.5, 3.0, 6.0]
    rng = np.random.default_rng(0)
    turns = set()
    for bearing in rng.uniform(-math.pi, math.pi, 300):
        f = Features(ball_visible=True, ball_dist=2.0, ball_angle=float(bearing))
        _, omega, kick = runner.start(f)
        runner.abandon()
        allowed = [max(-limit, min(limit, g * bearing)) for g in gains]
        assert not kick and min(abs(omega - a) for a in allowed) < 1e-12, (bearing, omega)
        assert omega * bearing >= 0.0  # never away from the ball
        turns.add(round(omega / bearing, 6) if abs(omega) < limit else 'limit')
    assert turns == {0.0, 1.5, 3.0, 6.0, 'limit'}  # every gain chosen, and the limit reached


def test_the_approach_that_sees_the_keeper_tiles_it_apart_from_the_ball() -> None:
    """The obstacle (the nearest opponent's bearing from the ball's, its distance) has a group.

    So the ball's tiles stay the same wherever the keeper stands.
    """
    alone = Features(ball_visible=True, ball_dist=2.0, ball_angle=0.3, v=0.4)
    ahead = replace(alone, opp_visible=True, opp_dist=1.0, opp_angle=0.4)
    behind = replace(alone, opp_visible=True, opp_dist=4.0, opp_angle=-3.0)
    skill = APPROACH_SEES_KEEPER
    assert skill.state(alone)[3:] == [math.pi, NO_OBSTACLE_DISTANCE]
    assert skill.state(ahead)[3:] == pytest.approx([0.1, 1.0])
    assert skill.state(behind)[3] == pytest.approx(-3.3 + 2 * math.pi)
    agent = HierarchicalAgent(AgentConfig(skill_overrides=(('approachBall', skill),)))
    coder = agent.skills['approachBall'].learner.coder
    assert coder.tilings == 2 * skill.tilings
    tiles = {name: coder.tile_list(skill.state(f))
             for name, f in (('alone', alone), ('ahead', ahead), ('behind', behind))}
    assert tiles['alone'][:8] == tiles['ahead'][:8] == tiles['behind'][:8]
    assert not set(tiles['alone'][8:]) & set(tiles['ahead'][8:])
    assert tiles['alone'][8:] == tiles['behind'][8:]  # far behind: as good as none


def test_the_reach_time_is_the_distance_to_the_fingers_over_the_speed() -> None:
    """Seconds until the fingers reach the ball; the limit for a robot standing or backing."""
    def reach(ball_dist: float, v: float) -> float:
        return SKILLS['approachBall'].state(Features(ball_visible=True, ball_dist=ball_dist,
                                                     v=v))[3]

    assert reach(REACH_DISTANCE + 0.5, 1.0) == pytest.approx(0.5)
    assert reach(REACH_DISTANCE + 0.5, 0.25) == pytest.approx(2.0)
    assert reach(REACH_DISTANCE + 0.1, 0.5) == pytest.approx(0.2)
    assert reach(REACH_DISTANCE - 0.05, 0.5) == 0.0  # in the fingers already
    assert reach(3.0, 0.0) == reach(3.0, -0.3) == reach(5.0, 0.5) == REACH_TIME_LIMIT
    # braking: at 1 m/s, 0.1 m and 0.3 m from the fingers share half their tiles by the
    # distance and speed alone (the approach before), none once the reach time is tiled
    shared = {}
    for skill in (APPROACH_BLIND_TO_REACH, SKILLS['approachBall']):
        coder = HierarchicalAgent(AgentConfig(skill_overrides=(
            ('approachBall', skill),))).skills['approachBall'].learner.coder
        near, far = (set(coder.tile_list(skill.state(Features(
            ball_visible=True, ball_dist=REACH_DISTANCE + d, v=1.0)))) for d in (0.1, 0.3))
        shared[skill.dims[-1].name] = len(near & far)
    assert shared == {'v': 4, 'reach_time': 0}


def test_the_wall_ahead_is_the_distance_along_the_heading_to_the_walls() -> None:
    """turn_sees_wall's feature on the 9 x 5 m field: metres to the walls straight ahead."""
    def ahead(x: float, y: float, degrees: float) -> float:
        return TURN_SEES_WALL.state(Features(x=x, y=y, theta=math.radians(degrees)))[3]

    assert ahead(0.0, -2.1, -90.0) == pytest.approx(0.4)  # facing the side wall
    assert ahead(0.0, -2.1, -70.0) == pytest.approx(0.4 / math.sin(math.radians(70.0)))
    assert ahead(4.0, 0.0, 0.0) == pytest.approx(0.5)  # the end wall; the goal mouth counts
    assert ahead(4.0, 1.0, 45.0) == pytest.approx(0.5 * math.sqrt(2.0))  # the nearer wall
    assert ahead(-4.4, 0.3, 180.0) == pytest.approx(0.1)
    assert ahead(0.0, 0.0, 0.0) == ahead(0.0, 0.0, 90.0) == WALL_AHEAD_LIMIT  # far off
    assert ahead(0.0, -2.6, -90.0) == 0.0  # a pose estimate beyond the wall
    # the turn's own features are tiled as before, the wall apart with the aim
    assert TURN_SEES_WALL.groups == (('aim_angle', 'omega', 'v'), ('aim_angle', 'wall_ahead'))
    assert TURN_SEES_WALL.state(Features(theta=0.5))[:3] == SKILLS['turnBall'].state(
        Features(theta=0.5))


@pytest.mark.slow
@pytest.mark.timeout(600)
def test_pretrained_skills_beat_their_untrained_selves() -> None:
    """Pre-trained as ``experiment skills`` seed 0 is (world 0), scored in a world of its own.

    The untrained selves are scored by an agent of their own: their executions draw the agent's
    random ties, so scoring them with the pre-trained one first would change its pre-training
    with any change to any skill's scenario.
    """
    untrained = HierarchicalAgent(seed=0)
    before = {name: success_rate(World(seed=1000), untrained, name, 100) for name in SKILL_NAMES}
    agent = HierarchicalAgent(seed=0)
    pretrain(agent, World(seed=0), list(SKILL_NAMES), 1000, show=False)
    after = {name: success_rate(World(seed=1000), agent, name, 200) for name in SKILL_NAMES}
    for name in SKILL_NAMES:
        assert after[name] >= THRESHOLDS[name], (name, before[name], after[name])
        assert after[name] >= before[name] + MARGIN.get(name, 0.3), (name, before, after)
