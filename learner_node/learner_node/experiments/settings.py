"""What each experiment plays: its variants' settings, and playing one (variant, seed) task.

A task plays from its own seeds (pre-training world ``seed``, game world ``seed + 1000``, agent
``seed``), so a run is reproducible whatever runs it and however many workers there are.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, replace

from learner_node.driver import EpisodeSummary
from learner_node.experiments.pretraining import pretrained_agent
from learner_node.hierarchy import (
    SELECTOR_GROUPS_AND_JOINT,
    AgentConfig,
    HierarchicalAgent,
    cycle_reward,
    freeze,
)
from learner_node.skill_variants import (
    APPROACH_ANY_SPEED,
    APPROACH_ARRIVAL_LEVEL,
    APPROACH_BEARING_FINE,
    APPROACH_BLIND_NEAR_KEEPER,
    APPROACH_BLIND_TO_REACH,
    APPROACH_DRIVES_ON,
    APPROACH_FINGER_GAP,
    APPROACH_FITTED,
    APPROACH_FIVE_BUDGETS,
    APPROACH_FIXED_TURNS,
    APPROACH_LOOSE_STARTS,
    APPROACH_LOOSE_STARTS_6X,
    APPROACH_ONE_BUDGET,
    APPROACH_SEES_KEEPER,
    APPROACH_WHILE_STALLED,
    CLEARANCE_BLOCKED_RUNS_ON,
    DRIBBLE_AIM_FINE,
    DRIBBLE_AIMED_TO_SHOOT,
    DRIBBLE_TO_RANGE,
    FREE_BACKS_OFF,
    FREE_BY_POSE,
    FREE_BY_POSE_AT_KEEPER,
    PINNED_PLAYS_ON,
    SHOOT_AT_REST,
    SHOOT_AWAY_FACING_ANYWHERE,
    SHOT_BLOCKED_RUNS_ON,
    TURN_DRIVES_ON,
    TURN_IN_DOMAIN,
    TURN_SEES_WALL,
    TURN_SPEED_FITTED,
)
from learner_node.skills import SKILL_NAMES
from learner_node.trainer import train
from sim_node.config import NORMAL_KICKER, STRONG_KICKER, KickerConfig, WorldConfig
from sim_node.handcoded import HandCodedPlayer
from sim_node.scenarios import reset
from sim_node.world import World
from worldmodel_node.model import EpisodeEnd

GAME_SEED_OFFSET = 1000
"""The game world of seed k is seeded k + 1000, apart from the pre-training world k."""
PRETRAIN_EXECUTIONS = 1000
"""Pre-training executions per skill (times its ``pretrain_factor``: 16,000 for shootGoal, 3,000
for approachBall) of an experiment's learners by default, and of ``make demo``'s."""


@dataclass(frozen=True)
class Task:
    """One variant of one experiment with one seed."""

    experiment: str
    variant: str
    seed: int
    episodes: int
    pretrain: int
    pretrained_dir: str | None = None
    """Where pre-trained agents are kept and shared between tasks (``pretraining``); None:
    every task pre-trains its own."""


@dataclass(frozen=True)
class Setting:
    """Who plays one variant, in which scenario, with which kicker in the game and before it."""

    scenario: str
    agent: AgentConfig | None = None
    """The learner's configuration; None: the hand-coded player drives the learner's robot."""
    speed: float = 1.0
    """The hand-coded player's speed relative to the robot's limits (no learner)."""
    kicker: KickerConfig = NORMAL_KICKER
    """The learner's kicker in the game."""
    pretrain_kicker: KickerConfig = NORMAL_KICKER
    """The learner's kicker while its skills are pre-trained alone."""
    greedy_after: bool = False
    """After the task's episodes of learning, play as many again greedily (no exploration, no
    learning, at either level) and report only those."""
    selector_from: AgentConfig | None = None
    """With ``greedy_after``: play the greedy episodes with the selector of a second learner,
    trained as ``agent`` was (the same seeds and episodes) but with this configuration, over
    this learner's skills. It crosses fig1's two learners: whose skills, whose selector."""
    pretrained_skills: tuple[str, ...] = ()
    """With ``greedy_after``: these skills play the greedy episodes with the weights they had
    after pre-training, what the game's learning did to them undone; the selector and the
    other skills are the learner's after its game. It swaps one skill at a time."""
    episode_timeout: float | None = None
    """Simulated seconds per game episode (a learner only); None: the scenario's own."""

    def __post_init__(self) -> None:
        if self.episode_timeout is not None and not (self.agent and self.episode_timeout > 0):
            raise ValueError('Setting: episode_timeout needs a learner (agent) and must be '
                             f'positive, not {self.episode_timeout}')
        for option, used in (('selector_from', self.selector_from is not None),
                             ('pretrained_skills', bool(self.pretrained_skills))):
            if used and not (self.greedy_after and self.agent):
                raise ValueError(f'Setting: {option} needs a learner (agent) and greedy_after')
        unknown = sorted(set(self.pretrained_skills) - set(SKILL_NAMES))
        if unknown:
            raise ValueError(f'Setting: pretrained_skills names no skill: {", ".join(unknown)} '
                             f'(the skills: {", ".join(SKILL_NAMES)})')


