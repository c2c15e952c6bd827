"""nlhinf.analysis.report: the verdict and ablation tables are computed from the sweep, by value."""

import dataclasses
import math

import numpy as np
import pytest

from nlhinf.analysis.report import (
    Claim,
    ablation_groups,
    ablation_table,
    bench_report,
    evaluate_claim,
    load_claims,
    paired_ratio,
)
from nlhinf.app.scenario_files import available_scenarios, load_scenario
from nlhinf.control.controllers import BUILTIN, CONTROLLERS
from nlhinf.loop.metrics import RunMetrics
from nlhinf.sweep.bench import run_sweep

from .test_compare import results


@pytest.fixture(scope="module")
def sweep():
    # 20 ms of the printed design and of ablation (a): long enough for (a) to diverge on every seed
    base = load_scenario("two_link_paper").replace(timing=dict(duration=0.02))
    derived = load_scenario("two_link_paper_bounds").replace(timing=dict(duration=0.02))
    return run_sweep([base, derived], lambda sc: (0, 1, 2), workers=1)


def test_a_derived_scenario_runs_only_what_it_changes_and_borrows_the_rest(sweep):
    ran = {(r.scenario, r.controller) for r in sweep.rows}
    assert {c for s, c in ran if s == "two_link_paper_bounds"} == {"rnlpid"}
    assert {c for s, c in ran if s == "two_link_paper"} == set(BUILTIN)

    # the derived scenario's RNL PID / NL PID ratio takes the base's NL PID run of the same seed
    def peak(scenario, controller, seed):
        row = next(x for x in sweep.rows if (x.scenario, x.controller, x.seed) == (scenario, controller, seed))
        return row.metrics.values["peak_error"]["shoulder"]

    r = paired_ratio(sweep, "two_link_paper", "rnlpid", "nlpid", "shoulder")
    np.testing.assert_array_equal(
        r, [peak("two_link_paper", "rnlpid", s) / peak("two_link_paper", "nlpid", s) for s in (0, 1, 2)]
    )
    # every ablation run diverged, so its ratios are undefined rather than borrowed
    assert np.isnan(paired_ratio(sweep, "two_link_paper_bounds", "rnlpid", "nlpid")).all()


def test_ablation_table_counts_outcomes_and_predictions_per_row(sweep):
    assert ablation_groups(sweep) == {"two_link_paper": ["two_link_paper", "two_link_paper_bounds"]}
    table = ablation_table(sweep, ablation_groups(sweep)["two_link_paper"])
    rows = {line.split("|")[1].strip(): line for line in table.splitlines()[2:]}
    assert (
        "| 0 of 3 |" in rows["`two_link_paper`"] and "| 3 of 3 | 3 diverges | yes |" in rows["`two_link_paper_bounds`"]
    )
    # a row that changes only the robust term does not change the NL PID / linear PID ratio
    assert rows["`two_link_paper_bounds`"].count("as the base") == 2


def _claim(**kw):
    base = dict(
        claim="c",
        section="6",
        kind="ratio",
        scenario="two_link_paper",
        paper=0.35,
        expect="reproduced",
        reason="r",
        num="nlpid",
        den="nlpd",
        joint="all",
    )
    return Claim(**{**base, **kw})


def _hand_sweep(ratios, diverged=()):
    """A sweep of ``two_link`` built by hand: NL PD's peak 1.0 at both joints, NL PID's the given ratios."""
    from nlhinf.design.stability import Prediction
    from nlhinf.sweep.bench import Sweep
    from nlhinf.sweep.journal import RunResult

    sc = load_scenario("two_link")
    rows = []
    for s, r in enumerate(ratios):
        for c, peak in (("nlpd", 1.0), ("nlpid", r)):
            status = "diverged" if (c, s) in diverged else "ok"
            rows.append(
                RunResult(
                    sc.name, c, s, status, metrics=RunMetrics({"peak_error": {"shoulder": peak, "elbow": peak / 2}})
                )
            )
    nothing = Prediction({}, 1000.0)
    return Sweep({sc.name: sc}, {sc.name: tuple(range(len(ratios)))}, {sc.name: nothing}, {}, rows=rows)


