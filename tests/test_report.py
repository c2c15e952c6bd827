"""nlhinf.report: the verdict and ablation tables are computed from the sweep, by value."""

import dataclasses

import numpy as np
import pytest

from nlhinf.bench import run_sweep
from nlhinf.controllers import BUILTIN, CONTROLLERS
from nlhinf.report import (
    Claim,
    ablation_groups,
    ablation_table,
    bench_report,
    evaluate_claim,
    load_claims,
    paired_ratio,
)
from nlhinf.scenarios import available_scenarios, load_scenario


@pytest.fixture(scope="module")
def sweep():
    # 20 ms of the printed design and of ablation (a): long enough for (a) to diverge on every seed
    base = dataclasses.replace(load_scenario("two_link_paper"), duration=0.02)
    derived = dataclasses.replace(load_scenario("two_link_paper_bounds"), duration=0.02)
    return run_sweep([base, derived], lambda sc: (0, 1, 2), workers=1)


def test_a_derived_scenario_runs_only_what_it_changes_and_borrows_the_rest(sweep):
    ran = {(r.scenario, r.controller) for r in sweep.rows}
    assert {c for s, c in ran if s == "two_link_paper_bounds"} == {"rnlpid"}
    assert {c for s, c in ran if s == "two_link_paper"} == set(BUILTIN)

    # the derived scenario's RNL PID / NL PID ratio takes the base's NL PID run of the same seed
    def peak(scenario, controller, seed):
        row = next(x for x in sweep.rows if (x.scenario, x.controller, x.seed) == (scenario, controller, seed))
        return row.metrics["peak_error"]["shoulder"]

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


@pytest.mark.parametrize(
    "paper, verdict",
    [(None, "reproduced"), (2.0, "larger improvement"), (0.01, "smaller improvement")],
)
def test_ratio_verdicts_follow_the_interval_against_the_paper_band(sweep, paper, verdict):
    values = paired_ratio(sweep, "two_link_paper", "nlpid", "nlpd")
    m = float(np.median(values))
    if paper is None:
        paper = m  # the paper's figure at our median: reproduced whatever the interval
    if verdict == "smaller improvement" and not np.max(values) < 1:
        pytest.skip("the ratio is not below one on these short runs")
    v = evaluate_claim(_claim(paper=paper), sweep)
    assert v.verdict == verdict and v.seeds == 3
    assert f"{m:.3g}" in v.figure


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
    base = dataclasses.replace(load_scenario("two_link_paper"), duration=0.02)
    derived = dataclasses.replace(
        base,
        name="thicker",
        base="two_link_paper",
        base_changes=("bench", "robust"),
        bench_controllers=("rnlpid",),
        robust=dataclasses.replace(base.robust, epsilon=2e-6),
    )
    sw = run_sweep([base, derived], lambda sc: (0, 1), workers=1)

    def peak(scenario, controller, seed):
        row = next(x for x in sw.rows if (x.scenario, x.controller, x.seed) == (scenario, controller, seed))
        return row.metrics["peak_error"]["elbow"]

    r = paired_ratio(sw, "thicker", "rnlpid", "nlpid", "elbow")
    np.testing.assert_array_equal(
        r, [peak("thicker", "rnlpid", s) / peak("two_link_paper", "nlpid", s) for s in (0, 1)]
    )
    assert not np.array_equal(r, paired_ratio(sw, "two_link_paper", "rnlpid", "nlpid", "elbow"))