def handcoded_episode(world: World, scenario: str, speed: float = 1.0) -> EpisodeSummary:
    """One episode of the hand-coded player driving the learner robot at ``speed`` x its limits.

    The return is counted as the learner's selection level counts it (``cycle_reward``).
    """
    robot = world.config.robot
    player = HandCodedPlayer(world.config.field, replace(
        robot, max_v=robot.max_v * speed, max_omega=robot.max_omega * speed))
    model = reset(world, scenario, world.done or EpisodeEnd.NONE)
    start = score = (model.goals_for, model.goals_against)
    episode_return, steps, use, last_kick = 0.0, 0, Counter(), ''
    while world.done is None:
        command = player(model)
        if command[2] and model.ball_in_fingers:
            last_kick = player.skill
        model = world.step(*command)
        use[player.skill] += 1
        steps += 1
        now = (model.goals_for, model.goals_against)
        episode_return += cycle_reward(score, now)
        score = now
    return EpisodeSummary(0, episode_return, steps, world.done.name, score[0] - start[0],
                          score[1] - start[1], use, last_kick=last_kick)


def pretrained(task: Task, config: AgentConfig,
               kicker: KickerConfig = NORMAL_KICKER) -> HierarchicalAgent:
    """An agent whose skills were pre-trained alone (with ``kicker``), then switched to ``config``.

    Pre-training always learns, whatever ``config.learn_skills`` says for the game after it.
    """
    agent = pretrained_agent(task.seed, task.pretrain, config, kicker, task.pretrained_dir)
    agent.config.learn_skills = config.learn_skills
    agent.apply_switches()
    return agent


def game_world(setting: Setting, task: Task) -> World:
    """A fresh game world of one task: its kicker, seeded ``task.seed + GAME_SEED_OFFSET``."""
    return World(WorldConfig(kicker=setting.kicker), seed=task.seed + GAME_SEED_OFFSET)


def play(setting: Setting, task: Task) -> list[EpisodeSummary]:
    """The episodes of one task: the learner (pre-trained first) or the hand-coded player."""
    world = game_world(setting, task)
    if setting.agent is None:
        return [replace(handcoded_episode(world, setting.scenario, setting.speed), episode=i + 1)
                for i in range(task.episodes)]
    agent = pretrained(task, setting.agent, setting.pretrain_kicker)
    kept = {name: agent.skills[name].learner.weights.copy()
            for name in setting.pretrained_skills}
    timeout = setting.episode_timeout
    episodes = train(agent, world, setting.scenario, task.episodes, episode_timeout=timeout)
    if not setting.greedy_after:
        return episodes
    for name, weights in kept.items():
        agent.skills[name].learner.weights = weights
    if setting.selector_from is not None:
        other = pretrained(task, setting.selector_from, setting.pretrain_kicker)
        train(other, game_world(setting, task), setting.scenario, task.episodes,
              episode_timeout=timeout)
        agent.selector = other.selector
    freeze(agent)
    return train(agent, world, setting.scenario, task.episodes, episode_timeout=timeout)


DEMO_EPISODES = 150
"""Episodes of ``make demo``, and of each task of ``experiment demo``."""
DEMO_EPISODE_TIMEOUT = 20.0
"""Simulated seconds per episode of ``make demo`` (a third of the goalkeeper scenario's), so
that its 150 episodes take about a minute and a half through the graph."""

BOTH_LEVELS_GREEDY = Setting('goalkeeper', AgentConfig(), greedy_after=True)
"""fig1's both-levels learner, played greedily after its episodes: crossed and swapped
start from it, so their both_levels tasks are the same (the same CSV for the same seed)."""

