"""Pre-trained agents kept on disk, so that the tasks of one seed pre-train once.

Every learner task pre-trains its skills alone before its game, and at the default budget that
is most of a task's time. Tasks that pre-train alike (the same seed, budget, kicker, skill
definitions, skill learning parameters and robot) get bit for bit the same agent: fig1's two
learners, every variant of crossed and swapped, and the experiments of ``all`` that share a
seed, and the selector variants of the ablation. The first such task saves its pre-trained
agent as a checkpoint in ``--out``'s ``pretrained/`` directory and the others load its skills
and random generator, keeping their own selector (untouched by pre-training) and
configuration.

A file is named by a hash of everything pre-training depends on, the code of the trainer's
packages included (``source_fingerprint``), so a tree whose code was edited never reads a file of
another, while an edit of comments, docstrings or layout keeps the files; a file that cannot be
loaded is pre-trained again and replaced. The name starts with
the source's own short hash, so a run removes the files of other trees, which it could never
read (``prune``). Skills replaced by a
definition that is not one of ``learner_node.skills``' named ones cannot be told apart by their
data (their conditions are functions), so such a learner is not cached.
"""

from __future__ import annotations

import ast
import hashlib
import json
import sys
from dataclasses import asdict, replace
from functools import cache
from pathlib import Path

import learner_node
import sim_node
import worldmodel_node
from learner_node import skills
from learner_node.checkpoint import VERSION, CheckpointError, load, save
from learner_node.experiments.executors import Executor
from learner_node.hierarchy import AgentConfig, HierarchicalAgent
from learner_node.skills import SKILL_NAMES
from learner_node.trainer import pretrain
from sim_node.config import KickerConfig, WorldConfig
from sim_node.world import World

PRETRAINED_DIR = 'pretrained'
"""The directory of ``--out`` that holds the pre-trained agents."""


SOURCE_PREFIX = 12
"""Hex digits of ``source_fingerprint`` that begin each file's name (the tree it was made by)."""


def shared_pretraining(out: Path, executor: Executor) -> str | None:
    """Where the tasks of a run under ``out`` share pre-trained agents (None: they don't).

    Only workers of this machine share them: a remote cluster's nodes see another disk. The
    files other source trees left there are removed first (``prune``).
    """
    if not executor.local:
        return None
    directory = out / PRETRAINED_DIR
    prune(directory)
    return str(directory)


def prune(directory: Path) -> int:
    """Remove the files of ``directory`` that another source tree made; how many were removed.

    Their names begin with another tree's ``source_fingerprint``, so no run of this tree would
    read them (about 19 MB a seed). What is removed is said on stderr.
    """
    mine = source_fingerprint()[:SOURCE_PREFIX]
    stale = [p for p in directory.glob('*') if p.is_file() and not p.name.startswith(mine)]
    removed, size = 0, 0
    for path in stale:
        try:
            bytes_ = path.stat().st_size
            path.unlink()
        except FileNotFoundError:  # removed meanwhile by another run
            continue
        removed, size = removed + 1, size + bytes_
    if removed:
        print(f'removed {removed} pre-trained agents of other source trees from {directory} '
              f'({size / 1e6:.0f} MB)', file=sys.stderr)
    return removed


class _WithoutDocstrings(ast.NodeTransformer):
    """Drops every statement that is a bare string, which computes nothing.

    These are the docstrings of modules, classes and functions, and of the constants and fields
    after which they stand.
    """

    def visit_Expr(self, node: ast.Expr) -> ast.Expr | None:
        if isinstance(node.value, ast.Constant) and isinstance(node.value.value, str):
            return None
        return node


def code_of(source: str) -> str:
    """A module's code, without what cannot change what it computes.

    Its syntax tree with the docstrings removed (``ast.dump``: no comments, layout or line
    numbers).
    """
    return ast.dump(_WithoutDocstrings().visit(ast.parse(source)))


@cache
def source_fingerprint() -> str:
    """SHA-256 of the code (``code_of``) of the trainer's packages (sim, world model, learner).

    The experiments' other modules are left out: what they give pre-training (the seed, the
    budget, the configuration) is in the name itself, so adding a variant keeps the files. So
    are comments and docstrings, which an edit of the README's claims often touches: a fresh
    pre-training of ten seeds costs tens of minutes.
    """
    digest = hashlib.sha256()
    here = Path(__file__).resolve()
    for package in (sim_node, worldmodel_node, learner_node):
        root = Path(package.__file__).resolve().parent
        for path in sorted(root.rglob('*.py')):
            if path.parent == here.parent and path != here:
                continue
            digest.update(str(path.relative_to(root.parent)).encode())
            digest.update(code_of(path.read_text(encoding='utf-8')).encode())
    return digest.hexdigest()


def _skill_names(config: AgentConfig) -> dict[str, str] | None:
    """Each replaced skill's name in ``learner_node.skills`` (None: one that has none there)."""
    named = {}
    for skill_name, skill in config.skill_overrides:
        names = [n for n, value in vars(skills).items() if value is skill and n.isupper()]
        if not names:
            return None
        named[skill_name] = names[0]
    return named


def pretraining_key(seed: int, executions: int, config: AgentConfig,
                    kicker: KickerConfig) -> str | None:
    """The name of the pre-trained agent of these inputs (None: they cannot be cached)."""
    replaced = _skill_names(config)
    if replaced is None:
        return None
    inputs = {'checkpoint_version': VERSION, 'code': source_fingerprint(), 'seed': seed,
              'executions': executions, 'kicker': asdict(kicker), 'replaced_skills': replaced,
              'skill_params': asdict(config.skill_params), 'robot': asdict(config.robot)}
    digest = hashlib.sha256(json.dumps(inputs, sort_keys=True).encode()).hexdigest()[:32]
    return f'{inputs["code"][:SOURCE_PREFIX]}-{digest}'


def pretrained_agent(seed: int, executions: int, config: AgentConfig, kicker: KickerConfig,
                     directory: str | Path | None = None) -> HierarchicalAgent:
    """An agent of ``config`` (learning its skills) whose skills were pre-trained alone.

    ``executions`` per skill with ``kicker``, agent and pre-training world seeded ``seed``.
    With ``directory``, an agent pre-trained alike before is loaded from there instead, and
    one pre-trained here is saved there. A load is all or nothing, so an agent whose file
    cannot be loaded is pre-trained as it is.
    """
    agent = HierarchicalAgent(replace(config, learn_skills=True), seed=seed)
    key = None if directory is None else pretraining_key(seed, executions, config, kicker)
    path = None if key is None else Path(directory) / f'{key}.npz'
    if path is not None and path.is_file():
        try:
            load(agent, path, skills_only=True)
            return agent
        except CheckpointError as error:
            print(f'pre-training again: {error}', file=sys.stderr)
            path.unlink(missing_ok=True)  # replaced below, not kept beside the new one as .prev
    pretrain(agent, World(WorldConfig(kicker=kicker), seed=seed), list(SKILL_NAMES),
             executions, show=False)
    if path is not None:
        try:
            save(agent, path)
        except (OSError, CheckpointError) as error:  # the task goes on; the next pre-trains
            print(f'pre-trained agent not kept: {error}', file=sys.stderr)
    return agent
