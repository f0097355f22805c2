"""The headless trainer: the hierarchy (or one skill) against the simulator, no ROS in between.

``ros2 run learner_node train`` runs episodes of a scenario, both levels learning unless
switched off, and writes one CSV row per episode; ``--skill NAME`` pre-trains one skill in its
own scenario and ``--skill all`` pre-trains every skill, one after the other. ``--checkpoint``
loads the learner from a file when it exists and saves it there at the end (and every
``--checkpoint-every`` episodes). Ctrl-C or SIGTERM stops it after the running episode (or
pre-training execution) and saves what it learned; the exit status is then 130. The graph's
learner node runs the same objects.
"""

from __future__ import annotations

import argparse
import csv
import sys
from collections import Counter, deque
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from learner_node.checkpoint import CheckpointError, load, save
from learner_node.driver import DriverCommand, EpisodeSummary, LearnerDriver
from learner_node.hierarchy import AgentConfig, HierarchicalAgent
from learner_node.progress import ProgressBar
from learner_node.skills import SKILL_NAMES, SKILLS
from learner_node.stop import INTERRUPTED, StopRequest
from sim_node.scenarios import SCENARIOS, reset
from sim_node.world import World
from worldmodel_node.atomic import atomic_path
from worldmodel_node.model import EpisodeEnd, WorldModel
from worldmodel_node.processing import (
    ProcessingConfig,
    Rejected,
    WorldModelProcessor,
    WorldStateData,
)

CSV_FIELDS = ('episode', 'return', 'steps', 'reason', 'goals_for', 'goals_against',
              *(f'use_{name}' for name in SKILL_NAMES),
              *(f'own_{name}' for name in SKILL_NAMES),
              *(f'success_{name}' for name in SKILL_NAMES),
              *(f'failure_{name}' for name in SKILL_NAMES),
              *(f'skill_return_{name}' for name in SKILL_NAMES), 'last_kick',
              'choices', 'chosen_value', 'received')
"""Per episode: executions started (use_), chosen while owning the ball (own_), ended in
success or failure, the sum of the skill-level returns of those that ended, the skill that
last kicked the ball from the fingers (to whom a goal goes), and the selector's calibration:
its choices, their values when chosen and the returns received from them, each summed."""


def summary_row(summary: EpisodeSummary) -> list:
    """The CSV row of an episode."""
    return [summary.episode, summary.episode_return, summary.steps, summary.reason,
            summary.goals_for, summary.goals_against,
            *(summary.skill_use[name] for name in SKILL_NAMES),
            *(summary.owning_use[name] for name in SKILL_NAMES),
            *(summary.outcomes[name, 'success'] for name in SKILL_NAMES),
            *(summary.outcomes[name, 'failure'] for name in SKILL_NAMES),
            *(summary.skill_return[name] for name in SKILL_NAMES), summary.last_kick,
            summary.choices, summary.chosen_value, summary.received]


STOP = (0.0, 0.0, False)
"""What moves the world when a model gets no answer (v m/s, omega rad/s, kick): sim_node's stop
after its lockstep timeout."""


def perceive(processor: WorldModelProcessor, model: WorldModel) -> WorldStateData | None:
    """The world state of a simulated world model, as the world-model node makes it.

    The simulator's stamp is the receive time. None when the processing refuses the model,
    which the world-model node drops (a ball beyond ``bounds.MAX_SPEED``, as pymunk's warm
    start gave before ``World._advance`` guarded against it).
    """
    state = processor.process(model, model.stamp)
    return None if isinstance(state, Rejected) else state


class HeadlessGame:
    """The world, the world-model processing and the driver in one loop.

    The graph in lockstep without the processes: sim_node, worldmodel_node and learner_node do
    the same steps in the same order, so a seed gives the same episodes.
    """

    def __init__(self, world: World, agent: HierarchicalAgent, scenario: str,
                 episode_timeout: float | None = None) -> None:
        self.world = world
        self.scenario = scenario
        self.episode_timeout = episode_timeout
        self.processor = WorldModelProcessor(ProcessingConfig(field=world.config.field))
        self.driver = LearnerDriver(agent)
        self._model = self._reset(EpisodeEnd.NONE)
        self._command: DriverCommand | None = None

    def _reset(self, reason: EpisodeEnd) -> WorldModel:
        model = reset(self.world, self.scenario, reason)
        if self.episode_timeout:
            self.world.episode_timeout = self.episode_timeout
        return model

    def play(self, episodes: int) -> list[EpisodeSummary]:
        """Run until ``episodes`` more episodes have finished; their summaries."""
        results: list[EpisodeSummary] = []
        while len(results) < episodes:
            if self._command is not None:  # the answer to the current model moves the world
                c = self._command
                self._model = (self._reset(self.world.done) if self.world.done is not None
                               else self.world.step(c.v, c.omega, c.kick))
            state = perceive(self.processor, self._model)
            if state is None:  # dropped, unanswered: the graph's simulator stops the robot
                self._command = DriverCommand(*STOP)
                continue
            finished = self.driver.finished_count
            self._command = self.driver.on_state(state)
            if self.driver.finished_count > finished:
                results.append(self.driver.last)
        return results


