"""nlhinf.analysis.statistics: the order-statistic interval against textbook values, the rule, the band, the power.

The power is checked three ways: against an independent implementation of the bootstrap (a loop over the
replicates through ``median_interval`` and ``equivalence_verdict``, bit for bit), against an exact trinomial
sum where the sample makes one possible, and by value on fixed samples (the seeded bootstrap is reproducible).
"""

import math

import numpy as np
import pytest

from nlhinf.analysis.statistics import (
    BOOTSTRAP_SEED,
    INNER_RESAMPLES,
    OUTER_RESAMPLES,
    RESAMPLES,
    band_distance,
    bootstrap_power,
    equivalence_verdict,
    false_pass_bound,
    median_interval,
    min_seeds_for_level,
    order_statistic_rank,
    power_interval,
    ratio_band,
    seeds_for_power,
)


def _coverage(n: int, k: int) -> float:
    """1 - 2 P(B <= k-1), B ~ Binomial(n, 1/2), in exact integer arithmetic."""
    return 1.0 - 2.0 * sum(math.comb(n, i) for i in range(k)) / 2**n


@pytest.mark.parametrize(
    "n, k, coverage",
    [
        (4, 1, 0.875),  # the case: the range of 4 seeds covers the median 87.5 % of the time
        (5, 1, 0.9375),
        (6, 1, 0.96875),
        (10, 2, 1 - 2 * 11 / 1024),  # textbook (Conover): ranks 2 and 9, 97.85 %
        (20, 6, 1 - 2 * 21700 / 2**20),  # ranks 6 and 15, 95.86 %
    ],
)
def test_order_statistic_rank_matches_textbook_ranks_and_coverage(n, k, coverage):
    got_k, got_cov = order_statistic_rank(n, 0.95)
    assert got_k == k
    assert got_cov == pytest.approx(coverage, abs=1e-12)


@pytest.mark.parametrize("n", [7, 12, 16, 32, 33, 64, 100])
def test_order_statistic_rank_is_the_largest_rank_that_reaches_the_level(n):
    k, cov = order_statistic_rank(n, 0.95)
    assert cov == pytest.approx(_coverage(n, k), abs=1e-12)
    assert _coverage(n, k) >= 0.95 > _coverage(n, k + 1)


def test_median_interval_leaves_out_nans_and_reads_the_ranks():
    x = np.array([0.9, np.nan, 0.1, 0.5, 0.3, 0.7, 0.2, 0.8, 0.4, 0.6, 1.0, np.inf])
    mi = median_interval(x)
    # 10 finite values 0.1 .. 1.0: median 0.55, ranks 2 and 9
    assert (mi.n, mi.k) == (10, 2)
    assert mi.median == pytest.approx(0.55, abs=1e-15)
    assert (mi.low, mi.high) == (0.2, 0.9)
    assert mi.coverage == pytest.approx(_coverage(10, 2), abs=1e-12)


def test_median_interval_is_at_95_percent_unless_told_otherwise():
    x = np.arange(1.0, 33.0)  # 32 seeds: ranks 10 and 23 at 95 % (97.99 %); 11 and 22 at 90 %
    assert (median_interval(x).low, median_interval(x).high) == (10.0, 23.0)
    assert (median_interval(x, 0.90).low, median_interval(x, 0.90).high) == (11.0, 22.0)


def test_median_interval_of_four_seeds_is_their_range_with_its_true_coverage():
    mi = median_interval(np.array([0.227, 0.418, 0.504, 0.265]))
    assert (mi.low, mi.high, mi.coverage) == (0.227, 0.504, 0.875)
    assert mi.median == pytest.approx((0.265 + 0.418) / 2, abs=1e-15)


def test_median_interval_of_one_or_no_value_has_no_interval():
    one, none = median_interval(np.array([0.3, np.nan])), median_interval(np.array([np.nan]))
    assert one.median == 0.3 and np.isnan(one.low) and one.n == 1
    assert np.isnan(none.median) and none.n == 0


def test_the_interval_of_ratios_is_the_exponential_of_the_interval_of_log_ratios():
    r = np.random.default_rng(3).lognormal(-1.0, 0.4, 31)
    a, b = median_interval(r), median_interval(np.log(r))
    assert (a.low, a.high) == (math.exp(b.low), math.exp(b.high)) or np.allclose(
        [a.low, a.high], np.exp([b.low, b.high]), rtol=1e-15, atol=0
    )


