"""Running an experiment: its tasks in worker processes, resuming a stopped run, its outputs.

Each task's CSV is written as the task ends and ``run.json`` records which tasks finished, so
``--resume`` plays only what is missing; a failing task is reported and the others go on.
Then the summary (``claims``) and the figure (``plots``) are written beside them.
"""

from __future__ import annotations

import json
import multiprocessing
import sys
import time
import traceback
from pathlib import Path

from learner_node.experiments.claims import SUMMARIES, WINDOW, diagnostics
from learner_node.experiments.plots import plot_experiment
from learner_node.experiments.results import Results, read_results, task_file
from learner_node.experiments.settings import DERIVED, VARIANTS, Task, play
from learner_node.trainer import summary_row, write_csv
from worldmodel_node.atomic import atomic_path


class ExperimentError(RuntimeError):
    """Tasks of an experiment failed (the others' outputs are kept for ``--resume``)."""


def run_task(task: Task) -> tuple[Task, list[list] | str, float]:
    """Run one task (in a worker): its CSV rows, or the traceback of its failure; its seconds.

    A failure is returned rather than raised, so that one task cannot take the others down.
    """
    start = time.monotonic()
    try:
        rows = [summary_row(s) for s in play(VARIANTS[task.experiment][task.variant], task)]
    except Exception:  # any failure of a task: reported with its traceback
        return task, traceback.format_exc(), time.monotonic() - start
    return task, rows, time.monotonic() - start


RUN_FILE = 'run.json'
"""What a directory's episodes are of (seeds, episodes, pre-training) and each task's seconds."""


def _load_run(directory: Path, run: dict) -> dict[str, float | None]:
    """The finished tasks (CSV file -> seconds it took) of an earlier run of the same kind."""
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


def _run_tasks(name: str, seeds: int, episodes: int, workers: int, directory: Path,
               pretrain_executions: int, resume: bool, seed_base: int) -> tuple[Results, dict]:
    """Play the tasks of an experiment in worker processes, writing each one's CSV as it ends.

    With ``resume``, the tasks an earlier run of the same seeds, episodes and pre-training
    finished (``run.json``) are read back instead. Returns the episodes and the run record.
    """
    run = {'experiment': name, 'seeds': seeds, 'seed_base': seed_base, 'episodes': episodes,
           'pretrain_executions': pretrain_executions}
    task_seconds = _load_run(directory, run) if resume else {}
    tasks = [Task(name, variant, seed, episodes, pretrain_executions)
             for variant in VARIANTS[name] for seed in range(seed_base, seed_base + seeds)]
    todo = [t for t in tasks if task_file(t.variant, t.seed) not in task_seconds]
    _save_run(directory, run, task_seconds)
    start = time.monotonic()
    failed = []
    # forkserver: workers start from a clean process, not a fork of one whose DDS or other
    # threads hold locks (a forked worker of the test process hung at exit, CI under load).
    with multiprocessing.get_context('forkserver').Pool(workers) as pool:
        for task, rows, seconds in pool.imap_unordered(run_task, todo):
            if isinstance(rows, str):
                failed.append(task_file(task.variant, task.seed))
                print(f'{name}: {task.variant} seed {task.seed} FAILED after {seconds:.0f} s:\n'
                      f'{rows}', file=sys.stderr, flush=True)
                continue
            file = task_file(task.variant, task.seed)
            write_csv(directory / file, rows)
            task_seconds[file] = round(seconds, 1)
            _save_run(directory, run, task_seconds)
            print(f'{name}: {task.variant} seed {task.seed} done in {seconds:.0f} s '
                  f'({len(task_seconds)}/{len(tasks)}, {time.monotonic() - start:.0f} s)',
                  file=sys.stderr, flush=True)
    if failed:
        raise ExperimentError(f'{name}: {len(failed)} of {len(tasks)} tasks failed '
                              f'({", ".join(failed)}); the others are kept in {directory}, '
                              f'--resume plays only what is missing')
    return read_results(directory, name, seeds, seed_base), {
        'resumed_tasks': len(tasks) - len(todo),
        'task_seconds_total': round(sum(v or 0.0 for v in task_seconds.values()), 1)}


def run_experiment(name: str, seeds: int, episodes: int, workers: int, out: Path,
                   pretrain_executions: int, resume: bool = False, seed_base: int = 0) -> dict:
    """Run an experiment's tasks (seeds ``seed_base`` on), write its outputs, return its summary.

    A derived experiment reads its source's episodes, playing only the source's tasks that no
    earlier run of the same seeds, episodes and pre-training finished in ``out``; with
    ``resume`` every experiment does so (a run that stopped goes on; a finished one is only
    summarised and plotted again).
    """
    start = time.monotonic()
    source = DERIVED.get(name, name)
    results, record = _run_tasks(source, seeds, episodes, workers, out / source,
                                 pretrain_executions, resume or name in DERIVED, seed_base)
    summary = SUMMARIES[name](results)
    summary['diagnostics'] = diagnostics(results, VARIANTS[source],
                                         min(WINDOW, max(1, episodes // 2)))
    summary.update(experiment=name, seeds=seeds, seed_base=seed_base, episodes=episodes,
                   workers=workers,
                   pretrain_executions=pretrain_executions, episodes_from=str(out / source),
                   **record)
    directory = out / name
    directory.mkdir(parents=True, exist_ok=True)
    summary['plot'] = str(plot_experiment(name, results, summary, directory))
    summary['wall_seconds'] = round(time.monotonic() - start, 1)
    with atomic_path(directory / 'summary.json') as tmp:
        tmp.write_text(json.dumps(summary, indent=2) + '\n')
    return summary
