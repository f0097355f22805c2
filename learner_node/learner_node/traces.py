"""Sparse replacing eligibility traces over a linear weight table.

Only the entries that are eligible are kept (flat indices into the weights, with their trace
values); they decay each step and are dropped below a cutoff. Dense traces over the whole table
cost hundreds of times more per step.
"""

from __future__ import annotations

import numpy as np

DEFAULT_CUTOFF = 0.01
"""Traces below this are dropped (0.8^21 < 0.01: about 21 steps of history with lambda=0.8)."""


class SparseTraces:
    """Replacing traces on flat weight indices."""

    def __init__(self, cutoff: float = DEFAULT_CUTOFF) -> None:
        self.cutoff = cutoff
        self.keys = np.empty(0, dtype=np.int64)
        self.values = np.empty(0, dtype=np.float64)

    def clear(self) -> None:
        """Forget every trace (episode start, or a cut after an exploratory choice)."""
        self.keys = np.empty(0, dtype=np.int64)
        self.values = np.empty(0, dtype=np.float64)

    def replace(self, keys: np.ndarray) -> None:
        """Set the traces of ``keys`` (unique flat indices) to 1."""
        if self.keys.size:
            keep = ~np.isin(self.keys, keys, assume_unique=True)
            self.keys = np.concatenate((self.keys[keep], keys))
            self.values = np.concatenate((self.values[keep], np.ones(keys.size)))
        else:
            self.keys = keys.copy()
            self.values = np.ones(keys.size)

    def decay(self, factor: float) -> None:
        """Multiply every trace by ``factor`` and drop those below the cutoff."""
        self.values *= factor
        keep = self.values >= self.cutoff
        if not keep.all():
            self.keys, self.values = self.keys[keep], self.values[keep]

    def apply(self, weights_flat: np.ndarray, step: float) -> None:
        """``weights += step * traces`` (keys are unique, so plain fancy indexing is exact)."""
        if self.keys.size:
            weights_flat[self.keys] += step * self.values