#: 32 ratios whose order statistics are known: 0.300, 0.305, ..., 0.455 (ranks 10 and 23 at 95 %: 0.345, 0.410)
EVEN = [0.300 + 0.005 * i for i in range(32)]


@pytest.mark.parametrize(
    "ratios, paper, verdict",
    [
        (EVEN, 0.35, "reproduced"),  # interval 0.345-0.410 within 0.269-0.455 (0.35 x/ 1.3)
        (EVEN, 0.40, "reproduced"),  # within 0.308-0.52
        (EVEN, 0.55, "larger improvement"),  # wholly below 0.423-0.715
        (EVEN, 0.20, "smaller improvement"),  # wholly above 0.154-0.26, below one
        ([r * 3 for r in EVEN], 0.20, "not reproduced"),  # above the band and reaching one
        (EVEN, 0.27, "inconclusive"),  # 0.208-0.351 holds only part of the interval
        (EVEN[:5], 0.35, "too few seeds"),
    ],
)
def test_ratio_verdicts_follow_the_equivalence_rule_on_a_hand_built_sweep(ratios, paper, verdict):
    v = evaluate_claim(_claim(scenario="two_link", paper=paper), _hand_sweep(ratios))
    assert v.verdict.split(" (")[0] == verdict and v.seeds == len(ratios)
    if ratios is EVEN:
        assert "0.378 (0.345–0.41)" in v.figure  # median (0.375 + 0.380) / 2 and ranks 10, 23
        assert v.coverage == pytest.approx(1 - 2 * sum(math.comb(32, i) for i in range(10)) / 2**32, abs=1e-12)


@pytest.mark.parametrize(
    "n, k, verdict",
    [(8, 3, "not reproduced"), (8, 4, "not reproduced"), (8, 5, "reproduced"), (7, 3, "not reproduced"),
     (7, 4, "reproduced"), (1, 1, "reproduced"), (1, 0, "not reproduced")],
)  # fmt: skip
def test_a_fails_claim_is_reproduced_when_more_than_half_of_the_runs_fail(n, k, verdict):
    """The fails rule is k > n / 2: half the runs failing (4 of 8) does not reproduce it, 5 of 8 does."""
    claim = _claim(scenario="two_link", kind="fails", controller="nlpid", num="", den="", paper=1.0)
    v = evaluate_claim(claim, _hand_sweep([0.4] * n, diverged={("nlpid", s) for s in range(k)}))
    assert v.verdict == verdict and v.figure == f"{k} of {n} runs fail (`two_link`)" and v.seeds == n


@pytest.mark.parametrize("k, verdict", [(4, "too few seeds"), (5, "not reproduced")])
def test_a_ratio_claim_whose_numerator_diverges_in_more_than_half_of_the_runs_is_not_reproduced(k, verdict):
    """4 of 8 numerator runs diverged leave 4 ratios (too few for the rule); 5 of 8 end the claim there."""
    v = evaluate_claim(_claim(scenario="two_link"), _hand_sweep(EVEN[:8], diverged={("nlpid", s) for s in range(k)}))
    assert v.verdict.split(" (")[0] == verdict
    assert ("diverged in 5 of 8" in v.figure) == (k == 5)


@pytest.mark.parametrize(
    "ratios, below, verdict",
    [
        ([0.5] * 7 + [1.0], 0, "not reproduced"),  # 8 seeds: the interval is their range, reaching 1.0
        ([0.5] * 7 + [float(np.nextafter(1.0, 0.0))], 2, "reproduced"),  # one ulp below 1.0 at both joints
        ([0.5], 0, "not reproduced"),  # one seed makes no interval: no joint shown below one
        ([0.5, 0.5], 2, "reproduced"),
    ],
)
def test_an_all_joints_claim_needs_each_joints_interval_strictly_below_one(ratios, below, verdict):
    claim = _claim(scenario="two_link", kind="all_joints_below_one", num="nlpid", den="nlpd", paper=1.0)
    v = evaluate_claim(claim, _hand_sweep(ratios))
    assert v.verdict == verdict and v.figure.startswith(f"interval below one at {below} of 2 joints")


