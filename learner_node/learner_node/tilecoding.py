"""Tile coding: the paper's state generalisation.

Several tilings, each offset from the others by a fraction of a tile, cover the feature space;
a state activates exactly one tile per tiling, so nearby states share most of their tiles and
distant ones few. Each feature has its own range and resolution (tiles across the range); angle
features wrap around, so -pi and pi are neighbours. Tiles are hashed into a fixed-size table
(splitmix64's finaliser over a linear key, near the ideal collision rate).

Offsets follow Miller & Glanz / Sutton's tiles3: tiling t is displaced by t * (1, 3, 5, ...) / n
tile widths, which spreads the tilings evenly without aligning them along the diagonals.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from math import floor
from operator import add

import numpy as np

_PRIMES = np.array([1_000_003, 2_000_029, 3_000_017, 4_000_037, 5_000_011, 6_000_011,
                    7_000_003, 8_000_009, 9_000_011, 10_000_019, 11_000_027, 12_000_017],
                   dtype=np.int64)
_TILING_PRIME = np.int64(999_999_937)
_GROUP_PRIME = np.int64(1_000_000_007)
_M1, _M2 = np.uint64(0xBF58476D1CE4E5B9), np.uint64(0x94D049BB133111EB)
_S30, _S27, _S31 = np.uint64(30), np.uint64(27), np.uint64(31)
"""splitmix64's finaliser (Steele, Lea & Flood 2014): multipliers and shifts."""


@dataclass(frozen=True)
class Dimension:
    """One feature as the tile coder sees it."""

    name: str
    low: float
    high: float
    tiles: int
    """Tiles across [low, high] in each tiling (the resolution)."""
    wrap: bool = False
    """True for angles: high and low are the same point."""


TABLE_LIMIT = 1 << 20
"""Tiles (all tilings' cells together) up to which a coder looks its hashed indices up in a
table made once, instead of hashing every state; every default coder is far below it (the
largest, approachBall's, has 94,080)."""


class TileCoder:
    """Maps a feature vector to one active tile index per tiling, in [0, size)."""

    def __init__(self, dims: Sequence[Dimension], tilings: int = 8, size: int = 4096,
                 salt: int = 0) -> None:
        """``salt`` tells apart coders that share one table (see ``TileGroups``)."""
        if not dims:
            raise ValueError('a tile coder needs at least one dimension')
        if len(dims) > len(_PRIMES):
            raise ValueError(f'at most {len(_PRIMES)} dimensions, got {len(dims)}')
        if tilings < 1 or size < tilings:
            raise ValueError('need tilings >= 1 and size >= tilings')
        for d in dims:
            if not d.high > d.low or d.tiles < 1:
                raise ValueError(f'dimension {d.name}: need high > low and tiles >= 1')
        self.dims = tuple(dims)
        self.tilings = tilings
        self.size = size
        self._size_u64 = np.uint64(size)
        n = len(dims)
        # Offsets in tile widths: tiling t shifted by t * (2k + 1) / tilings along dimension k.
        odd = 2 * np.arange(n) + 1
        offsets = (np.arange(tilings)[:, None] * odd[None, :] / tilings) % 1.0
        self._primes = _PRIMES[:n]
        self._tiling_hash = (np.arange(tilings, dtype=np.int64) * _TILING_PRIME
                             + np.int64(salt) * _GROUP_PRIME)
        self._keys_seen: dict[int, int] | None = None
        """Each distinct cell seen (numbered over all tilings) and its table entry."""
        # Each tiling's cells are numbered 0 .. cells - 1 (row-major over the dimensions) after
        # those of the tilings before it. Along a dimension the cells count from 0: a wrapped
        # one has `tiles`, the others one more on each side for what lies just outside.
        counts = [d.tiles if d.wrap else d.tiles + 2 for d in dims]
        self._counts = np.array(counts)
        self._shift = np.array([0 if d.wrap else 1 for d in dims])
        self._cells = math.prod(counts)
        strides = [math.prod(counts[k + 1:]) for k in range(n)]
        self._strides = np.array(strides)
        self._bases = [t * self._cells for t in range(tilings)]
        # Per dimension in plain numbers (a state has a few features: numpy's per-call cost
        # would dominate): low, tiles per unit, tiles, wrap, stride, each tiling's offset.
        self._dims = [(d.low, d.tiles / (d.high - d.low), d.tiles, d.wrap, stride, offs)
                      for d, stride, offs in zip(dims, strides, offsets.T.tolist(), strict=True)]
        self._table: list[int] | None = None
        if self._cells * tilings <= TABLE_LIMIT:
            every = np.indices(counts).reshape(n, -1).T - self._shift
            self._table = np.concatenate([self._hash(every, t) for t in range(tilings)]).tolist()

    def track_collisions(self) -> None:
        """Start remembering every distinct tile seen, to report the hash collision rate."""
        self._keys_seen = {}

    def _flat_cells(self, state: Sequence[float]) -> list[int]:
        """The active cell of each tiling (numbered over all tilings) of a state of floats."""
        flats = self._bases
        for v, (low, scale, tiles, wrap, stride, offsets) in zip(state, self._dims, strict=True):
            x = (v - low) * scale
            cells = [floor(x + off) for off in offsets]
            if wrap:  # the tile past the last is the first
                cells = [c % tiles * stride for c in cells]
            else:  # clipped to the range and its two outer cells
                cells = [(0 if c < -1 else tiles + 1 if c > tiles else c + 1) * stride
                         for c in cells]
            flats = list(map(add, flats, cells))
        return flats

    def _coordinates_of(self, flats: list[int]) -> np.ndarray:
        """Tile coordinates (tilings x dimensions) of each tiling's active cell."""
        within = np.array(flats) - np.array(self._bases)
        return within[:, None] // self._strides % self._counts - self._shift

    def coordinates(self, state: Sequence[float] | np.ndarray) -> np.ndarray:
        """Integer tile coordinates (tilings x dimensions) of a state, before hashing."""
        return self._coordinates_of(self._flat_cells([float(v) for v in state]))

    def _hash(self, coords: np.ndarray, tiling: int | None = None) -> np.ndarray:
        """Table indices of tile coordinates: one row per tiling, or all rows of ``tiling``."""
        th = self._tiling_hash if tiling is None else self._tiling_hash[tiling]
        key = ((coords * self._primes).sum(axis=1) + th).astype(np.uint64)
        # splitmix64's finaliser spreads the linear key over every bit: the bare key modulo
        # the size collided 14 % on the selector's tiles, near twice the ideal's 6.4 %.
        key = (key ^ (key >> _S30)) * _M1
        key = (key ^ (key >> _S27)) * _M2
        return ((key ^ (key >> _S31)) % self._size_u64).astype(np.int64)

    def tile_list(self, state: Sequence[float]) -> list[int]:
        """``indices`` of a state given as plain floats, as a list (the learners' fast path)."""
        flats = self._flat_cells(state)
        table = self._table
        index = (list(map(table.__getitem__, flats)) if table is not None
                 else self._hash(self._coordinates_of(flats)).tolist())
        if self._keys_seen is not None:
            for flat, i in zip(flats, index, strict=True):
                self._keys_seen.setdefault(flat, i)
        return index

    def indices(self, state: Sequence[float] | np.ndarray) -> np.ndarray:
        """The active tile of each tiling, as indices into the table (int64, length tilings)."""
        return np.array(self.tile_list([float(v) for v in state]), dtype=np.int64)

    def tiles_seen(self) -> int:
        """Distinct tiles seen since ``track_collisions()``."""
        return len(self.seen_indices())

    def seen_indices(self) -> list[int]:
        """The table entry of each distinct tile seen since ``track_collisions()``."""
        if self._keys_seen is None:
            raise RuntimeError('call track_collisions() before tiles_seen()')
        return list(self._keys_seen.values())

    def collision_rate(self) -> float:
        """Share of distinct tiles seen that share their table entry with another tile.

        Needs ``track_collisions()`` first; 0.0 when nothing was seen.
        """
        seen = self.seen_indices()
        return 1.0 - len(set(seen)) / len(seen) if seen else 0.0


