"""Seeded Gaussian noise drawn in blocks, so that per-cycle noise costs a list lookup."""

from __future__ import annotations

import numpy as np

_BLOCK = 8192


class Noise:
    """Standard normal and uniform draws from one seeded generator, in a fixed order."""

    def __init__(self, rng: np.random.Generator) -> None:
        self._rng = rng
        self._normals: list[float] = []
        self._next = 0

    def normal(self, sigma: float) -> float:
        """One draw from N(0, sigma^2)."""
        if self._next >= len(self._normals):
            self._normals = self._rng.standard_normal(_BLOCK).tolist()
            self._next = 0
        value = self._normals[self._next]
        self._next += 1
        return value * sigma
