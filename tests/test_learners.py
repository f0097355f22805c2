"""Sarsa(lambda) and SMDP Q(lambda): exact update math, convergence, Mountain Car, guards."""

from __future__ import annotations

import math
from pathlib import Path

import gymnasium
import numpy as np
import pytest

from learner_node.hierarchy import HierarchicalAgent
from learner_node.linear import LearningParams, SarsaLambda, SmdpQLambda
from learner_node.tilecoding import Dimension, TileCoder
from learner_node.traces import DEFAULT_CUTOFF, SparseTraces


def tabular(n_states: int) -> TileCoder:
    """One tile per integer state 0..n-1 (states passed as [s + 0.5])."""
    coder = TileCoder([Dimension('s', 0.0, float(n_states), n_states)], tilings=1, size=4096)
    tiles = {int(coder.indices([s + 0.5])[0]) for s in range(n_states)}
    assert len(tiles) == n_states  # no hash collision: the expectations below are exact
    return coder


def tile(coder: TileCoder, s: int) -> int:
    return int(coder.indices([s + 0.5])[0])


def at(s: int) -> np.ndarray:
    return np.array([s + 0.5])


class ScriptedRng:
    """Stands in for the generator: scripted draws, to force an exploratory choice."""

    def __init__(self, randoms: list[float], picks: list[int]) -> None:
        self.randoms, self.picks = list(randoms), list(picks)

    def random(self) -> float:
        """The next scripted uniform draw."""
        return self.randoms.pop(0)

    def integers(self, n: int) -> int:
        """The next scripted pick among n options (its index, which must be below n)."""
        pick = self.picks.pop(0)
        assert 0 <= pick < n
        return pick


def test_sarsa_lambda_three_steps_by_hand() -> None:
    coder = tabular(3)
    params = LearningParams(alpha=0.5, gamma=0.9, lam=0.8, epsilon=0.0)
    sarsa = SarsaLambda(coder, 2, params, np.random.default_rng(0))
    for s, q0 in ((0, 1.0), (1, 2.0), (2, 0.5)):  # action 0 is greedy everywhere
        sarsa.weights[0, tile(coder, s)] = q0
    assert sarsa.begin(at(0)) == 0
    assert sarsa.step(-1.0, at(1)) == 0
    # delta = -1 - 1 + 0.9 * 2 = -0.2; w(s0) = 1 + 0.5 * -0.2 = 0.9
    assert sarsa.weights[0, tile(coder, 0)] == pytest.approx(0.9)
    assert sarsa.step(-1.0, at(2)) == 0
    # delta = -1 - 2 + 0.9 * 0.5 = -2.55; e(s0) = 0.72, e(s1) = 1
    assert sarsa.weights[0, tile(coder, 1)] == pytest.approx(2.0 - 1.275)
    assert sarsa.weights[0, tile(coder, 0)] == pytest.approx(0.9 - 1.275 * 0.72)
    assert sarsa.step(10.0, None, terminal=True) is None
    # delta = 10 - 0.5 = 9.5; e(s0) = 0.5184, e(s1) = 0.72, e(s2) = 1
    w = sarsa.weights[0]
    assert w[tile(coder, 2)] == pytest.approx(0.5 + 4.75)
    assert w[tile(coder, 1)] == pytest.approx(0.725 + 4.75 * 0.72)
    assert w[tile(coder, 0)] == pytest.approx(0.9 - 1.275 * 0.72 + 4.75 * 0.5184)
    assert np.count_nonzero(sarsa.weights[1]) == 0  # the other action was never taken


def test_smdp_q_lambda_by_hand_with_a_cut_after_exploring() -> None:
    coder = tabular(3)
    params = LearningParams(alpha=0.5, gamma=0.9, lam=0.8, epsilon=0.5)
    rng = ScriptedRng(randoms=[0.9, 0.1, 0.9], picks=[1])  # exploit, explore (-> 1), exploit
    q = SmdpQLambda(coder, 2, params, rng)
    for s, values in ((0, (1.0, 0.0)), (1, (2.0, 1.0)), (2, (0.5, 3.0))):
        q.weights[:, tile(coder, s)] = values
    assert q.begin(at(0)) == 0
    # Option 0 ran 3 cycles for -3: delta = -3 - 1 + 0.9^3 * max(2, 1) = -2.542.
    assert q.step(-3.0, 3, at(1)) == 1  # the exploratory pick: traces are cut
    assert q.weights[0, tile(coder, 0)] == pytest.approx(1.0 - 1.271)
    assert q.traces.keys.size == 0
    # Option 1 ran 2 cycles for -2: delta = -2 - 1 + 0.9^2 * 3 = -0.57; only (s1, 1) eligible.
    assert q.step(-2.0, 2, at(2)) == 1  # greedy: traces decay by 0.9^2 * 0.8
    assert q.weights[1, tile(coder, 1)] == pytest.approx(1.0 - 0.285)
    assert q.weights[0, tile(coder, 0)] == pytest.approx(-0.271)
    assert q.step(100.0, 1, None, terminal=True) is None
    # delta = 100 - 3 = 97: (s2, 1) gets 48.5, (s1, 1) 48.5 * 0.648, (s0, 0) nothing (cut).
    assert q.weights[1, tile(coder, 2)] == pytest.approx(51.5)
    assert q.weights[1, tile(coder, 1)] == pytest.approx(0.715 + 48.5 * 0.648)
    assert q.weights[0, tile(coder, 0)] == pytest.approx(-0.271)


