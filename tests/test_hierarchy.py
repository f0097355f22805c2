"""The hierarchy: skills applied where they apply, switches that switch, counters that count."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest
from conftest import carried

from learner_node.hierarchy import AgentConfig, HierarchicalAgent
from learner_node.linear import LearningParams
from learner_node.skill_variants import (
    APPROACH_ANY_SPEED,
    APPROACH_DIMS_FITTED,
    APPROACH_DRIVES_ON,
    APPROACH_FITTED,
    DRIBBLE_TO_RANGE,
    SHOOT_AT_REST,
    TURN_DRIVES_ON,
)
from learner_node.skills import (
    APPROACH_DIMS,
    FAILURE_REWARD,
    SKILL_NAMES,
    SKILLS,
    STEP_REWARD,
    SUCCESS_REWARD,
)
from learner_node.trainer import play_episode, run_skill
from sim_node.scenarios import reset
from sim_node.world import World
from worldmodel_node.features import Features


def weights(agent: HierarchicalAgent) -> dict[str, np.ndarray]:
    out = {name: r.learner.weights.copy() for name, r in agent.skills.items()}
    out['selector'] = agent.selector.weights.copy()
    return out


def changed(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> set[str]:
    return {name for name in a if not np.array_equal(a[name], b[name])}


def test_both_levels_learn_at_the_same_time() -> None:
    agent, world = HierarchicalAgent(seed=1), World(seed=1)
    before = weights(agent)
    results = [play_episode(world, agent, 'goalkeeper') for _ in range(5)]
    moved = changed(before, weights(agent))
    assert 'selector' in moved and len(moved - {'selector'}) >= 3
    # Each fresh game also begins the next episode when a timeout is noticed: at most one
    # extra decision per episode.
    steps = sum(r.steps for r in results)
    assert steps <= agent.total_steps <= steps + 5
    assert all(r.reason in {'GOAL_FOR', 'GOAL_AGAINST', 'TIMEOUT'} for r in results)
    assert agent.episodes >= 5


def test_learning_switches_are_independent() -> None:
    for learn_skills, learn_selection in ((False, True), (True, False), (False, False)):
        agent = HierarchicalAgent(AgentConfig(learn_skills=learn_skills,
                                              learn_selection=learn_selection), seed=2)
        world = World(seed=2)
        before = weights(agent)
        for _ in range(3):
            play_episode(world, agent, 'goalkeeper')
        moved = changed(before, weights(agent))
        assert ('selector' in moved) == learn_selection
        assert bool(moved - {'selector'}) == learn_skills


def test_only_applicable_skills_are_chosen() -> None:
    agent = HierarchicalAgent(AgentConfig(random_selection=True), seed=3)
    # Held near the goal, 57 degrees off it; held near the own goal, facing the other one.
    near_goal = Features(ball_visible=True, ball_in_fingers=True, goal_dist=2.0, goal_angle=1.0,
                         goal_left_angle=1.3, goal_right_angle=0.7, own_goal_dist=7.0)
    near_own = Features(ball_visible=True, ball_in_fingers=True, goal_dist=8.0,
                        own_goal_dist=1.0, own_goal_angle=3.1)
    lost = Features(ball_visible=False)
    for _ in range(50):
        agent.begin_episode(near_goal)
        assert agent.active in {'turnBall', 'shootGoal'}
        agent.begin_episode(near_own)
        assert agent.active in {'dribbleBall', 'shootAway'}
        agent.begin_episode(lost)
        assert agent.active == 'searchBall'
    assert set(agent.owning_choices) == {'turnBall', 'dribbleBall', 'shootGoal', 'shootAway'}


def test_random_selection_spreads_choices_and_still_learns_skills() -> None:
    agent, world = HierarchicalAgent(AgentConfig(random_selection=True), seed=4), World(seed=4)
    for _ in range(100):  # the ball is reached, so the choices with it come up
        run_skill(world, agent, 'approachBall')
    use = Counter()
    for _ in range(6):
        use += play_episode(world, agent, 'goalkeeper').skill_use
    assert len(use) >= 5


def test_abandon_closes_steps_without_learning() -> None:
    agent = HierarchicalAgent(seed=5)
    f = Features(ball_visible=True, ball_dist=2.0)
    agent.begin_episode(f)
    agent.act(f)
    before = weights(agent)
    agent.abandon()
    assert agent.active is None and not agent.selector.active
    assert not changed(before, weights(agent))
    agent.act(Features(ball_visible=True, ball_dist=1.9))  # starts afresh, no jump learned
    assert agent.active == 'approachBall'


def test_interruption_is_off_by_default_and_can_be_switched_on() -> None:
    assert not AgentConfig().interrupt
    agent, world = HierarchicalAgent(AgentConfig(interrupt=True, interrupt_margin=0.0),
                                     seed=6), World(seed=6)
    result = play_episode(world, agent, 'goalkeeper')
    assert result.steps > 0 and sum(result.skill_use.values()) >= 1
    assert set(result.skill_use) <= set(SKILL_NAMES)


def test_switching_skill_learning_off_takes_effect_with_the_next_skill() -> None:
    """The running execution keeps learning to its end; the next skill learns nothing."""
    agent = HierarchicalAgent(seed=7)
    far = Features(ball_visible=True, ball_dist=3.0, ball_angle=0.5)
    agent.begin_episode(far)
    running = agent.active
    agent.config.learn_skills = False
    agent.apply_switches()
    assert agent.skills[running].learner.learning
    assert not any(r.learner.learning for n, r in agent.skills.items() if n != running)
    # Play on until another execution has begun: from then on no skill learns.
    world = World(seed=7)
    before = None
    for _ in range(5):
        summary = play_episode(world, agent, 'goalkeeper')
        assert summary.steps > 0
        if before is None:
            before = weights(agent)
    assert not any(r.learner.learning for r in agent.skills.values())
    assert changed(before, weights(agent)) <= {'selector'}
    assert 'selector' in changed(before, weights(agent))


def test_an_execution_return_is_the_sum_of_the_skill_rewards() -> None:
    agent, world = HierarchicalAgent(seed=8), World(seed=8)
    seen = Counter()
    for _ in range(30):
        outcome = run_skill(world, agent, 'shootGoal')
        if outcome == 'cut':
            continue
        seen[outcome] += 1
        runner = agent.skills['shootGoal']
        end = SUCCESS_REWARD if outcome == 'success' else FAILURE_REWARD
        assert runner.execution_return == STEP_REWARD * runner.progress.cycles + end
    assert seen['success'] and seen['failure']


def test_episode_counters_add_up_to_the_agent_totals() -> None:
    """Per-episode counters are consistent with each other and with the agent's totals.

    Owning choices and ended executions within executions started; an ended execution returns
    at most 99 (success) or -101 (failure); the owning choices summed over the episodes are the
    agent's cumulative Table 1 counts; the last kick is a kicking skill's.
    """
    agent, world = HierarchicalAgent(seed=9), World(seed=9)
    owning, ended, kicks = Counter(), 0, Counter()
    for _ in range(8):
        result = play_episode(world, agent, 'goalkeeper')
        owning += result.owning_use
        kicks[result.last_kick] += 1
        for name in SKILL_NAMES:
            ok, bad = result.outcomes[name, 'success'], result.outcomes[name, 'failure']
            ended += ok + bad
            assert result.owning_use[name] <= result.skill_use[name]
            assert ok + bad <= result.skill_use[name]
            assert result.skill_return[name] <= 99.0 * ok - 101.0 * bad
    assert owning == agent.owning_choices and sum(owning.values()) > 0 and ended > 0
    # Only the kicking skills kick; some episode had a kick.
    assert set(kicks) <= {'', 'shootGoal', 'shootAway'} and set(kicks) - {''}


def test_a_configuration_replaces_a_skill_and_nothing_else() -> None:
    """An ablation's variant changes one skill; the rest stays as skills.py says."""
    agent = HierarchicalAgent(AgentConfig(skill_overrides=(('approachBall', APPROACH_FITTED),)))
    assert agent.skills['approachBall'].skill.dims == APPROACH_DIMS_FITTED
    assert agent.skills['approachBall'].learner.coder.dims == APPROACH_DIMS_FITTED
    assert HierarchicalAgent().skills['approachBall'].skill.dims == APPROACH_DIMS
    for name in SKILL_NAMES:
        if name != 'approachBall':
            assert agent.skills[name].skill is SKILLS[name]
    with pytest.raises(ValueError, match='unknown skills: approach'):
        AgentConfig(skill_overrides=(('approach', APPROACH_FITTED),))
    with pytest.raises(ValueError, match='other skills for: turnBall'):
        AgentConfig(skill_overrides=(('turnBall', APPROACH_FITTED),))


