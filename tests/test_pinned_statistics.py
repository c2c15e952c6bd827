"""Every statistic a user reads, pinned by value on inputs built by hand (issue: verdicts a statistician would sign).

Each test computes its expected figure from first principles in the test and
names the plausible one-line bug it would catch; ``benchmarks/mutation.py``
carries those bugs so that they stay caught.
"""

import types

import numpy as np
import pytest

from nlhinf.analysis.compare import Comparison, median_ci
from nlhinf.analysis.report import cvar, evaluate_claim, paired_ratio, sensitivity, win_rate_table, win_rates
from nlhinf.analysis.robustness import ProfileResult, tolerance
from nlhinf.design.stability import Prediction
from nlhinf.io.regression import compare_to_baseline
from nlhinf.io.scenario_files import load_scenario
from nlhinf.loop.metrics import peak_integral_error
from nlhinf.sweep.journal import RunResult

from .test_report import _claim, _hand_sweep

NO_PREDICTION = Prediction({}, {}, {}, {}, {}, {}, {}, {}, 1000.0, {})


def _comparison(peaks: dict[str, list[list[float]]]) -> Comparison:
    """``two_link`` runs whose peak errors per (seed, joint) are given by controller (NaN: diverged)."""
    sc = load_scenario("two_link")
    runs = {}
    n = len(next(iter(peaks.values())))
    for c, rows in peaks.items():
        for s, row in enumerate(rows):
            status = "diverged" if np.isnan(row).any() else "ok"
            runs[(c, s)] = RunResult(sc.name, c, s, status, metrics={"peak_error": dict(zip(sc.robot.joints, row))})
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
            r.metrics["peak_error"]["elbow"] = 0.5 * (r.metrics["peak_error"]["shoulder"] + 0.1)
    v = evaluate_claim(_claim(scenario="two_link", kind="all_joints_below_one", den="nlpd", paper=1.0), sweep)
    assert v.verdict == "not reproduced" and "interval below one at 1 of 2 joints" in v.figure
    for r in sweep.rows:  # every elbow ratio 0.5: both intervals below one
        if r.controller == "nlpid":
            r.metrics["peak_error"]["elbow"] = 0.25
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
        median={k: [0.01, 0.01] for k in key},
        ci_low={k: [0.01, 0.01] for k in key},
        ci_high={k: [0.01, 0.01] for k in key},
        failures={k: (fails[k[1]], 8, 0.0, 1.0) for k in key},
        predicted={},
    )
    assert tolerance(result, sc, "velocity_cutoff", "pid") == "50 (at 10: 8/8 fail)"