def test_an_inconclusive_verdict_carries_the_bootstrap_power_its_interval_and_the_seeds_it_needs():
    from nlhinf.analysis.statistics import bootstrap_power, power_interval, seeds_for_power

    v = evaluate_claim(_claim(scenario="two_link", paper=0.27), _hand_sweep(EVEN))
    r = np.array(EVEN)
    assert v.verdict == "inconclusive" and not v.far
    assert v.power == bootstrap_power(r, 0.27, 0.30, min_seeds=6)
    assert (v.power_low, v.power_high) == power_interval(r, 0.27, 0.30, min_seeds=6)
    assert v.seeds_needed == seeds_for_power(r, 0.27, 0.30, 0.8, min_seeds=6, max_seeds=256) and v.reachable
    # 0.345-0.410 against 0.208-0.351: it reaches 0.059 past the band's upper end
    assert v.side == "past the upper end" and v.distance == pytest.approx(0.410 - 0.351, abs=1e-12)


def test_a_far_verdict_gives_no_power_but_its_distance_and_whether_the_claim_can_be_reproduced():
    v = evaluate_claim(_claim(scenario="two_link", paper=0.55), _hand_sweep(EVEN))
    assert v.verdict == "larger improvement" and v.far
    assert np.isnan(v.power) and np.isnan(v.power_low) and v.seeds_needed is None
    assert v.side == "below" and v.distance == pytest.approx(0.55 / 1.3 - 0.410, abs=1e-12)
    assert v.reachable  # the even spread, moved to 0.55, reaches 80 % well within 256 seeds
    wide = [0.55 * 4.0 ** ((i - 15.5) / 15.5) for i in range(32)]  # log-ratios spread +-1.4: the band cannot hold it
    v = evaluate_claim(_claim(scenario="two_link", paper=0.92), _hand_sweep(wide))
    assert v.verdict == "inconclusive" and v.seeds_needed is None and not v.reachable


def test_a_ratio_claim_counts_only_seeds_where_neither_run_diverged():
    v = evaluate_claim(_claim(scenario="two_link"), _hand_sweep(EVEN, diverged={("nlpd", 0), ("nlpid", 31)}))
    assert v.seeds == 30 and "30 seeds" in v.figure


def test_a_claims_own_margin_overrides_the_rule():
    v = evaluate_claim(_claim(scenario="two_link", paper=0.35, margin=0.04), _hand_sweep(EVEN))
    assert v.verdict == "inconclusive"  # 0.337-0.364 does not hold 0.345-0.410


def test_the_shipped_rule_is_the_documented_one():
    from nlhinf.analysis.report import load_rule

    rule = load_rule()
    assert (rule.margin, rule.level, rule.min_seeds, rule.power_target, rule.max_seeds) == (0.30, 0.95, 6, 0.8, 256)


def test_a_diverged_numerator_is_not_reproduced(sweep):
    v = evaluate_claim(_claim(scenario="two_link_paper_bounds", num="rnlpid", den="nlpid", paper=0.4), sweep)
    assert v.verdict == "not reproduced" and "diverged in 3 of 3" in v.figure


def test_every_shipped_claim_names_a_shipped_scenario_controllers_and_joint():
    shipped = set(available_scenarios())
    for c in load_claims():
        assert c.scenario in shipped, c
        sc = load_scenario(c.scenario)
        for name in filter(None, (c.num, c.den, c.controller)):
            assert name in CONTROLLERS, c
        assert c.joint == "all" or c.joint in sc.robot.joints, c
        assert c.kind in ("ratio", "fails", "all_joints_below_one")


def test_the_report_opens_with_the_verdicts_and_the_ablation(sweep, tmp_path):
    text = bench_report(sweep, header="header", out=tmp_path, plots=False)
    sections = [line for line in text.splitlines() if line.startswith("## ")]
    assert sections[:3] == ["## Verdicts on the paper's claims", "## Summary", "## Ablation: `two_link_paper`"]


