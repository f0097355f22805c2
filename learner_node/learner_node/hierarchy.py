"""The hierarchy: an SMDP skill selector over seven skills, both levels learning at once.

The selector learns by Q(lambda), each skill by Sarsa(lambda).

Each 10 Hz cycle the agent gets the features of the new world model and returns a command. A
running skill takes one Sarsa step (reward -1, +100 on success, -100 on failure); when it ends,
the selector takes one SMDP step with the reward accumulated meanwhile (-0.1 per cycle, +100
for a goal scored, -100 for one conceded) and the skill's duration, and picks the next skill
among those that apply. The selector tiles its state per object (``SELECTOR_GROUPS``), and a
step cut by the episode's time limit is learned as a truncation. ``learn_skills`` and
``learn_selection`` switch each level's learning; with ``random_selection`` the selector picks
uniformly. ``interrupt`` (off by default, as in the
paper) ends a skill early when another's value is clearly higher (Sutton, Precup & Singh 1999).
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field, replace

import numpy as np

from learner_node.linear import LearningParams, SarsaLambda, SmdpQLambda
from learner_node.skills import (
    FAILURE_REWARD,
    SKILL_NAMES,
    SKILLS,
    STEP_REWARD,
    SUCCESS_REWARD,
    Progress,
    Skill,
)
from learner_node.tilecoding import Dimension, TileCoder, TileGroups
from sim_node.config import RobotConfig
from worldmodel_node.features import Features

Command = tuple[float, float, bool]
STOP_COMMAND: Command = (0.0, 0.0, False)
GOAL_REWARD = 100.0
"""Selection level: reward for a goal scored (its negative for a goal conceded)."""
PI = np.pi
SELECTOR_DIMS = (
    Dimension('ball_dist', 0.0, 10.0, 5), Dimension('ball_angle', -PI, PI, 8, wrap=True),
    Dimension('opp_dist', 0.0, 10.0, 4), Dimension('opp_angle', -PI, PI, 6, wrap=True),
    Dimension('goal_dist', 0.0, 10.0, 5), Dimension('goal_angle', -PI, PI, 8, wrap=True),
    Dimension('ball_visible', -0.5, 1.5, 2), Dimension('opp_visible', -0.5, 1.5, 2),
)
"""The paper's selector state: angle and distance to ball, opponent and goal; the two flags."""
SELECTOR_GROUPS = (
    ('ball_dist', 'ball_angle', 'ball_visible'), ('opp_dist', 'opp_angle', 'opp_visible'),
    ('goal_dist', 'goal_angle'), ('ball_dist', 'ball_angle', 'goal_dist', 'goal_angle'),
)
"""Per-object tilings of the selector's state: the ball, the opponent, the goal, and the ball
against the goal. One joint tiling of all eight features visited each (tile, option) only 3-4
times in 500 episodes, so the optimistic initial 0 drove the choices."""
SELECTOR_GROUPS_AND_JOINT = (*SELECTOR_GROUPS, tuple(d.name for d in SELECTOR_DIMS))
"""Tried (the ablation's ``selector_groups_and_joint``): the per-object tilings and the one
joint tiling together, for the per-object groups' quick generalisation and the joint
tiling's resolution (re-measured with this design, the joint tiling alone ends higher over the
last 100 episodes but learns slower)."""
SELECTION_STEP_REWARD = -0.1
"""Selection level: reward per cycle. Small beside a goal, so that conceding (-100) is never
worth more than playing on to the time limit (600 cycles: -60). The paper's -1 per cycle made
a quick own goal (about -120) far better than a timeout (-600)."""


def cycle_reward(before: tuple[int, int], now: tuple[int, int],
                 step: float = SELECTION_STEP_REWARD) -> float:
    """Selection-level reward of one cycle from the score (for, against) before and after it.

    ``step`` per cycle, +-100 a goal. Only a rising count is a goal: a score that falls (a
    restarted source) rewards nothing.
    """
    scored, conceded = max(0, now[0] - before[0]), max(0, now[1] - before[1])
    return step + GOAL_REWARD * (scored - conceded)


