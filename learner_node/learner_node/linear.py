"""Linear action values over tile-coded states, and the two learners of the paper on top.

``SarsaLambda`` (skills, one step per 10 Hz cycle) and ``SmdpQLambda`` (skill selection, one
step per skill execution) share the weight table, the sparse replacing traces, the epsilon-greedy
choice and the guard that refuses a non-finite TD error. Updates follow Sutton & Barto's
Sarsa(lambda) with binary features (2nd ed., section 12.7), with the step size alpha divided by
the number of tilings.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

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
    """Weights (actions x table), traces, the current state-action, and refused updates."""

    def __init__(self, coder: TileCoder, n_actions: int, params: LearningParams,
                 rng: np.random.Generator) -> None:
        self.coder = coder
        self.n_actions = n_actions
        self.params = params
        self.rng = rng
        # Written, not just allocated (np.zeros's pages stay virtual until touched): the table
        # is resident from the start, so the learner's memory is known then and stays flat.
        self.weights = np.full((n_actions, coder.size), 0.0)
        self.traces = SparseTraces(n_actions * coder.size, params.trace_cutoff)
        self.learning = True
        """When False, actions are still chosen, but no weight changes."""
        self.refused_updates = 0
        """TD updates refused because their error was NaN or infinite."""
        self.steps = 0
        """Updates made (or refused)."""
        self._tiles: np.ndarray | None = None
        self._action = -1

    def values(self, tiles: np.ndarray) -> np.ndarray:
        """Action values of a state given its active tiles."""
        return self.weights[:, tiles].sum(axis=1)

    def tiles(self, state: Sequence[float]) -> np.ndarray:
        """The active tiles of a state (a list of floats is the cheapest to code)."""
        return np.array(self.coder.tile_list(state))

    def state_values(self, state: Sequence[float]) -> np.ndarray:
        """Action values of a state."""
        return self.values(self.tiles(state))

    def _keys(self, tiles: np.ndarray, action: int) -> np.ndarray:
        return action * self.coder.size + tiles

    def _update(self, delta: float) -> None:
        """Apply a TD error through the traces, unless it is not finite (then count it)."""
        self.steps += 1
        if not math.isfinite(delta):
            self.refused_updates += 1
            self.traces.clear()
            return
        if self.learning:
            self.traces.apply(self.weights.reshape(-1),
                              self.params.alpha / self.coder.tilings * delta)

    def _choose(self, state: Sequence[float], allowed: np.ndarray | None) -> tuple[int, bool]:
        self._tiles = self.tiles(state)
        action, greedy = epsilon_greedy(self.values(self._tiles), self.params.epsilon, self.rng,
                                        allowed)
        self._action = action
        return action, greedy

    def begin(self, state: Sequence[float], allowed: np.ndarray | None = None) -> int:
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
        self.traces.replace(self._keys(self._tiles, self._action))
        return reward - float(self.weights[self._action, self._tiles].sum())


class SarsaLambda(LinearLearner):
    """Linear Sarsa(lambda) with replacing traces, one step per cycle (the skills' learner)."""

    def step(self, reward: float, state: Sequence[float] | None, terminal: bool = False,
             allowed: np.ndarray | None = None) -> int | None:
        """Learn from (S, A, R, S', A') and return A' (None after a terminal step)."""
        delta = self._td_start(reward)
        if terminal:
            self._update(delta)
            self._tiles, self._action = None, -1
            return None
        action, _ = self._choose(state, allowed)  # from the weights before this update
        delta += self.params.gamma * float(self.weights[action, self._tiles].sum())
        self._update(delta)
        self.traces.decay(self.params.gamma * self.params.lam)
        return action


class SmdpQLambda(LinearLearner):
    """Watkins's Q(lambda) over temporally extended actions (the skill selector's learner).

    One step per skill execution: the target is the reward accumulated during it (discounted
    within it) plus gamma^t times the best value of the next state, t the execution's length in
    cycles; traces decay by gamma^t * lambda and are cut after an exploratory choice.
    """

    def step(self, reward: float, duration: int, state: Sequence[float] | None,
             terminal: bool = False, allowed: np.ndarray | None = None) -> int | None:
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
        q_next = self.values(tiles)
        best = float(q_next[allowed].max() if allowed is not None else q_next.max())
        self._update(delta + discount * best)
        option, greedy = epsilon_greedy(self.values(tiles), self.params.epsilon, self.rng,
                                        allowed)
        self._tiles, self._action = tiles, option
        if greedy:
            self.traces.decay(discount * self.params.lam)
        else:
            self.traces.clear()
        return option

    def truncate(self, reward: float, duration: int, state: Sequence[float],
                 allowed: np.ndarray | None = None) -> None:
        """The episode was cut off by its time limit in ``state``, not ended there.

        A time limit is not part of the task: the open step is learned towards the value of
        where it was cut (reward plus gamma^t max Q there), then closed without a next choice.
        """
        delta = self._td_start(reward)
        q_next = self.state_values(state)
        best = float(q_next[allowed].max() if allowed is not None else q_next.max())
        self._update(delta + self.params.gamma ** duration * best)
        self.abandon()
