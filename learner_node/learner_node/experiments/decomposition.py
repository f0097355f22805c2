"""How good the learned skills are, apart from the selector: the skills experiment's measures.

Two measures, each for learned (greedy, frozen) and hand-coded skills:

- in each skill's own scenario: success rate, cycles to success and the speed driven;
- in the static-goalkeeper game under the hand-coded player's choice of skill, made when the
  running skill ends (as the SMDP selector chooses): the return per episode, with every skill
  hand-coded, every skill learned, or one learned skill swapped in among hand-coded ones; and
  how each skill's executions went there (``GameExecutions``: how many, how many succeeded,
  how long they took, how the others failed, how many own goals went in while it ran, and
  how they fared by where they began: at the opponent, at a wall, or in the open), which shows
  where a gap in the return comes from.

With the choice fixed, a gap between learned and hand-coded returns is the skills' alone: it
is what even a perfect selector could not make up.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Collection, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from learner_node.experiments.pretraining import pretrained_agent
from learner_node.hierarchy import (
    AgentConfig,
    Command,
    HierarchicalAgent,
    SkillRunner,
    cycle_reward,
    freeze,
)
from learner_node.skills import SKILL_NAMES, STEP_REWARD
from learner_node.trainer import STOP, Execution, execute_skill, perceive
from sim_node.config import NORMAL_KICKER, KickerConfig, WorldConfig
from sim_node.handcoded import select_skill
from sim_node.scenarios import reset
from sim_node.world import World
from worldmodel_node.features import Features
from worldmodel_node.field import FieldConfig
from worldmodel_node.model import EpisodeEnd
from worldmodel_node.processing import ProcessingConfig, WorldModelProcessor


@dataclass(frozen=True)
class ScenarioStats:
    """A skill's executions in its own scenario."""

    success_rate: float
    """Share of the judged executions (not cut short by the episode) that succeeded."""
    cycles_to_success: float | None
    """Mean actions of the successful executions (None when none succeeded)."""
    speed: float
    """Mean translational speed over every judged execution, m/s."""
    executions: int
    """Executions judged."""


SCENARIO_WORLD_OFFSET = 1000
"""The skills experiment plays the scenarios of seed k in a world of seed k + this."""
GAME_WORLD_OFFSET = 2000
"""And its game variants in a world of seed k + this."""

MEASURED_IN = {'approachBall': 'approachBall'}
"""Skills measured in a fixed scenario, whatever scenario their definition pre-trains in:
approachBall from balls in view anywhere, where its cycles target was set, so that a design
pre-trained elsewhere (``APPROACH_LOOSE_STARTS``: half its starts a loose ball at the fingers,
which are quick) is timed on the same yardstick."""


def scenario_stats(world: World, agent: HierarchicalAgent, name: str, executions: int,
                   handcoded: bool = False) -> ScenarioStats:
    """``executions`` runs of a skill in its scenario, learned (greedy, no learning) or not.

    The scenario is the skill's own unless ``MEASURED_IN`` names another.
    """
    scenario = MEASURED_IN.get(name)
    return tally([execute_skill(world, agent, name, handcoded, scenario)
                  for _ in range(executions)])


def tally(runs: Sequence[Execution]) -> ScenarioStats:
    """What executions in a scenario came to; those cut short by the episode are not judged."""
    judged = [r for r in runs if r.outcome != 'cut']
    won = [r for r in judged if r.outcome == 'success']
    return ScenarioStats(
        success_rate=len(won) / len(judged) if judged else 0.0,
        cycles_to_success=float(np.mean([r.cycles for r in won])) if won else None,
        speed=float(np.mean([r.speed for r in judged])) if judged else 0.0,
        executions=len(judged))


@dataclass(frozen=True)
class GameExecutions:
    """One skill's executions in the game under the hand-coded choice."""

    per_episode: float
    """Executions started per episode."""
    success_rate: float
    """Share of the ended executions (not cut by the episode's end) that succeeded."""
    cycles_to_success: float | None
    """Mean actions of the successful executions (None when none succeeded)."""
    cycles_per_episode: float
    """Cycles spent in the skill per episode."""
    stalled_failures: float
    """Share of the ended executions that failed with the robot stalled."""
    timeouts: float
    """Share of the ended executions that ran out of their cycles."""
    own_goals_per_episode: float
    """Goals the learner scored against itself per episode while this skill ran, whether or
    not its terms end on one (an own goal costs about 200: the -100 and the goal that would
    have followed)."""
    starts_at_opponent: float
    """Share of the executions that began with the opponent seen within ``NEAR_OPPONENT``."""
    starts_at_wall: float
    """Share that began within ``NEAR_WALL`` of a wall, the opponent not that near."""
    success_at_opponent: float | None
    """Success rate of the ended executions that began at the opponent (None: none did)."""
    success_at_wall: float | None
    """Success rate of those that began at a wall."""
    success_in_open: float | None
    """Success rate of those that began at neither."""