@dataclass
class AgentConfig:
    """Everything the agent is built from (defaults: the paper's values)."""

    skill_params: LearningParams = field(default_factory=LearningParams)
    """Sarsa(lambda) inside the skills: gamma 1.0, alpha 0.1, epsilon 0.05, lambda 0.8."""
    selection_params: LearningParams = field(
        default_factory=lambda: LearningParams(alpha=0.1, gamma=1.0, lam=0.8, epsilon=0.3))
    """Q(lambda) of the selector; exploration is high at this level."""
    learn_skills: bool = True
    learn_selection: bool = True
    random_selection: bool = False
    interrupt: bool = False
    """End a skill early when another applicable one is worth ``interrupt_margin`` more."""
    interrupt_margin: float = 10.0
    selector_tilings: int = 8
    """Tilings of each selector group (or of the one joint tiling)."""
    selector_table_size: int = 2**15
    selector_groups: tuple[tuple[str, ...], ...] | None = SELECTOR_GROUPS
    """Per-object tilings of the selector state; None: one joint tiling (the old design)."""
    selection_step_reward: float = SELECTION_STEP_REWARD
    """Selection-level reward per cycle (the paper: -1)."""
    bootstrap_timeouts: bool = True
    """Learn the selector's step cut by a time limit towards the value where it was cut
    (a truncation); False: drop it unlearned (the old design)."""
    skill_overrides: tuple[tuple[str, Skill], ...] = ()
    """(skill name, definition) pairs that replace those skills of skills.py (ablations: a
    design of skill_variants.py, such as ``APPROACH_FITTED`` or ``DRIBBLE_TO_RANGE``)."""
    robot: RobotConfig = field(default_factory=RobotConfig)

    def __post_init__(self) -> None:
        unknown = sorted({name for name, _ in self.skill_overrides} - set(SKILL_NAMES))
        if unknown:
            raise ValueError(f'skill_overrides names unknown skills: {", ".join(unknown)}')
        misnamed = sorted(name for name, skill in self.skill_overrides if skill.name != name)
        if misnamed:
            raise ValueError(f'skill_overrides gives other skills for: {", ".join(misnamed)}')

    def skill(self, name: str) -> Skill:
        """A skill's definition under this configuration (replaced if asked)."""
        return dict(self.skill_overrides).get(name, SKILLS[name])


