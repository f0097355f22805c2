"""The paper's claims as tested statements: each experiment's summary, and diagnostics.

Every claim carries its numbers (mean and 95 % t interval over seeds), the one-sided test used
and whether it holds, and the paper's numbers; descriptive ones carry no test.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Sequence

import numpy as np

from learner_node.experiments.results import Results, seed_curves
from learner_node.experiments.settings import Setting
from learner_node.hierarchy import GOAL_REWARD, SELECTION_STEP_REWARD
from learner_node.skills import SKILL_NAMES
from learner_node.stats import (
    TestResult,
    band,
    greater_paired,
    greater_than,
    greater_welch,
    mean_interval,
    smoothed,
)
from sim_node.config import CYCLE_DT

SMOOTHING = 100
"""Episodes in the moving mean of the plots (the paper's)."""
WINDOW = 100
"""Episodes at the start and at the end compared by the claims of fig1 and fig3."""
LONG_WINDOW = 1000
"""The same for the 6000 episodes of fig2, and table1's final episodes."""
OFFENSIVE_SKILLS = ('dribbleBall', 'shootGoal', 'shootAway', 'turnBall')
"""The skills of Table 1."""
LEARNER_TARGET = 0.8
"""The learner should score at least this share of the 1/3-speed hand-coded player's goals per
minute (the paper's real robot: 0.75 against 0.94)."""


def _variants(results: Results) -> list[str]:
    return sorted({v for v, _ in results})


def _first_last(curves: np.ndarray, window: int) -> tuple[np.ndarray, np.ndarray]:
    """Per seed, the mean of the first and of the last ``window`` episodes."""
    return curves[:, :window].mean(axis=1), curves[:, -window:].mean(axis=1)


def _claim(text: str, numbers: dict, test: TestResult | None, **extra: object) -> dict:
    """A claim of the summary; ``holds`` is the test's verdict (None: descriptive)."""
    return {'claim': text, 'numbers': numbers, 'test': None if test is None else test.as_dict(),
            'holds': None if test is None else test.holds, **extra}


def _intervals(values: dict[str, np.ndarray]) -> dict:
    """Each key's mean and 95 % interval over seeds (all null when no seed has a value)."""
    empty = {'mean': None, 'low': None, 'high': None, 'n': 0}
    return {k: mean_interval(v).as_dict() if len(v) else empty for k, v in values.items()}


def summarise_fig1(results: Results) -> dict:
    """The claims of figure 1 with their numbers and tests."""
    both = seed_curves(results, 'skills_and_selection')
    selection = seed_curves(results, 'selection_only')
    window = min(WINDOW, both.shape[1] // 2)
    first, last = {}, {}
    for variant, curves in (('skills_and_selection', both), ('selection_only', selection)):
        first[variant], last[variant] = _first_last(curves, window)
    claims = [_claim(
        f'learning inside the skills gives a higher mean return than selection-only learning '
        f'over the last {window} episodes', _intervals(last),
        greater_welch(last['skills_and_selection'], last['selection_only']),
        paper='learning inside the skills is noticeably better')]
    for variant, last_values in last.items():
        claims.append(_claim(
            f'{variant} beats its own first {window} episodes',
            {'first': mean_interval(first[variant]).as_dict(),
             'last': mean_interval(last_values).as_dict()},
            greater_paired(last_values, first[variant])))
    claims.append(_claim(
        'where the learners stand against the hand-coded baseline (descriptive)',
        {'handcoded_mean_return': handcoded_baseline(results)[1],
         **_intervals(last)}, None))
    return {'claims': claims}


CROSSED_CLAIMS = (
    ('both_levels', 'selection_only',
     "fig1's claim played greedily: both levels' learner beats the selection-only one"),
    ('both_levels', 'pretrained_skills_both_levels_selector',
     "under both levels' selector, the skills learned in the game beat the pre-trained ones"),
    ('game_skills_selection_only_selector', 'selection_only',
     'under the selection-only selector, the skills learned in the game beat the pre-trained '
     'ones'),
    ('pretrained_skills_both_levels_selector', 'selection_only',
     "over the pre-trained skills, both levels' selector beats the selection-only one"),
)
"""The crossed experiment's comparisons: (better, worse, what it says)."""


def summarise_crossed(results: Results) -> dict:
    """fig1's two learners after their game, played greedily, their skills and selectors crossed.

    Each claim compares two variants' mean greedy return per seed with a paired one-sided test:
    the variants of a seed share the pre-training and the game's seeds, and differ only in whose
    skills and whose selector play. That separates what learning inside the skills in the game
    did to the skills from what it did to the selector learned beside them.
    """
    return {'claims': _greedy_comparisons(results, 'each crossing', CROSSED_CLAIMS)}


def summarise_swapped(results: Results) -> dict:
    """fig1's both-levels learner played greedily, one skill at a time as after pre-training.

    For each skill, whether the game's learning of it pays: the learner as it is against the
    same learner with only that skill's weights from before the game, paired per seed (the same
    pre-training, game, selector and other skills).
    """
    comparisons = tuple(
        ('both_levels', f'pretrained_{name}',
         f"under both levels' selector, {name} learned in the game beats its pre-trained self")
        for name in SKILL_NAMES)
    return {'claims': _greedy_comparisons(results, 'each swap', comparisons)}


def _greedy_comparisons(results: Results, what: str,
                        comparisons: Sequence[tuple[str, str, str]]) -> list[dict]:
    """Every variant's mean greedy return (descriptive), then each comparison's claim.

    A comparison is (better, worse, what it says), tested with a paired one-sided t-test over
    the seeds.
    """
    returns = {v: seed_curves(results, v).mean(axis=1) for v in _variants(results)}
    claims = [_claim(f'mean greedy return per episode of {what} (descriptive)',
                     _intervals(returns), None)]
    claims += [_claim(text, _intervals({better: returns[better], worse: returns[worse]}),
                      greater_paired(returns[better], returns[worse]))
               for better, worse, text in comparisons]
    return claims


def _crossing(above: np.ndarray, below: np.ndarray) -> int | None:
    """The first episode from which the smoothed mean of ``above`` stays over ``below``'s."""
    over = band(smoothed(above, SMOOTHING))[0] > band(smoothed(below, SMOOTHING))[0]
    if not over[-1]:
        return None
    under = np.flatnonzero(~over)
    return int(under[-1] + 2) if under.size else 1


def summarise_fig2(results: Results) -> dict:
    """Figure 2: the normal kicker trails the strong one early and overtakes it late."""
    normal, strong = seed_curves(results, 'normal_kicker'), seed_curves(results, 'strong_kicker')
    window = min(LONG_WINDOW, normal.shape[1] // 2)
    (normal_first, normal_last), (strong_first, strong_last) = (
        _first_last(normal, window), _first_last(strong, window))
    return {'claims': [
        _claim(f'the normal kicker trails the strong one over the first {window} episodes',
               _intervals({'normal_kicker': normal_first, 'strong_kicker': strong_first}),
               greater_welch(strong_first, normal_first),
               paper='the normal kicker first trails'),
        _claim(f'the normal kicker overtakes the strong one over the last {window} episodes',
               _intervals({'normal_kicker': normal_last, 'strong_kicker': strong_last}),
               greater_welch(normal_last, strong_last),
               paper='then overtakes (over about 6000 episodes)'),
        _claim('where the curves cross and stand against the hand-coded baseline (descriptive)',
               {'normal_stays_above_strong_from_episode': _crossing(normal, strong),
                'handcoded_mean_return': handcoded_baseline(results)[1]}, None),
        *(_wins(results, kicker, window) for kicker in ('normal_kicker', 'strong_kicker')),
    ]}


def _wins(results: Results, variant: str, window: int) -> dict:
    """The claim that a learner scores more goals than the hand-coded player concedes it.

    Per seed, goals for less goals against per episode over the last ``window`` episodes; the
    one-sample test says whether that is above 0 over seeds (issue 13's target for fig2).
    """
    scored = seed_curves(results, variant, 'goals_for')[:, -window:].mean(axis=1)
    conceded = seed_curves(results, variant, 'goals_against')[:, -window:].mean(axis=1)
    return _claim(f'the {variant.replace("_", " ")} wins against the 1/3-speed hand-coded '
                  f'player over the last {window} episodes (more goals for than against)',
                  _intervals({'goals_for_per_episode': scored,
                              'goals_against_per_episode': conceded,
                              'difference': scored - conceded}),
                  greater_than(scored - conceded, 0.0))


PAPER_TABLE1 = {'normal_kicker': {'dribbleBall': 48.9, 'shootGoal': 37.0},
                'strong_kicker': {'dribbleBall': 30.3, 'shootGoal': 57.6}}
"""Table 1 of the paper: per cent of the choices while owning the ball."""


def owning_shares(results: Results, variant: str, window: int) -> dict[str, np.ndarray]:
    """Per seed, the per cent of the owning-the-ball choices of each offensive skill.

    Over the last ``window`` episodes; the choices of every skill count in the whole.
    """
    owned = {name: seed_curves(results, variant, f'own_{name}')[:, -window:].sum(axis=1)
             for name in SKILL_NAMES}
    total = np.maximum(1.0, sum(owned.values()))
    return {name: 100.0 * owned[name] / total for name in OFFENSIVE_SKILLS}


def summarise_table1(results: Results) -> dict:
    """Table 1: the normal kicker dribbles more and shoots at the goal less than the strong."""
    window = min(LONG_WINDOW, seed_curves(results, 'normal_kicker').shape[1] // 2)
    shares = {k: owning_shares(results, k, window) for k in ('normal_kicker', 'strong_kicker')}
    normal, strong = shares['normal_kicker'], shares['strong_kicker']
    table = {k: _intervals(v) for k, v in shares.items()}
    return {'window': window, 'table_percent': table, 'paper_percent': PAPER_TABLE1, 'claims': [
        _claim(f'the normal kicker chooses dribbleBall more than the strong kicker while owning '
               f'the ball (last {window} episodes)',
               {k: table[k]['dribbleBall'] for k in table},
               greater_welch(normal['dribbleBall'], strong['dribbleBall']),
               paper={k: PAPER_TABLE1[k]['dribbleBall'] for k in PAPER_TABLE1}),
        _claim(f'the normal kicker chooses shootGoal less than the strong kicker while owning '
               f'the ball (last {window} episodes)',
               {k: table[k]['shootGoal'] for k in table},
               greater_welch(strong['shootGoal'], normal['shootGoal']),
               paper={k: PAPER_TABLE1[k]['shootGoal'] for k in PAPER_TABLE1}),
    ]}


def shoot_goal_curves(results: Results, variant: str) -> tuple[np.ndarray, np.ndarray]:
    """Per seed and episode: shootGoal's return summed over its ended executions; how many."""
    ended = (seed_curves(results, variant, 'success_shootGoal')
             + seed_curves(results, variant, 'failure_shootGoal'))
    return seed_curves(results, variant, 'skill_return_shootGoal'), ended


FIG3_VARIANTS = ('skills_and_selection', 'skills_only_random_selection', 'selection_only')


def summarise_fig3(results: Results) -> dict:
    """Figure 3: the return of shootGoal is highest with both levels learning."""
    window = min(WINDOW, seed_curves(results, FIG3_VARIANTS[0]).shape[1] // 2)
    last, executions = {}, {}
    for variant in FIG3_VARIANTS:
        returns, ended = shoot_goal_curves(results, variant)
        sums, counts = returns[:, -window:].sum(axis=1), ended[:, -window:].sum(axis=1)
        last[variant] = sums[counts > 0] / counts[counts > 0]
        executions[variant] = counts / window
    claims = [_claim(
        f'both levels learning gives shootGoal a higher return per execution than {other} '
        f'(last {window} episodes)',
        _intervals({'skills_and_selection': last['skills_and_selection'],
                    other: last[other]}),
        greater_welch(last['skills_and_selection'], last[other]),
        paper='both levels about +50, the others -25 or less')
        for other in FIG3_VARIANTS[1:]]
    claims.append(_claim(
        f"with both levels learning, shootGoal's return per execution is above 0 (last {window} "
        f"episodes)", _intervals({'skills_and_selection': last['skills_and_selection']}),
        greater_than(last['skills_and_selection'], 0.0), paper='about +50'))
    claims.append(_claim('shootGoal executions that ended, per episode (descriptive)',
                         _intervals(executions), None))
    return {'claims': claims}


PAPER_GOALS = {'learner': 0.75, 'handcoded_third_speed': 0.94, 'handcoded_full_speed': 1.37}
"""Goals per minute in the paper (the learner on the real robot; whether it still explored
there the paper does not say, so it stands beside both of ours)."""


def goals_per_minute(results: Results, variant: str,
                     episodes: slice = slice(None)) -> np.ndarray:
    """Per seed of a variant, goals per minute of game time over ``episodes`` (default all)."""
    goals = seed_curves(results, variant, 'goals_for')[:, episodes]
    steps = seed_curves(results, variant, 'steps')[:, episodes]
    return goals.sum(axis=1) / (steps.sum(axis=1) * CYCLE_DT / 60.0)


def summarise_goals(results: Results) -> dict:
    """Goals per minute of game time of each player, with confidence intervals.

    The claims are the paper's ordering: the hand-coded player scores more at full speed than
    at 1/3 speed, and at 1/3 speed more than the learner (while learning, and greedy after).
    """
    rates = {v: goals_per_minute(results, v) for v in _variants(results)}
    numbers = _intervals(rates)
    claims = [_claim('goals per minute of game time against the static goalkeeper '
                     '(descriptive)', numbers, None, paper=PAPER_GOALS),
              _claim("mean return per episode of each player (descriptive; fig1's measure)",
                     _intervals({v: seed_curves(results, v).mean(axis=1) for v in rates}), None)]
    for better, worse in (('handcoded_full_speed', 'handcoded_third_speed'),
                          ('handcoded_third_speed', 'learner'),
                          ('handcoded_third_speed', 'learner_greedy')):
        claims.append(_claim(
            f'{better} scores more goals per minute than {worse}',
            {better: numbers[better], worse: numbers[worse]},
            greater_welch(rates[better], rates[worse]),
            paper={k: PAPER_GOALS.get(k) for k in (better, worse)}))
    # The targets: the learner's last episodes against the slowed hand-coded player.
    window = min(WINDOW, len(next(iter(results.values()))['steps']))
    late = goals_per_minute(results, 'learner', slice(-window, None))
    third = rates['handcoded_third_speed']
    claims.append(_claim(
        f'the learner scores at least {LEARNER_TARGET:g}x the goals per minute of the '
        f'hand-coded player at 1/3 speed (learner: its last {window} episodes)',
        _intervals({'learner_last': late, f'{LEARNER_TARGET:g}x handcoded_third_speed':
                    LEARNER_TARGET * third}),
        greater_welch(late, LEARNER_TARGET * third)))
    claims.append(_claim(
        'the same learner played greedily scores more goals per minute than while learning '
        f'(its last {window} episodes)',
        _intervals({'learner_greedy': rates['learner_greedy'], 'learner_last': late}),
        greater_paired(rates['learner_greedy'], late)))
    return {'claims': claims}


ABLATION_REFERENCE = 'all_changes'
"""The ablation's variant with every change; each other variant takes some back or plays a
design tried and not adopted."""


DEMO_WINDOW = 50
"""Episodes at the start and at the end of ``make demo`` that it and ``experiment demo``
compare."""
DEMO_SMOOTHING = 25
"""Episodes in the moving mean of the demo's live line and of ``experiment demo``'s figure."""


def demo_window(episodes: int) -> int:
    """Episodes compared at each end of a demo of ``episodes``: ``DEMO_WINDOW``, or a third."""
    return min(DEMO_WINDOW, max(1, episodes // 3))


def summarise_demo(results: Results) -> dict:
    """``make demo``'s game over seeds: the last episodes beat the first, in return and goals.

    Paired by seed (the same learner early and late), one-sided.
    """
    returns = seed_curves(results, 'learner')
    window = demo_window(returns.shape[1])
    first, last = _first_last(returns, window)
    early = goals_per_minute(results, 'learner', slice(None, window))
    late = goals_per_minute(results, 'learner', slice(-window, None))
    overall = {'goals_per_minute': goals_per_minute(results, 'learner'),
               'against_per_episode': seed_curves(results, 'learner', 'goals_against').mean(
                   axis=1)}
    claims = [
        _claim(f'the learner returns more over its last {window} episodes than over its first '
               f'{window}', _intervals({'first': first, 'last': last}),
               greater_paired(last, first)),
        _claim(f'the learner scores more goals per minute over its last {window} episodes than '
               f'over its first {window}', _intervals({'first': early, 'last': late}),
               greater_paired(late, early)),
        _claim('goals per minute over all the episodes, and goals against per episode '
               '(descriptive)', _intervals(overall), None)]
    return {'claims': claims, 'window': window}


def summarise_ablation(results: Results) -> dict:
    """Each change taken back (or a design tried) against all of them together.

    Over the last ``WINDOW`` episodes: goals per minute and the return counted by one rule for
    all (``cycle_reward``'s default step; each variant's own return differs in scale with its
    step reward). A claim per change: all changes together score more goals per minute.
    """
    window = min(WINDOW, len(next(iter(results.values()))['steps']))
    rates = {v: goals_per_minute(results, v, slice(-window, None)) for v in _variants(results)}
    returns = {}
    for (variant, _), t in sorted(results.items()):
        last = {k: t[k][-window:] for k in ('steps', 'goals_for', 'goals_against')}
        common = (GOAL_REWARD * (last['goals_for'] - last['goals_against'])
                  + SELECTION_STEP_REWARD * last['steps'])
        returns.setdefault(variant, []).append(float(common.mean()))
    numbers = _intervals(rates)
    claims = [_claim(f'goals per minute over the last {window} episodes (descriptive)', numbers,
                     None),
              _claim(f'return per episode over the last {window} episodes, one rule for all '
                     '(descriptive)', _intervals({k: np.array(v) for k, v in returns.items()}),
                     None)]
    for variant, rate in rates.items():
        if variant != ABLATION_REFERENCE:
            claims.append(_claim(
                f'{ABLATION_REFERENCE} scores more goals per minute than {variant}',
                {ABLATION_REFERENCE: numbers[ABLATION_REFERENCE], variant: numbers[variant]},
                greater_welch(rates[ABLATION_REFERENCE], rate)))
    return {'claims': claims, 'window': window}


def diagnostics(results: Results, settings: dict[str, Setting], window: int) -> dict:
    """How each learner's skills fare in the game over its last ``window`` episodes.

    Per skill: executions started per episode and the share of those that ended which
    succeeded; per variant: the share of episodes ending in a goal for and against, which
    skill had last kicked the ball from the fingers when each kind of goal fell, and the
    selector's calibration (``selector_calibration``).
    """
    out = {}
    for variant in _variants(results):
        if settings[variant].agent is None:
            continue

        def last(column: str, variant: str = variant) -> np.ndarray:
            return seed_curves(results, variant, column)[:, -window:]

        reasons = last('reason').ravel()
        skills = {}
        for name in SKILL_NAMES:
            ok, bad = last(f'success_{name}').sum(), last(f'failure_{name}').sum()
            skills[name] = {'executions_per_episode': round(float(last(f'use_{name}').mean()), 3),
                            'success_share': round(float(ok / (ok + bad)), 3)
                            if ok + bad else None}
        out[variant] = {'episodes_goal_for': round(float(np.mean(reasons == 'GOAL_FOR')), 3),
                        'episodes_goal_against': round(float(np.mean(
                            reasons == 'GOAL_AGAINST')), 3),
                        'skills': skills}
        if all('last_kick' in t for (v, _), t in results.items() if v == variant):
            kicks = last('last_kick').ravel()
            for reason in ('GOAL_FOR', 'GOAL_AGAINST'):
                by = Counter(kicks[reasons == reason])
                total = max(1, sum(by.values()))
                out[variant][f'{reason.lower()}_by_last_kick'] = {
                    k or 'no kick': round(n / total, 3) for k, n in by.most_common()}
        if all('choices' in t for (v, _), t in results.items() if v == variant):
            out[variant]['selector_calibration'] = selector_calibration(
                last('choices'), last('chosen_value'), last('received'))
    return out


def selector_calibration(choices: np.ndarray, chosen: np.ndarray, received: np.ndarray) -> dict:
    """The selector's mean value of its choices beside the mean return received from them.

    Arrays of (seeds x episodes) sums per episode; per choice within each seed, then the mean
    over seeds. A value well above what is received is optimistic: the choices are driven by
    values that have not learned what they bring. While the selector explores, part of the gap
    is by design (Q(lambda) values the greedy continuation); greedy episodes show the rest.
    """
    counts = np.maximum(choices.sum(axis=1), 1)
    value, got = chosen.sum(axis=1) / counts, received.sum(axis=1) / counts
    return {'chosen_value': round(float(value.mean()), 2), 'received': round(float(got.mean()), 2),
            'choices_per_episode': round(float(choices.mean()), 2)}


SUMMARIES: dict[str, Callable[[Results], dict]] = {
    'fig1': summarise_fig1, 'crossed': summarise_crossed, 'swapped': summarise_swapped,
    'fig2': summarise_fig2,
    'table1': summarise_table1, 'fig3': summarise_fig3, 'goals': summarise_goals,
    'demo': summarise_demo, 'ablation': summarise_ablation}


def handcoded_baseline(results: Results) -> tuple[str, float]:
    """The hand-coded player's label and mean return over its seeds and episodes (a baseline)."""
    return 'handcoded', float(np.mean(seed_curves(results, 'handcoded')))