#: The band of 0.35 at margin 0.30: 0.35 / 1.3 and 0.35 * 1.3, at the 12 decimals of ratio_band.
LOW, HIGH = 0.269230769231, 0.455


@pytest.mark.parametrize(
    "low, high, n, verdict",
    [
        (0.30, 0.44, 32, "reproduced"),  # inside 0.35 x/ 1.3
        (LOW, HIGH, 32, "reproduced"),  # the band's ends are inside
        (LOW - 1e-12, HIGH, 32, "inconclusive"),  # one step past the lower end
        (LOW, HIGH + 1e-12, 32, "inconclusive"),  # one step past the upper end
        (0.10, 0.26, 32, "larger improvement"),
        (0.10, LOW - 1e-12, 32, "larger improvement"),
        (0.46, 0.90, 32, "smaller improvement"),
        (0.46, 1.20, 32, "not reproduced"),  # reaches no improvement at all
        (0.227, 0.504, 32, "inconclusive"),  # the old rule's 'reproduced' of 4 seeds: it overlaps, no more
        (0.30, 0.40, 5, "too few seeds"),
        (0.30, 0.40, 6, "reproduced"),
        (np.nan, np.nan, 32, "too few seeds"),
    ],
)
def test_equivalence_rule_by_hand(low, high, n, verdict):
    assert equivalence_verdict(low, high, 0.35, 0.30, n=n, min_seeds=6) == verdict


UP, DOWN = (lambda x: float(np.nextafter(x, 2.0))), (lambda x: float(np.nextafter(x, -1.0)))


@pytest.mark.parametrize(
    "low, high, n, min_seeds, verdict",
    [
        (DOWN(LOW), 0.40, 32, 6, "inconclusive"),  # one ulp below the band's lower end
        (0.30, UP(HIGH), 32, 6, "inconclusive"),  # one ulp above its upper end
        (0.10, LOW, 32, 6, "inconclusive"),  # touching the band from below is not wholly below it
        (0.10, DOWN(LOW), 32, 6, "larger improvement"),
        (HIGH, 0.90, 32, 6, "inconclusive"),  # touching it from above
        (UP(HIGH), 0.90, 32, 6, "smaller improvement"),
        (0.46, 1.0, 32, 6, "not reproduced"),  # above the band and reaching one (no improvement)
        (0.46, DOWN(1.0), 32, 6, "smaller improvement"),
        (0.30, 0.40, 6, 6, "reproduced"),  # min_seeds itself is enough
        (0.30, 0.40, 5, 6, "too few seeds"),
        (0.30, 0.40, 2, 0, "reproduced"),  # without min_seeds two values make an interval
        (0.30, 0.40, 1, 0, "too few seeds"),
    ],
)
def test_the_equivalence_rule_at_each_edge_of_its_band_of_one_and_of_min_seeds(low, high, n, min_seeds, verdict):
    """Each comparison of the rule exactly at its edge and one ulp beyond: the band's ends belong to the band
    (paper 0.35 x/ 1.3: LOW and HIGH), an interval reaching 1.0 shows no improvement, min_seeds is a minimum."""
    assert equivalence_verdict(low, high, 0.35, 0.30, n=n, min_seeds=min_seeds) == verdict


@pytest.mark.parametrize("n, k", [(10, 2), (20, 6), (32, 10)])
def test_the_rank_at_a_level_equal_to_its_coverage_is_that_rank(n, k):
    """Coverage >= level: a level equal to rank k's exact coverage gives k; one ulp above it gives k - 1."""
    exact = _coverage(n, k)
    assert order_statistic_rank(n, exact) == (k, pytest.approx(exact, abs=1e-15))
    assert order_statistic_rank(n, UP(exact))[0] == k - 1


def test_the_interval_note_appears_only_where_the_coverage_falls_short_of_the_level():
    """Six seeds' range covers the median 96.875 %: no note at that level, the note one ulp above it."""
    from nlhinf.analysis.compare import interval_note

    assert interval_note(6, 0.96875) == "" and interval_note(6, UP(0.96875)) == ", 97%"
    assert interval_note(6, DOWN(0.96875)) == ""