class SkillRunner:
    """One skill's learner and the state of its current execution."""

    def __init__(self, skill: Skill, params: LearningParams, rng: np.random.Generator,
                 robot: RobotConfig) -> None:
        self.skill = skill
        self.robot = robot
        coder = (TileCoder(skill.dims, skill.tilings, skill.table_size) if skill.groups is None
                 else TileGroups(skill.dims, skill.groups, skill.tilings, skill.table_size))
        self.learner = SarsaLambda(coder, len(skill.actions), params, rng)
        self.progress = Progress()
        self.steps = 0
        """Actions taken by this skill since the learner was made (checkpointed)."""
        self.execution_return = 0.0
        """The skill-level return of the current execution so far."""
        self._action = -1
        self._held = False
        self._charged = False
        self._kicking = False
        self._pending = 0.0

    def _command(self, action: int, f: Features) -> Command:
        self._action = action
        v, omega, kick = self.skill.actions[action]
        self._kicking = kick
        turn = self.skill.turn_fraction(omega, f, self.robot.max_omega)
        return v * self.robot.max_v, turn * self.robot.max_omega, kick

    def reset_progress(self, f: Features) -> None:
        """Start judging a new execution from situation ``f``."""
        self.progress = Progress(goals_for=f.goals_for, goals_against=f.goals_against,
                                 start=(f.x, f.y))
        self._held = f.ball_in_fingers
        self._charged = f.kick_ready
        self._pending = 0.0
        """Reward of the cycles spent waiting for a kick's outcome (``kick_ends_choice``)."""

    def judge(self, f: Features, kicked: bool) -> str:
        """How the execution stands after an action led to ``f``.

        'success', 'failure' (a timeout is one) or 'running'; ``kicked``: the action commanded
        a kick.
        """
        p = self.progress
        p.cycles += 1
        if kicked and self._held:
            p.kicked = True
            if self._charged and p.kicked_at < 0:
                p.kicked_at = p.cycles
        p.since_release = 0 if f.ball_in_fingers else p.since_release + 1
        p.free_cycles = 0 if f.stalled else p.free_cycles + 1
        self._held, self._charged = f.ball_in_fingers, f.kick_ready
        if self.skill.success(f, p):
            return 'success'
        if self.skill.failure(f, p) or p.cycles >= self.skill.max_cycles:
            return 'failure'
        return 'running'

    def start(self, f: Features) -> Command:
        """Begin an execution in a situation; the first command."""
        self.reset_progress(f)
        self.steps += 1
        self.execution_return = 0.0
        return self._command(self.learner.begin(self.skill.state(f)), f)

    def step(self, f: Features) -> tuple[Command | None, str]:
        """Learn from the last action's outcome; the next command, or None and how it ended."""
        outcome = self.judge(f, self._kicking)
        p = self.progress
        if outcome != 'running':
            reward = STEP_REWARD + (SUCCESS_REWARD if outcome == 'success' else FAILURE_REWARD)
            self.execution_return += reward
            self.learner.step(self._pending + reward, None, terminal=True)
            return None, outcome
        self.execution_return += STEP_REWARD
        if self.skill.kick_ends_choice and p.kicked and not f.ball_in_fingers:
            self._pending += STEP_REWARD  # waiting for the kick's outcome: no choice to make
            self._kicking = False
            return STOP_COMMAND, outcome
        self.steps += 1
        return self._command(self.learner.step(STEP_REWARD, self.skill.state(f)), f), outcome

    def abandon(self) -> None:
        """End the execution without learning from it (episode over, interrupted, input jump)."""
        self.learner.abandon()


