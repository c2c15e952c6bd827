"""nlhinf.analysis.statistics: the order-statistic interval against textbook values, the rule, the power."""

import math

import numpy as np
import pytest

from nlhinf.analysis.statistics import (
    equivalence_verdict,
    false_pass_rate,
    log_spread,
    median_interval,
    order_statistic_rank,
    power,
    reproduce_probability,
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


@pytest.mark.parametrize(
    "low, high, n, verdict",
    [
        (0.30, 0.44, 32, "reproduced"),  # inside 0.35 +- 0.10
        (0.25, 0.45, 32, "reproduced"),  # the band's ends are inside
        (0.10, 0.24, 32, "larger improvement"),
        (0.46, 0.90, 32, "smaller improvement"),
        (0.46, 1.20, 32, "not reproduced"),  # reaches no improvement at all
        (0.227, 0.504, 32, "inconclusive"),  # the old rule's 'reproduced' of 4 seeds: it overlaps, no more
        (0.30, 0.40, 5, "too few seeds"),
        (np.nan, np.nan, 32, "too few seeds"),
    ],
)
def test_equivalence_rule_by_hand(low, high, n, verdict):
    assert equivalence_verdict(low, high, 0.35, 0.10, n=n, min_seeds=6) == verdict


UP, DOWN = (lambda x: float(np.nextafter(x, 2.0))), (lambda x: float(np.nextafter(x, -1.0)))


@pytest.mark.parametrize(
    "low, high, n, min_seeds, verdict",
    [
        (DOWN(0.25), 0.40, 32, 6, "inconclusive"),  # one ulp below the band's lower end
        (0.30, UP(0.45), 32, 6, "inconclusive"),  # one ulp above its upper end
        (0.10, 0.25, 32, 6, "inconclusive"),  # touching the band from below is not wholly below it
        (0.10, DOWN(0.25), 32, 6, "larger improvement"),
        (0.45, 0.90, 32, 6, "inconclusive"),  # touching it from above
        (UP(0.45), 0.90, 32, 6, "smaller improvement"),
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
    (paper 0.35 +- 0.10: 0.25 and 0.45), an interval reaching 1.0 shows no improvement, min_seeds is a minimum."""
    assert equivalence_verdict(low, high, 0.35, 0.10, n=n, min_seeds=min_seeds) == verdict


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


def test_log_spread_is_the_sample_sd_of_the_log_ratios():
    r = np.array([0.5, 1.0, 2.0, np.nan, -1.0])
    assert log_spread(r) == pytest.approx(math.log(2.0), abs=1e-15)  # logs -l, 0, l: sd = l
    assert np.isnan(log_spread(np.array([0.4])))


def _simulated(n, sigma, m, paper, margin, draws=20000, seed=11):
    """The rule applied to simulated sweeps: vectorised, and checked row by row on the first 200 draws."""
    rng = np.random.default_rng(seed)
    x = np.sort(np.exp(rng.normal(math.log(m), sigma, (draws, n))), axis=1)
    k, _ = order_statistic_rank(n)
    a, b = round(paper - margin, 12), round(paper + margin, 12)
    hit = (x[:, k - 1] >= a) & (x[:, n - k] <= b)
    for row, h in zip(x[:200], hit[:200]):
        mi = median_interval(row)
        assert (equivalence_verdict(mi.low, mi.high, paper, margin, n=mi.n) == "reproduced") == h
    return hit.mean()


@pytest.mark.parametrize("n, sigma, m", [(8, 0.15, 0.35), (32, 0.3, 0.35), (32, 0.3, 0.42), (17, 0.2, 0.30)])
def test_exact_reproduce_probability_equals_a_simulation_of_the_rule(n, sigma, m):
    exact = reproduce_probability(n, sigma, m, 0.35, 0.10)
    sim = _simulated(n, sigma, m, 0.35, 0.10)
    se = math.sqrt(max(exact * (1 - exact), 1e-4) / 20000)
    assert abs(exact - sim) < 4 * se, (exact, sim)


def test_false_pass_rate_is_bounded_by_the_interval_level():
    """At the band's end with a tiny spread, half the seeds lie beyond it: P = P(B <= k-1) = (1 - coverage)/2."""
    for n in (8, 16, 32, 64):
        k, cov = order_statistic_rank(n)
        assert false_pass_rate(n, 1e-6, 0.35, 0.10) == pytest.approx((1 - cov) / 2, abs=1e-9)
        assert (1 - cov) / 2 <= 0.025


def test_power_grows_to_one_with_seeds_and_falls_with_spread():
    assert power(64, 0.05, 0.35, 0.10) > 0.999
    assert power(32, 0.6, 0.35, 0.10) < power(32, 0.3, 0.35, 0.10) < power(32, 0.15, 0.35, 0.10)
    n = seeds_for_power(0.3, 0.35, 0.10)
    assert n is not None and power(n, 0.3, 0.35, 0.10) >= 0.8
    assert all(power(m, 0.3, 0.35, 0.10) < 0.8 for m in range(2, n))
