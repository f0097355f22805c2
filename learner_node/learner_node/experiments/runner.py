"""Running an experiment: its tasks on an executor, resuming a stopped run, its outputs.

Each task's CSV is written as the task ends and ``run.json`` records which tasks finished, so
``--resume`` plays only what is missing; a failing task is reported and the others go on.
Then the summary (``claims``) and the figure (``plots``) are written beside them. Whatever
runs the tasks (``executors``: local processes or Ray), the outputs are written here alone.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TypeVar

from learner_node.experiments.claims import ABLATION_REFERENCE, SUMMARIES, WINDOW, diagnostics
from learner_node.experiments.executors import Executor, ExperimentError, PoolExecutor
from learner_node.experiments.plots import plot_experiment
from learner_node.experiments.pretraining import shared_pretraining
from learner_node.experiments.progress import Progress
from learner_node.experiments.results import (
    Results,
    read_results,
    seed_set_suffix,
    summary_file,
    task_file,
)
from learner_node.experiments.settings import DERIVED, VARIANTS, Task, play
from learner_node.trainer import summary_row, write_csv
from worldmodel_node.atomic import atomic_path

J = TypeVar('J')
R = TypeVar('R')


def run_task(task: Task) -> list[list]:
    """Play one task (in a worker): its CSV rows, which depend on the task alone."""
    return [summary_row(s) for s in play(VARIANTS[task.experiment][task.variant], task)]


def run_jobs(name: str, executor: Executor, function: Callable[[J], R], jobs: Sequence[J],
             label: Callable[[J], str], keep: Callable[[J, R, float], None],
             total: int | None = None) -> list[J]:
    """Run ``function`` over ``jobs`` on ``executor``, showing progress; the failed jobs.

    ``keep`` gets each result and its seconds as its job ends; a failure is reported with its
    traceback and the others go on. ``total`` counts jobs done before (``--resume``) too.
    """
    total = len(jobs) if total is None else total
    failed = []
    with Progress(name, total, total - len(jobs), executor.slots) as progress:
        for outcome in executor.run(function, jobs):
            if outcome.error is None:
                keep(outcome.job, outcome.result, outcome.seconds)
            else:
                failed.append(outcome.job)
            progress.finished(label(outcome.job), outcome.seconds, outcome.error)
    return failed


RUN_FILE = 'run.json'
"""What a directory's episodes are of (experiment, episodes, pre-training) and the seconds of
each task finished with them, of every set of seeds played there."""


def _load_run(directory: Path, run: dict) -> dict[str, float | None]:
    """The finished tasks (CSV file -> seconds it took) of earlier runs of the same kind.

    Tasks of other seeds (another ``--seed-base`` or ``--seeds``) are of the same kind and
    kept: a task is its variant and seed, played for the same episodes after the same
    pre-training.
    """
    try:
        done = json.loads((directory / RUN_FILE).read_text())
    except (OSError, ValueError):
        return {}
    if not isinstance(done, dict) or {k: done.get(k) for k in run} != run:
        return {}
    tasks = done.get('task_seconds')
    return {k: v for k, v in tasks.items() if (directory / k).is_file()} if isinstance(
        tasks, dict) else {}


def _save_run(directory: Path, run: dict, task_seconds: dict[str, float | None]) -> None:
    directory.mkdir(parents=True, exist_ok=True)
    with atomic_path(directory / RUN_FILE) as tmp:
        tmp.write_text(json.dumps({**run, 'task_seconds': task_seconds}, indent=2) + '\n')


def chosen_variants(name: str, variants: Sequence[str] | None = None) -> tuple[str, ...]:
    """The variants an experiment plays: all of them, or for the ablation only ``variants``.

    The ablation's claims compare each variant with ``all_changes``, so it is always played;
    the other experiments' claims compare fixed variants and play all of them. ValueError
    saying what is wrong.
    """
    if variants is None:
        return tuple(VARIANTS[DERIVED.get(name, name)])
    if name != 'ablation':
        raise ValueError(f'only the ablation plays a choice of its variants, not {name}')
    every = tuple(VARIANTS[name])
    unknown = [v for v in variants if v not in every]
    if unknown:
        raise ValueError(f'the ablation has no variant {", ".join(unknown)} (its variants: '
                         f'{", ".join(every)})')
    return tuple(v for v in every if v in variants or v == ABLATION_REFERENCE)


def _run_tasks(name: str, seeds: int, episodes: int, executor: Executor, directory: Path,
               pretrain_executions: int, resume: bool, seed_base: int,
               task_function: Callable[[Task], list[list]],
               variants: tuple[str, ...], pretrained_dir: str | None) -> tuple[Results, dict]:
    """Play the tasks of an experiment on ``executor``, writing each one's CSV as it ends.

    With ``resume``, the tasks an earlier run of the same seeds, episodes and pre-training
    finished (``run.json``) are read back instead. Tasks share pre-trained agents through
    ``pretrained_dir`` (None: each pre-trains its own). Returns the episodes and the run
    record.
    """
    run = {'experiment': name, 'episodes': episodes, 'pretrain_executions': pretrain_executions}
    task_seconds = _load_run(directory, run)
    # Variant after variant: the first variant's tasks pre-train each seed, the others load it.
    tasks = [Task(name, variant, seed, episodes, pretrain_executions, pretrained_dir)
             for variant in variants for seed in range(seed_base, seed_base + seeds)]
    todo = [t for t in tasks if not resume or task_file(t.variant, t.seed) not in task_seconds]
    _save_run(directory, run, task_seconds)

    def keep(task: Task, rows: list[list], seconds: float) -> None:
        file = task_file(task.variant, task.seed)
        write_csv(directory / file, rows)
        task_seconds[file] = round(seconds, 1)
        _save_run(directory, run, task_seconds)

    failed = run_jobs(name, executor, task_function, todo,
                      lambda t: f'{t.variant} seed {t.seed}', keep, len(tasks))
    if failed:
        raise ExperimentError(f'{name}: {len(failed)} of {len(tasks)} tasks failed '
                              f'({", ".join(task_file(t.variant, t.seed) for t in failed)}); '
                              f'the others are kept in {directory}, --resume plays only what '
                              f'is missing')
    return read_results(directory, name, seeds, seed_base, variants), {
        'resumed_tasks': len(tasks) - len(todo),
        'task_seconds_total': round(sum(v or 0.0 for v in task_seconds.values()), 1)}


def run_experiment(name: str, seeds: int, episodes: int, workers: int, out: Path,
                   pretrain_executions: int, resume: bool = False, seed_base: int = 0,
                   executor: Executor | None = None,
                   task_function: Callable[[Task], list[list]] = run_task,
                   variants: Sequence[str] | None = None) -> dict:
    """Run an experiment's tasks (seeds ``seed_base`` on), write its outputs, return its summary.

    The tasks run on ``executor`` (entered by the caller), by default a pool of ``workers``
    local processes; each is ``task_function`` (``run_task``; tests stand in for it). A derived
    experiment reads its source's episodes, playing only the source's tasks that no earlier
    run of the same seeds, episodes and pre-training finished in ``out``; with ``resume``
    every experiment does so (a run that stopped goes on; a finished one is only summarised
    and plotted again). ``variants`` narrows the ablation to some of its variants
    (``chosen_variants``).
    """
    start = time.monotonic()
    source, played = DERIVED.get(name, name), chosen_variants(name, variants)
    executor = PoolExecutor(workers) if executor is None else executor
    pretrained_dir = shared_pretraining(out, executor)
    results, record = _run_tasks(source, seeds, episodes, executor, out / source,
                                 pretrain_executions, resume or name in DERIVED, seed_base,
                                 task_function, played, pretrained_dir)
    summary = SUMMARIES[name](results)
    summary['diagnostics'] = diagnostics(results, {v: VARIANTS[source][v] for v in played},
                                         min(WINDOW, max(1, episodes // 2)))
    summary.update(experiment=name, variants=list(played), seeds=seeds, seed_base=seed_base,
                   episodes=episodes,
                   workers=workers, executor=executor.description,
                   pretrain_executions=pretrain_executions, episodes_from=str(out / source),
                   pretrained_agents=pretrained_dir,
                   **record)
    directory = out / name
    directory.mkdir(parents=True, exist_ok=True)
    summary['plot'] = str(plot_experiment(name, results, summary, directory,
                                          seed_set_suffix(seed_base)))
    summary['wall_seconds'] = round(time.monotonic() - start, 1)
    with atomic_path(directory / summary_file(seed_base)) as tmp:
        tmp.write_text(json.dumps(summary, indent=2) + '\n')
    return summary