NEAR_OPPONENT = 0.8
"""An execution begins at the opponent when it is seen this close, m, centre to centre: two
robots' footprints (0.56 x 0.5 m with the fingers) touch between 0.44 and 0.80 m apart, by how
they face each other."""
NEAR_WALL = 0.5
"""An execution begins at a wall when the robot's centre is this close to a side or end wall,
m (its half length is about 0.25)."""
PLACES = ('opponent', 'wall', 'open')
"""Where an execution begins, as ``GameExecutions`` tells them apart."""


def place(f: Features, field: FieldConfig) -> str:
    """Where an execution beginning on ``f`` begins: at the opponent, at a wall, in the open."""
    if f.opp_visible and f.opp_dist < NEAR_OPPONENT:
        return 'opponent'
    if (abs(f.x) > field.half_length - NEAR_WALL
            or abs(f.y) > field.half_width - NEAR_WALL):
        return 'wall'
    return 'open'


class _Tally:
    """Counts one skill's executions as they end (``GameExecutions`` once the games are over)."""

    def __init__(self, field: FieldConfig) -> None:
        self.field = field
        self.stalled = self.timeouts = self.cycles = 0
        self.own_goals = 0
        self.success_cycles: list[int] = []
        self.started_at = dict.fromkeys(PLACES, 0)
        self.ended_at = dict.fromkeys(PLACES, 0)
        self.won_at = dict.fromkeys(PLACES, 0)
        self._place = 'open'

    @property
    def started(self) -> int:
        """Executions begun."""
        return sum(self.started_at.values())

    @property
    def ended(self) -> int:
        """Executions ended (not cut by the episode's end)."""
        return sum(self.ended_at.values())

    def start(self, f: Features) -> None:
        """An execution began on the features ``f``."""
        self._place = place(f, self.field)
        self.started_at[self._place] += 1

    def end(self, runner: SkillRunner, outcome: str, f: Features) -> None:
        """An execution ended with ``outcome`` ('success' or 'failure') on the features ``f``."""
        p = runner.progress
        self.ended_at[self._place] += 1
        self.cycles += p.cycles
        if outcome == 'success':
            self.success_cycles.append(p.cycles)
            self.won_at[self._place] += 1
        elif p.cycles >= runner.skill.max_cycles:
            self.timeouts += 1
        elif f.stalled:
            self.stalled += 1

    def _success_at(self, where: str) -> float | None:
        ended = self.ended_at[where]
        return self.won_at[where] / ended if ended else None

    def summary(self, episodes: int) -> GameExecutions:
        ended, started = max(self.ended, 1), max(self.started, 1)
        won = self.success_cycles
        return GameExecutions(
            per_episode=self.started / episodes, success_rate=len(won) / ended,
            cycles_to_success=float(np.mean(won)) if won else None,
            cycles_per_episode=self.cycles / episodes, stalled_failures=self.stalled / ended,
            timeouts=self.timeouts / ended, own_goals_per_episode=self.own_goals / episodes,
            starts_at_opponent=self.started_at['opponent'] / started,
            starts_at_wall=self.started_at['wall'] / started,
            success_at_opponent=self._success_at('opponent'),
            success_at_wall=self._success_at('wall'), success_in_open=self._success_at('open'))


class _ChosenSkill:
    """One execution under the hand-coded choice: the learned skill acts, or the hand-coded."""

    def __init__(self, runner: SkillRunner, learned: bool, agent: HierarchicalAgent) -> None:
        self.runner, self.learned, self.robot = runner, learned, agent.config.robot
        self._kick = False
        self.outcome = 'running'
        """How the execution stands by the skill's terms: 'running', 'success' or 'failure'."""

    def start(self, f: Features) -> Command:
        if self.learned:
            return self.runner.start(f)
        self.runner.reset_progress(f)
        return self._handcoded(f)

    def _handcoded(self, f: Features) -> Command:
        command = self.runner.skill.handcoded(f, self.robot)
        self._kick = command[2]
        return command

    def step(self, f: Features) -> Command | None:
        """The next command, or None when the execution ended (judged by the skill's terms)."""
        if self.learned:
            command, self.outcome = self.runner.step(f)
            return command
        self.outcome = self.runner.judge(f, self._kick)
        return None if self.outcome != 'running' else self._handcoded(f)


