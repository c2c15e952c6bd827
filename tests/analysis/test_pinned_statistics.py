"""Every statistic a user reads, pinned by value on inputs built by hand (issue: verdicts a statistician would sign).

Each test computes its expected figure from first principles in the test and
names the plausible one-line bug it would catch; ``benchmarks/tools/mutation.py``
carries those bugs so that they stay caught.
"""

import functools
import math
import types
from pathlib import Path

import numpy as np
import pytest

from nlhinf.analysis.compare import Comparison, median_ci
from nlhinf.analysis.report import cvar, evaluate_claim, paired_ratio, sensitivity, win_rate_table, win_rates
from nlhinf.analysis.robustness import ProfileCell, ProfileResult, tolerance
from nlhinf.app.regression import compare_to_baseline
from nlhinf.app.scenario_files import load_scenario
from nlhinf.design.stability import Prediction
from nlhinf.loop.metrics import RunMetrics, peak_integral_error
from nlhinf.sweep.journal import RunResult

from .test_report import _claim, _hand_sweep

NO_PREDICTION = Prediction({}, 1000.0)


def _comparison(peaks: dict[str, list[list[float]]]) -> Comparison:
    """``two_link`` runs whose peak errors per (seed, joint) are given by controller (NaN: diverged)."""
    sc = load_scenario("two_link")
    runs = {}
    n = len(next(iter(peaks.values())))
    for c, rows in peaks.items():
        for s, row in enumerate(rows):
            status = "diverged" if np.isnan(row).any() else "ok"
            runs[(c, s)] = RunResult(
                sc.name, c, s, status, metrics=RunMetrics({"peak_error": dict(zip(sc.robot.joints, row))})
            )
    return Comparison(sc, tuple(range(n)), runs, NO_PREDICTION)


def test_peak_integral_error_is_the_peak_of_the_signed_running_integral():
    """Bug caught: the integral of |e| (an alternating error winds up nothing)."""
    e = np.array([[1.0, 0.5], [-1.0, 0.5], [1.0, 0.5], [-1.0, -2.0]])
    tape = types.SimpleNamespace(e=e, control_rate=1000.0, t=np.arange(4) / 1000.0)
    # running sums: joint 0: 1, 0, 1, 0 -> 1; joint 1: 0.5, 1, 1.5, -0.5 -> 1.5; times Ts = 1 ms
    np.testing.assert_allclose(peak_integral_error(tape), [1e-3, 1.5e-3], rtol=0, atol=1e-18)


def test_all_joint_ratio_divides_the_largest_peak_over_the_joints_seed_by_seed():
    """Bug caught: the 'all joints' peak reduced over seeds instead of joints."""
    sweep = _hand_sweep([0.2, 0.4, 0.6])  # NL PD 1.0 / 0.5, NL PID r / r/2 at shoulder / elbow
    np.testing.assert_array_equal(paired_ratio(sweep, "two_link", "nlpid", "nlpd"), [0.2, 0.4, 0.6])
    np.testing.assert_array_equal(paired_ratio(sweep, "two_link", "nlpid", "nlpd", "elbow"), [0.2, 0.4, 0.6])


def test_median_ci_leaves_diverged_runs_out_of_the_median():
    """Bug caught: NaNs of diverged runs taken into the median."""
    m, lo, hi, k = median_ci(np.array([0.1, 0.2, np.nan, 0.9, np.nan]))
    assert (m, k) == (0.2, 3)
    assert 0.1 <= lo <= m <= hi <= 0.9


def test_cvar_averages_the_ceiling_of_level_times_n_worst_values():
    """Bug caught: a tail of floor(level n) seeds (one seed of 15 at 10 % instead of two)."""
    v = np.arange(1.0, 16.0)  # 15 values: ceil(1.5) = 2 worst are 15 and 14
    assert cvar(v, 0.10) == 14.5
    assert cvar(np.array([3.0, np.nan, 1.0]), 0.10) == 3.0  # at least one value, NaNs left out