def corridor_episode(learner: SarsaLambda, n: int) -> int:
    """States 0..n-1, actions left (0) / right (1), -1 per step, the end right of n-1."""
    s, steps = 0, 0
    action = learner.begin(at(s))
    while True:
        s = max(0, s - 1) if action == 0 else s + 1
        steps += 1
        if s == n:
            learner.step(-1.0, None, terminal=True)
            return steps
        action = learner.step(-1.0, at(s))


def test_sarsa_converges_to_the_corridor_values() -> None:
    n = 6
    sarsa = SarsaLambda(tabular(n), 2, LearningParams(alpha=0.5, lam=0.8, epsilon=0.0),
                        np.random.default_rng(1))
    for _ in range(300):
        corridor_episode(sarsa, n)
    values = [sarsa.state_values(at(s)).max() for s in range(n)]
    assert values == pytest.approx([-(n - s) for s in range(n)], abs=0.01)
    assert corridor_episode(sarsa, n) == n  # and the greedy policy is optimal


def test_smdp_q_lambda_converges_to_the_optimal_option_values() -> None:
    """Options jump 1 or 2 states right in as many cycles (-1 each), or 1 left; gamma 0.9."""
    n, gamma = 7, 0.9
    q = SmdpQLambda(tabular(n), 3, LearningParams(alpha=0.3, gamma=gamma, lam=0.7,
                                                  epsilon=0.3), np.random.default_rng(2))
    moves = {0: -1, 1: 1, 2: 2}
    for _ in range(3000):
        s = 0
        option = q.begin(at(s))
        while True:
            k = moves[option]
            duration = abs(k)
            reward = -sum(gamma**i for i in range(duration))
            s = max(0, s + k)
            if s >= n:
                q.step(reward, duration, None, terminal=True)
                break
            option = q.step(reward, duration, at(s))
    # Optimal: two-state jumps all the way (the discounted cost of each is -(1 + gamma)).
    v = np.zeros(n + 2)
    for _ in range(200):
        for s in reversed(range(n)):
            v[s] = max(-1 + gamma * v[max(0, s - 1)], -1 + gamma * v[s + 1],
                       -(1 + gamma) + gamma**2 * v[s + 2])
    learned = [q.state_values(at(s)).max() for s in range(n)]
    assert learned == pytest.approx(list(v[:n]), abs=0.05)


def mountain_car_steps(seed: int, episodes: int = 100) -> list[int]:
    env = gymnasium.make('MountainCar-v0', max_episode_steps=100_000).unwrapped
    coder = TileCoder([Dimension('position', -1.2, 0.6, 8), Dimension('velocity', -0.07, 0.07, 8)],
                      tilings=8, size=4096)
    sarsa = SarsaLambda(coder, 3, LearningParams(alpha=0.5, lam=0.9, epsilon=0.0),
                        np.random.default_rng(seed))
    steps = []
    for episode in range(episodes):
        obs, _ = env.reset(seed=seed * 1000 + episode)
        action = sarsa.begin(obs)
        for t in range(1, 100_000):
            obs, reward, terminated, _, _ = env.step(action)
            if terminated:
                sarsa.step(reward, None, terminal=True)
                steps.append(t)
                break
            action = sarsa.step(reward, obs)
    return steps


@pytest.mark.slow
def test_mountain_car_below_300_steps_within_100_episodes() -> None:
    runs = np.array([mountain_car_steps(seed) for seed in range(3)])
    late = runs[:, 90:].mean()
    assert late < 300, late
    assert runs[:, :5].mean() > late  # it learned


