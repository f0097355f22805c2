"""Checkpoints of the learner, for life-long learning: saved atomically, loaded on start.

A checkpoint is one ``.npz`` file: the selector's and every skill's weights, the counters
(episodes, decision cycles, actions per skill, choices while owning the ball), the random
generator's state, the learning configuration, and a format version. Saving writes a temporary
file in the same directory, fsyncs it, keeps the previous checkpoint as ``<name>.prev`` and
renames the new one into place, so a kill at any moment leaves a complete checkpoint behind
(and ``.prev`` never the same file as it). Files get the mode the umask gives, like any other.
A corrupt, incompatible or crafted file is refused with a clear error naming it and the field
that is wrong (every field's type, shape and range is checked before anything is applied); the
previous one is loaded instead only when asked (``fallback=True``).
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
from learner_node.skills import Skill

FORMAT = 'soccer-learner-checkpoint'
VERSION = 10
"""2: the skills' features, terminal states and scenarios were redesigned (weights of version 1
mean something else and cannot be carried over). 3: each skill's features are recorded and
checked on load (``AgentConfig.skill_overrides`` can change them). 4: dribbleBall's goal is a
shot position (aimed), and its scenario reaches 7.5 m: its values of version 3 mean something
else. 5: shootGoal sees its speed and may drive on with the ball (three features, two speeds).
6: approachBall fails when it reaches the ball too fast to hand over: its values of version 5
learned to drive on from there. 7: approachBall's turns are gains on the ball's bearing (16
actions instead of 28 fixed turn rates); each skill's actions are recorded and checked on load.
8: freeFromStall sees what stopped it (a near opponent, the walls ahead and behind) instead of
its pose, pre-trained at the goalkeeper too. 9: freeFromStall's goal is the way to the ball
clear, and it sees which way round the obstacle the ball lies: its values of version 8 learned
to back straight off. A blocked kick decides shootGoal and shootAway: their values of version 8
learned from executions that ran on pinned against the keeper. 10: a ball held pinned against an
opponent is freeFromStall's alone, and its goal counts a ball left against the keeper as a way
still blocked: its values of version 9 learned to stop there.
"""


_CONFIG_KEYS = ('learn_skills', 'learn_selection', 'random_selection', 'interrupt',
                'interrupt_margin', 'selection_step_reward', 'bootstrap_timeouts')
"""The agent's switches and settings a checkpoint keeps, beside the learning parameters."""


WEIGHT_LIMIT = 1e6
"""No weight of a sane learner comes near this: returns are bounded by an episode's cycles and
the goal rewards (|return| < 1e4), and a weight is a share of one."""
COUNTER_LIMIT = 2**63 - 1
"""Counters (episodes, cycles, executions) fit a signed 64-bit integer."""
_CONFIG_RANGES = {'interrupt_margin': (0.0, 1e3), 'selection_step_reward': (-1e3, 1e3)}
"""Ranges of the numeric settings in _CONFIG_KEYS; the others are switches (bool)."""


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
                          'refused': r.learner.refused_updates,
                          'features': _features(r.skill), 'groups': _groups(r.skill),
                          'commands': _commands(r.skill)}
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


def _features(skill: Skill) -> list[list]:
    """A skill's tile-coded features as JSON: [name, low, high, tiles, wrap] each."""
    return [[d.name, d.low, d.high, d.tiles, d.wrap] for d in skill.dims]


def _commands(skill: Skill) -> dict:
    """What a skill's actions command, as JSON: their (v, omega, kick) levels, steered or not."""
    return {'steer_gains': skill.steer_gains, 'actions': [list(a) for a in skill.actions]}