def test_a_derived_ratio_divides_by_the_base_runs_of_the_same_seed():
    base = load_scenario("two_link_paper").replace(timing=dict(duration=0.02))
    derived = base.replace(
        name="thicker",
        base="two_link_paper",
        base_changes=("bench", "robust"),
        robust=dataclasses.replace(base.robust, epsilon=2e-6),
        bench=dict(controllers=("rnlpid",)),
    )
    sw = run_sweep([base, derived], lambda sc: (0, 1), workers=1)

    def peak(scenario, controller, seed):
        row = next(x for x in sw.rows if (x.scenario, x.controller, x.seed) == (scenario, controller, seed))
        return row.metrics.values["peak_error"]["elbow"]

    r = paired_ratio(sw, "thicker", "rnlpid", "nlpid", "elbow")
    np.testing.assert_array_equal(
        r, [peak("thicker", "rnlpid", s) / peak("two_link_paper", "nlpid", s) for s in (0, 1)]
    )
    assert not np.array_equal(r, paired_ratio(sw, "two_link_paper", "rnlpid", "nlpid", "elbow"))


def test_wilson_intervals_and_cvar_are_the_textbook_values():
    from nlhinf.analysis.report import cvar, wilson_interval

    # Wilson 95 % intervals (Newcombe 1998, table I): 0/10 -> (0, 0.2775), 5/10 -> (0.2366, 0.7634)
    lo, hi = wilson_interval(0, 10)
    assert lo == 0.0 and hi == pytest.approx(0.2775, abs=1e-4)
    assert wilson_interval(5, 10) == pytest.approx((0.2366, 0.7634), abs=1e-4)
    assert np.isnan(wilson_interval(0, 0)[0])
    assert cvar(np.arange(1.0, 11.0)) == 10.0  # the worst 10 % of ten values is the largest
    assert cvar(np.arange(1.0, 21.0)) == 19.5  # of twenty, the mean of the two largest
    assert cvar(np.array([np.nan, 3.0, 1.0])) == 3.0


def test_worst_cases_and_win_rates_count_divergence_as_failure_and_loss(two_link):
    from nlhinf.analysis.compare import Comparison
    from nlhinf.analysis.report import win_rates, worst_case_table

    def run(peaks, diverged=False, sat=0.0):
        return {
            "peak_error": dict(zip(("shoulder", "elbow"), peaks)),
            "diverged": diverged,
            "saturation": {"shoulder": sat, "elbow": 0.0},
        }

    runs = {
        ("pid", 0): run((1.0, 0.5)),
        ("pid", 1): run((2.0, 0.5)),
        ("pid", 2): run((3.0, 0.5)),
        ("nlpid", 0): run((0.5, 0.5)),
        ("nlpid", 1): run((9.0, 9.0), diverged=True),
        ("nlpid", 2): run((4.0, 1.0), sat=0.2),
    }
    comp = Comparison(two_link, (0, 1, 2), results(runs), prediction=None)
    # nlpid beats pid on seed 0 only; pid beats nlpid on seeds 1 (nlpid diverged) and 2
    assert win_rates(comp, "nlpid", "pid") == (1, 3) and win_rates(comp, "pid", "nlpid") == (2, 3)
    table = worst_case_table(comp)
    rows = {line.split("|")[1].strip(): line for line in table.splitlines()[2:]}
    assert "| 2 | 3 | 3 | 0 of 3" in rows["linear PID"]  # median 2, max 3, CVaR of the worst seed 3
    # nlpid: seed 1 diverged, seed 2 saturated 20 % of its periods: two failures of three
    assert "| 2 of 3 (" in rows["NL PID"] and "| 2.25 | 4 | 4 |" in rows["NL PID"]


