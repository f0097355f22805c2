"""Statistics across seeds: means with t confidence intervals, and one-sided tests.

Each seed is one independent sample (its learning curve summarised into one number), so the
tests are on per-seed values: Welch's t-test between two groups of seeds, the paired t-test
between two windows of the same seeds. Both one-sided, as each claim says which way it goes.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np
from scipy import stats

CONFIDENCE = 0.95


@dataclass(frozen=True)
class Interval:
    """A mean and its confidence interval (t distribution, seeds as samples)."""

    mean: float
    low: float
    high: float
    n: int

    def as_dict(self) -> dict:
        """For JSON."""
        return asdict(self)


def mean_interval(values: Sequence[float], confidence: float = CONFIDENCE) -> Interval:
    """The mean of per-seed values with its t confidence interval (zero width for one seed)."""
    data = np.asarray(values, dtype=float)
    if data.size == 0:
        raise ValueError('no values')
    mean = float(data.mean())
    if data.size < 2:
        return Interval(mean, mean, mean, 1)
    half = float(stats.t.ppf(0.5 + confidence / 2, data.size - 1)
                 * data.std(ddof=1) / np.sqrt(data.size))
    return Interval(mean, mean - half, mean + half, int(data.size))


@dataclass(frozen=True)
class TestResult:
    """A one-sided test of 'a is greater than b'."""

    test: str
    statistic: float
    p_value: float
    holds: bool
    """p < 0.05."""

    def as_dict(self) -> dict:
        """For JSON (an undefined statistic, e.g. of identical samples, becomes null)."""
        out = asdict(self)
        for key in ('statistic', 'p_value'):
            if not np.isfinite(out[key]):
                out[key] = None
        return out


def greater_welch(a: Sequence[float], b: Sequence[float]) -> TestResult:
    """Welch's t-test (unequal variances), one-sided: whether mean(a) > mean(b).

    Undefined (reported as not holding) with fewer than two values on a side or no spread.
    """
    if min(len(a), len(b)) < 2 or (_constant(a) and _constant(b)):
        return TestResult("Welch's t-test, one-sided", math.nan, math.nan, False)
    result = stats.ttest_ind(a, b, equal_var=False, alternative='greater')
    return _result("Welch's t-test, one-sided", result)


def greater_paired(a: Sequence[float], b: Sequence[float]) -> TestResult:
    """Paired t-test, one-sided: whether a > b seed by seed (a[i], b[i] from one seed)."""
    if _constant(np.subtract(a, b)):
        return TestResult('paired t-test, one-sided', math.nan, math.nan, False)
    result = stats.ttest_rel(a, b, alternative='greater')
    return _result('paired t-test, one-sided', result)


def greater_than(values: Sequence[float], bound: float) -> TestResult:
    """One-sample t-test, one-sided: whether the mean of ``values`` (one per seed) > ``bound``."""
    if _constant(values):
        return TestResult('one-sample t-test, one-sided', math.nan, math.nan, False)
    result = stats.ttest_1samp(values, bound, alternative='greater')
    return _result('one-sample t-test, one-sided', result)


def _constant(values: Sequence[float]) -> bool:
    """No spread at all: a t statistic is undefined (the test is reported as not holding)."""
    return float(np.ptp(np.asarray(values, dtype=float))) == 0.0


def _result(name: str, result: object) -> TestResult:
    statistic, p = float(result.statistic), float(result.pvalue)
    return TestResult(name, statistic, p, bool(np.isfinite(p) and p < 0.05))


def smoothed(curves: np.ndarray, window: int) -> np.ndarray:
    """Each row's trailing mean over ``window`` episodes (fewer at the start)."""
    curves = np.atleast_2d(np.asarray(curves, dtype=float))
    sums = np.cumsum(np.pad(curves, ((0, 0), (1, 0))), axis=1)
    idx = np.arange(1, curves.shape[1] + 1)
    start = np.maximum(0, idx - window)
    return (sums[:, idx] - sums[:, start]) / (idx - start)


def smoothed_ratio(numerators: np.ndarray, denominators: np.ndarray, window: int) -> np.ndarray:
    """Each row's trailing sum of numerators over that of denominators, over ``window`` episodes.

    The mean per event (e.g. return per execution of a skill) over the last ``window``
    episodes, however many events each had; NaN where the window holds none.
    """
    num, den = smoothed(numerators, window), smoothed(denominators, window)
    with np.errstate(invalid='ignore', divide='ignore'):
        return np.where(den > 0, num / np.where(den > 0, den, 1.0), np.nan)


def band(curves: np.ndarray, confidence: float = CONFIDENCE) -> tuple[np.ndarray, np.ndarray,
                                                                      np.ndarray]:
    """Mean over seeds (rows) per episode and the t confidence band around it."""
    curves = np.atleast_2d(np.asarray(curves, dtype=float))
    mean = curves.mean(axis=0)
    if curves.shape[0] < 2:
        return mean, mean, mean
    half = (stats.t.ppf(0.5 + confidence / 2, curves.shape[0] - 1)
            * curves.std(axis=0, ddof=1) / np.sqrt(curves.shape[0]))
    return mean, mean - half, mean + half