def _groups(skill: Skill) -> list[list[str]] | None:
    """A skill's feature groups as JSON, or None for one joint tiling."""
    return None if skill.groups is None else [list(g) for g in skill.groups]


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
        os.fchmod(fd, 0o666 & ~_umask())  # mkstemp makes 0600; a checkpoint is an ordinary file
        with os.fdopen(fd, 'wb') as out:
            np.savez(out, **arrays)
            out.flush()
            os.fsync(out.fileno())
        # The old checkpoint gets a second name first and becomes .prev only once the new one
        # is in place: a kill in between leaves the new one and the generation before as .prev.
        old = path.exists()
        if old:
            os.link(path, prev_tmp)
        os.replace(tmp, path)
        if old:
            os.replace(prev_tmp, previous_path(path))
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


def _umask() -> int:
    """The process's file-creation mask (read by setting it and putting it back)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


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
                              f'reads version {VERSION} (its skills are defined or recorded '
                              'differently: pre-train again)')
    return meta, arrays


def _fail(path: Path, where: str, value: object, expected: str) -> CheckpointError:
    return CheckpointError(f'{path}: {where} is {value!r:.80}, expected {expected}')


def _counter(path: Path, where: str, value: object) -> None:
    """Refuse a counter that is not an integer in [0, COUNTER_LIMIT]."""
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= COUNTER_LIMIT:
        raise _fail(path, where, value, f'an integer in [0, {COUNTER_LIMIT}]')


def _check_weights(path: Path, agent: HierarchicalAgent, arrays: dict[str, np.ndarray],
                   skills_only: bool = False) -> None:
    """Refuse weight tables that are missing, misshapen, not real floats or absurd."""
    expected = {} if skills_only else {'selector': agent.selector.weights.shape}
    expected.update({f'skill_{n}': r.learner.weights.shape for n, r in agent.skills.items()})
    missing = sorted(set(expected) - set(arrays))
    if missing:
        raise CheckpointError(f'{path}: lacks {", ".join(missing)}')
    for name, shape in expected.items():
        weights = arrays[name]
        if weights.shape != shape:
            raise CheckpointError(f'{path}: {name} has weights of shape {weights.shape}, '
                                  f'this learner has {shape}')
        if weights.dtype.kind != 'f':
            raise CheckpointError(f'{path}: {name} holds {weights.dtype} weights, expected '
                                  'real floats')
        if not np.all(np.isfinite(weights)):
            raise CheckpointError(f'{path}: {name} holds NaN or infinite weights')
        if np.any(np.abs(weights) > WEIGHT_LIMIT):
            raise CheckpointError(f'{path}: {name} holds weights beyond +-{WEIGHT_LIMIT:g} '
                                  f'(largest {np.abs(weights).max():g})')


def _check_config(path: Path, config: object) -> None:
    """Refuse learning parameters and settings of the wrong type or outside their range."""
    if not isinstance(config, dict):
        raise _fail(path, 'config', config, 'a mapping')
    for key in ('skill_params', 'selection_params'):
        params = config.get(key)
        if not isinstance(params, dict):
            raise _fail(path, f'config.{key}', params, 'a mapping')
        try:
            LearningParams(**params)
        except (TypeError, ValueError) as exc:
            raise CheckpointError(f'{path}: config.{key}: {exc}') from None
    for key in _CONFIG_KEYS:
        value = config.get(key)
        if key in _CONFIG_RANGES:
            low, high = _CONFIG_RANGES[key]
            if (isinstance(value, bool) or not isinstance(value, int | float)
                    or not low <= value <= high):
                raise _fail(path, f'config.{key}', value, f'a number in [{low:g}, {high:g}]')
        elif not isinstance(value, bool):
            raise _fail(path, f'config.{key}', value, 'true or false')


def _check_features(path: Path, agent: HierarchicalAgent, meta: dict) -> None:
    """Refuse weights learned over other features or actions than the agent's skills have."""
    for name, runner in agent.skills.items():
        for key, what, mine in (('features', 'features', _features(runner.skill)),
                                ('groups', 'feature groups', _groups(runner.skill)),
                                ('commands', 'actions', _commands(runner.skill))):
            saved = meta['skills'][name].get(key)
            if saved != mine:
                raise CheckpointError(f'{path}: {name} was learned over the {what} '
                                      f"{saved!r:.200}, this learner's are {mine!r:.200}")