VARIANTS: dict[str, dict[str, Setting]] = {
    'fig1': {
        'skills_and_selection': Setting('goalkeeper', AgentConfig()),
        'selection_only': Setting('goalkeeper', AgentConfig(learn_skills=False)),
        'handcoded': Setting('goalkeeper'),
    },
    'fig2': {
        'normal_kicker': Setting('handcoded', AgentConfig(), kicker=NORMAL_KICKER,
                                 pretrain_kicker=STRONG_KICKER),
        'strong_kicker': Setting('handcoded', AgentConfig(), kicker=STRONG_KICKER,
                                 pretrain_kicker=STRONG_KICKER),
        'handcoded': Setting('handcoded'),
    },
    'fig3': {
        'skills_and_selection': Setting('goalkeeper', AgentConfig()),
        'skills_only_random_selection': Setting(
            'goalkeeper', AgentConfig(learn_selection=False, random_selection=True)),
        'selection_only': Setting('goalkeeper', AgentConfig(learn_skills=False)),
    },
    'goals': {
        'learner': Setting('goalkeeper', AgentConfig()),
        'learner_greedy': Setting('goalkeeper', AgentConfig(), greedy_after=True),
        'handcoded_full_speed': Setting('goalkeeper'),
        'handcoded_third_speed': Setting('goalkeeper', speed=1.0 / 3.0),
    },
    'crossed': {
        'both_levels': BOTH_LEVELS_GREEDY,
        'selection_only': Setting('goalkeeper', AgentConfig(learn_skills=False),
                                  greedy_after=True),
        'pretrained_skills_both_levels_selector': Setting(
            'goalkeeper', AgentConfig(learn_skills=False), greedy_after=True,
            selector_from=AgentConfig()),
        'game_skills_selection_only_selector': Setting(
            'goalkeeper', AgentConfig(), greedy_after=True,
            selector_from=AgentConfig(learn_skills=False)),
    },
    'swapped': {
        'both_levels': BOTH_LEVELS_GREEDY,
        **{f'pretrained_{name}': replace(BOTH_LEVELS_GREEDY, pretrained_skills=(name,))
           for name in SKILL_NAMES},
    },
    'demo': {
        'learner': Setting('goalkeeper', AgentConfig(), episode_timeout=DEMO_EPISODE_TIMEOUT),
    },
    'ablation': {
        'all_changes': Setting('goalkeeper', AgentConfig()),
        'joint_selector_tiling': Setting('goalkeeper', AgentConfig(selector_groups=None)),
        # tried: the per-object tilings and the joint one together (README)
        'selector_groups_and_joint': Setting('goalkeeper', AgentConfig(
            selector_groups=SELECTOR_GROUPS_AND_JOINT)),
        'timeouts_not_bootstrapped': Setting('goalkeeper',
                                             AgentConfig(bootstrap_timeouts=False)),
        'paper_step_reward': Setting('goalkeeper', AgentConfig(selection_step_reward=-1.0)),
        'old_selector': Setting('goalkeeper', AgentConfig(
            selector_groups=None, bootstrap_timeouts=False, selection_step_reward=-1.0)),
        'clear_facing_anywhere': Setting('goalkeeper', AgentConfig(
            skill_overrides=(('shootAway', SHOOT_AWAY_FACING_ANYWHERE),))),
        'dribble_to_range': Setting('goalkeeper', AgentConfig(
            skill_overrides=(('dribbleBall', DRIBBLE_TO_RANGE),))),
        'approach_while_stalled': Setting('goalkeeper', AgentConfig(
            skill_overrides=(('approachBall', APPROACH_WHILE_STALLED),))),
        'shoot_at_rest': Setting('goalkeeper', AgentConfig(
            skill_overrides=(('shootGoal', SHOOT_AT_REST),))),
        'approach_pretraining_1x': Setting('goalkeeper', AgentConfig(
            skill_overrides=(('approachBall', APPROACH_ONE_BUDGET),))),
        'approach_pretraining_5x': Setting('goalkeeper', AgentConfig(
            skill_overrides=(('approachBall', APPROACH_FIVE_BUDGETS),))),
        'approach_drives_on_too_fast': Setting('goalkeeper', AgentConfig(
            skill_overrides=(('approachBall', APPROACH_DRIVES_ON),))),
        'approach_blind_to_reach': Setting('goalkeeper', AgentConfig(
            skill_overrides=(('approachBall', APPROACH_BLIND_TO_REACH),))),
        'approach_fixed_turns': Setting('goalkeeper', AgentConfig(
            skill_overrides=(('approachBall', APPROACH_FIXED_TURNS),))),
        # not a change taken back but one tried and not adopted (README), on fixed turns
        'approach_features_fitted': Setting('goalkeeper', AgentConfig(
            skill_overrides=(('approachBall', APPROACH_FITTED),))),
        'approach_bearing_fine': Setting('goalkeeper', AgentConfig(
            skill_overrides=(('approachBall', APPROACH_BEARING_FINE),))),
        'approach_loose_starts': Setting('goalkeeper', AgentConfig(
            skill_overrides=(('approachBall', APPROACH_LOOSE_STARTS),))),
        'approach_loose_starts_6x': Setting('goalkeeper', AgentConfig(
            skill_overrides=(('approachBall', APPROACH_LOOSE_STARTS_6X),))),
        'approach_sees_keeper': Setting('goalkeeper', AgentConfig(
            skill_overrides=(('approachBall', APPROACH_SEES_KEEPER),))),
        'approach_blind_near_keeper': Setting('goalkeeper', AgentConfig(
            skill_overrides=(('approachBall', APPROACH_BLIND_NEAR_KEEPER),))),
        'turn_drives_on': Setting('goalkeeper', AgentConfig(
            skill_overrides=(('turnBall', TURN_DRIVES_ON),))),
        # tried: turnBall seeing the wall ahead (README)
        'turn_sees_wall': Setting('goalkeeper', AgentConfig(
            skill_overrides=(('turnBall', TURN_SEES_WALL),))),
        'approach_any_speed_turn_drives_on': Setting('goalkeeper', AgentConfig(
            skill_overrides=(('approachBall', APPROACH_ANY_SPEED), ('turnBall', TURN_DRIVES_ON)))),
        'free_backs_off': Setting('goalkeeper', AgentConfig(
            skill_overrides=(('freeFromStall', FREE_BACKS_OFF),))),
        'kicks_blocked_run_on': Setting('goalkeeper', AgentConfig(
            skill_overrides=(('shootGoal', SHOT_BLOCKED_RUNS_ON),
                             ('shootAway', CLEARANCE_BLOCKED_RUNS_ON)))),
        'pinned_plays_on': Setting('goalkeeper', AgentConfig(skill_overrides=PINNED_PLAYS_ON)),
        'free_by_pose': Setting('goalkeeper', AgentConfig(
            skill_overrides=(('freeFromStall', FREE_BY_POSE),))),
        'free_by_pose_at_keeper': Setting('goalkeeper', AgentConfig(
            skill_overrides=(('freeFromStall', FREE_BY_POSE_AT_KEEPER),))),
        # tried in their scenarios with tools/skill_scan.py, not adopted (README)
        'approach_finger_gap': Setting('goalkeeper', AgentConfig(
            skill_overrides=(('approachBall', APPROACH_FINGER_GAP),))),
        'approach_arrival_level': Setting('goalkeeper', AgentConfig(
            skill_overrides=(('approachBall', APPROACH_ARRIVAL_LEVEL),))),
        'turn_speed_fitted': Setting('goalkeeper', AgentConfig(
            skill_overrides=(('turnBall', TURN_SPEED_FITTED),))),
        'turn_in_domain': Setting('goalkeeper', AgentConfig(
            skill_overrides=(('turnBall', TURN_IN_DOMAIN),))),
        'dribble_aimed_to_shoot': Setting('goalkeeper', AgentConfig(
            skill_overrides=(('dribbleBall', DRIBBLE_AIMED_TO_SHOOT),))),
        'dribble_aim_fine': Setting('goalkeeper', AgentConfig(
            skill_overrides=(('dribbleBall', DRIBBLE_AIM_FINE),))),
    },
}
"""The tasks of each experiment that plays games: variant name -> setting."""
DERIVED = {'table1': 'fig2'}
"""Experiments computed from another's episodes: name -> the experiment that plays them."""
EXPERIMENTS = ('fig1', 'crossed', 'swapped', 'fig2', 'table1', 'fig3', 'goals', 'demo',
               'ablation')
DEFAULT_EPISODES = {'fig1': 500, 'crossed': 500, 'swapped': 500, 'fig2': 6000, 'table1': 6000,
                    'fig3': 500, 'goals': 500, 'demo': DEMO_EPISODES, 'ablation': 500}
