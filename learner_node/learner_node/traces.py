"""Sparse replacing eligibility traces over a linear weight table.

Only the eligible entries are kept, grouped by the step that set them: every trace of a group
was set to 1 at the same step and has decayed by the same factors since, so a group holds one
value for all its entries. A step's decay then costs one multiplication per group (about 21
with lambda = 0.8), not one per entry, and a replaced trace moves to the newest group. Groups
below a cutoff are dropped, so at most (steps of history x active tiles) entries live at once.
The values are exactly those of decaying each trace on its own. Dense traces, updated over the
whole table every step, cost hundreds of times more.
"""

from __future__ import annotations

from collections.abc import Iterable, MutableSequence

import numpy as np

DEFAULT_CUTOFF = 0.01
"""Traces below this are dropped (0.8^21 < 0.01: about 21 steps of history with lambda=0.8)."""


class _Group:
    """Traces set at the same step: their common value and their flat indices."""

    __slots__ = ('keys', 'value')

    def __init__(self) -> None:
        self.value = 1.0
        self.keys: set[int] = set()


class SparseTraces:
    """Replacing traces on flat weight indices."""

    def __init__(self, cutoff: float = DEFAULT_CUTOFF) -> None:
        self.cutoff = cutoff
        self._groups: list[_Group] = []
        """Oldest first, so values rise along the list."""
        self._group_of: dict[int, _Group] = {}

    @property
    def keys(self) -> np.ndarray:
        """The eligible flat indices, each once."""
        return np.array([k for g in self._groups for k in g.keys], dtype=np.int64)

    @property
    def values(self) -> np.ndarray:
        """The traces of ``keys``, in the same order."""
        return np.array([g.value for g in self._groups for _ in g.keys])

    def __len__(self) -> int:
        return len(self._group_of)

    def clear(self) -> None:
        """Forget every trace (episode start, or a cut after an exploratory choice)."""
        self._groups = []
        self._group_of = {}

    def replace(self, keys: Iterable[int]) -> None:
        """Set the traces of ``keys`` (unique flat indices) to 1."""
        new, group_of = _Group(), self._group_of
        for k in keys:
            old = group_of.get(k)
            if old is not None:
                old.keys.discard(k)
            group_of[k] = new
            new.keys.add(k)
        self._groups.append(new)

    def decay(self, factor: float) -> None:
        """Multiply every trace by ``factor`` and drop those below the cutoff."""
        cutoff, kept = self.cutoff, []
        for g in self._groups:
            g.value *= factor
            if g.value >= cutoff and g.keys:
                kept.append(g)
            else:
                for k in g.keys:
                    del self._group_of[k]
        self._groups = kept

    def apply(self, weights: MutableSequence[float], step: float) -> None:
        """``weights += step * traces`` over the eligible entries (flat indices)."""
        for g in self._groups:
            change = step * g.value
            for k in g.keys:
                weights[k] += change
