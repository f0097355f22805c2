"""A skill's designs in its own scenario: each pre-trained alone, then greedy against hand-coded.

For the ablation's variants that replace one skill, and the adopted design (``all_changes``),
it pre-trains that skill alone in its scenario (``--pretrain`` executions times the design's
``pretrain_factor``; agent and world seed k, as the experiments' pre-training), freezes it and
plays it and the hand-coded skill from the same ``--starts`` starts (start i of seed k drawn
with world seed (k + 1000) * 1000 + i), both judged by the design's own conditions, in the
scenario the skills experiment measures the skill in. Per design: the success rates, the cycles
to success, their ratio per seed (the skills experiment's cycles target) and over the starts
both won (a hand-coded skill that fails some starts is timed on the rest), and a paired
one-sided t-test that the design's ratio is lower than the adopted one's (over the seeds where
both won at least once). A quick look at a skill's design before its game is measured (about
17 s a seed and design for approachBall, 10 for turnBall). Run it from the repository root:

    .venv/bin/python tools/skill_scan.py approachBall --variants approach_finger_gap --seeds 10

(``--variants`` defaults to every variant of the skill; ``--seed-base N`` starts at seed N.)
With ``--game 200`` each design also plays the skills experiment's game of that skill alone
(``only_<skill>``: the hand-coded choice, this skill learned, the others hand-coded; world seed
k + 2000), with the same numbers as that experiment's for the same seed, at a fraction of its
cost (it pre-trains the one skill and plays one game variant of nine): the mean return, the
skill's timeouts and cycles an episode, and a paired one-sided t-test that the design returns
more than the adopted one (about 60 s a seed and design for turnBall).
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass

import numpy as np

from learner_node.experiments.decomposition import (
    GAME_WORLD_OFFSET,
    MEASURED_IN,
    SCENARIO_WORLD_OFFSET,
    GameExecutions,
    handcoded_choice_returns,
    tally,
)
from learner_node.experiments.settings import PRETRAIN_EXECUTIONS, VARIANTS
from learner_node.hierarchy import AgentConfig, HierarchicalAgent, freeze
from learner_node.skills import SKILL_NAMES, SKILLS, Skill
from learner_node.stats import greater_paired
from learner_node.trainer import Execution, execute_skill, pretrain
from sim_node.config import NORMAL_KICKER, WorldConfig
from sim_node.world import World

ADOPTED = 'all_changes'
"""The ablation's name of the adopted design."""


def designs(skill: str) -> dict[str, Skill]:
    """The adopted design of ``skill`` and the ablation's variants that replace it alone."""
    found = {ADOPTED: SKILLS[skill]}
    for name, setting in VARIANTS['ablation'].items():
        overrides = setting.agent.skill_overrides if setting.agent else ()
        if len(overrides) == 1 and overrides[0][0] == skill:
            found[name] = overrides[0][1]
    return found


@dataclass(frozen=True)
class Scan:
    """One design's and the hand-coded skill's executions from the same starts."""

    learned: tuple[Execution, ...]
    handcoded: tuple[Execution, ...]
    game_return: float = math.nan
    """Mean return per episode of the skills experiment's game of this skill alone (nan: not
    played)."""
    game: GameExecutions | None = None
    """The skill's executions in that game (None: not played, or never chosen)."""

    @property
    def success(self) -> tuple[float, float]:
        """Success rates of the judged executions (not cut short): learned, hand-coded."""
        return tally(self.learned).success_rate, tally(self.handcoded).success_rate

    @property
    def cycles(self) -> tuple[float, float]:
        """Mean cycles of the successful executions (nan: none): learned, hand-coded."""
        return tuple(math.nan if c is None else c for c in (
            tally(self.learned).cycles_to_success, tally(self.handcoded).cycles_to_success))

    @property
    def ratio(self) -> float:
        """The learned cycles to success over the hand-coded ones (nan: either never won)."""
        learned, handcoded = self.cycles
        return learned / handcoded

    @property
    def paired_ratio(self) -> float:
        """The ratio over the starts both won alone (nan: none): the same starts' cycles."""
        both = [(a.cycles, b.cycles) for a, b in zip(self.learned, self.handcoded, strict=True)
                if a.outcome == b.outcome == 'success']
        return sum(a for a, _ in both) / sum(b for _, b in both) if both else math.nan


