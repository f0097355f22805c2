"""Linear action values over tile-coded states, and the two learners of the paper on top.

``SarsaLambda`` (skills, one step per 10 Hz cycle) and ``SmdpQLambda`` (skill selection, one
step per skill execution) share the weight table, the sparse replacing traces, the epsilon-greedy
choice and the guard that refuses a non-finite TD error. Updates follow Sutton & Barto's
Sarsa(lambda) with binary features (2nd ed., section 12.7), with the step size alpha divided by
the number of tilings.
"""

from __future__ import annotations

import math
from array import array
from collections.abc import Sequence
from dataclasses import dataclass
from operator import add

import numpy as np

from learner_node.policy import epsilon_greedy
from learner_node.tilecoding import TileCoder
from learner_node.traces import DEFAULT_CUTOFF, SparseTraces


@dataclass
class LearningParams:
    """Step size, discount, trace decay, exploration (the paper's skill values as defaults)."""

    alpha: float = 0.1
    """Step size of the whole state (divided by the number of tilings per weight)."""
    gamma: float = 1.0
    """Discount per 10 Hz cycle."""
    lam: float = 0.8
    """Trace decay lambda."""
    epsilon: float = 0.05
    """Probability of a uniformly random action."""
    trace_cutoff: float = DEFAULT_CUTOFF
    """Traces below this are dropped."""

    def __post_init__(self) -> None:
        for name in ('alpha', 'gamma', 'lam', 'epsilon', 'trace_cutoff'):
            value = getattr(self, name)
            if (isinstance(value, bool) or not isinstance(value, int | float)
                    or not (math.isfinite(value) and 0.0 <= value <= 1.0)):
                raise ValueError(f'{name} must be a number in [0, 1], got {value!r}')
        if self.alpha == 0.0:
            raise ValueError('alpha must be positive')


class LinearLearner:
    """Weights (actions x table), traces, the current state-action, and refused updates.

    A step touches a few active tiles of a few dozen actions, where numpy's per-call cost
    would dominate: the weights live in an ``array`` of doubles laid out tile by tile, so a
    tile's action values lie together; one action's value and the trace updates run over it
    in plain Python, and ``weights`` is a numpy (actions x table) view of the same memory for
    everything else. Sums keep numpy's orders, so values are those of
    ``weights[:, tiles].sum(axis=1)`` (tile after tile) and ``weights[a, tiles].sum()``
    (pairwise) to the bit.
    """

    def __init__(self, coder: TileCoder, n_actions: int, params: LearningParams,
                 rng: np.random.Generator) -> None:
        self.coder = coder
        self.n_actions = n_actions
        self.params = params
        self.rng = rng
        # Written, not just allocated: the table is resident from the start, so the learner's
        # memory is known then and stays flat.
        self._w = array('d', [0.0]) * (coder.size * n_actions)
        self._view, self._by_tile = self._views_of(self._w)
        self.traces = SparseTraces(params.trace_cutoff)
        self.learning = True
        """When False, actions are still chosen, but no weight changes."""
        self.refused_updates = 0
        """TD updates refused because their error was NaN or infinite."""
        self.steps = 0
        """Updates made (or refused)."""
        self._tiles: list[int] | None = None
        self._action = -1
        self.choice_values: list[float] = []
        """Every action's value in the state of the last choice, as the choice saw them."""

    def _views_of(self, w: array) -> tuple[np.ndarray, np.ndarray]:
        """(actions x table) and (table x actions) numpy views of the weights' memory."""
        by_tile = np.frombuffer(w, dtype=np.float64).reshape(self.coder.size, self.n_actions)
        return by_tile.T, by_tile

    @property
    def weights(self) -> np.ndarray:
        """The weights as a (actions x table) numpy view; assigning copies values in."""
        return self._view

    @weights.setter
    def weights(self, value: np.ndarray) -> None:
        self._view[...] = value

    def __getstate__(self) -> dict:
        return {k: v for k, v in self.__dict__.items() if k not in ('_view', '_by_tile')}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._view, self._by_tile = self._views_of(self._w)

    def _row_sums(self, tiles: list[int]) -> list[float]:
        """Every action's value of a state's active tiles (summed tile after tile)."""
        return self._by_tile[tiles].sum(axis=0).tolist()

    def _keys(self, tiles: list[int], action: int) -> list[int]:
        """Where one action's weights of a state's active tiles lie in ``_w``."""
        n = self.n_actions
        return [t * n + action for t in tiles]

    def _sum(self, keys: list[int]) -> float:
        """The weights at ``keys``, summed pairwise (as numpy sums a 1-D array)."""
        return pairwise_sum(list(map(self._w.__getitem__, keys)))

    def _value(self, tiles: list[int], action: int) -> float:
        """One action's value of a state's active tiles."""
        return self._sum(self._keys(tiles, action))

    def values(self, tiles: Sequence[int]) -> np.ndarray:
        """Action values of a state given its active tiles."""
        return np.array(self._row_sums([int(t) for t in tiles]))

    def tiles(self, state: Sequence[float]) -> list[int]:
        """The active tiles of a state (a list of floats is the cheapest to code)."""
        return self.coder.tile_list(state)

    def state_values(self, state: Sequence[float]) -> np.ndarray:
        """Action values of a state."""
        return np.array(self._row_sums(self.tiles(state)))

    def _update(self, delta: float) -> None:
        """Apply a TD error through the traces, unless it is not finite (then count it)."""
        self.steps += 1
        if not math.isfinite(delta):
            self.refused_updates += 1
            self.traces.clear()
            return
        if self.learning:
            self.traces.apply(self._w, self.params.alpha / self.coder.tilings * delta)

    def _choose(self, state: Sequence[float], allowed: Sequence[bool] | None) -> tuple[int, bool]:
        self._tiles = self.tiles(state)
        self.choice_values = self._row_sums(self._tiles)
        action, greedy = epsilon_greedy(self.choice_values, self.params.epsilon, self.rng,
                                        allowed)
        self._action = action
        return action, greedy

    def begin(self, state: Sequence[float], allowed: Sequence[bool] | None = None) -> int:
        """Start an episode (or a new execution) in ``state``: clear traces, choose."""
        self.traces.clear()
        return self._choose(state, allowed)[0]

    def abandon(self) -> None:
        """Drop the current state-action without learning (e.g. the input jumped)."""
        self.traces.clear()
        self._tiles, self._action = None, -1

    @property
    def active(self) -> bool:
        """True between ``begin`` and the terminal step (or ``abandon``)."""
        return self._tiles is not None

    def _td_start(self, reward: float) -> float:
        """R - Q(S, A), with the traces of (S, A) set to 1."""
        if self._tiles is None:
            raise RuntimeError('step() before begin()')
        keys = self._keys(self._tiles, self._action)
        self.traces.replace(keys)
        return reward - self._sum(keys)


