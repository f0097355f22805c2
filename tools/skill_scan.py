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
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass

import numpy as np

from learner_node.experiments.decomposition import MEASURED_IN, tally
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


def scan(definition: Skill, seed: int, executions: int, starts: int) -> Scan:
    """Pre-train ``definition`` alone for seed ``seed``; it and the hand-coded skill's runs."""
    name = definition.name
    agent = HierarchicalAgent(AgentConfig(skill_overrides=((name, definition),)), seed=seed)
    pretrain(agent, World(WorldConfig(kicker=NORMAL_KICKER), seed=seed), [name], executions,
             show=False)
    freeze(agent)
    world = World(WorldConfig(kicker=NORMAL_KICKER), seed=seed + 1000)
    runs = {}
    for handcoded in (False, True):
        played = []
        for i in range(starts):
            world.reseed((seed + 1000) * 1000 + i)
            played.append(execute_skill(world, agent, name, handcoded, MEASURED_IN.get(name)))
        runs[handcoded] = tuple(played)
    return Scan(runs[False], runs[True])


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
    return parser


def main(argv: list[str] | None = None) -> int:
    """Print each design's success, cycles and cycle ratio per seed, and the paired test."""
    parser = _parser()
    args = parser.parse_args(argv)
    if args.seeds < 1 or args.seed_base < 0 or args.pretrain < 1 or args.starts < 1:
        parser.error('--seeds, --pretrain and --starts must be positive, --seed-base not '
                     'negative')
    known = designs(args.skill)
    asked = list(known) if args.variants is None else [
        ADOPTED, *(v for v in args.variants.split(',') if v != ADOPTED)]
    unknown = [v for v in asked if v not in known]
    if unknown:
        parser.error(f'not variants of {args.skill} alone: {", ".join(unknown)} '
                     f'(known: {", ".join(known)})')
    seeds = range(args.seed_base, args.seed_base + args.seeds)
    ratios: dict[str, list[float]] = {}
    for name in asked:
        scans = [scan(known[name], seed, args.pretrain, args.starts) for seed in seeds]
        ratios[name] = [s.ratio for s in scans]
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
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
