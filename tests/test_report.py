"""``ros2 run learner_node claims``: summaries as one table of claims, bad files refused."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from conftest import ROOT

from learner_node.experiments.report import claims_table, load_summary, main


def _interval(mean: float, low: float, high: float) -> dict:
    return {'mean': mean, 'low': low, 'high': high, 'n': 10}


def _test(p: float, holds: bool) -> dict:
    return {'test': "Welch's t-test, one-sided", 'statistic': 2.1, 'p_value': p, 'holds': holds}


SUMMARY = {
    'experiment': 'fig1', 'seeds': 3, 'seed_base': 10,
    'claims': [
        {'claim': 'a beats b', 'numbers': {'a': _interval(78.0407, 75.29, 80.79),
                                           'b': _interval(3.4826, 3.304, 3.661)},
         'test': _test(0.026007, True), 'holds': True},
        {'claim': 'b | c beats a', 'numbers': {'ratio': 0.81}, 'test': _test(0.0004, False),
         'holds': False},
        {'claim': 'a skill that never learned beats its old self',
         'numbers': {'a': _interval(1.0, 0.5, 1.5), 'b': _interval(1.0, 0.5, 1.5)},
         'test': {'test': 'paired t-test, one-sided', 'statistic': None, 'p_value': None,
                  'holds': False}, 'holds': False},
        {'claim': 'where they stand (descriptive)', 'numbers': {'a': _interval(1.0, 0.5, 1.5)},
         'test': None, 'holds': None},
    ]}


def _write(path: Path, data: object) -> Path:
    path.write_text(json.dumps(data))
    return path


def test_each_tested_claim_is_a_row_with_its_numbers_test_and_verdict() -> None:
    rows = claims_table([SUMMARY]).splitlines()
    assert len(rows) == 5  # the head's two lines and the three tested claims
    assert rows[2] == ("| fig1, seeds 10-12 | a beats b | a 78.0 [75.3, 80.8]; "
                       "b 3.48 [3.30, 3.66] | Welch's t-test, one-sided | 0.026 | **yes** |")
    assert rows[3] == ("| fig1, seeds 10-12 | b \\| c beats a | ratio 0.81 "
                       "| Welch's t-test, one-sided | < 0.001 | no |")
    # a test that had no p-value (the same numbers on both sides, as swapped's can be)
    assert rows[4].endswith('| paired t-test, one-sided | n/a | no |')
    everything = claims_table([SUMMARY], descriptive=True).splitlines()
    assert everything[5] == ('| fig1, seeds 10-12 | where they stand (descriptive) '
                             '| a 1.00 [0.50, 1.50] |  |  | (descriptive) |')


def test_seeds_given_as_a_list_and_a_run_directory(tmp_path: Path,
                                                    capsys: pytest.CaptureFixture) -> None:
    run = tmp_path / 'skills'
    run.mkdir()
    _write(run / 'summary.json', {**SUMMARY, 'experiment': 'skills', 'seeds': [0, 1, 2, 7]})
    assert main([str(run)]) == 0
    out = capsys.readouterr().out
    assert '| skills, seeds 0, 1, 2, 7 | a beats b |' in out
    assert 'descriptive' not in out
    assert main([str(run), '--all']) == 0
    assert 'where they stand (descriptive)' in capsys.readouterr().out


@pytest.mark.parametrize(('content', 'fault'), [
    ('{"experiment": "fig1", "claims": [', 'not JSON'),
    (b'\xff\xfe', 'not JSON'),
    ('[1, 2]', 'not an experiment summary'),
    ('{"experiment": "fig1"}', 'no list of "claims"'),
    ('{"experiment": "fig1", "claims": [{"holds": true}]}', 'claims[0]: not a claim'),
    ('{"experiment": "fig1", "claims": [{"claim": "x", "holds": true, "test": null}]}',
     'claims[0]: a verdict without a test'),
    ('{"experiment": "fig1", "claims": [{"claim": "x", "holds": "yes", "test": null}]}',
     '"holds" must be'),
    ('{"experiment": "fig1", "claims": [{"claim": "x", "holds": false, '
     '"test": {"test": "t", "p_value": "0.1"}}]}', 'numeric or null "p_value"'),
])
def test_a_file_that_is_not_a_summary_is_refused_naming_it(
        tmp_path: Path, capsys: pytest.CaptureFixture, content: str | bytes, fault: str) -> None:
    bad = tmp_path / 'bad.json'
    if isinstance(content, bytes):
        bad.write_bytes(content)
    else:
        bad.write_text(content)
    good = _write(tmp_path / 'good.json', SUMMARY)
    assert main([str(good), str(bad)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ''  # nothing half-printed
    assert captured.err.startswith(f'claims: {bad}: ') and fault in captured.err


def test_a_missing_file_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert main([str(tmp_path / 'nowhere.json')]) == 2
    assert 'nowhere.json: cannot be read' in capsys.readouterr().err


def test_the_readme_table_is_what_the_command_prints_of_the_summaries_it_names() -> None:
    """The README's results at a glance are generated: the marker names the summaries."""
    readme = (ROOT / 'README.md').read_text()
    found = re.search(r'<!-- claims: (.+?) -->\n(.*?)\n<!-- /claims -->', readme, re.S)
    assert found, 'the README has no generated table of claims'
    summaries = [load_summary(ROOT / p) for p in found.group(1).split()]
    assert found.group(2) == claims_table(summaries), (
        'README out of date: regenerate with `ros2 run learner_node claims '
        f'{found.group(1)}`')