def pairwise_sum(values: list[float]) -> float:
    """The sum of ``values`` in numpy's pairwise order (``np.add.reduce`` of a 1-D array).

    Eight partial sums over strides of eight, added as a tree, the rest one by one; fewer than
    eight values in a row; blocks beyond 128 split in halves (multiples of eight).
    """
    n = len(values)
    if n == 8:
        a, b, c, d, e, f, g, h = values
        return ((a + b) + (c + d)) + ((e + f) + (g + h))
    if n < 8:
        total = 0.0
        for v in values:
            total += v
        return total
    if n > PAIRWISE_BLOCK:
        half = n // 2
        half -= half % 8
        return pairwise_sum(values[:half]) + pairwise_sum(values[half:])
    r = values[:8]
    end = n - n % 8
    for i in range(8, end, 8):
        r = list(map(add, r, values[i:i + 8]))
    total = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]))
    for v in values[end:]:
        total += v
    return total


PAIRWISE_BLOCK = 128
"""numpy's PW_BLOCKSIZE: longer sums are split in halves."""


class SarsaLambda(LinearLearner):
    """Linear Sarsa(lambda) with replacing traces, one step per cycle (the skills' learner)."""

    def step(self, reward: float, state: Sequence[float] | None, terminal: bool = False,
             allowed: Sequence[bool] | None = None) -> int | None:
        """Learn from (S, A, R, S', A') and return A' (None after a terminal step)."""
        delta = self._td_start(reward)
        if terminal:
            self._update(delta)
            self._tiles, self._action = None, -1
            return None
        action, _ = self._choose(state, allowed)  # from the weights before this update
        delta += self.params.gamma * self._value(self._tiles, action)
        self._update(delta)
        self.traces.decay(self.params.gamma * self.params.lam)
        return action


class SmdpQLambda(LinearLearner):
    """Watkins's Q(lambda) over temporally extended actions (the skill selector's learner).

    One step per skill execution: the target is the reward accumulated during it (discounted
    within it) plus gamma^t times the best value of the next state, t the execution's length in
    cycles; traces decay by gamma^t * lambda and are cut after an exploratory choice.
    """

    def _best(self, tiles: list[int], allowed: Sequence[bool] | None) -> float:
        q = self._row_sums(tiles)
        return max(q if allowed is None else [v for v, ok in zip(q, allowed, strict=True) if ok])

    def step(self, reward: float, duration: int, state: Sequence[float] | None,
             terminal: bool = False, allowed: Sequence[bool] | None = None) -> int | None:
        """Learn from one execution (S, O, R, t, S') and return the next option."""
        if duration < 1:
            raise ValueError(f'duration must be at least one cycle, got {duration}')
        delta = self._td_start(reward)
        if terminal:
            self._update(delta)
            self._tiles, self._action = None, -1
            return None
        discount = self.params.gamma ** duration
        tiles = self.tiles(state)
        self._update(delta + discount * self._best(tiles, allowed))
        self.choice_values = self._row_sums(tiles)
        option, greedy = epsilon_greedy(self.choice_values, self.params.epsilon, self.rng,
                                        allowed)
        self._tiles, self._action = tiles, option
        if greedy:
            self.traces.decay(discount * self.params.lam)
        else:
            self.traces.clear()
        return option

    def truncate(self, reward: float, duration: int, state: Sequence[float],
                 allowed: Sequence[bool] | None = None) -> None:
        """The episode was cut off by its time limit in ``state``, not ended there.

        A time limit is not part of the task: the open step is learned towards the value of
        where it was cut (reward plus gamma^t max Q there), then closed without a next choice.
        """
        delta = self._td_start(reward)
        self._update(delta + self.params.gamma ** duration
                     * self._best(self.tiles(state), allowed))
        self.abandon()