def handcoded_choice_returns(world: World, agent: HierarchicalAgent, learned: Collection[str],
                             episodes: int, scenario: str = 'goalkeeper'
                             ) -> tuple[np.ndarray, dict[str, GameExecutions]]:
    """Returns per episode with the hand-coded choice and the ``learned`` skills swapped in.

    A learned skill is chosen only inside its domain (``Skill.applicable``); where the hand-coded
    choice falls outside it, the choice passes over it to the next of the hand-coded player's
    rules (``select_skill``). Also each chosen skill's executions (``GameExecutions``). The
    agent's skills should be frozen (``freeze``). Rewards are -1 a cycle (the paper's, in which
    the skills' gap was first measured: not the selector's smaller step, which would shrink
    every gap) and +-100 a goal.
    """
    def may_run(name: str, f: Features) -> bool:
        return name not in learned or agent.skills[name].skill.applicable(f)

    returns = []
    tallies: dict[str, _Tally] = defaultdict(lambda: _Tally(world.config.field))
    for _ in range(episodes):
        processor = WorldModelProcessor(ProcessingConfig(field=world.config.field))
        model = reset(world, scenario, world.done or EpisodeEnd.NONE)
        score, total, running = (model.goals_for, model.goals_against), 0.0, None
        while True:
            state = perceive(processor, model)
            if state is None:  # dropped, unanswered: the simulator stops the robot
                command = STOP
            else:
                f = state.features
                command = running.step(f) if running is not None else None
            if command is None:
                if running is not None:
                    tallies[running.runner.skill.name].end(running.runner,
                                                           running.outcome, f)
                    running = None
                if world.done is None:  # none starts on the episode's last world model
                    name = select_skill(f, may_run)
                    running = _ChosenSkill(agent.skills[name], name in learned, agent)
                    tallies[name].start(f)
                    command = running.start(f)
            if world.done is not None:
                break
            model = world.step(*command)
            now = (model.goals_for, model.goals_against)
            total += cycle_reward(score, now, STEP_REWARD)
            if running is not None:  # None: the episode's first world model was refused
                tallies[running.runner.skill.name].own_goals += max(0, now[1] - score[1])
            score = now
        if running is not None:
            running.runner.abandon()
        returns.append(total)
    return np.array(returns), {name: t.summary(episodes) for name, t in tallies.items()}


def measure(seed: int, pretrain_executions: int, executions: int, episodes: int,
            kicker: KickerConfig = NORMAL_KICKER,
            pretrained_dir: str | Path | None = None) -> dict:
    """Every measure of the skills experiment for one seed, as plain numbers.

    Skills are pre-trained alone (seed ``seed``, each skill on draws of its own; shared through
    ``pretrained_dir`` with the other experiments' learners of that seed), then frozen;
    scenarios are played in a world of seed ``seed + SCENARIO_WORLD_OFFSET`` and the game in
    one of ``seed + GAME_WORLD_OFFSET``, so learned and hand-coded skills meet the same
    situations. Each scenario and each game variant starts from the same state of the agent's
    generator (which breaks the ties of greedy choices), so that no variant's draws depend on
    the variants before it.
    """
    agent = pretrained_agent(seed, pretrain_executions, AgentConfig(), kicker, pretrained_dir)
    config = WorldConfig(kicker=kicker)
    freeze(agent)
    draws = agent.rng.bit_generator.state

    def restart(offset: int) -> World:
        """A world of seed ``seed + offset``, the agent's generator set back to ``draws``."""
        agent.rng.bit_generator.state = draws
        return World(config, seed=seed + offset)

    scenarios = {}
    for name in SKILL_NAMES:
        scenarios[name] = {
            who: asdict(scenario_stats(restart(SCENARIO_WORLD_OFFSET), agent, name, executions,
                                       handcoded=who == 'handcoded'))
            for who in ('learned', 'handcoded')}
    variants = {'all_handcoded': (), 'all_learned': SKILL_NAMES,
                **{f'only_{name}': (name,) for name in SKILL_NAMES}}
    game, executions = {}, {}
    for variant, learned in variants.items():
        returns, played = handcoded_choice_returns(restart(GAME_WORLD_OFFSET), agent, learned,
                                                   episodes)
        game[variant] = float(returns.mean())
        executions[variant] = {name: asdict(played[name]) for name in SKILL_NAMES
                               if name in played and (len(learned) != 1 or name in learned)}
    return {'seed': seed, 'scenarios': scenarios, 'game': game, 'game_executions': executions}