def test_a_tie_is_a_win_for_neither_and_two_divergences_are_no_contest(two_link):
    """A lower peak wins: equal peaks (seed 0) win for neither side; one ulp lower (seed 1) wins; a seed where
    both diverged (seed 2) is left out of the count."""
    from nlhinf.analysis.compare import Comparison
    from nlhinf.analysis.report import win_rates

    def run(peak, diverged=False):
        return {"peak_error": {"shoulder": peak, "elbow": 0.0}, "diverged": diverged}

    runs = {("pid", 0): run(0.5), ("nlpid", 0): run(0.5), ("pid", 1): run(0.5)}
    runs |= {("nlpid", 1): run(float(np.nextafter(0.5, 0.0))), ("pid", 2): run(1.0, True), ("nlpid", 2): run(1.0, True)}
    comp = Comparison(two_link, (0, 1, 2), results(runs), prediction=None)
    assert win_rates(comp, "nlpid", "pid") == (1, 2) and win_rates(comp, "pid", "nlpid") == (0, 2)


def test_a_run_fails_on_saturation_only_above_five_percent_of_its_periods(two_link):
    """150 of 3000 periods saturated is 0.05 exactly (as compute_metrics' mean gives it): not a failure; a
    share one ulp above is. Diverged runs fail whatever their saturation."""
    from nlhinf.analysis.compare import Comparison
    from nlhinf.analysis.report import SATURATION_FAILURE, failed_seeds

    share = float(np.mean(np.arange(3000) < 150))
    assert share == SATURATION_FAILURE == 0.05
    sats = (share, float(np.nextafter(share, 1.0)), 0.0, float(np.nextafter(share, 0.0)))
    runs = {
        ("pid", s): {"peak_error": {"shoulder": 1.0, "elbow": 1.0}, "diverged": s == 2, "saturation": {"elbow": v}}
        for s, v in enumerate(sats)
    }
    comp = Comparison(two_link, (0, 1, 2, 3), results(runs), prediction=None)
    assert failed_seeds(comp, "pid") == ([1, 2], 4)


def test_sensitivity_ranks_the_parameter_that_orders_the_peaks(two_link):
    from nlhinf.analysis.compare import Comparison
    from nlhinf.analysis.report import sensitivity

    seeds = tuple(range(12))
    # a controller whose peak grows with the drawn m2 factor, and nothing else
    runs = {
        ("nlpid", s): {"peak_error": {"shoulder": two_link.factors(s)["m2"], "elbow": 0.0}, "diverged": False}
        for s in seeds
    }
    ranked = sensitivity(Comparison(two_link, seeds, results(runs), prediction=None), "nlpid")
    assert ranked[0][0] == "m2" and ranked[0][1] == pytest.approx(1.0) and ranked[0][2] < 1e-6
    assert all(abs(rho) < 1.0 for _, rho, _ in ranked[1:])


@pytest.mark.parametrize("seeds, diverged, ranked", [(4, (), True), (3, (), False), (5, (4,), True), (4, (3,), False)])
def test_the_sensitivity_ranking_needs_four_finished_seeds(two_link, seeds, diverged, ranked):
    """Spearman's rho over fewer than four finished seeds is no ranking: four give one (rho 1 for m2, whose
    factor orders the peaks here), three, or four of which one diverged, give none and the table is empty."""
    from nlhinf.analysis.compare import Comparison
    from nlhinf.analysis.report import sensitivity, sensitivity_table

    runs = {
        ("nlpid", s): {"peak_error": {"shoulder": two_link.factors(s)["m2"], "elbow": 0.0}, "diverged": s in diverged}
        for s in range(seeds)
    }
    comp = Comparison(two_link, tuple(range(seeds)), results(runs), prediction=None)
    got = sensitivity(comp, "nlpid")
    assert bool(got) == ranked and (sensitivity_table(comp) != "") == ranked
    if ranked:
        assert got[0][0] == "m2" and got[0][1] == pytest.approx(1.0, abs=1e-12)
        assert len(got) == len(two_link.uncertainty.parameters)


