"""Experiment summaries as one Markdown table of claims: ``ros2 run learner_node claims``.

``ros2 run learner_node claims PATH... [--all]`` reads the ``summary.json`` of experiment runs
(a file, or a run's directory holding one; copies such as ``docs/results/*_summary.json`` too)
and prints one row per tested claim: the experiment and its seeds, the claim, its numbers (mean
and 95 % interval over seeds), the test and its p-value, and whether it holds. The results of
many runs then read as one table, for a README or an issue. Descriptive claims, which carry no
test, are left out unless ``--all``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path

HEADER = ('| experiment | claim | numbers: mean [95 % interval] over seeds | test | p | holds |\n'
          '|---|---|---|---|---|---|')
"""The table's head (Markdown)."""
VERDICTS = {True: '**yes**', False: 'no', None: '(descriptive)'}


class SummaryError(ValueError):
    """A file that is not an experiment summary; the message names the file and the fault."""


def _check_claim(claim: object, where: str) -> None:
    """Check one claim for the fields the table reads (``SummaryError`` if one is wrong)."""
    if not isinstance(claim, dict) or not isinstance(claim.get('claim'), str):
        raise SummaryError(f'{where}: not a claim (an object with a "claim" text)')
    if claim.get('holds') not in (True, False, None):
        raise SummaryError(f'{where}: "holds" must be true, false or null')
    test = claim.get('test')
    if test is not None and not (
            isinstance(test, dict) and isinstance(test.get('test'), str)
            and (test.get('p_value') is None or isinstance(test['p_value'], (int, float)))):
        raise SummaryError(f'{where}: "test" must be null or have a "test" name and a '
                           f'numeric or null "p_value"')
    if claim['holds'] is not None and test is None:
        raise SummaryError(f'{where}: a verdict without a test')


def load_summary(path: Path) -> dict:
    """A summary read from ``path`` (a file, or a directory holding ``summary.json``), checked.

    Raises ``SummaryError`` naming the file when it cannot be read or is not a summary.
    """
    file = path / 'summary.json' if path.is_dir() else path
    try:
        data = json.loads(file.read_text())
    except OSError as error:
        raise SummaryError(f'{file}: cannot be read ({error.strerror or error})') from None
    except (UnicodeDecodeError, json.JSONDecodeError) as error:
        raise SummaryError(f'{file}: not JSON ({error})') from None
    if not isinstance(data, dict) or not isinstance(data.get('experiment'), str):
        raise SummaryError(f'{file}: not an experiment summary (no "experiment" name)')
    claims = data.get('claims')
    if not isinstance(claims, list):
        raise SummaryError(f'{file}: no list of "claims"')
    for i, claim in enumerate(claims):
        _check_claim(claim, f'{file}: claims[{i}]')
    return data


def _seeds(summary: dict) -> str:
    """The seeds a summary is over, as a range when they run on ('seeds 0-9')."""
    seeds = summary.get('seeds')
    if isinstance(seeds, int) and not isinstance(seeds, bool):
        base = summary.get('seed_base', 0)
        seeds = list(range(base, base + seeds)) if isinstance(base, int) else []
    if not isinstance(seeds, list) or not seeds or not all(isinstance(s, int) for s in seeds):
        return 'seeds ?'
    if seeds == list(range(seeds[0], seeds[0] + len(seeds))):
        return f'seeds {seeds[0]}-{seeds[-1]}' if len(seeds) > 1 else f'seed {seeds[0]}'
    return 'seeds ' + ', '.join(map(str, seeds))


def _number(value: float) -> str:
    """A figure at the precision the results are read at: 78.0, 3.48, -0.71."""
    return f'{value:.1f}' if abs(value) >= 10 else f'{value:.2f}'


def _numbers(numbers: object) -> str:
    """A claim's numbers: each interval as 'name mean [low, high]', each plain figure as is."""
    if not isinstance(numbers, dict):
        return ''
    parts = []
    for name, value in numbers.items():
        if isinstance(value, dict) and all(
                isinstance(value.get(k), (int, float)) and math.isfinite(value[k])
                for k in ('mean', 'low', 'high')):
            parts.append(f'{name} {_number(value["mean"])} '
                         f'[{_number(value["low"])}, {_number(value["high"])}]')
        elif isinstance(value, (int, float)) and not isinstance(value, bool) \
                and math.isfinite(value):
            parts.append(f'{name} {_number(value)}')
    return '; '.join(parts)


def _p(p: float | None) -> str:
    """A p-value as read; 'n/a' where the test had none (the two sides the same on every seed)."""
    if p is None or not math.isfinite(p):
        return 'n/a'
    return '< 0.001' if p < 0.001 else f'{p:.3f}'


def _cell(text: str) -> str:
    """Text that cannot break a Markdown table's row."""
    return text.replace('|', '\\|').replace('\n', ' ')


def claim_rows(summary: dict, descriptive: bool = False) -> list[str]:
    """The table's rows for one summary: its tested claims (and descriptive ones if asked)."""
    where = f'{summary["experiment"]}, {_seeds(summary)}'
    rows = []
    for claim in summary['claims']:
        test = claim.get('test')
        if test is None and not descriptive:
            continue
        test_name, p = (test['test'], _p(test['p_value'])) if test else ('', '')
        rows.append(f'| {_cell(where)} | {_cell(claim["claim"])} | '
                    f'{_cell(_numbers(claim.get("numbers")))} | {_cell(test_name)} | {p} | '
                    f'{VERDICTS[claim["holds"]]} |')
    return rows


def claims_table(summaries: Sequence[dict], descriptive: bool = False) -> str:
    """Every summary's claims as one Markdown table, in the order given."""
    rows = [row for s in summaries for row in claim_rows(s, descriptive)]
    return '\n'.join([HEADER, *rows])


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``ros2 run learner_node claims``."""
    parser = argparse.ArgumentParser(prog='ros2 run learner_node claims',
                                     description=__doc__.split('\n')[0])
    parser.add_argument('paths', nargs='+', type=Path, metavar='PATH',
                        help='summary.json files, or run directories holding one')
    parser.add_argument('--all', action='store_true',
                        help='also the descriptive claims (no test, no verdict)')
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    try:
        summaries = [load_summary(p) for p in args.paths]
    except SummaryError as error:
        print(f'claims: {error}', file=sys.stderr)
        return 2
    print(claims_table(summaries, args.all))
    return 0


if __name__ == '__main__':
    sys.exit(main())