@pytest.mark.parametrize(
    "paper, margin, band",
    [
        (0.35, 0.30, (LOW, HIGH)),
        (0.40, 0.25, (0.32, 0.5)),  # the decimals of 0.40 * 1.25 rounded away
        (0.40, 0.30, (0.307692307692, 0.52)),
        (0.85, 0.30, (0.7225, 1.0)),  # narrowed to f = 1 / 0.85: the band stops at one, symmetric in log
        (0.92, 0.30, (0.8464, 1.0)),
        (0.5, 1.0, (0.25, 1.0)),  # f = 2 = 1 / 0.5 exactly: the narrowing changes nothing
        (1.0, 0.30, (0.769230769231, 1.3)),  # a claim of no change is not narrowed
        (1.5, 0.30, (1.153846153846, 1.95)),
    ],
)
def test_ratio_band_is_multiplicative_and_stops_at_one_for_an_improvement(paper, margin, band):
    assert ratio_band(paper, margin) == band
    a, b = ratio_band(paper, margin)
    assert math.log(b / paper) == pytest.approx(math.log(paper / a), abs=1e-11)  # symmetric in log


@pytest.mark.parametrize(
    "level, n",
    [(0.95, 6), (0.9375, 5), (0.9375 + 1e-12, 6), (0.99, 8), (0.5, 2), (0.75, 3), (0.75 + 1e-12, 4), (0.999, 11)],
)
def test_min_seeds_for_level_is_the_fewest_whose_range_reaches_the_level(level, n):
    """The range of n values covers the median with probability 1 - 2^(1-n): 6 at 95 %, exactly 93.75 % at 5."""
    assert min_seeds_for_level(level) == n
    assert 1 - 2.0 ** (1 - n) >= level > 1 - 2.0 ** (2 - n)


@pytest.mark.parametrize(
    "low, high, distance, side",
    [
        (0.207, 0.276, 0.32 - 0.276, "below"),
        (0.55, 0.70, 0.05, "above"),
        (0.33, 0.49, 0.01, "inside"),  # nearer edge: 0.50 - 0.49
        (0.35, 0.56, 0.06, "past the upper end"),
        (0.25, 0.45, 0.07, "past the lower end"),
        (0.25, 0.58, 0.08, "past the upper end"),  # across both: the farther overshoot
        (np.nan, np.nan, np.nan, ""),
    ],
)
def test_band_distance_by_hand(low, high, distance, side):
    d, s = band_distance(low, high, (0.32, 0.50))
    assert s == side
    assert (np.isnan(d) and np.isnan(distance)) or d == pytest.approx(distance, abs=1e-15)


@pytest.mark.parametrize(
    "high, side",
    [
        (0.625, "past the upper end"),  # 0.125 past each end: the tie goes to the upper end
        (float(np.nextafter(0.625, 0.0)), "past the lower end"),  # one ulp less over the upper end
        (float(np.nextafter(0.625, 1.0)), "past the upper end"),
    ],
)
def test_an_interval_past_both_ends_by_the_same_amount_is_past_the_upper_end(high, side):
    """Across both ends of the band (0.25, 0.5) the farther overshoot is named, and a tie (0.125 each way,
    exact in binary) the upper end: the claims table's distance column. One ulp either side of the tie moves
    the distance by one ulp (1e-16 of 0.125), within the 1e-15 held."""
    d, s = band_distance(0.125, high, (0.25, 0.5))
    assert s == side
    assert d == pytest.approx(0.125, abs=1e-15)


def _simulated(n, sigma, m, paper, margin, draws=20000, seed=11):
    """The rule applied to simulated sweeps: vectorised, and checked row by row on the first 200 draws."""
    rng = np.random.default_rng(seed)
    x = np.sort(np.exp(rng.normal(math.log(m), sigma, (draws, n))), axis=1)
    k, _ = order_statistic_rank(n)
    a, b = ratio_band(paper, margin)
    hit = (x[:, k - 1] >= a) & (x[:, n - k] <= b)
    for row, h in zip(x[:200], hit[:200]):
        mi = median_interval(row)
        assert (equivalence_verdict(mi.low, mi.high, paper, margin, n=mi.n) == "reproduced") == h
    return hit.mean()