def test_the_sensitivity_plot_draws_the_strongest_parameters_first(two_link, tmp_path):
    from matplotlib.image import imread

    from nlhinf.analysis.compare import Comparison
    from nlhinf.analysis.plots import sensitivity_bars, strongest
    from nlhinf.analysis.report import sensitivity

    seeds = tuple(range(12))
    runs = {
        ("nlpid", s): {"peak_error": {"shoulder": two_link.factors(s)["m2"], "elbow": 0.0}, "diverged": False}
        for s in seeds
    }
    ranked = {"nlpid": sensitivity(Comparison(two_link, seeds, results(runs), prediction=None), "nlpid")}
    ranked["pid"] = [("l1", -0.9, 0.0), ("m2", 0.1, 0.5)]
    names = strongest(ranked, top=3)
    assert names[:2] == ["m2", "l1"] and len(names) == 3  # m2 at rho 1 (nlpid), then l1 at |rho| 0.9 (pid)
    png = sensitivity_bars(ranked, "t", tmp_path / "s.png")
    image = imread(png)
    # at most 9 inches at 110 dpi: readable on a laptop screen
    assert image.shape[1] <= 990 and image.shape[0] == round(3.4 * 110)


def test_the_nominal_plant_scenarios_are_the_claims_scenarios_and_bases_with_every_factor_one():
    from nlhinf.analysis.report import nominal_plant_scenarios

    names = ("two_link", "two_link_paper", "two_link_paper_computed", "two_link_paper_bounds")
    scenarios = {n: load_scenario(n) for n in names}
    got = nominal_plant_scenarios(scenarios)
    # the claims name two_link_paper, two_link and two_link_paper_computed (whose base is two_link_paper);
    # two_link_paper_bounds is named by no claim
    assert [sc.name for sc in got] == ["two_link_paper", "two_link", "two_link_paper_computed"]
    for sc in got:
        assert set(sc.factors(0).values()) == {1.0} and set(sc.factors(7).values()) == {1.0}
        assert sc.uncertainty.fraction == scenarios[sc.name].uncertainty.fraction  # the design keeps its box


@pytest.mark.parametrize(
    "ratio, text",
    [
        (0.36, "0.36 (= 0.35 at ±0.025)"),
        (0.38, "0.38 (≠ 0.35 at ±0.025)"),
        # the rounding's edges belong to it (0.375 - 0.35 is 0.025 and 2e-17: the 1e-12 slack takes decimals as
        # written), 1e-9 beyond them not
        (0.375, "0.375 (= 0.35 at ±0.025)"),
        (0.375 + 1e-9, "0.375 (≠ 0.35 at ±0.025)"),
        (0.325, "0.325 (= 0.35 at ±0.025)"),
        (0.325 - 1e-9, "0.325 (≠ 0.35 at ±0.025)"),
    ],
)
def test_the_nominal_figure_is_the_one_plants_ratio_against_the_papers_rounding(ratio, text):
    from nlhinf.analysis.report import nominal_figure

    nominal = _hand_sweep([ratio])
    assert nominal_figure(_claim(scenario="two_link"), nominal) == text
    assert nominal_figure(_claim(scenario="rm10"), nominal) == "–"  # not in the nominal sweep
    diverged = _hand_sweep([ratio], diverged={("nlpid", 0)})
    assert nominal_figure(_claim(scenario="two_link"), diverged) == "diverged"


def test_the_verdict_table_carries_the_nominal_plant_column():
    from nlhinf.analysis.report import verdict_table

    table = verdict_table(_hand_sweep(EVEN), [_claim(scenario="two_link")], nominal=_hand_sweep([0.36]))
    header, _, row = table.splitlines()
    assert header.split("|")[9].strip() == "nominal plant"
    assert row.split("|")[9].strip() == "0.36 (= 0.35 at ±0.025)"
    assert row.split("|")[8].strip() == "**reproduced**"