def test_win_rates_count_the_row_controllers_wins_over_the_column():
    """Bug caught: the win-rate table with the pair swapped."""
    comp = _comparison(
        {
            "pid": [[1.0, 1.0]] * 5,
            "nlpid": [[0.5, 0.5], [0.5, 0.5], [0.5, 0.5], [2.0, 2.0], [np.nan, np.nan]],
        }
    )
    # seeds 0-2: NL PID lower; seed 3: PID lower; seed 4: NL PID diverged, PID finished (a PID win)
    assert win_rates(comp, "nlpid", "pid") == (3, 5)
    assert win_rates(comp, "pid", "nlpid") == (2, 5)
    rows = {line.split("|")[1].strip(): line for line in win_rate_table(comp).splitlines()[2:]}
    assert rows["NL PID"].split("|")[2].strip().startswith("3/5")
    assert rows["linear PID"].split("|")[3].strip().startswith("2/5")


def test_sensitivity_ranks_parameters_by_the_size_of_rho_not_its_sign():
    """Bug caught: ranking by signed rho (a perfect negative correlation ranked last)."""
    sc = load_scenario("two_link")
    seeds = range(12)
    p0 = sc.uncertainty.parameters[0]
    # the peak falls exactly as the first parameter's factor rises: rho = -1 for it
    peaks = [[2.0 - sc.factors(s)[p0], 0.1] for s in seeds]
    ranked = sensitivity(_comparison({"nlpid": peaks}), "nlpid")
    assert ranked[0][0] == p0 and ranked[0][1] == pytest.approx(-1.0, abs=1e-12)
    assert all(abs(r[1]) <= 1.0 for r in ranked[1:])


def test_every_joint_claim_counts_intervals_below_one_not_medians():
    """Bug caught: 'every joint < 1' counting medians below one."""
    ratios = [0.5 + 0.02 * i for i in range(32)]  # shoulder: 0.5 .. 1.12, median 0.81, interval 0.68-0.94
    sweep = _hand_sweep(ratios)
    for r in sweep.rows:  # the elbow: ratios 0.6 .. 1.22, median 0.91 below one, interval 0.78-1.04 reaching it
        if r.controller == "nlpid":
            r.metrics.values["peak_error"]["elbow"] = 0.5 * (r.metrics.values["peak_error"]["shoulder"] + 0.1)
    v = evaluate_claim(_claim(scenario="two_link", kind="all_joints_below_one", den="nlpd", paper=1.0), sweep)
    assert v.verdict == "not reproduced" and "interval below one at 1 of 2 joints" in v.figure
    for r in sweep.rows:  # every elbow ratio 0.5: both intervals below one
        if r.controller == "nlpid":
            r.metrics.values["peak_error"]["elbow"] = 0.25
    v = evaluate_claim(_claim(scenario="two_link", kind="all_joints_below_one", den="nlpd", paper=1.0), sweep)
    assert v.verdict == "reproduced" and "at 2 of 2 joints" in v.figure


def _baseline(value: float) -> dict:
    return {
        "tolerance": 0.03,
        "scenarios": {"s": {"ratios": {"nlpid/pid": {"waist": value}}, "diverged": {"pid": 0}}},
    }


@pytest.mark.parametrize(
    "base, current, regressions",
    [
        (10.0, 10.2, 0),  # 2 % of a large ratio: within 3 % (an absolute 0.03 would flag it)
        (10.0, 10.4, 1),  # 4 %
        (0.5, 0.52, 1),  # 4 % of a small ratio (an absolute 0.03 would pass it)
        (0.5, 0.51, 0),  # 2 %
    ],
)
def test_regression_tolerance_is_relative_to_the_baseline(base, current, regressions):
    """Bug caught: the tolerance taken as an absolute 0.03 instead of 3 %."""
    assert len(compare_to_baseline(_baseline(current), _baseline(base))) == regressions


def test_velocity_cutoff_walk_starts_at_the_mildest_filter():
    """Bug caught: the walk of velocity_cutoff from the largest departure (the lowest cut-off)."""
    sc = load_scenario("two_link")
    levels = (0.0, 10.0, 50.0, 200.0)  # 0: no filter (plain); lower cut-offs depart further
    fails = {0.0: 0, 10.0: 8, 50.0: 0, 200.0: 0}
    key = [("velocity_cutoff", lv, "pid") for lv in levels]
    result = ProfileResult(
        scenario=sc.name,
        joints=sc.robot.joints,
        seeds=tuple(range(8)),
        levels={"velocity_cutoff": levels},
        cells={k: ProfileCell([0.01, 0.01], (fails[k[1]], 8, 0.0, 1.0), [0.01, 0.01], [0.01, 0.01]) for k in key},
    )
    assert tolerance(result, sc, "velocity_cutoff", "pid") == "50 (at 10: 8/8 fail)"


