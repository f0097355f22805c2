"""Sparse replacing eligibility traces over a linear weight table.

Only the eligible entries are visited: their flat indices into the weights are kept in a list,
their values in a table of the weights' size (so finding and replacing a trace costs one
lookup). Each step they decay, and those below a cutoff are dropped. Dense traces, updated over
the whole table every step, cost hundreds of times more.
"""

from __future__ import annotations

import numpy as np

DEFAULT_CUTOFF = 0.01
"""Traces below this are dropped (0.8^21 < 0.01: about 21 steps of history with lambda=0.8)."""


class SparseTraces:
    """Replacing traces on flat weight indices in [0, size)."""

    def __init__(self, size: int, cutoff: float = DEFAULT_CUTOFF) -> None:
        self.cutoff = cutoff
        self._value = np.full(size, 0.0)  # resident from the start, as the weights
        self.keys = np.empty(0, dtype=np.int64)
        """The eligible flat indices, each once."""

    @property
    def values(self) -> np.ndarray:
        """The traces of ``keys``, in the same order."""
        return self._value[self.keys]

    def clear(self) -> None:
        """Forget every trace (episode start, or a cut after an exploratory choice)."""
        self._value[self.keys] = 0.0
        self.keys = np.empty(0, dtype=np.int64)

    def replace(self, keys: np.ndarray) -> None:
        """Set the traces of ``keys`` (unique flat indices) to 1."""
        new = keys[self._value[keys] == 0.0]
        if new.size:
            self.keys = np.concatenate((self.keys, new))
        self._value[keys] = 1.0

    def decay(self, factor: float) -> None:
        """Multiply every trace by ``factor`` and drop those below the cutoff."""
        values = self._value[self.keys] * factor
        keep = values >= self.cutoff
        if keep.all():
            self._value[self.keys] = values
            return
        self._value[self.keys[~keep]] = 0.0
        self.keys = self.keys[keep]
        self._value[self.keys] = values[keep]

    def apply(self, weights_flat: np.ndarray, step: float) -> None:
        """``weights += step * traces`` (keys are unique, so plain fancy indexing is exact)."""
        if self.keys.size:
            weights_flat[self.keys] += step * self._value[self.keys]