def test_a_replaced_skill_decides_where_it_applies_and_when_it_ends() -> None:
    """The old dribbleBall ends in range unaimed; the adopted one only with the shot aimed."""
    old = HierarchicalAgent(AgentConfig(skill_overrides=(('dribbleBall', DRIBBLE_TO_RANGE),)))
    assert old.skills['dribbleBall'].skill.scenario == 'dribbleBallNear'
    unaimed = Features(ball_in_fingers=True, goal_dist=2.5, goal_angle=0.5,
                       goal_left_angle=0.6, goal_right_angle=0.4, v=0.3)
    aimed = Features(ball_in_fingers=True, goal_dist=2.5, goal_angle=0.02,
                     goal_left_angle=0.12, goal_right_angle=-0.08, v=0.3)
    for f in (unaimed, aimed):
        assert old.skills['dribbleBall'].judge(f, kicked=False) == 'success'
    new = HierarchicalAgent().skills['dribbleBall']
    new.reset_progress(unaimed)
    assert new.judge(unaimed, kicked=False) == 'running'
    assert new.judge(aimed, kicked=False) == 'success'


def test_the_turn_that_drives_on_keeps_a_ball_handed_over_under_way() -> None:
    """The adopted turn's speeds lose a ball handed over at 0.6 m/s; the drive-on turn's keep it.

    The drive-on turn slows down in steps the ball follows (0.6, then 0.45, then 0.3), sees
    its speed, and is pre-trained under way; the adopted turn is pre-trained at rest.
    """
    world, turn = World(seed=0), SKILLS['turnBall']
    assert not all(carried(world, 0.6, [max(turn.v_levels)] * 10)[:4])
    steps = [0.6] * 5 + [0.45] * 10 + [0.3] * 10
    assert set(steps) == set(TURN_DRIVES_ON.v_levels)
    assert all(carried(world, 0.6, steps))
    assert not all(carried(world, 0.6, [0.3] * 10)[:4])
    held = dict(ball_in_fingers=True, goal_angle=2.0, goal_left_angle=2.1,
                goal_right_angle=1.9)
    assert (TURN_DRIVES_ON.state(Features(**held, v=0.2))
            != TURN_DRIVES_ON.state(Features(**held, v=0.6)))
    speeds = set()
    for _ in range(20):
        assert reset(world, TURN_DRIVES_ON.scenario).ball_in_fingers
        speeds.add(round(world.learner.v, 3))
    assert len(speeds) > 10 and max(speeds) > 0.5
    reset(world, turn.scenario)
    assert world.learner.v == 0.0


