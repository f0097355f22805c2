"""Checkpoints of the learner, for life-long learning: saved atomically, loaded on start.

A checkpoint is one ``.npz`` file: the selector's and every skill's weights, the counters
(episodes, decision cycles, actions per skill, choices while owning the ball), the random
generator's state, the learning configuration, and a format version. Saving writes a temporary
file in the same directory, fsyncs it, keeps the previous checkpoint as ``<name>.prev`` and
renames the new one into place, so a kill at any moment leaves a complete checkpoint behind.
A corrupt or incompatible file is refused with a clear error naming it; the previous one is
loaded instead only when asked (``fallback=True``).
"""

from __future__ import annotations

import io
import json
import os
import tempfile
import zipfile
from dataclasses import asdict
from pathlib import Path

import numpy as np

from learner_node.hierarchy import HierarchicalAgent
from learner_node.linear import LearningParams

FORMAT = 'soccer-learner-checkpoint'
VERSION = 2
"""2: the skills' features, terminal states and scenarios were redesigned (weights of version 1
mean something else and cannot be carried over)."""


_CONFIG_KEYS = ('learn_skills', 'learn_selection', 'random_selection', 'interrupt',
                'interrupt_margin', 'selection_step_reward', 'bootstrap_timeouts')
"""The agent's switches and settings a checkpoint keeps, beside the learning parameters."""


class CheckpointError(Exception):
    """A checkpoint that cannot be used; the message names the file and what is wrong."""


def previous_path(path: Path) -> Path:
    """Where the checkpoint before the newest one is kept."""
    return path.with_name(path.name + '.prev')


def _metadata(agent: HierarchicalAgent) -> dict:
    c = agent.config
    return {
        'format': FORMAT, 'version': VERSION,
        'skills': {name: {'actions': r.learner.n_actions, 'size': r.learner.coder.size,
                          'tilings': r.learner.coder.tilings, 'steps': r.steps,
                          'refused': r.learner.refused_updates}
                   for name, r in agent.skills.items()},
        'selector': {'actions': agent.selector.n_actions, 'size': agent.selector.coder.size,
                     'tilings': agent.selector.coder.tilings,
                     'refused': agent.selector.refused_updates},
        'episodes': agent.episodes, 'total_steps': agent.total_steps,
        'owning_choices': dict(agent.owning_choices),
        'rng': agent.rng.bit_generator.state,
        'config': {'skill_params': asdict(c.skill_params),
                   'selection_params': asdict(c.selection_params),
                   **{key: getattr(c, key) for key in _CONFIG_KEYS}},
    }


def save(agent: HierarchicalAgent, path: str | Path) -> Path:
    """Write the agent's checkpoint to ``path`` atomically, keeping the previous as .prev."""
    path = Path(path)
    if not path.name or path.is_dir():
        raise CheckpointError(f'{path}: a checkpoint needs a file name, not a directory')
    path.parent.mkdir(parents=True, exist_ok=True)
    arrays = {'selector': agent.selector.weights,
              'meta': np.frombuffer(json.dumps(_metadata(agent)).encode(), dtype=np.uint8)}
    arrays.update({f'skill_{name}': r.learner.weights for name, r in agent.skills.items()})
    for stale in path.parent.glob(f'.{path.name}.*.tmp*'):  # left by a save that was killed
        stale.unlink(missing_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f'.{path.name}.', suffix='.tmp')
    prev_tmp = f'{tmp}.prev'
    try:
        with os.fdopen(fd, 'wb') as out:
            np.savez(out, **arrays)
            out.flush()
            os.fsync(out.fileno())
        if path.exists():
            os.link(path, prev_tmp)
            os.replace(prev_tmp, previous_path(path))
        os.replace(tmp, path)
        dir_fd = os.open(path.parent, os.O_RDONLY)
        try:
            os.fsync(dir_fd)
        finally:
            os.close(dir_fd)
    finally:
        # rename() leaves its source when both names are already the same file (a killed
        # save can leave .prev and the checkpoint linked to one file): tidy up either way.
        for leftover in (tmp, prev_tmp):
            if os.path.exists(leftover):
                os.unlink(leftover)
    return path