def play_episode(world: World, agent: HierarchicalAgent, scenario: str) -> EpisodeSummary:
    """One episode of a scenario from a fresh start, with the hierarchy deciding every cycle."""
    return HeadlessGame(world, agent, scenario).play(1)[0]


@dataclass
class Execution:
    """How one execution of a skill in its scenario went."""

    outcome: str
    """'success', 'failure' or 'cut' (the episode ended first, the skill did not apply, or a
    world model was refused)."""
    cycles: int = 0
    """Actions taken."""
    speed: float = 0.0
    """Mean translational speed driven over those cycles, m/s."""


def execute_skill(world: World, agent: HierarchicalAgent, name: str,
                  handcoded: bool = False, scenario: str | None = None) -> Execution:
    """One execution of a skill in its scenario, seen through the game's world-model processing.

    The skill perceives what it would in the game: ``WorldModelProcessor`` features, with a
    briefly unseen ball remembered. With ``handcoded`` the hand-coded skill acts and the
    learned skill's conditions judge it (no learning). ``scenario``: another scenario to start
    from than the skill's own.
    """
    runner = agent.skills[name]
    skill = runner.skill
    processor = WorldModelProcessor(ProcessingConfig(field=world.config.field))

    state = perceive(processor, reset(world, scenario or skill.scenario,
                                      world.done or EpisodeEnd.NONE))
    if state is None or not skill.applicable(state.features):
        return Execution('cut')
    features = state.features
    if handcoded:
        runner.reset_progress(features)
        command = skill.handcoded(features, agent.config.robot)
    else:
        command = runner.start(features)
    cycles, distance = 0, 0.0
    while True:
        model = world.step(*command)
        state = perceive(processor, model)
        cycles, distance = cycles + 1, distance + abs(model.v)
        if state is None:  # an unphysical world ends the execution, as the episode's end does
            runner.abandon()
            return Execution('cut', cycles, distance / cycles)
        features = state.features
        if handcoded:
            outcome = runner.judge(features, command[2])
            command = skill.handcoded(features, agent.config.robot)
        else:
            command, outcome = runner.step(features)
        if outcome != 'running':
            return Execution(outcome, cycles, distance / cycles)
        if world.done is not None:
            runner.abandon()
            return Execution('cut', cycles, distance / cycles)


def run_skill(world: World, agent: HierarchicalAgent, name: str,
              handcoded: bool = False) -> str:
    """The outcome of one execution of a skill in its scenario (see ``execute_skill``)."""
    return execute_skill(world, agent, name, handcoded).outcome


def success_rate(world: World, agent: HierarchicalAgent, name: str, executions: int,
                 handcoded: bool = False) -> float:
    """Share of successful executions among those that ran to an outcome.

    The skill acts greedily and learns nothing; its switches are restored afterwards.
    """
    learner = agent.skills[name].learner
    learning, params = learner.learning, learner.params
    learner.learning, learner.params = False, replace(params, epsilon=0.0)
    try:
        outcomes = Counter(run_skill(world, agent, name, handcoded) for _ in range(executions))
    finally:
        learner.learning, learner.params = learning, params
    judged = outcomes['success'] + outcomes['failure']
    return outcomes['success'] / judged if judged else 0.0


def write_csv(path: Path, rows: list[list]) -> None:
    """Write per-episode rows (``summary_row``) as CSV with a header, atomically."""
    with atomic_path(path) as tmp, tmp.open('w', newline='') as out:
        writer = csv.writer(out)
        writer.writerow(CSV_FIELDS)
        writer.writerows(rows)


def train(agent: HierarchicalAgent, world: World, scenario: str, episodes: int,
          on_episode: Callable[[EpisodeSummary], None] | None = None,
          episode_timeout: float | None = None,
          stop: Callable[[], bool] | None = None) -> list[EpisodeSummary]:
    """Play episodes of a scenario one after the other; the summaries in order.

    ``stop``, asked before each episode, ends the run early between two episodes.
    """
    game = HeadlessGame(world, agent, scenario, episode_timeout)
    results = []
    for _ in range(episodes):
        if stop is not None and stop():
            break
        summary = game.play(1)[0]
        results.append(summary)
        if on_episode is not None:
            on_episode(summary)
    return results