def test_an_approach_that_reaches_the_ball_too_fast_fails() -> None:
    """Above the hand-over speed the approach has failed.

    The approach taken back drove on from there; the one tried at any speed is done.
    """
    held = dict(ball_in_fingers=True, ball_visible=True, ball_dist=0.1)
    adopted = SKILLS['approachBall']
    expected = {(adopted, 0.55): 'success', (adopted, 0.9): 'failure',
                (APPROACH_DRIVES_ON, 0.55): 'success', (APPROACH_DRIVES_ON, 0.9): 'running',
                (APPROACH_ANY_SPEED, 0.55): 'success', (APPROACH_ANY_SPEED, 0.9): 'success'}
    for (skill, v), outcome in expected.items():
        runner = HierarchicalAgent(AgentConfig(
            skill_overrides=(('approachBall', skill),))).skills['approachBall']
        runner.reset_progress(Features(ball_visible=True, ball_dist=1.0))
        assert runner.judge(Features(**held, v=v), kicked=False) == outcome, (skill, v)


def test_the_shot_sees_its_speed_and_is_pre_trained_under_way() -> None:
    """The shot tells a ball held at rest from one held under way and may drive on with it.

    The shot taken back (``SHOOT_AT_REST``) only stops, cannot tell them apart and is
    pre-trained from rest.
    """
    shot, at_rest_shot = SKILLS['shootGoal'], SHOOT_AT_REST
    assert shot.scenario == 'shootGoalUnderWay' and at_rest_shot.scenario == 'shootGoal'
    assert {v for v, _, _ in shot.actions} == {0.0, 0.6}
    assert {v for v, _, _ in at_rest_shot.actions} == {0.0}
    held = dict(ball_in_fingers=True, goal_dist=2.5, goal_angle=0.1, goal_left_angle=0.2,
                goal_right_angle=0.0)
    at_rest, under_way = Features(**held, v=0.0), Features(**held, v=0.6)
    assert shot.state(at_rest) != shot.state(under_way)
    assert at_rest_shot.state(at_rest) == at_rest_shot.state(under_way)


