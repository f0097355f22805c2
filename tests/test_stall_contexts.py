"""tools/stall_contexts.py watches fig1's episodes themselves, and counts what it says."""

from __future__ import annotations

import importlib.util
from pathlib import Path
from types import ModuleType

from learner_node.experiments.runner import run_task
from learner_node.experiments.settings import Task
from learner_node.trainer import CSV_FIELDS

TOOL = Path(__file__).resolve().parent.parent / 'tools' / 'stall_contexts.py'


def _tool() -> ModuleType:
    spec = importlib.util.spec_from_file_location('stall_contexts', TOOL)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_it_plays_fig1s_episodes_and_counts_stalls_by_skill() -> None:
    seed, episodes, pretrain = 4, 6, 8  # a seed whose six episodes hand freeFromStall over
    stalls, handed, mean = _tool().watch(seed, episodes, 'skills_and_selection', pretrain)
    rows = run_task(Task('fig1', 'skills_and_selection', seed, episodes, pretrain, None))
    assert mean == sum(row[1] for row in rows) / episodes  # the CSV's returns
    assert sum(stalls.values()) > 0  # a fresh learner stalls against something
    places = {'keeper', 'end wall/goal', 'side wall', 'open'}
    assert all(set(place.split('+')) <= places for _, place in stalls)
    freed = sum(row[CSV_FIELDS.index('use_freeFromStall')] for row in rows)
    # Each run of freeFromStall that another skill's end handed over (one right after its own
    # is not counted), by that skill.
    assert 0 < sum(handed.values()) <= freed
    assert 'freeFromStall' not in handed