# ----------------------------------------------------------------------------------------------------------
# The verdict table's power, seeds and distance columns (issue 30): written out again here, from the committed
# bench data as JSON, and held against the function's output and the README's rendered table.

ROOT = Path(__file__).resolve().parent.parent.parent


def _own_k(n: int, level: float = 0.95) -> int:
    """The largest rank k with 1 - 2 P(B <= k-1) >= level, B ~ Binomial(n, 1/2), in integers."""
    k = 1
    while 2 * sum(math.comb(n, i) for i in range(k + 1)) <= (1 - level) * 2**n:
        k += 1
    return k


def _own_band(paper: float, margin: float) -> tuple[float, float]:
    f = min(1 + margin, 1 / paper) if paper < 1 else 1 + margin
    return round(paper / f, 12), round(paper * f, 12)


def _own_ratios(data: dict, claim) -> np.ndarray:
    """num / den of the peak (the largest over the joints for "all") seed by seed, from the JSON's runs."""
    runs = {(c, s): (status, peaks) for c, s, status, peaks in data["sweep"][claim.scenario]["runs"]}

    def peak(c, s):
        status, peaks = runs.get((c, s), ("absent", {}))
        if status != "ok":
            return np.nan
        return max(peaks.values()) if claim.joint == "all" else peaks[claim.joint]

    seeds = data["sweep"][claim.scenario]["seeds"]
    return np.array([peak(claim.num, s) / peak(claim.den, s) for s in seeds])


def _own_power(logs: np.ndarray, paper: float, band: tuple[float, float], n: int, replicates: int, seed: int):
    """Share of ``replicates`` samples of ``n`` (PCG64's raw stream modulo the size) of the logs moved to the
    paper whose order statistics k and n-k+1 lie in the band; ``logs`` may hold several samples (rows)."""
    x = logs - np.median(logs, axis=-1, keepdims=True) + math.log(paper)
    m, k = x.shape[-1], _own_k(n)
    idx = (np.random.PCG64(seed).random_raw(replicates * n) % np.uint64(m)).astype(np.intp).reshape(replicates, n)
    part = np.partition(x[..., idx], (k - 1, n - k), axis=-1)
    ok = (band[0] <= np.exp(part[..., k - 1])) & (np.exp(part[..., n - k]) <= band[1])
    return ok.mean(axis=-1)


def _own_columns(data: dict, claim, rule) -> tuple[str, str, str] | None:
    r = _own_ratios(data, claim)
    r = r[np.isfinite(r)]
    if len(r) < 2:
        return None
    logs, n = np.log(r), len(r)
    band = _own_band(claim.paper, rule.margin if claim.margin is None else claim.margin)
    s, k = np.sort(r), _own_k(n)
    low, high = s[k - 1], s[n - k]
    far = high < band[0] or low > band[1]
    if far:
        power = "far from the paper"
    else:
        p = float(_own_power(logs, claim.paper, band, n, 4000, 2005))
        outer = (np.random.PCG64(2006).random_raw(200 * n) % np.uint64(n)).astype(np.intp).reshape(200, n)
        lo, hi = np.quantile(_own_power(logs[outer], claim.paper, band, n, 1000, 2007), [0.025, 0.975])
        power = f"{p:.0%} ({lo:.0%}–{hi:.0%})"
    at_max = float(_own_power(logs, claim.paper, band, rule.max_seeds, 4000, 2005))
    if at_max < rule.power_target:
        seeds = f"> {rule.max_seeds}: the band is too narrow for the spread"
    elif far:
        seeds = "–"
    else:  # the first n from which on the power holds the target: checked on the 24 seed counts after it
        pw = functools.cache(lambda m: float(_own_power(logs, claim.paper, band, m, 4000, 2005)))
        first = next(m for m in range(6, rule.max_seeds) if all(pw(j) >= rule.power_target for j in range(m, m + 24)))
        seeds = str(first)
    if far:
        d, side = (band[0] - high, "below") if high < band[0] else (low - band[1], "above")
    elif band[0] <= low and high <= band[1]:
        d, side = min(low - band[0], band[1] - high), "inside"
    else:
        d, side = max((high - band[1], "past the upper end"), (band[0] - low, "past the lower end"))
    return power, seeds, f"{d:.2g} {side}"


