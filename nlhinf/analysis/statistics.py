"""The statistics of a verdict: a distribution-free interval for the median, an equivalence rule and its power.

A claim of the paper is a figure (a peak-error ratio); this suite measures a population of randomised
plants, one paired ratio per seed. A verdict is drawn in three steps:

1. **The interval** (:func:`median_interval`): the median's confidence
   interval from order statistics, exact for any continuous distribution.
2. **The rule** (:func:`equivalence_verdict`): *reproduced* when the whole
   interval lies within the band ``paper / f .. paper * f`` (:func:`ratio_band`);
   *larger* / *smaller improvement*, *not reproduced*, *inconclusive* or *too few seeds* otherwise.
3. **Its power** (:func:`bootstrap_power`): P(*reproduced*) for seeds drawn from the observed log-ratios
   moved so that their median is the paper's figure, each sample judged by the rule: 4000 resamples
   (:data:`RESAMPLES`, seed :data:`BOOTSTRAP_SEED`), with its percentile interval over 200 resamples of the
   seeds of 1000 each (:func:`power_interval`) and the seeds a target needs (:func:`seeds_for_power`).
   Where the true median lies outside the band the rule says *reproduced* with probability at most
   ``(1 - coverage) / 2`` (:func:`false_pass_bound`), whatever the distribution.

The derivations: ``docs/index.md``. Here too: the tables' :func:`median_ci`, :func:`wilson_interval`, :func:`cvar`.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "BOOTSTRAP_SEED",
    "CVAR_LEVEL",
    "INNER_RESAMPLES",
    "MedianInterval",
    "OUTER_RESAMPLES",
    "RESAMPLES",
    "band_distance",
    "bootstrap_power",
    "cvar",
    "equivalence_verdict",
    "false_pass_bound",
    "finite_median",
    "interval_note",
    "median_ci",
    "median_interval",
    "min_seeds_for_level",
    "order_statistic_rank",
    "power_interval",
    "ratio_band",
    "seeds_for_power",
    "wilson_interval",
]

#: The bootstrap's fixed seed: every power, interval and seed count is the same, bit for bit, on every run.
BOOTSTRAP_SEED = 2005
#: Replicates of a power (:func:`bootstrap_power`): its Monte Carlo standard error is at most 0.8 points.
RESAMPLES = 4000
#: Outer replicates (resampled seeds) of the power's interval (:func:`power_interval`), and the replicates
#: of each one's power: the interval's width is the sample's uncertainty, the inner Monte Carlo's is
#: at most 1.6 points per replicate and, the same draws serving every replicate, mostly shared.
OUTER_RESAMPLES = 200
INNER_RESAMPLES = 1000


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


#: The tail of the worst cases: CVaR over the worst 10 % of the seeds.
CVAR_LEVEL = 0.10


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


def median_ci(values: np.ndarray, level: float = 0.95) -> tuple[float, float, float, int]:
    """(median, interval low, high, count) of the finite values; NaNs and 0 if there are none.

    The interval is the distribution-free one of the order statistics
    (:func:`median_interval`): it covers the population's
    median with at least ``level`` probability, or, for five seeds or fewer,
    with the coverage :func:`interval_note` states.
    """
    mi = median_interval(values, level)
    return mi.median, mi.low, mi.high, mi.n


def interval_note(n: int, level: float = 0.95) -> str:
    """``", 88 %"`` where ``n`` seeds cannot reach ``level`` (the interval's achieved coverage), else ``""``."""
    if n < 2:
        return ""
    _, coverage = order_statistic_rank(n, level)
    return f", {coverage:.0%}" if coverage < level else ""


def finite_median(values: np.ndarray) -> float:
    """Median of the finite values (diverged runs are NaN), NaN if there are none."""
    v = values[np.isfinite(values)]
    return float(np.median(v)) if len(v) else float("nan")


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


def ratio_band(paper: float, margin: float) -> tuple[float, float]:
    """The band of a ratio claim: ``paper / f .. paper * f``, ``f = 1 + margin``, with ``f <= 1 / paper`` where
    ``paper < 1``; both ends rounded to 12 decimals (0.40 * 1.25 is 0.50).

    Multiplicative (``benchmarks/claims/paper.toml`` argues it): the band is the same width in log-ratio,
    the scale on which the plants spread the ratios, whatever the figure. An improvement claim's band is
    narrowed, still symmetric in log, so that it does not pass one: no improvement never reads *reproduced*.
    """
    f = 1.0 + margin
    if paper < 1.0:
        f = min(f, 1.0 / paper)
    return round(paper / f, 12), round(paper * f, 12)


def _within_upper(high, b: float):
    """Whether an interval's upper end ``high`` (a number or an array) lies within the band's upper end ``b``:
    inclusive, but strict where the band stops at one (an improvement claim's capped band), so that an interval
    reaching one, no improvement, never reads *reproduced*."""
    return high < b if b == 1.0 else high <= b


def equivalence_verdict(low: float, high: float, paper: float, margin: float, n: int = 0, min_seeds: int = 0) -> str:
    """The verdict of the equivalence rule (module docstring) on an interval ``[low, high]`` of a ratio.

    Returns one of ``"too few seeds"``, ``"reproduced"``, ``"larger improvement"``,
    ``"smaller improvement"``, ``"not reproduced"`` (the interval lies above the
    band and reaches one) and ``"inconclusive"``; the band is :func:`ratio_band`'s.
    """
    if n < max(min_seeds, 2) or not (np.isfinite(low) and np.isfinite(high)):
        return "too few seeds"
    a, b = ratio_band(paper, margin)
    if a <= low and _within_upper(high, b):
        return "reproduced"
    if high < a:
        return "larger improvement"
    if low > b:
        return "smaller improvement" if high < 1.0 else "not reproduced"
    return "inconclusive"


def band_distance(low: float, high: float, band: tuple[float, float]) -> tuple[float, str]:
    """How far the interval ``[low, high]`` lies from the band ``(a, b)``, in ratio units, and where.

    ``"below"`` / ``"above"``: the gap from the interval's nearer end to the band (the interval lies
    wholly outside it); ``"inside"``: the least distance from an end to the band's edge; ``"past the
    upper end"`` / ``"past the lower end"``: how far the interval reaches beyond the edge it crosses
    (the farther, if it crosses both). NaN and ``""`` without an interval.
    """
    a, b = band
    if not (np.isfinite(low) and np.isfinite(high)):
        return np.nan, ""
    if high < a:
        return a - high, "below"
    if low > b:
        return low - b, "above"
    over, under = high - b, a - low  # how far each end lies outside the band (negative: inside)
    if over <= 0 and under <= 0:
        return min(-over, -under), "inside"
    return (over, "past the upper end") if over >= under else (under, "past the lower end")


def false_pass_bound(n: int, level: float = 0.95) -> float:
    """The most often the rule says *reproduced* when the population's median lies outside the band.

    *Reproduced* then needs the interval wholly on one side of the true median,
    ``P(B <= k-1) = (1 - coverage) / 2`` for any continuous distribution, at most ``(1 - level) / 2``.
    """
    return (1.0 - order_statistic_rank(n, level)[1]) / 2.0 if n > 1 else 0.5


def _draws(seed: int, replicates: int, n: int, m: int) -> np.ndarray:
    """Indices (replicates, n) into ``m`` values: a seeded PCG64's raw 64-bit stream modulo ``m``.

    The raw stream of PCG64 is fixed across numpy versions (``Generator``'s methods are not promised
    to be); the modulo's bias is below ``m / 2**64``.
    """
    raw = np.random.PCG64(seed).random_raw(replicates * n)
    return (raw % np.uint64(m)).astype(np.intp).reshape(replicates, n)


def _recentred(ratios: np.ndarray, paper: float) -> np.ndarray:
    """The logs of the finite positive ``ratios`` (shape (seeds,)), shifted so that their median is ``log(paper)``."""
    r = np.asarray(ratios, dtype=float).ravel()
    return _moved(np.log(r[np.isfinite(r) & (r > 0)]), paper)


def _moved(x: np.ndarray, paper: float) -> np.ndarray:
    """Log-ratios ``x`` (last axis: seeds) shifted, row by row, so that each row's median is ``log(paper)``."""
    return x - np.median(x, axis=-1, keepdims=True) + math.log(paper)


def _rule_holds(x: np.ndarray, n: int, band: tuple[float, float], level: float) -> np.ndarray:
    """Whether the rule says *reproduced* on each row (last axis, ``n`` log-ratios) of ``x``: the interval of
    :func:`median_interval`, ``[x_(k), x_(n-k+1)]`` back in ratios, within the band (:func:`equivalence_verdict`)."""
    k, _ = order_statistic_rank(n, level)
    s = np.sort(x, axis=-1)
    a, b = band
    return (a <= np.exp(s[..., k - 1])) & _within_upper(np.exp(s[..., n - k]), b)


def bootstrap_power(ratios: np.ndarray, paper: float, margin: float, n: int | None = None, level: float = 0.95,
                    min_seeds: int = 0, resamples: int = RESAMPLES, seed: int = BOOTSTRAP_SEED) -> float:  # fmt: skip
    """The rule's power: P(*reproduced*) for ``n`` seeds if the population were the observed one moved to the paper.

    The finite positive ``ratios`` (shape (seeds,)) are moved, in log, so that their
    median is the paper's figure; ``resamples`` samples of ``n`` (default: as many as
    there are) are drawn from them with replacement (:data:`BOOTSTRAP_SEED`) and each
    is judged by the rule. Distribution-free: the shape is the observed one; the
    assumption is that the plants would spread the ratios so about the paper's figure.
    NaN for fewer than two ratios; 0 where ``n`` is below ``min_seeds`` (*too few seeds*).
    """
    x = _recentred(ratios, paper)
    n = len(x) if n is None else n
    if len(x) < 2:
        return np.nan
    if n < max(min_seeds, 2):
        return 0.0
    hits = _rule_holds(x[_draws(seed, resamples, n, len(x))], n, ratio_band(paper, margin), level)
    return float(np.mean(hits))


def power_interval(ratios: np.ndarray, paper: float, margin: float, level: float = 0.95, min_seeds: int = 0,
                   confidence: float = 0.95, outer: int = OUTER_RESAMPLES, inner: int = INNER_RESAMPLES,
                   seed: int = BOOTSTRAP_SEED) -> tuple[float, float]:  # fmt: skip
    """The percentile interval (at ``confidence``) of :func:`bootstrap_power` over ``outer`` resamples of the seeds.

    Each outer replicate draws as many seeds as were observed, with replacement, moves them to the paper's
    figure and takes its power over ``inner`` samples (the same inner draws for every replicate), so that
    the interval's width is the uncertainty of a power estimated from this many seeds.
    """
    x = _recentred(ratios, paper)
    m = len(x)
    if m < 2:
        return np.nan, np.nan
    if m < max(min_seeds, 2):
        return 0.0, 0.0
    band = ratio_band(paper, margin)
    samples = _moved(x[_draws(seed + 1, outer, m, m)], paper)  # (outer, m), each moved to the paper
    idx = _draws(seed + 2, inner, m, m)
    powers = np.array([np.mean(_rule_holds(row[idx], m, band, level)) for row in samples])
    tail = (1.0 - confidence) / 2.0
    low, high = np.quantile(powers, [tail, 1.0 - tail])
    return float(low), float(high)


def _plateau_ends(lo: int, hi: int, level: float) -> list[int]:
    """The seed counts in ``[lo, hi]`` after which the rank ``k`` steps up (and ``hi``): along a run of
    equal ``k`` the interval widens and the power falls, so each run's least power is at its end."""
    return [
        n
        for n in range(lo, hi + 1)
        if n == hi or order_statistic_rank(n + 1, level)[0] > order_statistic_rank(n, level)[0]
    ]


def seeds_for_power(ratios: np.ndarray, paper: float, margin: float, target: float = 0.8, level: float = 0.95,
                    min_seeds: int = 0, max_seeds: int = 256, seed: int = BOOTSTRAP_SEED) -> int | None:  # fmt: skip
    """The fewest seeds from which on :func:`bootstrap_power` stays at or above ``target``; None past ``max_seeds``.

    Power is a sawtooth in ``n``: it falls along each run of equal rank ``k`` and jumps where ``k`` steps.
    The ends of the runs carry its low points and rise with ``n``; the first end that reaches the target
    is found by bisection over them, and the answer is the first ``n`` of its run (every ``n`` of that run,
    and of each run after it, has at least that power, up to the Monte Carlo error).
    """
    ends = _plateau_ends(max(min_seeds, 2), max_seeds, level)
    reach = functools.cache(lambda n: bootstrap_power(ratios, paper, margin, n, level, min_seeds, seed=seed) >= target)
    if not ends or not reach(ends[-1]):
        return None
    lo, hi = -1, len(ends) - 1  # ends[hi] reaches the target; ends[lo] does not (-1: none before)
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (lo, mid) if reach(ends[mid]) else (mid, hi)
    return ends[hi - 1] + 1 if hi > 0 else max(min_seeds, 2)


def wilson_interval(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """95 % Wilson score interval of a proportion k / n (sensible at 0 and n, unlike the normal one)."""
    if n == 0:
        return (np.nan, np.nan)
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def cvar(values: np.ndarray, level: float = CVAR_LEVEL) -> float:
    """Mean of the worst ``level`` fraction of ``values`` (at least one value): the expected tail."""
    v = np.sort(values[np.isfinite(values)])[::-1]
    if not len(v):
        return np.nan
    k = max(1, int(np.ceil(level * len(v))))
    return float(v[:k].mean())
