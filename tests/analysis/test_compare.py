"""nlhinf.analysis.compare: paired runs, worker-count independence, ratio bookkeeping."""

import numpy as np

from nlhinf.analysis.compare import format_report, from_sweep
from nlhinf.loop.metrics import compute_metrics
from nlhinf.loop.sim import simulate
from nlhinf.sweep.bench import run_sweep


def test_comparison_is_paired_and_independent_of_workers(two_link, two_link_design):
    sc = two_link.replace(timing=dict(duration=1.5))
    # the three laws without a boundary layer: the RNL PID's check of the seeds costs seconds, and its runs'
    # independence of their batch is tests/loop/test_batch.py's (bit for bit)
    three = ("pid", "nlpd", "nlpid")
    one = from_sweep(run_sweep([sc], lambda s: (3, 4), workers=1, controllers=three), sc.name)
    two = from_sweep(run_sweep([sc], lambda s: (3, 4), workers=2, controllers=three), sc.name)
    assert {k: r.metrics for k, r in one.runs.items()} == {k: r.metrics for k, r in two.runs.items()}
    # a run in the comparison (the batched loop) is the same as the run on its own
    alone = compute_metrics(simulate(scenario=sc, controller="nlpid", seed=4, design=two_link_design))
    assert one.runs[("nlpid", 4)].metrics == alone
    r = one.ratio("nlpid", "nlpd")
    expected = [
        [
            one.runs[("nlpid", s)].metrics.values["peak_error"][j]
            / one.runs[("nlpd", s)].metrics.values["peak_error"][j]
            for j in sc.robot.joints
        ]
        for s in (3, 4)
    ]
    np.testing.assert_array_equal(r, expected)
    report = format_report(one)
    assert "NL PID / NL PD" in report and "2 seeds (3..4)" in report


def test_median_ci_is_the_order_statistic_interval_and_notes_a_coverage_below_95_percent():
    from nlhinf.analysis.compare import interval_note, median_ci

    v = np.random.default_rng(7).lognormal(size=16)
    m, lo, hi, n = median_ci(np.append(v, np.nan))
    s = np.sort(v)
    # 16 seeds: ranks 4 and 13 (coverage 1 - 2 P(B <= 3) = 97.9 %)
    assert (m, lo, hi, n) == (float(np.median(v)), s[3], s[12], 16)
    assert interval_note(16) == "" and interval_note(4) == ", 88%" and interval_note(5) == ", 94%"


def test_diverged_runs_are_left_out_of_the_metrics_and_counted(two_link):
    from nlhinf.analysis.compare import Comparison

    peak = {"shoulder": 1.0, "elbow": 2.0}
    runs = {
        ("nlpid", 0): {"peak_error": peak, "diverged": False},
        ("nlpid", 1): {"peak_error": {"shoulder": 5.0, "elbow": 9.0}, "diverged": True},
        ("nlpd", 0): {"peak_error": {"shoulder": 4.0, "elbow": None}, "diverged": False},
        ("nlpd", 1): {"peak_error": {"shoulder": 2.0, "elbow": 2.0}, "diverged": False},
    }
    comp = Comparison(two_link, (0, 1), results(runs), prediction=None)
    np.testing.assert_array_equal(comp.metric("nlpid", "peak_error"), [[1.0, 2.0], [np.nan, np.nan]])
    np.testing.assert_array_equal(comp.ratio("nlpid", "nlpd"), [[0.25, np.nan], [np.nan, np.nan]])
    assert comp.diverged("nlpid") == 1 and comp.diverged("nlpd") == 0


def results(metrics: dict) -> dict:
    """RunResults of the given metrics by (controller, seed), as a sweep files them."""
    from nlhinf.loop.metrics import RunMetrics
    from nlhinf.sweep.journal import RunResult

    return {
        (c, s): RunResult("two_link", c, s, "diverged" if m["diverged"] else "ok", metrics=RunMetrics.from_json(m))
        for (c, s), m in metrics.items()
    }


def test_a_diverged_run_says_why_at_which_joint_and_how_saturated(two_link):
    from nlhinf.analysis.compare import Comparison, divergence_line

    why = "tracking error above limits.max_error = 3 rad"
    ok = {
        "peak_error": {"shoulder": 1.0, "elbow": 2.0},
        "saturation": {"shoulder": 0.0, "elbow": 0.0},
        "diverged": False,
    }

    def gone(seed_time, sat, joint="elbow", reason=why):
        return {
            "peak_error": {"shoulder": 9.0, "elbow": 9.0},
            "saturation": {"shoulder": 0.25, "elbow": sat},
            "diverged": True,
            "diverged_time": seed_time,
            "diverged_reason": reason,
            "diverged_joint": joint,
        }

    runs = {
        ("nlpid", 0): gone(0.41, 1.0),
        ("nlpid", 1): ok,
        ("nlpid", 2): gone(0.52, 0.5),  # the same reason at the same joint: counted with seed 0
        ("nlpid", 3): {
            **gone(1.5, 0.0, "shoulder", "MuJoCo: Nan, Inf or huge value in QACC at DOF 0."),
            "diverged_joint": None,
        },
        ("nlpd", 0): ok,
    }
    comp = Comparison(two_link, (0, 1, 2, 3), results(runs), prediction=None)
    assert divergence_line(comp, "nlpd") is None
    assert divergence_line(comp, "nlpid") == (
        "NL PID diverged in 3 of 4: tracking error above limits.max_error = 3 rad at joint 'elbow' (seed 0 at 0.41 s, "
        "100 % of periods saturated at 'elbow'), and 1 more such; "
        "MuJoCo: Nan, Inf or huge value in QACC at DOF 0. (seed 3 at 1.5 s)"  # no joint named: none claimed
    )
    old = {k: {m: v for m, v in r.items() if m != "diverged_joint"} for k, r in runs.items()}  # an older journal
    assert divergence_line(Comparison(two_link, (0, 1, 2, 3), results(old), prediction=None), "nlpid").startswith(
        "NL PID diverged in 3 of 4: tracking error above limits.max_error = 3 rad (seed 0 at 0.41 s)"
    )


def test_compare_of_diverging_runs_names_the_reason_joint_and_saturation(paper):
    """The paper's weights at 1 kHz: the loop runs away within milliseconds (docs/design.md)."""
    sc = paper.replace(
        timing=dict(control_rate=1000.0, physics_substeps=4, duration=0.05), stability=dict(action="warn")
    )
    comp = from_sweep(run_sweep([sc], lambda s: (0, 1), workers=1, controllers=("pid",)), sc.name)
    m = comp.runs[("pid", 0)].metrics
    assert m.diverged and m.diverged_joint in sc.robot.joints
    line = next(line for line in format_report(comp).splitlines() if line.startswith("linear PID diverged in 2 of 2: "))
    joint = m.diverged_joint
    share = f"{100 * m.values['saturation'][joint]:.0f} % of periods saturated at {joint!r}"
    assert f"{m.diverged_reason} at joint {joint!r} (seed 0 at {m.diverged_time:.3g} s, {share})" in line