@pytest.mark.parametrize('gamma', [1.0, 0.5])
def test_the_calibration_sums_each_choices_value_and_the_return_received_after_it(
        gamma: float) -> None:
    agent = HierarchicalAgent(AgentConfig(selection_params=LearningParams(
        alpha=0.1, gamma=gamma, lam=0.8, epsilon=0.3)))
    # Two finished options, (value when chosen, reward received within it, cycles), and the
    # running one, chosen at 1.5, which has received -0.3 in 2 cycles so far.
    agent._options = [(5.0, -1.0, 10), (2.0, 100.0, 3)]
    agent._chosen_value, agent._option_reward, agent._option_cycles = 1.5, -0.3, 2
    third = -0.3
    second = 100.0 + gamma ** 3 * third
    first = -1.0 + gamma ** 10 * second
    assert agent.episode_calibration() == (3, 8.5, pytest.approx(first + second + third,
                                                                 abs=1e-12))


def test_a_played_episodes_calibration_is_what_its_choices_valued_and_received(
        monkeypatch: pytest.MonkeyPatch) -> None:
    agent, world = HierarchicalAgent(seed=2), World(seed=2)
    seen: list[tuple[float, float]] = []
    begin = agent._begin_skill

    def watched(option: int, f: Features, allowed: list[bool]):
        seen.append((agent.episode_return, agent.selector.choice_values[option]))
        return begin(option, f, allowed)

    monkeypatch.setattr(agent, '_begin_skill', watched)
    for _ in range(4):
        seen.clear()
        summary = play_episode(world, agent, 'goalkeeper')
        # The state after a time limit begins the next episode too (its first choice is last).
        mine = seen[:summary.choices]
        assert summary.choices == len(mine) == sum(summary.skill_use.values())
        assert summary.chosen_value == pytest.approx(sum(q for _, q in mine), abs=1e-9)
        # gamma = 1: a choice receives every reward of the episode after it.
        assert summary.received == pytest.approx(
            sum(summary.episode_return - before for before, _ in mine), abs=1e-6)
