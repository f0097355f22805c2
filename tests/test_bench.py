"""The benchmarks measure what they say: the physics limit, and a revision side by side."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

from learner_node import bench as trainer_bench
from sim_node import bench as sim_bench
from sim_node import bodies
from sim_node.world import World

ROOT = Path(__file__).resolve().parent.parent


def test_the_sim_bench_prints_the_rate_against_the_physics_limit(capsys) -> None:
    assert sim_bench.main(['--cycles', '400', '--repeats', '1']) == 0
    out = capsys.readouterr().out
    rate, limit, share = re.search(r'median ([\d,]+) cycles/s.* allow ([\d,]+) cycles/s.* at '
                                   r'([\d.]+) of the physics limit', out).groups()
    rate, limit = (float(v.replace(',', '')) for v in (rate, limit))
    assert 0 < rate < limit and 0.0 < float(share) < 1.0


def test_the_physics_clock_counts_only_the_physics_and_puts_the_step_back() -> None:
    step = bodies.step
    world = World(seed=0)
    with sim_bench.physics_clock() as spent:
        sim_bench.run(world, 'goalkeeper', 200)
    assert spent[0] > 0.0 and bodies.step is step


def test_a_revision_is_checked_out_for_the_side_by_side_run(tmp_path) -> None:
    if subprocess.run(['git', '-C', str(ROOT), 'rev-parse', 'HEAD'],
                      capture_output=True).returncode != 0:
        pytest.skip('not a git checkout')
    tree = trainer_bench.checkout('HEAD', tmp_path)
    assert {p.name for p in tree.iterdir()} == set(trainer_bench.PACKAGES)
    assert (tree / 'learner_node' / 'learner_node' / 'trainer.py').is_file()
    with pytest.raises(ValueError, match='--against no-such-revision: git archive failed'):
        trainer_bench.checkout('no-such-revision', tmp_path / 'x')


def test_the_side_by_side_run_measures_both_trees(tmp_path, monkeypatch) -> None:
    if subprocess.run(['git', '-C', str(ROOT), 'rev-parse', 'HEAD'],
                      capture_output=True).returncode != 0:
        pytest.skip('not a git checkout')
    monkeypatch.setattr(trainer_bench, 'PRETRAIN', 3)
    ours, theirs = trainer_bench.compare('HEAD', episodes=1, repeats=2)
    assert len(ours) == len(theirs) == 2 and min(ours + theirs) > 0.0
