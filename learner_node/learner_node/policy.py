"""Action choice shared by the learners: greedy with random tie-breaking, epsilon-greedy, masks.

Values and masks are short sequences (a few dozen actions at most): plain lists, since numpy's
per-call cost would dominate. The random draws are those of ``rng.choice`` over the candidates
(``rng.integers`` of their count: the same draw at a third of the cost).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np


def greedy(q: Sequence[float], rng: np.random.Generator,
           allowed: Sequence[bool] | None = None) -> int:
    """An action of highest value (ties broken at random by ``rng``), among ``allowed`` ones."""
    values = (list(q) if allowed is None
              else [v if ok else -math.inf for v, ok in zip(q, allowed, strict=True)])
    best = max(values)
    if values.count(best) == 1:
        return values.index(best)
    ties = [i for i, v in enumerate(values) if v == best]
    return ties[int(rng.integers(len(ties)))]


def epsilon_greedy(q: Sequence[float], epsilon: float, rng: np.random.Generator,
                   allowed: Sequence[bool] | None = None) -> tuple[int, bool]:
    """(action, whether it is greedy) of an epsilon-greedy choice.

    A uniformly random allowed action with probability epsilon, else a greedy one; a random
    pick that happens to be greedy counts as greedy.
    """
    if epsilon > 0.0 and rng.random() < epsilon:
        choices = (range(len(q)) if allowed is None
                   else [i for i, ok in enumerate(allowed) if ok])
        action = choices[int(rng.integers(len(choices)))]
        return action, bool(q[action] == max(q[i] for i in choices))
    return greedy(q, rng, allowed), True