def test_the_benchs_nominal_sweep_runs_each_claims_controllers_once_on_the_nominal_plant():
    from nlhinf.analysis.report import nominal_plant_scenarios
    from nlhinf.loop.metrics import compute_metrics
    from nlhinf.loop.sim import simulate
    from nlhinf.sweep.bench import run_sweep

    short = load_scenario("two_link").replace(timing=dict(duration=0.3), disturbances=())
    variants = nominal_plant_scenarios({"two_link": short})  # as the bench runs them: rows of its sweep
    nominal = run_sweep([short], lambda sc: (0,), workers=1, controllers=("pid", "nlpid"), nominal=variants).nominal
    assert nominal.seeds == {"two_link": (0,)}
    assert {(r.controller, r.seed) for r in nominal.rows} == {("pid", 0), ("nlpid", 0)}
    sc = nominal.scenarios["two_link"]
    assert set(sc.factors(0).values()) == {1.0}
    run = next(r for r in nominal.rows if r.controller == "nlpid")
    alone = compute_metrics(simulate(scenario=sc, controller="nlpid", seed=0, design=nominal.designs["two_link"]))
    assert run.metrics == alone  # as filed: NaN (no disturbance) as None, in both


def test_a_table_is_data_rendered_once_and_its_columns_are_selected_as_data():
    """Issue 32, tables as data: the one markdown renderer, a column dropped or read by its title, and a row
    of the wrong length refused."""
    from nlhinf.analysis.tables import Table

    t = Table(("a", "b", "d"), (("1", "2", "3"), ("x", "y", "z")))
    assert t.markdown() == "| a | b | d |\n|---|---|---|\n| 1 | 2 | 3 |\n| x | y | z |"
    assert t.without("b").markdown() == "| a | d |\n|---|---|\n| 1 | 3 |\n| x | z |"
    assert t.column("d") == ("3", "z") and t.without("nothing") == t
    with pytest.raises(ValueError, match="a row of 2 cells in a table of 3 columns"):
        Table(("a", "b", "c"), (("1", "2"),))


@pytest.mark.parametrize("kept", [1, 2, 3])
def test_the_error_plot_is_drawn_only_where_two_controllers_traces_can_be_compared(sweep, tmp_path, monkeypatch, kept):
    """The tracking-error figure compares controllers: the report draws it where at least two controllers kept
    a trace of the seed (a sweep of one controller, or one whose others diverged at t = 0, has no such plot)."""
    import copy

    import nlhinf.analysis.plots

    one = copy.deepcopy(sweep)
    traced = [c for c in CONTROLLERS if any(r.controller == c and r.trace is not None for r in one.rows)][:kept]
    assert len(traced) == kept
    for r in one.rows:
        if r.controller not in traced:
            r.trace = None
    drawn = []
    monkeypatch.setattr(
        nlhinf.analysis.plots, "error_traces", lambda traces, joints, title, path: drawn.append(list(traces)) or path
    )
    text = bench_report(one, header="", out=tmp_path)
    assert drawn == ([] if kept == 1 else [traced])
    assert ("![tracking error, two_link_paper](two_link_paper-errors.png)" in text) == (kept > 1)


@pytest.mark.parametrize(
    ("seeds", "drawn"), [([[0.5, 0.8], [math.nan, math.nan]], True), ([[math.nan] * 2] * 2, False)]
)
def test_the_ratios_figure_keeps_a_pair_with_one_finished_seed_and_drops_one_with_none(seeds, drawn):
    """A pair of controllers is drawn in the ratios figure when any seed has a finite ratio (fresh set 6, A2:
    keeping only pairs finite on every seed dropped the whole pair from the figure once a single run diverged,
    and every tested report's runs all finished); a pair with no finite ratio is left out, and with none left
    no figure is drawn."""
    from pathlib import Path
    from types import SimpleNamespace

    from nlhinf.analysis.compare import ratio_pairs
    from nlhinf.analysis.report import _scenario_figures

    sc = load_scenario("two_link")
    comp = SimpleNamespace(ratio=lambda a, b: np.array(seeds))
    figures = _scenario_figures(SimpleNamespace(rows=[]), "two_link", sc, comp, (), Path("/nonexistent"))
    ratios = [args[0] for alt, _, args in figures if alt.startswith("peak-error ratios")]
    assert len(ratios) == drawn
    if drawn:
        assert len(ratios[0]) == len(ratio_pairs())  # every pair, each with its one finished seed