def test_the_verdict_tables_new_columns_equal_an_independent_implementation_on_the_committed_data():
    """Bug caught: any change of the power's draws, its recentring, the rule it applies, the outer
    resampling, the seed search or the distance; and a README rendered from other data."""
    import json

    from nlhinf.analysis.report import load_claims, load_rule
    from nlhinf.app.docs import VERDICTS, verdicts_from_data

    data, rule = json.loads(VERDICTS.read_text()), load_rule()
    readme = {
        row.split(" | ")[0][2:]: row[2:-2].split(" | ")
        for row in (ROOT / "README.md").read_text().splitlines()
        if row.startswith("| ") and " | **" in row
    }
    computed = {row[2:-2].split(" | ")[0]: row[2:-2].split(" | ") for row in verdicts_from_data(data).splitlines()}
    checked = 0
    for claim in load_claims():
        if claim.kind != "ratio" or claim.scenario not in data["sweep"]:
            continue
        own = _own_columns(data, claim, rule)
        if own is None:  # the computed design: every RNL PID run diverged
            continue
        row = readme[f"{claim.claim} ({claim.section})"]
        assert tuple(row[4:7]) == own, claim.claim
        assert tuple(computed[f"{claim.claim} ({claim.section})"][4:7]) == own, claim.claim
        checked += 1
    assert checked == 6


def _exact_power(logs: np.ndarray, paper: float, band: tuple[float, float], n: int) -> float:
    """The bootstrap's limit, with no resampling: a resample's interval ``[x_(k), x_(n-k+1)]`` lies in the band
    exactly when fewer than k of its n draws fall below the band and fewer than k above it, so P(*reproduced*)
    is a trinomial sum over (below, inside, above) with the shares of the moved log-ratios (found by an
    independent review, 2026-12-25). At a band stopped at one the upper end is strict (a ratio of one is
    above it)."""
    x = np.exp(logs - np.median(logs) + math.log(paper))
    below = float(np.mean(x < band[0]))
    above = float(np.mean(x >= band[1] if band[1] == 1.0 else x > band[1]))
    inside, k = 1.0 - below - above, _own_k(n)
    return sum(
        math.comb(n, i) * math.comb(n - i, j) * below**i * above**j * inside ** (n - i - j)
        for i in range(k)
        for j in range(k)
        if i + j <= n
    )


def test_each_rows_bootstrap_power_is_within_its_monte_carlo_error_of_the_exact_trinomial_sum():
    """The power column's draws against the exact probability they estimate, on every ratio row of the
    committed data that is not far from the paper: within 4 standard errors of the mean of 4000 Bernoulli
    draws (sqrt(p (1 - p) / 4000) <= 0.0079), so a bias of the draws (a modulo gone wrong, a recentring on
    the ratios instead of their logs) shows though the bootstrap's own noise cannot fail it."""
    import json

    from nlhinf.analysis.report import load_claims, load_rule
    from nlhinf.analysis.statistics import RESAMPLES, bootstrap_power, ratio_band
    from nlhinf.app.docs import VERDICTS

    data, rule = json.loads(VERDICTS.read_text()), load_rule()
    checked = 0
    for claim in load_claims():
        if claim.kind != "ratio" or claim.scenario not in data["sweep"]:
            continue
        r = _own_ratios(data, claim)
        r = r[np.isfinite(r)]
        if len(r) < 2:
            continue
        margin = rule.margin if claim.margin is None else claim.margin
        exact = _exact_power(np.log(r), claim.paper, ratio_band(claim.paper, margin), len(r))
        got = bootstrap_power(r, claim.paper, margin, min_seeds=rule.min_seeds)
        assert abs(got - exact) <= 4 * math.sqrt(exact * (1 - exact) / RESAMPLES) + 1e-12, (claim.claim, got, exact)
        checked += 1
    assert checked >= 6


def test_the_exact_trinomial_sum_is_one_inside_a_wide_band_and_zero_outside():
    logs = np.log(np.array([0.9, 1.0, 1.1, 1.2, 0.8, 1.05, 0.95]))
    assert _exact_power(logs, 2.0, (0.5, 8.0), 7) == 1.0  # every moved ratio inside
    assert _exact_power(logs, 2.0, (5.0, 8.0), 7) == 0.0  # every moved ratio below
