"""Sparse replacing eligibility traces over a linear weight table.

Only the eligible entries are kept: a dict from flat weight index to trace, so finding and
replacing a trace costs one lookup. Each step they decay, and those below a cutoff are dropped,
so at most (steps of history x active tiles) entries live at once. Dense traces, updated over
the whole table every step, cost hundreds of times more; plain Python over the few dozen live
entries costs less than numpy's per-call overhead on arrays that small.
"""

from __future__ import annotations

from collections.abc import Iterable, MutableSequence

import numpy as np

DEFAULT_CUTOFF = 0.01
"""Traces below this are dropped (0.8^21 < 0.01: about 21 steps of history with lambda=0.8)."""


class SparseTraces:
    """Replacing traces on flat weight indices."""

    def __init__(self, cutoff: float = DEFAULT_CUTOFF) -> None:
        self.cutoff = cutoff
        self._traces: dict[int, float] = {}

    @property
    def keys(self) -> np.ndarray:
        """The eligible flat indices, each once."""
        return np.array(list(self._traces), dtype=np.int64)

    @property
    def values(self) -> np.ndarray:
        """The traces of ``keys``, in the same order."""
        return np.array(list(self._traces.values()))

    def __len__(self) -> int:
        return len(self._traces)

    def clear(self) -> None:
        """Forget every trace (episode start, or a cut after an exploratory choice)."""
        self._traces = {}

    def replace(self, keys: Iterable[int]) -> None:
        """Set the traces of ``keys`` (unique flat indices) to 1."""
        self._traces.update(dict.fromkeys(keys, 1.0))

    def decay(self, factor: float) -> None:
        """Multiply every trace by ``factor`` and drop those below the cutoff."""
        cutoff = self.cutoff
        self._traces = {k: v for k, v in ((k, v * factor) for k, v in self._traces.items())
                        if v >= cutoff}

    def apply(self, weights: MutableSequence[float], step: float) -> None:
        """``weights += step * traces`` over the eligible entries (flat indices)."""
        for k, v in self._traces.items():
            weights[k] += step * v