def test_a_non_finite_td_error_never_reaches_the_weights() -> None:
    coder = tabular(2)
    sarsa = SarsaLambda(coder, 2, LearningParams(epsilon=0.0), np.random.default_rng(0))
    sarsa.begin(at(0))
    before = sarsa.weights.copy()
    sarsa.step(float('nan'), at(1))
    sarsa.step(float('inf'), at(0))
    assert np.array_equal(sarsa.weights, before)
    assert sarsa.refused_updates == 2
    sarsa.step(-1.0, None, terminal=True)
    assert not np.array_equal(sarsa.weights, before)
    assert np.all(np.isfinite(sarsa.weights))


def test_no_learning_when_switched_off_and_ties_are_broken_at_random() -> None:
    sarsa = SarsaLambda(tabular(2), 4, LearningParams(epsilon=0.0), np.random.default_rng(3))
    sarsa.learning = False
    picks = {sarsa.begin(at(0)) for _ in range(50)}
    assert picks == {0, 1, 2, 3}  # all tied at zero: every action gets picked
    sarsa.step(-5.0, at(1))
    assert np.count_nonzero(sarsa.weights) == 0


def test_parameters_are_checked() -> None:
    with pytest.raises(ValueError, match='epsilon'):
        LearningParams(epsilon=1.5)
    with pytest.raises(ValueError, match='alpha'):
        LearningParams(alpha=0.0)


def _resident_mb() -> float:
    return int(Path('/proc/self/statm').read_text().split()[1]) * 4096 / 1e6


def test_the_learners_memory_is_resident_from_the_start_and_bounded() -> None:
    """The learner's memory is known at construction.

    Filling every weight adds no memory, and traces keep a bounded history.
    """
    agent = HierarchicalAgent(seed=1)
    learners = [agent.selector] + [r.learner for r in agent.skills.values()]
    tables = sum(lrn.weights.nbytes for lrn in learners) / 1e6
    before = _resident_mb()
    for lrn in learners:
        lrn.weights[:] = 1.0
    assert tables > 15.0  # what the weight tables take (19.1 MB today)
    assert _resident_mb() - before < 0.1 * tables
    sarsa = agent.skills['approachBall'].learner
    rng = np.random.default_rng(2)
    sarsa.begin([3.0, 0.0, 0.0, 2.0])
    history = math.ceil(math.log(DEFAULT_CUTOFF) / math.log(0.8)) + 1
    for _ in range(500):
        sarsa.step(-1.0, rng.uniform([0.0, -1.5, -1.0, 0.0], [6.0, 1.5, 1.0, 2.0]).tolist())
        assert len(sarsa.traces) <= history * sarsa.coder.tilings


def test_the_pure_python_sums_are_numpys_to_the_bit() -> None:
    """Row sums (left to right) and one action's value (pairwise) equal numpy's own sums."""
    rng = np.random.default_rng(7)
    for tilings in (1, 3, 8, 32, 200):
        coder = TileCoder([Dimension('x', 0.0, 1.0, 4)], tilings=tilings, size=4096)
        learner = SarsaLambda(coder, 9, LearningParams(), rng)
        learner.weights = rng.normal(size=(9, 4096)) * rng.uniform(0.1, 100.0, (9, 4096))
        for _ in range(200):
            tiles = rng.integers(0, 4096, tilings).tolist()
            rows = learner.weights[:, tiles].sum(axis=1)
            assert learner.values(tiles).tolist() == rows.tolist()
            action = int(rng.integers(9))
            assert learner._value(tiles, action) == learner.weights[action, tiles].sum()


def test_grouped_traces_are_traces_decayed_one_by_one() -> None:
    """Grouped traces are exactly a plain dict of traces, each multiplied on its own.

    Through replacing, decaying by varying factors, cutting off, applying and clearing.
    """
    rng = np.random.default_rng(3)
    traces, reference = SparseTraces(cutoff=0.05), {}
    weights, expected = [0.0] * 64, [0.0] * 64
    for _ in range(400):
        keys = rng.choice(64, size=int(rng.integers(1, 9)), replace=False).tolist()
        traces.replace(keys)
        reference.update(dict.fromkeys(keys, 1.0))
        step = float(rng.normal())
        traces.apply(weights, step)
        for k, v in reference.items():
            expected[k] += step * v
        factor = float(rng.choice([0.8, 0.9 ** 3 * 0.8, 0.5]))
        traces.decay(factor)
        reference = {k: v * factor for k, v in reference.items() if v * factor >= 0.05}
        assert dict(zip(traces.keys.tolist(), traces.values.tolist(), strict=True)) == reference
        assert len(traces) == len(reference)
        if rng.random() < 0.05:
            traces.clear()
            reference = {}
    assert weights == expected