def _check_counters(path: Path, agent: HierarchicalAgent, meta: dict) -> None:
    """Refuse counters of the agent, its skills and its selector that are not sane integers."""
    for key in ('episodes', 'total_steps'):
        _counter(path, key, meta.get(key))
    skills, selector = meta.get('skills'), meta.get('selector')
    if not isinstance(skills, dict) or not isinstance(selector, dict):
        raise CheckpointError(f'{path}: bad skill or selector metadata')
    _counter(path, 'selector.refused', selector.get('refused', 0))
    for name in agent.skills:
        info = skills.get(name, {})
        if not isinstance(info, dict):
            raise _fail(path, f'skills.{name}', info, 'a mapping')
        for key in ('steps', 'refused'):
            _counter(path, f'skills.{name}.{key}', info.get(key, 0))
    choices = meta.get('owning_choices', {})
    if not isinstance(choices, dict):
        raise _fail(path, 'owning_choices', choices, 'a mapping')
    for name, count in choices.items():
        if name not in agent.skills:
            raise _fail(path, 'owning_choices', name, 'a skill name')
        _counter(path, f'owning_choices.{name}', count)


def _check(path: Path, agent: HierarchicalAgent, meta: dict,
           arrays: dict[str, np.ndarray], skills_only: bool) -> None:
    """Refuse a checkpoint whose shapes, types or values do not fit the agent.

    Everything _apply reads is checked here, so that a load is all or nothing.
    """
    _check_weights(path, agent, arrays, skills_only)
    _check_counters(path, agent, meta)
    _check_features(path, agent, meta)
    _check_config(path, meta.get('config'))
    try:
        np.random.PCG64().state = meta['rng']
    except (KeyError, TypeError, ValueError) as exc:
        raise CheckpointError(f'{path}: rng is not a PCG64 generator state ({exc})') from None


def _apply(agent: HierarchicalAgent, meta: dict, arrays: dict[str, np.ndarray],
           skills_only: bool) -> None:
    for name, runner in agent.skills.items():
        runner.learner.weights = arrays[f'skill_{name}'].astype(np.float64, copy=True)
        info = meta['skills'].get(name, {})
        runner.steps = int(info.get('steps', 0))
        runner.learner.refused_updates = int(info.get('refused', 0))
    agent.rng.bit_generator.state = meta['rng']
    if not skills_only:
        agent.selector.weights = arrays['selector'].astype(np.float64, copy=True)
        agent.selector.refused_updates = int(meta['selector'].get('refused', 0))
        agent.episodes, agent.total_steps = meta['episodes'], meta['total_steps']
        agent.owning_choices.clear()
        agent.owning_choices.update(meta.get('owning_choices', {}))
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


def load(agent: HierarchicalAgent, path: str | Path, fallback: bool = False,
         skills_only: bool = False) -> Path:
    """Load a checkpoint into the agent (all of it or nothing); the file actually loaded.

    With ``fallback``, an unusable newest checkpoint is reported in the error only if the
    previous one is unusable too. With ``skills_only``, the agent takes only its skills (their
    weights and counters) and the random generator's state, and keeps its own selector, episode
    counters, learning parameters and switches: skills pre-trained for a learner of another
    configuration.
    """
    path = Path(path)
    candidates = [path, previous_path(path)] if fallback else [path]
    errors = []
    for candidate in candidates:
        try:
            meta, arrays = _read(candidate)
            _check(candidate, agent, meta, arrays, skills_only)
            _apply(agent, meta, arrays, skills_only)
        except (CheckpointError, KeyError, TypeError, ValueError) as exc:
            errors.append(str(exc) if isinstance(exc, CheckpointError)
                          else f'{candidate}: bad metadata: {exc!r}')
            continue
        return candidate
    raise CheckpointError('; '.join(errors))