def test_false_pass_bound_is_half_the_miss_of_the_coverage_and_holds_at_the_bands_end():
    """At the band's end with a tiny spread half the seeds lie beyond it: P(reproduced) -> (1 - coverage) / 2."""
    for n in (8, 16, 32, 64):
        k, _ = order_statistic_rank(n)
        assert false_pass_bound(n) == pytest.approx((1 - _coverage(n, k)) / 2, abs=1e-12)
        assert false_pass_bound(n) <= 0.025
    sim = _simulated(32, 1e-6, ratio_band(0.35, 0.30)[1], 0.35, 0.30)
    assert abs(sim - false_pass_bound(32)) < 4 * math.sqrt(false_pass_bound(32) / 20000)


def _independent_power(ratios, paper, margin, n, replicates, seed, min_seeds=0):
    """The bootstrap power written out: PCG64's raw stream modulo the sample size gives each replicate's seeds,
    the sample moved in log so that its median is the paper's figure, each replicate judged by the rule's own
    functions (median_interval, equivalence_verdict), one at a time."""
    r = np.asarray(ratios, dtype=float)
    x = np.log(r[np.isfinite(r) & (r > 0)])
    x = x - np.median(x) + math.log(paper)
    raw = np.random.PCG64(seed).random_raw(replicates * n) % np.uint64(len(x))
    hits = 0
    for row in raw.astype(np.intp).reshape(replicates, n):
        mi = median_interval(np.exp(x[row]))
        hits += equivalence_verdict(mi.low, mi.high, paper, margin, n=mi.n, min_seeds=min_seeds) == "reproduced"
    return hits / replicates


#: 32 ratios of an uneven shape (a skewed draw, fixed here so that the figures below are pinned).
SKEWED = np.exp(np.random.default_rng(30).gamma(2.0, 0.15, 32)) * 0.3


@pytest.mark.parametrize("paper, n", [(0.35, 32), (0.35, 17), (0.40, 64), (0.92, 32)])
def test_bootstrap_power_equals_an_independent_loop_through_the_rule(paper, n):
    got = bootstrap_power(SKEWED, paper, 0.30, n, resamples=600, min_seeds=6)
    assert got == _independent_power(SKEWED, paper, 0.30, n, 600, BOOTSTRAP_SEED, min_seeds=6)


def test_bootstrap_power_equals_the_exact_trinomial_sum_on_a_three_point_sample():
    """8 values below the band, 14 at the paper's figure, 10 above: each seed falls below / above with
    probability 8/32 / 10/32, and 'reproduced' is at most k-1 below and at most k-1 above."""
    r = np.array([0.35 / 2] * 8 + [0.35] * 14 + [0.35 * 2] * 10)
    n = 32
    k, _ = order_statistic_rank(n)
    pa, pb = 8 / 32, 10 / 32
    exact = sum(
        math.comb(n, i) * math.comb(n - i, j) * pa**i * pb**j * (1 - pa - pb) ** (n - i - j)
        for i in range(k)
        for j in range(k)
        if i + j <= n
    )
    got = bootstrap_power(r, 0.35, 0.30)
    assert abs(got - exact) < 4 * math.sqrt(exact * (1 - exact) / RESAMPLES), (got, exact)


def test_bootstrap_power_by_value_and_reproducible():
    """Pinned: the seeded bootstrap gives these figures on every run (a change of the draws or the rule shows)."""
    assert bootstrap_power(SKEWED, 0.35, 0.30) == bootstrap_power(SKEWED, 0.35, 0.30)
    assert bootstrap_power(SKEWED, 0.35, 0.30) == PINNED["power"]
    assert bootstrap_power(SKEWED, 0.35, 0.30, seed=BOOTSTRAP_SEED + 7) != PINNED["power"]
    assert bootstrap_power(SKEWED, 0.35, 0.30, n=5, min_seeds=6) == 0.0  # too few seeds never reproduce
    assert np.isnan(bootstrap_power(np.array([0.3, np.nan]), 0.35, 0.30))
    constant = np.full(12, 0.8)  # no spread: moved to the paper, every replicate's interval is the figure
    assert bootstrap_power(constant, 0.35, 0.30) == 1.0


