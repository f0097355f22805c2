"""Action choice shared by the learners: greedy with random tie-breaking, epsilon-greedy, masks."""

from __future__ import annotations

import numpy as np


def greedy(q: np.ndarray, rng: np.random.Generator, allowed: np.ndarray | None = None) -> int:
    """An action of highest value (ties broken at random by ``rng``), among ``allowed`` ones."""
    if allowed is not None:
        q = np.where(allowed, q, -np.inf)
    best = np.flatnonzero(q == q.max())
    return int(best[0]) if best.size == 1 else int(rng.choice(best))


def epsilon_greedy(q: np.ndarray, epsilon: float, rng: np.random.Generator,
                   allowed: np.ndarray | None = None) -> tuple[int, bool]:
    """(action, whether it is greedy) of an epsilon-greedy choice.

    A uniformly random allowed action with probability epsilon, else a greedy one; a random
    pick that happens to be greedy counts as greedy.
    """
    if epsilon > 0.0 and rng.random() < epsilon:
        choices = np.flatnonzero(allowed) if allowed is not None else np.arange(q.size)
        action = int(rng.choice(choices))
        best = q[allowed].max() if allowed is not None else q.max()
        return action, bool(q[action] == best)
    return greedy(q, rng, allowed), True