RATE_WINDOW = 100
"""Pre-training reports each skill's success over this many of its last executions."""

PRETRAINING_STREAM = 0x5EED_5C11
"""A tag mixed into the pre-training seeds (``pretraining_seeds``), so that no other use of a
(seed, skill index) pair draws the same numbers."""


@dataclass(frozen=True)
class SuccessRate:
    """Successes among a skill's last executions that were judged (a cut one is not)."""

    successes: int
    judged: int
    cut: int

    def __str__(self) -> str:
        if not self.judged:
            return f'no execution judged ({self.cut} cut by the time limit)'
        cut = f', {self.cut} more cut by the time limit' if self.cut else ''
        return (f'{100 * self.successes / self.judged:.1f} % of the last {self.judged} '
                f'judged executions{cut}')


def pretraining_seeds(seed: int, name: str, done: int) -> tuple[int, int]:
    """The seeds of skill ``name``'s pre-training world and of its learner's draws there.

    Drawn from ``seed`` and the skill's place in ``SKILL_NAMES``, so that a skill's pre-training
    sees the same draws whichever skills are pre-trained before it and however they are
    defined: an ablation of one skill then changes that skill alone. ``done``, the actions the
    skill took before (0 for a fresh learner; a trailing 0 adds nothing to a ``SeedSequence``),
    makes pre-training resumed from a checkpoint draw anew instead of repeating its start.
    """
    world_seed, learner_seed = np.random.SeedSequence(
        (PRETRAINING_STREAM, seed, SKILL_NAMES.index(name), done)).generate_state(2)
    return int(world_seed), int(learner_seed)


def pretrain(agent: HierarchicalAgent, world: World, names: list[str], executions: int,
             show: bool = True,
             stop: Callable[[], bool] | None = None) -> dict[str, SuccessRate]:
    """Pre-train skills alone in their scenarios; each skill's success over its last 100.

    ``executions`` per skill, times the skill's ``pretrain_factor``. Each skill plays in a
    world of ``world``'s configuration and draws its exploration from a generator of its own,
    both seeded by ``pretraining_seeds`` from ``world.seed``; ``world`` itself and the agent's
    generator are left as they were. ``stop``, asked before each execution, ends it early
    between two executions (the skills not begun are left out).
    """
    rates = {}
    for name in names:
        if stop is not None and stop():
            break
        runner = agent.skills[name]
        world_seed, learner_seed = pretraining_seeds(world.seed, name, runner.steps)
        skill_world = World(world.config, seed=world_seed)
        learner = runner.learner
        learner.rng = np.random.default_rng(learner_seed)
        try:
            rates[name] = _pretrain_skill(agent, skill_world, name, show, stop, executions)
        finally:
            learner.rng = agent.rng
    return rates