def _independent_interval(ratios, paper, margin, outer, inner, seed, confidence=0.95):
    """The percentile interval written out: each outer replicate draws the seeds (seed + 1), and its power is
    the independent loop over ``inner`` replicates of the same draws (seed + 2)."""
    r = np.asarray(ratios, dtype=float)
    m = len(r)
    raw = np.random.PCG64(seed + 1).random_raw(outer * m) % np.uint64(m)
    powers = [
        _independent_power(r[row], paper, margin, m, inner, seed + 2) for row in raw.astype(np.intp).reshape(outer, m)
    ]
    return tuple(np.quantile(powers, [(1 - confidence) / 2, (1 + confidence) / 2]))


def test_power_interval_equals_an_independent_outer_bootstrap():
    got = power_interval(SKEWED, 0.35, 0.30, outer=40, inner=100)
    assert got == _independent_interval(SKEWED, 0.35, 0.30, 40, 100, BOOTSTRAP_SEED)


def test_power_interval_by_value_and_around_the_power():
    low, high = power_interval(SKEWED, 0.35, 0.30)
    assert (low, high) == PINNED["interval"]
    assert 0.0 <= low <= bootstrap_power(SKEWED, 0.35, 0.30) <= high <= 1.0
    assert (OUTER_RESAMPLES, INNER_RESAMPLES, RESAMPLES) == (200, 1000, 4000)  # the counts the claims file states


def test_seeds_for_power_is_where_the_power_stays_above_the_target():
    """Against a scan of every n: the fewest n from which on the power reaches the target up to the maximum."""
    r = SKEWED * np.exp(0.8 * (np.log(SKEWED) - np.median(np.log(SKEWED))))  # wider: the target lies past 32 seeds
    scan = {n: bootstrap_power(r, 0.35, 0.30, n, min_seeds=6) for n in range(6, 97)}
    first = min(n for n in scan if all(scan[m] >= 0.8 for m in scan if m >= n))
    assert seeds_for_power(r, 0.35, 0.30, min_seeds=6, max_seeds=96) == first == PINNED["seeds"]
    assert scan[first - 1] < 0.8
    assert seeds_for_power(r, 0.35, 0.30, min_seeds=6, max_seeds=first - 1) is None  # bounded by the maximum
    assert seeds_for_power(np.full(12, 0.8), 0.35, 0.30, min_seeds=6) == 6  # reached at once


#: The figures of SKEWED (and its widened copy) that the seeded bootstrap gives.
PINNED = {"power": 0.982, "interval": (0.58085, 1.0), "seeds": 35}


def test_an_interval_reaching_one_never_reads_reproduced_on_a_band_stopped_at_one():
    """paper 0.9 at margin 0.3: the band is (0.81, 1) (capped). An interval ending exactly at 1 is not within it
    (inconclusive), one ending a hair below is (reproduced); an uncapped band's upper end stays inclusive
    (paper 0.35: 0.455 exactly is reproduced). The bootstrap's rule agrees on the same edge."""
    from nlhinf.analysis import statistics as st

    assert st.ratio_band(0.9, 0.3) == (0.81, 1.0)
    assert st.equivalence_verdict(0.85, 1.0, 0.9, 0.3, n=16, min_seeds=6) == "inconclusive"
    assert st.equivalence_verdict(0.85, 1.0 - 1e-12, 0.9, 0.3, n=16, min_seeds=6) == "reproduced"
    assert st.equivalence_verdict(0.3, 0.455, 0.35, 0.3, n=16, min_seeds=6) == "reproduced"
    n = 6
    at_one = np.log(np.array([[0.85, 0.9, 0.9, 0.9, 0.9, 1.0]]))
    below = np.log(np.array([[0.85, 0.9, 0.9, 0.9, 0.9, 0.999]]))
    assert not st._rule_holds(at_one, n, (0.81, 1.0), 0.95)[0] and st._rule_holds(below, n, (0.81, 1.0), 0.95)[0]


@pytest.mark.parametrize("n, expected", [(0, None), (1, (1, 0.0)), (2, (1, 0.5))])
def test_order_statistic_rank_takes_one_value_as_no_interval_and_refuses_none(n, expected):
    """One value has no interval (rank 1, coverage 0, as the docstring states); zero values are refused."""
    if expected is None:
        with pytest.raises(ValueError, match="order_statistic_rank needs n >= 1, got 0"):
            order_statistic_rank(n, 0.95)
        return
    assert order_statistic_rank(n, 0.95) == expected


