"""Action choice shared by the learners: greedy with random tie-breaking, epsilon-greedy, masks."""

from __future__ import annotations

import numpy as np


def greedy(q: np.ndarray, rng: np.random.Generator, allowed: np.ndarray | None = None) -> int:
    """An action of highest value (ties broken at random by ``rng``), among ``allowed`` ones."""
    values = (np.where(allowed, q, -np.inf) if allowed is not None else q).tolist()
    best = max(values)
    if values.count(best) == 1:  # plain lists: cheaper than numpy for a few dozen actions
        return values.index(best)
    ties = [i for i, v in enumerate(values) if v == best]
    return ties[int(rng.integers(len(ties)))]  # rng.choice(ties)'s draw, at a third of its cost


def epsilon_greedy(q: np.ndarray, epsilon: float, rng: np.random.Generator,
                   allowed: np.ndarray | None = None) -> tuple[int, bool]:
    """(action, whether it is greedy) of an epsilon-greedy choice.

    A uniformly random allowed action with probability epsilon, else a greedy one; a random
    pick that happens to be greedy counts as greedy.
    """
    if epsilon > 0.0 and rng.random() < epsilon:
        choices = np.flatnonzero(allowed) if allowed is not None else np.arange(q.size)
        action = int(choices[rng.integers(choices.size)])  # rng.choice's draw
        best = q[allowed].max() if allowed is not None else q.max()
        return action, bool(q[action] == best)
    return greedy(q, rng, allowed), True
