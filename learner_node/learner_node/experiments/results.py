"""An experiment's episodes as tables: one array per CSV column, read back from the tasks' CSVs."""

from __future__ import annotations

import csv
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from learner_node.experiments.settings import VARIANTS
from learner_node.trainer import CSV_FIELDS

Table = dict[str, np.ndarray]
"""One task's episodes: a column of ``CSV_FIELDS`` each."""
Results = dict[tuple[str, int], Table]
"""An experiment's episodes by (variant, seed)."""


TEXT_FIELDS = ('reason', 'last_kick')
CALIBRATION_FIELDS = ('choices', 'chosen_value', 'received')
"""The selector's calibration, which CSVs written before 2026-12-21 lack."""
KNOWN_HEADERS = tuple(tuple(f for f in CSV_FIELDS if f not in missing) for missing in (
    (), CALIBRATION_FIELDS, ('last_kick', *CALIBRATION_FIELDS)))
"""The headers of this version and of the two before it (without the calibration, and without
the last kick too); summaries leave out what needs a missing column."""


def _table(rows: Sequence[Sequence], header: Sequence[str] = CSV_FIELDS) -> Table:
    """A task's rows (as written or as read back from its CSV) as one array per column."""
    columns = list(zip(*rows, strict=True)) if rows else [()] * len(header)
    return {name: np.array(column, dtype=str if name in TEXT_FIELDS else float)
            for name, column in zip(header, columns, strict=True)}


def task_file(variant: str, seed: int) -> str:
    """The CSV file name of a task's episodes."""
    return f'{variant}_seed{seed}.csv'


def seed_set_suffix(seed_base: int) -> str:
    """What names a set of seeds' outputs beside those of seeds 0 on: '' or ``_seed_base<N>``.

    A directory holds the CSVs of every seed played in it, but each set's summary and figure
    on its own, so that checking seeds 10-19 does not overwrite what seeds 0-9 showed.
    """
    return f'_seed_base{seed_base}' if seed_base else ''


def summary_file(seed_base: int) -> str:
    """The file name of the summary of the seeds from ``seed_base`` on (``seed_set_suffix``)."""
    return f'summary{seed_set_suffix(seed_base)}.json'


def read_results(directory: Path, experiment: str, seeds: int, seed_base: int = 0,
                 variants: Sequence[str] | None = None) -> Results:
    """The episodes of an experiment's tasks (seeds ``seed_base`` on) from their CSVs.

    Of ``variants`` only, if given (default: all the experiment's). ValueError naming a bad
    file.
    """
    results: Results = {}
    for variant in VARIANTS[experiment] if variants is None else variants:
        for seed in range(seed_base, seed_base + seeds):
            path = directory / task_file(variant, seed)
            with path.open(newline='') as f:
                rows = list(csv.reader(f))
            if not rows or tuple(rows[0]) not in KNOWN_HEADERS:
                raise ValueError(f'{path}: not an episode CSV of this version (header differs)')
            try:
                results[(variant, seed)] = _table(rows[1:], rows[0])
            except ValueError as error:
                raise ValueError(f'{path}: {error}') from None
    return results


def seed_curves(results: Results, variant: str, column: str = 'return') -> np.ndarray:
    """One row per seed of a variant: ``column`` per episode."""
    return np.array([t[column] for (v, _), t in sorted(results.items()) if v == variant])
