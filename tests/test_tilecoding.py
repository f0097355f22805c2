"""Tile coding: one tile per tiling, generalisation by distance, wrap-around, determinism."""

from __future__ import annotations

import math

import numpy as np
import pytest

from learner_node import tilecoding
from learner_node.tilecoding import Dimension, TileCoder


def coder(tilings: int = 8, size: int = 2**16) -> TileCoder:
    return TileCoder([Dimension('dist', 0.0, 5.0, 10),
                      Dimension('angle', -math.pi, math.pi, 12, wrap=True)], tilings, size)


def shared(a: np.ndarray, b: np.ndarray) -> int:
    return int(np.sum(a == b))  # tile t of a vs tile t of b: same tiling, same tile


def test_one_tile_per_tiling_in_range_and_deterministic() -> None:
    c = coder()
    rng = np.random.default_rng(0)
    for _ in range(200):
        state = rng.uniform([-1.0, -4.0], [6.0, 4.0])
        tiles = c.indices(state)
        assert tiles.shape == (8,) and tiles.dtype == np.int64
        assert np.all((tiles >= 0) & (tiles < c.size))
        assert np.array_equal(tiles, c.indices(state.copy()))
        # Exactly one tile per tiling: the coordinates give one cell per tiling row.
        assert c.coordinates(state).shape == (8, 2)


def test_nearby_states_share_most_tiles_far_ones_few() -> None:
    c = coder()
    base = c.indices([2.0, 0.3])
    assert shared(base, c.indices([2.0 + 0.02, 0.3])) >= 7
    assert shared(base, c.indices([2.0 + 0.25, 0.3 + 0.2])) in range(1, 8)
    assert shared(base, c.indices([4.5, -2.5])) == 0
    # Generalisation falls off with distance.
    counts = [shared(base, c.indices([2.0 + d, 0.3])) for d in (0.0, 0.1, 0.2, 0.3, 0.5, 0.8)]
    assert counts == sorted(counts, reverse=True) and counts[0] == 8 and counts[-1] == 0


def test_wrap_around_makes_minus_pi_and_pi_neighbours() -> None:
    c = coder()
    # As close as two states across any tile boundary: one tiling (offset 0) splits them.
    assert shared(c.indices([1.0, math.pi - 1e-6]), c.indices([1.0, -math.pi + 1e-6])) == 7
    assert shared(c.indices([1.0, math.pi - 0.05]), c.indices([1.0, -math.pi + 0.05])) >= 6
    # Without wrap-around the two ends of a range are far apart.
    flat = TileCoder([Dimension('a', -math.pi, math.pi, 12)], 8, 2**16)
    assert shared(flat.indices([math.pi - 1e-6]), flat.indices([-math.pi + 1e-6])) == 0


def test_offsets_make_tilings_differ() -> None:
    c = coder()
    coords = c.coordinates([2.0, 0.3])
    assert len({tuple(row) for row in coords}) > 1


def test_collision_rate_is_reported_and_grows_as_the_table_fills() -> None:
    rates = []
    for size in (64, 1024, 2**16):
        c = coder(size=size)
        c.track_collisions()
        for state in np.random.default_rng(1).uniform([0, -math.pi], [5, math.pi], (3000, 2)):
            c.indices(state)
        rates.append(c.collision_rate())
    assert rates[0] > rates[1] > rates[2] >= 0.0
    assert rates[0] > 0.5 and rates[2] < 0.05


def test_bad_configurations_are_refused() -> None:
    with pytest.raises(ValueError, match='high > low'):
        TileCoder([Dimension('x', 1.0, 1.0, 4)])
    with pytest.raises(ValueError, match='at least one'):
        TileCoder([])
    with pytest.raises(RuntimeError, match='track_collisions'):
        coder().collision_rate()


def test_the_table_of_hashed_cells_is_the_hash(monkeypatch: pytest.MonkeyPatch) -> None:
    """A coder too large for a table hashes every state; both give the same tiles."""
    dims = [Dimension('d', 0.0, 5.0, 10), Dimension('a', -math.pi, math.pi, 8, wrap=True),
            Dimension('v', -1.0, 1.0, 4)]
    looked_up = TileCoder(dims, tilings=8, size=4096, salt=2)
    monkeypatch.setattr(tilecoding, 'TABLE_LIMIT', 0)
    hashed = TileCoder(dims, tilings=8, size=4096, salt=2)
    assert looked_up._table is not None and hashed._table is None
    low, high = np.array([0.0, -math.pi, -1.0]), np.array([5.0, math.pi, 1.0])
    tiles, wrap = np.array([10, 8, 4]), np.array([False, True, False])
    offsets = (np.arange(8)[:, None] * (2 * np.arange(3) + 1)[None, :] / 8) % 1.0
    for state in np.random.default_rng(4).uniform([-1, -4, -2], [6, 4, 2], (2000, 3)).tolist():
        assert looked_up.tile_list(state) == hashed.tile_list(state)
        # The coordinates as the vectorised coder computed them before the table.
        raw = np.floor(((np.array(state) - low) * (tiles / (high - low)))[None, :] + offsets)
        raw = raw.astype(np.int64)
        expected = np.where(wrap, raw % tiles, np.minimum(np.maximum(raw, -1), tiles))
        assert np.array_equal(looked_up.coordinates(state), expected)
        assert np.array_equal(hashed.coordinates(state), expected)
