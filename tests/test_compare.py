"""nlhinf.compare: paired runs, worker-count independence, ratio bookkeeping."""

import dataclasses

import numpy as np

from nlhinf.compare import compare, format_report
from nlhinf.metrics import compute_metrics
from nlhinf.sim import simulate


def test_comparison_is_paired_and_independent_of_workers(two_link, two_link_design):
    sc = dataclasses.replace(two_link, duration=1.5)
    one = compare(sc, seeds=(3, 4), workers=1)
    two = compare(sc, seeds=(3, 4), workers=2)
    assert one.runs == two.runs
    # a run in the comparison is the same as the run on its own
    alone = compute_metrics(simulate(scenario=sc, controller="nlpid", seed=4, design=two_link_design))
    assert one.runs[("nlpid", 4)] == alone
    r = one.ratio("nlpid", "nlpd")
    expected = [
        [one.runs[("nlpid", s)]["peak_error"][j] / one.runs[("nlpd", s)]["peak_error"][j] for j in sc.robot.joints]
        for s in (3, 4)
    ]
    np.testing.assert_array_equal(r, expected)
    report = format_report(one)
    assert "NL PID / NL PD" in report and "2 seeds (3..4)" in report