class HierarchicalAgent:
    """Skill selection over the seven skills, both levels learning at once."""

    def __init__(self, config: AgentConfig | None = None, seed: int = 0) -> None:
        self.config = config or AgentConfig()
        c = self.config
        self.rng = np.random.default_rng(seed)
        self.skills = {name: SkillRunner(c.skill(name), c.skill_params, self.rng, c.robot)
                       for name in SKILL_NAMES}
        coder = (TileCoder(SELECTOR_DIMS, c.selector_tilings, c.selector_table_size)
                 if c.selector_groups is None else
                 TileGroups(SELECTOR_DIMS, c.selector_groups, c.selector_tilings,
                            c.selector_table_size))
        self.selector = SmdpQLambda(coder, len(SKILL_NAMES), c.selection_params, self.rng)
        self.episodes = 0
        """Episodes finished since the very first start (checkpointed)."""
        self.total_steps = 0
        """Decision cycles since the very first start (checkpointed)."""
        self.active: str | None = None
        """The running skill."""
        self.skill_age = 0
        self.episode_return = 0.0
        self.episode_steps = 0
        self.episode_skill_use: Counter = Counter()
        """Executions started per skill in the current episode."""
        self.episode_owning: Counter = Counter()
        """Skills chosen while owning the ball in the current episode (Table 1)."""
        self.episode_outcomes: Counter = Counter()
        """Executions of the current episode that ended, per (skill, 'success'|'failure')."""
        self.episode_skill_return: Counter = Counter()
        """Sum of the skill-level returns of those executions, per skill (Figure 3)."""
        self.last_kick = ''
        """The skill that last kicked the ball from the fingers in the current episode."""
        self.owning_choices: Counter = Counter()
        """Skills chosen while owning the ball, since the agent was made (Table 1)."""
        self._option_reward = 0.0
        self._option_cycles = 0
        self._chosen_value: float | None = None
        """The selector's value of the running option when it was chosen."""
        self._options: list[tuple[float, float, int]] = []
        """The episode's finished options: chosen value, reward received (discounted within
        it) and cycles, for ``episode_calibration``."""
        self._score = (0, 0)
        self._last: Features | None = None
        """The situation the agent last acted in (where a time limit cuts an episode)."""
        self.apply_switches()

    # --- switches -----------------------------------------------------------------------

    def apply_switches(self) -> None:
        """Make the learners follow the config's learning switches (call after changing them).

        The selector follows at once (its next update is at the next choice); a running skill
        keeps the setting it began with until it ends, so the switch takes effect with the
        next skill and no execution is learned in part.
        """
        for name, runner in self.skills.items():
            if name != self.active:
                runner.learner.learning = self.config.learn_skills
        self.selector.learning = self.config.learn_selection

    # --- selection ------------------------------------------------------------------------

    def _selector_state(self, f: Features) -> list[float]:
        return [float(getattr(f, d.name)) for d in SELECTOR_DIMS]

    def _allowed(self, f: Features) -> list[bool]:
        return [self.skills[name].skill.applicable(f) for name in SKILL_NAMES]

    def _begin_skill(self, option: int, f: Features, allowed: list[bool]) -> Command:
        if self.config.random_selection:
            option = int(self.rng.choice(np.flatnonzero(allowed)))
        name = SKILL_NAMES[option]
        self.active, self.skill_age = name, 0
        self._option_reward, self._option_cycles = 0.0, 0
        self._chosen_value = self.selector.choice_values[option]
        self.episode_skill_use[name] += 1
        self.skills[name].learner.learning = self.config.learn_skills
        if f.ball_in_fingers:
            self.owning_choices[name] += 1
            self.episode_owning[name] += 1
        return self.skills[name].start(f)

    def _select(self, f: Features) -> Command:
        """Close the selector's step for the finished skill and start the next one."""
        self._close_option()
        allowed = self._allowed(f)
        state = self._selector_state(f)
        if self.selector.active:
            option = self.selector.step(self._option_reward, max(1, self._option_cycles), state,
                                        allowed=allowed)
        else:
            option = self.selector.begin(state, allowed)
        return self._begin_skill(option, f, allowed)

    # --- cycles ---------------------------------------------------------------------------

    def _cycle_reward(self, f: Features) -> float:
        """Selection-level reward of the last cycle: -1, +-100 for a goal."""
        reward = cycle_reward(self._score, (f.goals_for, f.goals_against),
                              self.config.selection_step_reward)
        self._score = (f.goals_for, f.goals_against)
        return reward

    def _running_option(self) -> list[tuple[float, float, int]]:
        """The running option as ``_options`` keeps one (none: an empty list)."""
        if self._chosen_value is None:
            return []
        return [(self._chosen_value, self._option_reward, self._option_cycles)]

    def _close_option(self) -> None:
        """Keep the running option's chosen value and what it received, as it ends."""
        self._options += self._running_option()
        self._chosen_value = None

    def episode_calibration(self) -> tuple[int, float, float]:
        """The episode's selector choices so far, their values summed, their returns summed.

        Values as chosen, returns as received from each choice to the episode's end. Per choice
        they show whether the values have learned what the choices bring: a value far above
        what is received is an optimistic one. The return after a choice is its option's reward
        plus, discounted by its length, the return after the next choice; a time limit ends it
        (no bootstrap).
        """
        options = self._options + self._running_option()
        gamma, after, chosen, received = self.config.selection_params.gamma, 0.0, 0.0, 0.0
        for value, reward, cycles in reversed(options):
            after = reward + gamma ** cycles * after
            chosen += value
            received += after
        return len(options), chosen, received

    def begin_episode(self, f: Features) -> Command:
        """The first command of an episode."""
        self.abandon()
        self._options = []
        self._score = (f.goals_for, f.goals_against)
        self.episode_return, self.episode_steps = 0.0, 0
        self.episode_skill_use = Counter()
        self.episode_owning = Counter()
        self.episode_outcomes = Counter()
        self.episode_skill_return = Counter()
        self.last_kick = ''
        return self._act(f)

    def _take_reward(self, f: Features) -> None:
        """Add the last cycle's reward to the episode and, discounted, to the running skill's."""
        reward = self._cycle_reward(f)
        self.episode_return += reward
        self._option_reward += self.config.selection_params.gamma ** self._option_cycles * reward
        self._option_cycles += 1

    def act(self, f: Features) -> Command:
        """Learn from the last cycle's outcome and return the command for this one."""
        self._take_reward(f)
        return self._act(f)

    def _act(self, f: Features) -> Command:
        self._last = f
        self.total_steps += 1
        self.episode_steps += 1
        command = self._continue(f)
        if command is None:
            command = self._select(f)
        if command[2] and f.ball_in_fingers:
            self.last_kick = self.active
        return command

    def _continue(self, f: Features) -> Command | None:
        """The running skill's next command; None when none runs, it ended or is interrupted."""
        if self.active is None:
            return None
        runner = self.skills[self.active]
        if self.config.interrupt and self._should_interrupt(f):
            runner.abandon()
            return None
        command = self._step_skill(runner, f)
        if command is not None:
            self.skill_age += 1
        return command

    def _step_skill(self, runner: SkillRunner, f: Features) -> Command | None:
        """One step of the running skill; None when it ended (its outcome and return counted)."""
        command, outcome = runner.step(f)
        if command is None:
            name = runner.skill.name
            self.episode_outcomes[name, outcome] += 1
            self.episode_skill_return[name] += runner.execution_return
        return command

    def _should_interrupt(self, f: Features) -> bool:
        allowed = self._allowed(f)
        q = self.selector.state_values(self._selector_state(f))
        current = SKILL_NAMES.index(self.active)
        return bool(q[np.array(allowed)].max() > q[current] + self.config.interrupt_margin)

    def end_episode(self, f: Features) -> None:
        """The episode ended with a goal in situation ``f`` (a terminal state).

        The running skill gets its last step (a goal can be its success); if it would go on,
        it is abandoned. The selector's last step is terminal.
        """
        self._take_reward(f)
        if self.active is not None:
            runner = self.skills[self.active]
            if self._step_skill(runner, f) is not None:
                runner.abandon()
        if self.selector.active:
            self.selector.step(self._option_reward, self._option_cycles, None, terminal=True)
        self._close_option()
        self.active = None
        self.episodes += 1

    def truncate_episode(self, timeout: bool = False) -> None:
        """The episode was cut off (``timeout``: by its time limit; else reset from outside).

        No terminal state. A time limit is a truncation: with ``bootstrap_timeouts`` the
        selector's open step is learned towards the value of the situation where it was cut;
        otherwise (and after a reset) the open steps are closed without an update. The
        episode is counted.
        """
        c = self.config
        if (timeout and c.bootstrap_timeouts and self.selector.active and self._option_cycles
                and self._last is not None):
            self.selector.truncate(self._option_reward, self._option_cycles,
                                   self._selector_state(self._last), self._allowed(self._last))
        self.abandon()
        self.episodes += 1

    def abandon(self) -> None:
        """Close every open step without a TD update (source change, stale input, new episode)."""
        self._close_option()
        if self.active is not None:
            self.skills[self.active].abandon()
        self.selector.abandon()
        self.active = None
        self._option_reward, self._option_cycles = 0.0, 0

    def selector_values(self, f: Features) -> np.ndarray:
        """The selector's Q-values in a situation, in ``SKILL_NAMES`` order."""
        return self.selector.state_values(self._selector_state(f))

    @property
    def refused_updates(self) -> int:
        """TD updates refused anywhere in the hierarchy (NaN or infinite errors)."""
        return self.selector.refused_updates + sum(
            r.learner.refused_updates for r in self.skills.values())


def freeze(agent: HierarchicalAgent) -> None:
    """Make an agent act greedily at both levels and learn nothing (to evaluate its policy)."""
    agent.config.learn_skills = agent.config.learn_selection = False
    agent.config.random_selection = False
    for learner in (agent.selector, *(r.learner for r in agent.skills.values())):
        learner.params = replace(learner.params, epsilon=0.0)
    agent.apply_switches()