def _pretrain_skill(agent: HierarchicalAgent, world: World, name: str, show: bool,
                    stop: Callable[[], bool] | None, executions: int) -> SuccessRate:
    """One skill's pre-training executions in ``world`` (see ``pretrain``)."""
    budget = executions * agent.skills[name].skill.pretrain_factor
    bar = ProgressBar(budget, f'{name:13s}', show, unit=' executions')
    recent: deque[str] = deque(maxlen=RATE_WINDOW)
    for i in range(budget):
        if stop is not None and stop():
            break
        recent.append(run_skill(world, agent, name))
        judged = len(recent) - recent.count('cut')
        rate = recent.count('success') / max(1, judged)
        bar.update(i + 1, f'success {100 * rate:5.1f} %')
    return SuccessRate(recent.count('success'), len(recent) - recent.count('cut'),
                       recent.count('cut'))


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog='ros2 run learner_node train',
                                     description=__doc__.split('\n')[0])
    parser.add_argument('--scenario', default='goalkeeper', choices=list(SCENARIOS))
    parser.add_argument('--episodes', type=int, default=500,
                        help='episodes (with --skill: executions per skill, times its '
                             'pretrain_factor)')
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--learn-skills', action=argparse.BooleanOptionalAction, default=True)
    parser.add_argument('--learn-selection', action=argparse.BooleanOptionalAction,
                        default=True)
    parser.add_argument('--random-selection', action='store_true',
                        help='the selector picks skills uniformly at random')
    parser.add_argument('--interrupt', action='store_true',
                        help='interrupt a skill when another is clearly better (not the paper)')
    parser.add_argument('--skill', help="pre-train one skill in its scenario, or 'all'")
    parser.add_argument('--checkpoint', type=Path, help='load from (if it exists) and save to')
    parser.add_argument('--checkpoint-every', type=int, default=100,
                        help='save every N episodes as well (0: only at the end)')
    parser.add_argument('--fallback', action='store_true',
                        help='load the previous checkpoint when the newest is unreadable')
    parser.add_argument('--out', type=Path, help='directory for episodes.csv')
    parser.add_argument('--quiet', action='store_true', help='no progress bar')
    parser.add_argument('--collisions', action='store_true',
                        help='track every tile seen and report how full each table is and '
                             'its hash collision rate (slower)')
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``ros2 run learner_node train``."""
    parser = _parser()
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    if args.episodes <= 0 or args.checkpoint_every < 0:
        parser.error('--episodes must be positive and --checkpoint-every not negative')
    if args.skill and args.skill != 'all' and args.skill not in SKILLS:
        parser.error(f"--skill must be one of {', '.join(SKILL_NAMES)} or 'all'")
    config = AgentConfig(learn_skills=args.learn_skills, learn_selection=args.learn_selection,
                         random_selection=args.random_selection, interrupt=args.interrupt)
    agent = HierarchicalAgent(config, seed=args.seed)
    if args.checkpoint is not None and (args.checkpoint.exists() or args.fallback):
        try:
            load(agent, args.checkpoint, fallback=args.fallback)
        except CheckpointError as exc:
            print(f'train: {exc}', file=sys.stderr)
            return 1
        agent.config.learn_skills, agent.config.learn_selection = (args.learn_skills,
                                                                   args.learn_selection)
        agent.config.random_selection, agent.config.interrupt = (args.random_selection,
                                                                 args.interrupt)
        agent.apply_switches()
        print(f'train: loaded {args.checkpoint} (episode {agent.episodes})', file=sys.stderr)
    world = World(seed=args.seed)
    coders = {name: r.learner.coder for name, r in agent.skills.items()}
    coders['selector'] = agent.selector.coder
    if args.collisions:
        for coder in coders.values():
            coder.track_collisions()

    try:
        with StopRequest() as stop:  # a signal during the run or the save ends it after them
            _run(args, agent, world, stop)
            if args.checkpoint is not None:
                save(agent, args.checkpoint)
                print(f'train: saved {args.checkpoint} (episode {agent.episodes})',
                      file=sys.stderr)
    except KeyboardInterrupt:  # asked twice: ends at once (a checkpoint is written atomically)
        print('train: stopped at once; only what was saved before is kept', file=sys.stderr)
        return INTERRUPTED
    if args.collisions:
        for name, coder in coders.items():
            print(f'{name}: {coder.tiles_seen():,} tiles seen in a table of {coder.size:,}, '
                  f'hash collision rate {100 * coder.collision_rate():.1f} %')
    if stop.requested:
        print('train: stopped before the end, as asked (the learning so far is kept)',
              file=sys.stderr)
        return INTERRUPTED
    return 0


def _run(args: argparse.Namespace, agent: HierarchicalAgent, world: World,
         stop: StopRequest) -> None:
    """Pre-train (``--skill``) or play the game's episodes, until done or ``stop``."""
    if args.skill:
        names = list(SKILL_NAMES) if args.skill == 'all' else [args.skill]
        rates = pretrain(agent, world, names, args.episodes, show=not args.quiet, stop=stop)
        for name, rate in rates.items():
            print(f'{name}: success {rate}')
    else:
        bar = ProgressBar(args.episodes, args.scenario, not args.quiet, unit=' episodes')
        rows: list[list] = []
        returns: list[float] = []

        def on_episode(result: EpisodeSummary) -> None:
            rows.append(summary_row(result))
            returns.append(result.episode_return)
            recent = returns[-100:]
            bar.update(len(rows), f'mean return {sum(recent) / len(recent):7.1f}')
            if (args.checkpoint is not None and args.checkpoint_every
                    and len(rows) % args.checkpoint_every == 0):
                save(agent, args.checkpoint)
            if args.out is not None and len(rows) % 50 == 0:
                write_csv(args.out / 'episodes.csv', rows)

        train(agent, world, args.scenario, args.episodes, on_episode, stop=stop)
        if args.out is not None:
            write_csv(args.out / 'episodes.csv', rows)
        if rows:
            goals = sum(r[4] for r in rows)
            print(f'{args.scenario}: {len(rows)} episodes, mean return of the last 100 '
                  f'{sum(returns[-100:]) / len(returns[-100:]):.1f}, {goals} goals')


if __name__ == '__main__':
    sys.exit(main())
