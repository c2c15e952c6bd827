"""The statistics of a verdict: a distribution-free interval for the median, an equivalence rule and its power.

A claim of the paper is a figure (a peak-error ratio); this suite measures a
population of randomised plants, one paired ratio per seed. A verdict is
drawn in three steps, each fixed before the data:

1. **The interval** (:func:`median_interval`): the median's confidence
   interval from order statistics, exact for any continuous distribution.
2. **The rule** (:func:`equivalence_verdict`): *reproduced* when the whole
   interval lies within ``paper +- margin``; *larger* / *smaller improvement*,
   *not reproduced*, *inconclusive* or *too few seeds* otherwise.
3. **Its operating characteristic** (:func:`reproduce_probability`): the
   exact probability that the rule says *reproduced* at a given true median,
   seeds and spread: the rule's **power** and **false-pass rate**.

The derivations: ``docs/index.md`` (how a verdict is drawn).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "MedianInterval",
    "equivalence_verdict",
    "false_pass_rate",
    "log_spread",
    "median_interval",
    "min_seeds_for_level",
    "order_statistic_rank",
    "power",
    "reproduce_probability",
    "seeds_for_power",
]


@dataclass(frozen=True)
class MedianInterval:
    """The sample median of the finite values and its order-statistic interval.

    Attributes
    ----------
    median : float
        ``numpy.median`` of the finite values (NaN if there are none).
    low, high : float
        ``x_(k)`` and ``x_(n-k+1)`` of the sorted finite values (NaN for fewer than two).
    coverage : float
        The interval's exact coverage of the true median, ``1 - 2 P(B <= k-1)``;
        below ``level`` only where ``n`` makes the nominal level impossible.
    n, k : int
        The number of finite values and the rank of the interval's lower end (1-based).
    """

    median: float
    low: float
    high: float
    coverage: float
    n: int
    k: int


@functools.cache  # a pure function of (n, level), called per table cell; scipy's cdf is slow
def order_statistic_rank(n: int, level: float = 0.95) -> tuple[int, float]:
    """The rank ``k`` of the median's interval ``[x_(k), x_(n-k+1)]`` for ``n`` values, and its coverage.

    ``k`` is the largest rank with coverage ``1 - 2 P(B <= k-1) >= level``,
    ``B ~ Binomial(n, 1/2)``; where even ``k = 1`` falls short (``n`` small), ``k = 1``
    and its coverage ``1 - 2^(1-n)``. ``n = 1`` has no interval: ``(1, 0.0)``.
    """
    if n < 1:
        raise ValueError(f"order_statistic_rank needs n >= 1, got {n}")
    if not 0.0 < level < 1.0:
        raise ValueError(f"level must lie in (0, 1), got {level}")
    from scipy.stats import binom  # here, not at the top: reading a scenario imports this module, and scipy.stats
    # takes longer to import than most commands take to run

    ks = np.arange(1, n // 2 + 1)
    cov = 1.0 - 2.0 * binom.cdf(ks - 1, n, 0.5)
    ok = ks[cov >= level]
    k = int(ok.max()) if len(ok) else 1
    return k, float(1.0 - 2.0 * binom.cdf(k - 1, n, 0.5)) if n > 1 else 0.0


def min_seeds_for_level(level: float) -> int:
    """The fewest values whose order-statistic interval (the range, ``k = 1``) reaches ``level``: 6 at 0.95.

    The range of ``n`` values covers the median with probability ``1 - 2^(1-n)``
    (:func:`order_statistic_rank`); below this ``n`` no interval of the rule has the stated level.
    """
    if not 0.0 < level < 1.0:
        raise ValueError(f"level must lie in (0, 1), got {level}")
    n = 2
    while order_statistic_rank(n, level)[1] < level:
        n += 1
    return n


def median_interval(values: np.ndarray, level: float = 0.95) -> MedianInterval:
    """The median of the finite entries of ``values`` (shape (seeds,)) and its order-statistic interval.

    NaNs (diverged or missing runs) are left out, so ``n`` counts the seeds the
    figure rests on.
    """
    v = np.sort(np.asarray(values, dtype=float).ravel())
    v = v[np.isfinite(v)]
    n = len(v)
    if n == 0:
        return MedianInterval(np.nan, np.nan, np.nan, 0.0, 0, 0)
    if n == 1:
        return MedianInterval(float(v[0]), np.nan, np.nan, 0.0, 1, 1)
    k, coverage = order_statistic_rank(n, level)
    return MedianInterval(float(np.median(v)), float(v[k - 1]), float(v[n - k]), coverage, n, k)


def equivalence_verdict(low: float, high: float, paper: float, margin: float, n: int = 0, min_seeds: int = 0) -> str:
    """The verdict of the equivalence rule (module docstring) on an interval ``[low, high]`` of a ratio.

    Returns one of ``"too few seeds"``, ``"reproduced"``, ``"larger improvement"``,
    ``"smaller improvement"``, ``"not reproduced"`` (the interval lies above the
    band and reaches one) and ``"inconclusive"``.
    """
    if n < max(min_seeds, 2) or not (np.isfinite(low) and np.isfinite(high)):
        return "too few seeds"
    a, b = _band(paper, margin)
    if a <= low and high <= b:
        return "reproduced"
    if high < a:
        return "larger improvement"
    if low > b:
        return "smaller improvement" if high < 1.0 else "not reproduced"
    return "inconclusive"


def _band(paper: float, margin: float) -> tuple[float, float]:
    """The band ``paper +- margin``, rounded to 12 decimals: figures and margins are decimal (0.35 + 0.10 is 0.45)."""
    return round(paper - margin, 12), round(paper + margin, 12)


def log_spread(ratios: np.ndarray) -> float:
    """Sample standard deviation (ddof = 1) of the log of the finite positive ratios; NaN for fewer than two."""
    r = np.asarray(ratios, dtype=float).ravel()
    r = r[np.isfinite(r) & (r > 0)]
    return float(np.std(np.log(r), ddof=1)) if len(r) >= 2 else np.nan


def reproduce_probability(n: int, sigma: float, true_ratio: float, paper: float, margin: float,
                          level: float = 0.95) -> float:  # fmt: skip
    """P(the rule says *reproduced*) for ``n`` seeds with log-ratios ~ Normal(log true_ratio, sigma) (exact).

    Parameters
    ----------
    n : int
        Seeds (the finite ratios the interval rests on).
    sigma : float
        Standard deviation of the log-ratios (:func:`log_spread` of the observed ones).
    true_ratio, paper, margin : float
        The population's median ratio, the paper's figure and the rule's margin.
    level : float
        The interval's confidence level.
    """
    if n < 2 or not (np.isfinite(sigma) and sigma > 0 and true_ratio > 0):
        return np.nan
    from scipy.stats import binom, norm  # as in order_statistic_rank

    k, _ = order_statistic_rank(n, level)
    a, b = _band(paper, margin)
    mu = math.log(true_ratio)
    pa = float(norm.cdf((math.log(a) - mu) / sigma)) if a > 0 else 0.0  # P(one seed below the band)
    pb = float(norm.sf((math.log(b) - mu) / sigma))  # P(one seed above it)
    i = np.arange(0, min(k - 1, n) + 1)
    # at most k-1 below a, and given i below, at most k-1 of the other n-i above b
    above = pb / (1.0 - pa) if pa < 1.0 else 0.0
    return float(np.sum(binom.pmf(i, n, pa) * binom.cdf(k - 1, n - i, min(above, 1.0))))


def power(n: int, sigma: float, paper: float, margin: float, level: float = 0.95) -> float:
    """The rule's power: P(*reproduced*) when the population's median ratio equals the paper's figure."""
    return reproduce_probability(n, sigma, paper, paper, margin, level)


def false_pass_rate(n: int, sigma: float, paper: float, margin: float, level: float = 0.95) -> float:
    """P(*reproduced*) when the true median ratio lies at an end of the band, ``paper +- margin`` (the larger)."""
    ends = [m for m in (paper - margin, paper + margin) if m > 0]
    return max(reproduce_probability(n, sigma, m, paper, margin, level) for m in ends)


def seeds_for_power(sigma: float, paper: float, margin: float, target: float = 0.8, level: float = 0.95,
                    max_seeds: int = 4096) -> int | None:  # fmt: skip
    """The fewest seeds whose power (:func:`power`) reaches ``target`` at spread ``sigma``; None past ``max_seeds``.

    Power is not monotone in ``n`` (the rank ``k`` steps), so this is the first
    ``n`` that reaches the target, found by a scan.
    """
    if not (np.isfinite(sigma) and sigma > 0):
        return None
    for n in range(2, max_seeds + 1):
        if power(n, sigma, paper, margin, level) >= target:
            return n
    return None