class TileGroups:
    """Several tile coders over groups of one state's features, sharing one table.

    Each group (for example the ball's distance and angle) is tiled on its own, so what is
    learned of one object generalises over every value of the others; the active tiles of all
    groups together make the state's. The interface is ``TileCoder``'s.
    """

    def __init__(self, dims: Sequence[Dimension], groups: Sequence[Sequence[str]],
                 tilings: int = 8, size: int = 4096) -> None:
        names = [d.name for d in dims]
        unknown = {n for group in groups for n in group} - set(names)
        if not groups or unknown:
            raise ValueError(f'need at least one group, of known features (unknown: '
                             f'{sorted(unknown)})')
        self.dims = tuple(dims)
        self.size = size
        self._columns = [[names.index(n) for n in group] for group in groups]
        self.coders = [TileCoder([dims[i] for i in columns], tilings, size, salt=g)
                       for g, columns in enumerate(self._columns)]
        self.tilings = tilings * len(groups)
        """Active tiles per state, over all groups."""

    def tile_list(self, state: Sequence[float]) -> list[int]:
        """``indices`` of a state given as plain floats, as a list (the learners' fast path)."""
        return [index for c, cols in zip(self.coders, self._columns, strict=True)
                for index in c.tile_list([state[i] for i in cols])]

    def indices(self, state: Sequence[float] | np.ndarray) -> np.ndarray:
        """The active tiles of every group, as indices into the shared table."""
        return np.array(self.tile_list([float(v) for v in state]), dtype=np.int64)

    def track_collisions(self) -> None:
        """Start remembering every distinct tile of every group (see ``TileCoder``)."""
        for c in self.coders:
            c.track_collisions()

    def tiles_seen(self) -> int:
        """Distinct tiles seen since ``track_collisions()``, over all groups."""
        return sum(c.tiles_seen() for c in self.coders)

    def collision_rate(self) -> float:
        """Share of distinct tiles of all groups that share their table entry with another."""
        seen = [index for c in self.coders for index in c.seen_indices()]
        return 1.0 - len(set(seen)) / len(seen) if seen else 0.0