@pytest.mark.parametrize(
    "level, expected",
    [
        (0.0, None),
        (5e-324, (5, 1 - 2 * 386 / 1024)),  # any positive level: the narrowest interval, ranks 5 and 6 of 10
        (math.nextafter(1.0, 0.0), (1, 1 - 2 / 1024)),  # no rank reaches it: the range, and its coverage
        (1.0, None),
    ],
)
def test_order_statistic_rank_takes_a_level_strictly_between_zero_and_one(level, expected):
    """The level is a probability the interval must reach: 0 and 1 are refused (one asks nothing, the other
    what no finite sample gives); the floats next to them inside are levels."""
    if expected is None:
        with pytest.raises(ValueError, match="level must lie in"):
            order_statistic_rank(10, level)
        return
    k, coverage = order_statistic_rank(10, level)
    assert k == expected[0] and coverage == pytest.approx(expected[1], abs=1e-12)


@pytest.mark.parametrize("n, note", [(1, ""), (2, ", 50%"), (3, ", 75%")])
def test_the_interval_note_states_the_coverage_from_two_values_on(n, note):
    """Two values already have an interval (their range, covering the median half the time), so a table of
    two seeds says its coverage; one value has no interval and no note."""
    from nlhinf.analysis.statistics import interval_note

    assert interval_note(n, 0.95) == note


@pytest.mark.parametrize(
    "low, high, distance, side",
    [
        # an interval that ends at the band's lower end 0.25 touches it: past the lower end by 0.25 - 0.125
        (0.125, float(np.nextafter(0.25, 0.0)), 0.25 - float(np.nextafter(0.25, 0.0)), "below"),
        (0.125, 0.25, 0.125, "past the lower end"),
        (0.125, float(np.nextafter(0.25, 1.0)), 0.125, "past the lower end"),
        # one that starts at the upper end 0.5 touches it too: past the upper end by 0.75 - 0.5
        (float(np.nextafter(0.5, 1.0)), 0.75, float(np.nextafter(0.5, 1.0)) - 0.5, "above"),
        (0.5, 0.75, 0.25, "past the upper end"),
        (float(np.nextafter(0.5, 0.0)), 0.75, 0.25, "past the upper end"),
    ],
)
def test_an_interval_that_ends_on_an_edge_of_the_band_touches_it(low, high, distance, side):
    """*Below* and *above* are for an interval wholly outside the band (0.25, 0.5): one whose end lies on an
    edge touches the band and is past that end by how far its other end reaches (the claims table's distance
    column); one float further out it lies outside, at a distance of that float."""
    assert band_distance(low, high, (0.25, 0.5)) == (distance, side)


UP_HALF, DOWN_HALF = float(np.nextafter(0.5, 1.0)), float(np.nextafter(0.5, 0.0))
UP_QUARTER, DOWN_QUARTER = float(np.nextafter(0.25, 1.0)), float(np.nextafter(0.25, 0.0))


@pytest.mark.parametrize(
    "low, high, distance, side",
    [
        (0.375, DOWN_HALF, 0.5 - DOWN_HALF, "inside"),
        (0.375, 0.5, 0.0, "inside"),  # the upper end on the band's edge: inside, at no distance from it
        (0.375, UP_HALF, UP_HALF - 0.5, "past the upper end"),
        (UP_QUARTER, 0.375, UP_QUARTER - 0.25, "inside"),
        (0.25, 0.375, 0.0, "inside"),  # the lower end on the band's edge
        (DOWN_QUARTER, 0.375, 0.25 - DOWN_QUARTER, "past the lower end"),
    ],
)
def test_an_interval_whose_end_is_an_edge_of_the_band_lies_inside_it(low, high, distance, side):
    """The band (0.25, 0.5) is closed, as the rule's *reproduced* is: an interval ending on an edge lies inside
    it, at distance 0; one float further out it is past that end by that float."""
    assert band_distance(low, high, (0.25, 0.5)) == (distance, side)