def _read(path: Path) -> tuple[dict, dict[str, np.ndarray]]:
    """The metadata and arrays of a checkpoint file, or CheckpointError."""
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise CheckpointError(f'{path}: no such checkpoint') from None
    except OSError as exc:
        raise CheckpointError(f'{path}: cannot be read: {exc}') from exc
    try:
        with np.load(io.BytesIO(data), allow_pickle=False) as npz:
            arrays = {name: npz[name] for name in npz.files}
        meta = json.loads(arrays.pop('meta').tobytes().decode())
    except (zipfile.BadZipFile, ValueError, KeyError, EOFError, OSError,
            UnicodeDecodeError) as exc:
        raise CheckpointError(f'{path}: not a readable checkpoint (truncated or corrupt: '
                              f'{exc})') from exc
    if not isinstance(meta, dict) or meta.get('format') != FORMAT:
        raise CheckpointError(f'{path}: not a soccer learner checkpoint')
    if meta.get('version') != VERSION:
        raise CheckpointError(f'{path}: format version {meta.get("version")}, this learner '
                              f'reads version {VERSION} (its skills are defined differently: '
                              'pre-train again)')
    return meta, arrays


def _check(path: Path, agent: HierarchicalAgent, meta: dict,
           arrays: dict[str, np.ndarray]) -> None:
    """Refuse a checkpoint whose shapes or values do not fit the agent."""
    expected = {'selector': agent.selector.weights.shape}
    expected.update({f'skill_{n}': r.learner.weights.shape for n, r in agent.skills.items()})
    missing = sorted(set(expected) - set(arrays))
    if missing:
        raise CheckpointError(f'{path}: lacks {", ".join(missing)}')
    for name, shape in expected.items():
        if arrays[name].shape != shape:
            raise CheckpointError(f'{path}: {name} has weights of shape {arrays[name].shape}, '
                                  f'this learner has {shape}')
        if not np.all(np.isfinite(arrays[name])):
            raise CheckpointError(f'{path}: {name} holds NaN or infinite weights')
    for key in ('episodes', 'total_steps'):
        if not isinstance(meta.get(key), int) or meta[key] < 0:
            raise CheckpointError(f'{path}: bad counter {key}={meta.get(key)!r}')
    # Everything _apply reads must be there and usable, so that a load is all or nothing.
    config = meta['config']
    LearningParams(**config['skill_params'])
    LearningParams(**config['selection_params'])
    for key in _CONFIG_KEYS:
        config[key]
    np.random.PCG64().state = meta['rng']
    if not isinstance(meta['skills'], dict) or not isinstance(meta['selector'], dict):
        raise CheckpointError(f'{path}: bad skill or selector metadata')


def _apply(agent: HierarchicalAgent, meta: dict, arrays: dict[str, np.ndarray]) -> None:
    agent.selector.weights = arrays['selector'].astype(np.float64, copy=True)
    agent.selector.refused_updates = int(meta['selector'].get('refused', 0))
    for name, runner in agent.skills.items():
        runner.learner.weights = arrays[f'skill_{name}'].astype(np.float64, copy=True)
        info = meta['skills'].get(name, {})
        runner.steps = int(info.get('steps', 0))
        runner.learner.refused_updates = int(info.get('refused', 0))
    agent.episodes, agent.total_steps = meta['episodes'], meta['total_steps']
    agent.owning_choices.clear()
    agent.owning_choices.update(meta.get('owning_choices', {}))
    agent.rng.bit_generator.state = meta['rng']
    c, saved = agent.config, meta['config']
    c.skill_params = LearningParams(**saved['skill_params'])
    c.selection_params = LearningParams(**saved['selection_params'])
    for runner in agent.skills.values():
        runner.learner.params = c.skill_params
    agent.selector.params = c.selection_params
    for key in _CONFIG_KEYS:
        setattr(c, key, saved[key])
    agent.apply_switches()
    agent.abandon()


def load(agent: HierarchicalAgent, path: str | Path, fallback: bool = False) -> Path:
    """Load a checkpoint into the agent (all of it or nothing); the file actually loaded.

    With ``fallback``, an unusable newest checkpoint is reported in the error only if the
    previous one is unusable too.
    """
    path = Path(path)
    candidates = [path, previous_path(path)] if fallback else [path]
    errors = []
    for candidate in candidates:
        try:
            meta, arrays = _read(candidate)
            _check(candidate, agent, meta, arrays)
            _apply(agent, meta, arrays)
        except (CheckpointError, KeyError, TypeError, ValueError) as exc:
            errors.append(str(exc) if isinstance(exc, CheckpointError)
                          else f'{candidate}: bad metadata: {exc!r}')
            continue
        return candidate
    raise CheckpointError('; '.join(errors))