def scan(definition: Skill, seed: int, executions: int, starts: int,
         episodes: int = 0) -> Scan:
    """Pre-train ``definition`` alone for seed ``seed``; it and the hand-coded skill's runs.

    With ``episodes``, also the skills experiment's game of the skill alone, from the state of
    the agent's generator that experiment starts it from (the one after pre-training).
    """
    name = definition.name
    agent = HierarchicalAgent(AgentConfig(skill_overrides=((name, definition),)), seed=seed)
    pretrain(agent, World(WorldConfig(kicker=NORMAL_KICKER), seed=seed), [name], executions,
             show=False)
    freeze(agent)
    draws = agent.rng.bit_generator.state
    world = World(WorldConfig(kicker=NORMAL_KICKER), seed=seed + SCENARIO_WORLD_OFFSET)
    runs = {}
    for handcoded in (False, True):
        played = []
        for i in range(starts):
            world.reseed((seed + SCENARIO_WORLD_OFFSET) * 1000 + i)
            played.append(execute_skill(world, agent, name, handcoded, MEASURED_IN.get(name)))
        runs[handcoded] = tuple(played)
    if not episodes:
        return Scan(runs[False], runs[True])
    agent.rng.bit_generator.state = draws
    returns, games = handcoded_choice_returns(
        World(WorldConfig(kicker=NORMAL_KICKER), seed=seed + GAME_WORLD_OFFSET), agent, (name,),
        episodes)
    return Scan(runs[False], runs[True], float(returns.mean()), games.get(name))


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('skill', choices=SKILL_NAMES)
    parser.add_argument('--variants', default=None,
                        help='comma-separated ablation variants of the skill (default: all); '
                             f'{ADOPTED}, the adopted design, is always measured')
    parser.add_argument('--seeds', type=int, default=5)
    parser.add_argument('--seed-base', type=int, default=0)
    parser.add_argument('--pretrain', type=int, default=PRETRAIN_EXECUTIONS,
                        help="pre-training executions (times the design's pretrain_factor)")
    parser.add_argument('--starts', type=int, default=100,
                        help='starts per seed played by each design and the hand-coded skill')
    parser.add_argument('--game', type=int, default=0, metavar='EPISODES',
                        help="also play the skills experiment's game of the skill alone for "
                             'EPISODES episodes a seed (that experiment plays 200; default 0: '
                             'not played)')
    return parser


def main(argv: list[str] | None = None) -> int:
    """Print each design's success, cycles and cycle ratio per seed, and the paired test."""
    parser = _parser()
    args = parser.parse_args(argv)
    if (args.seeds < 1 or args.seed_base < 0 or args.pretrain < 1 or args.starts < 1
            or args.game < 0):
        parser.error('--seeds, --pretrain and --starts must be positive, --seed-base and '
                     '--game not negative')
    known = designs(args.skill)
    asked = list(known) if args.variants is None else [
        ADOPTED, *(v for v in args.variants.split(',') if v != ADOPTED)]
    unknown = [v for v in asked if v not in known]
    if unknown:
        parser.error(f'not variants of {args.skill} alone: {", ".join(unknown)} '
                     f'(known: {", ".join(known)})')
    seeds = range(args.seed_base, args.seed_base + args.seeds)
    ratios: dict[str, list[float]] = {}
    returns: dict[str, list[float]] = {}
    for name in asked:
        scans = [scan(known[name], seed, args.pretrain, args.starts, args.game)
                 for seed in seeds]
        ratios[name] = [s.ratio for s in scans]
        returns[name] = [s.game_return for s in scans]
        success = np.mean([s.success for s in scans], axis=0)
        cycles = np.nanmean([s.cycles for s in scans], axis=0)
        line = (f'{name}: success {success[0]:.2f} (hand-coded {success[1]:.2f}), cycles '
                f'{cycles[0]:.1f} ({cycles[1]:.1f}), ratio {np.mean(ratios[name]):.3f}, per '
                f'seed {" ".join(f"{r:.2f}" for r in ratios[name])}; over the starts both won '
                f'{np.nanmean([s.paired_ratio for s in scans]):.3f}')
        both = [(a, b) for a, b in zip(ratios[ADOPTED], ratios[name], strict=True)
                if math.isfinite(a) and math.isfinite(b)]
        if name != ADOPTED and len(both) > 1:
            test = greater_paired(*zip(*both, strict=True))
            line += (f'; lower than {ADOPTED}: paired one-sided p = {test.p_value:.3f} over '
                     f'{len(both)} seeds')
        print(line, flush=True)
        if args.game:
            print(_game_line(name, scans, returns), flush=True)
    return 0


def _game_line(name: str, scans: list[Scan], returns: dict[str, list[float]]) -> str:
    """One design's game of the skill alone over the seeds, tested against the adopted one's."""
    played = [s.game for s in scans if s.game is not None]
    line = (f'  {name} in the game alone: return {np.mean(returns[name]):.1f}, per seed '
            f'{" ".join(f"{r:.1f}" for r in returns[name])}')
    if played:
        line += (f'; timeouts {np.mean([g.timeouts for g in played]):.3f}, cycles an episode '
                 f'{np.mean([g.cycles_per_episode for g in played]):.1f}')
    if name != ADOPTED and len(returns[name]) > 1:
        test = greater_paired(returns[name], returns[ADOPTED])
        gain = float(np.mean(np.subtract(returns[name], returns[ADOPTED])))
        line += f'; more than {ADOPTED}: {gain:+.1f}, paired one-sided p = {test.p_value:.3f}'
    return line


if __name__ == '__main__':
    raise SystemExit(main())