@pytest.mark.parametrize("low", [float(np.nextafter(0.25, 0.0)), 0.25, float(np.nextafter(0.25, 1.0))])
def test_bootstrap_power_counts_an_interval_that_starts_on_the_bands_lower_end_as_reproduced(low):
    """The vectorised rule holds the band's lower end as the rule does (``a <= low``): ratios 0.25 and 0.5 with
    the paper 0.5 at margin 1 (band 0.25 .. 1, its ends exact) move to themselves, so each replicate's interval
    starts on 0.25 or at 0.5 and every one is *reproduced*: power 1, as the loop through equivalence_verdict
    counts it; one float below 0.25 the replicates that start there are not."""
    ratios = np.array([low] * 3 + [0.5] * 4)
    assert ratio_band(0.5, 1.0) == (0.25, 1.0)
    got = bootstrap_power(ratios, 0.5, 1.0, resamples=400)
    assert got == _independent_power(ratios, 0.5, 1.0, 7, 400, BOOTSTRAP_SEED)
    assert (got == 1.0) == (low >= 0.25)


@pytest.mark.parametrize("low", [-5e-324, 0.0, 5e-324])
def test_the_power_leaves_out_ratios_that_are_not_positive(low):
    """The power is computed on the logs of the finite positive ratios: a ratio of 0 (or below) has no log and
    is left out like a NaN, so with one other ratio there is too little to say (NaN); the least positive float
    is a ratio (two values: a power, the loop through the rule's)."""
    got = bootstrap_power(np.array([low, 0.5]), 0.5, 0.3, resamples=50)
    if low <= 0:
        assert np.isnan(got)
        return
    assert np.isfinite(got) and got == _independent_power([low, 0.5], 0.5, 0.3, 2, 50, BOOTSTRAP_SEED)


@pytest.mark.parametrize("n", [5, 6, 7])
def test_bootstrap_power_at_min_seeds_is_the_rules_power_and_below_it_zero(n):
    """min_seeds = 6: a sample of 6 seeds is judged by the rule (power as the loop through it counts), one of 5
    is *too few seeds*, never *reproduced* (power 0)."""
    got = bootstrap_power(SKEWED, 0.35, 0.30, n, resamples=400, min_seeds=6)
    assert got == (0.0 if n < 6 else _independent_power(SKEWED, 0.35, 0.30, n, 400, BOOTSTRAP_SEED, min_seeds=6))
    assert n < 6 or got > 0.0


@pytest.mark.parametrize("m", [1, 2, 3])
def test_power_interval_from_two_ratios_on(m):
    """The power's interval needs two ratios (one has no spread to resample): NaN for one, the outer
    bootstrap's interval from two on."""
    got = power_interval(SKEWED[:m], 0.35, 0.30, outer=20, inner=50)
    if m == 1:
        assert np.isnan(got).all()
        return
    assert got == _independent_interval(SKEWED[:m], 0.35, 0.30, 20, 50, BOOTSTRAP_SEED)


@pytest.mark.parametrize("m", [5, 6, 7])
def test_power_interval_at_min_seeds_is_computed_and_below_it_zero(m):
    """min_seeds = 6: six observed seeds have a power interval; five are *too few seeds*, whose power is 0
    at every replicate: (0, 0)."""
    got = power_interval(SKEWED[:m], 0.35, 0.30, min_seeds=6, outer=20, inner=50)
    assert got == ((0.0, 0.0) if m < 6 else _independent_interval(SKEWED[:m], 0.35, 0.30, 20, 50, BOOTSTRAP_SEED))
    assert m < 6 or got[1] > 0.0


def test_seeds_for_power_counts_a_power_of_exactly_the_target_as_reaching_it():
    """The power must reach the target (at or above): with the target set to the power at the end of the run
    of equal ranks that holds the answer for 0.8 (35 seeds for the widened sample), that end reaches it
    and the answer stands; one float above that power it does not, and the answer moves past that run."""
    r = SKEWED * np.exp(0.8 * (np.log(SKEWED) - np.median(np.log(SKEWED))))
    first = seeds_for_power(r, 0.35, 0.30, min_seeds=6, max_seeds=96)
    k = order_statistic_rank(first)[0]
    end = max(n for n in range(first, 97) if order_statistic_rank(n)[0] == k)
    exact = bootstrap_power(r, 0.35, 0.30, end, min_seeds=6)
    assert exact >= 0.8
    assert seeds_for_power(r, 0.35, 0.30, exact, min_seeds=6, max_seeds=96) == first
    assert seeds_for_power(r, 0.35, 0.30, math.nextafter(exact, 0.0), min_seeds=6, max_seeds=96) == first
    assert seeds_for_power(r, 0.35, 0.30, math.nextafter(exact, 1.0), min_seeds=6, max_seeds=96) > end
