"""nlhinf.robustness: level 0 is the plain scenario; the check's delay boundary is where runs start failing."""

import dataclasses

import numpy as np
import pytest

from nlhinf.boundary_layer import predicted_layer
from nlhinf.design import prepare
from nlhinf.robustness import parse_axis, profile, variant
from nlhinf.scenario import ScenarioError
from nlhinf.sim import simulate
from nlhinf.stability import predict_seeds


def test_level_zero_of_every_axis_reproduces_the_plain_scenario_bit_for_bit(two_link, two_link_design):
    sc = dataclasses.replace(two_link, duration=1.3)
    axes = [("delay", (0.0,)), ("noise", (0.0,)), ("velocity_cutoff", (0.0,)), ("lag", (0.0,)), ("rate", (1000.0,))]
    result = profile(sc, axes, seeds=(0,), workers=1, controllers=("nlpid",))
    plain = np.abs(simulate(scenario=sc, controller="nlpid", seed=0, design=two_link_design).e).max(axis=0)
    for axis, (level,) in axes:
        assert result.median[(axis, level, "nlpid")] == plain.tolist(), axis


def test_the_predicted_delay_boundary_is_where_runs_start_to_fail(two_link):
    """The sampled-data map with the delay line (stability.predict) is a worst case over the box: where it
    predicts a stable loop no seed fails, where it predicts an unstable one some do, and well past it all.
    Seed by seed (the map of each seed's own plant) every run that fails was predicted to; the check's
    false alarms are marginal loops (frozen radius within 2 % of one) that grow but stay within the limits."""
    sc = dataclasses.replace(two_link, duration=2.0)
    levels = (0.0, 1.0, 2.0, 4.0)
    controllers = ("pid", "nlpd", "nlpid")
    result = profile(sc, [("delay", levels)], seeds=range(4), controllers=controllers)
    for c in controllers:
        for level in levels:
            key = ("delay", level, c)
            failed, runs = result.failures[key][:2]
            if result.predicted[key]:
                assert failed > 0, (c, level)
            else:
                assert failed == 0, (c, level)
            assert set(result.failed_seeds[key]) <= set(result.predicted_seeds[key]), key
            false_alarms = set(result.predicted_seeds[key]) - set(result.failed_seeds[key])
            if false_alarms:
                v = dataclasses.replace(variant(sc, "delay", level, 0), stability_action="warn")
                radii = predict_seeds(v, prepare(v)[0], false_alarms, controllers=(c,))
                assert max(p.radius[c] for p in radii.values()) < 1.02, (key, radii)
        assert result.failures[("delay", 4.0, c)][0] == 4


def test_the_predicted_rate_boundary_matches_every_seed(two_link):
    """Along the control rate the check on each seed's own plant (and, for the RNL PID, the boundary layer
    at the states the run visits) predicts exactly which runs fail: none at 1 kHz and 400 Hz (where the
    box-wide check already warns: its worst vertex is no drawn plant), some at 300 Hz, most at 250 Hz."""
    sc = dataclasses.replace(two_link, duration=1.0)
    levels = (1000.0, 400.0, 300.0, 250.0)
    result = profile(sc, [("rate", levels)], seeds=range(4))
    for c in ("pid", "nlpd", "nlpid", "rnlpid"):
        for level in levels:
            key = ("rate", level, c)
            if key == ("rate", 300.0, "rnlpid"):
                continue  # the reduced model's known miss: test_the_rnlpid_layer_misses_seed_0_at_300_hz
            assert result.failed_seeds[key] == result.predicted_seeds[key], key
        assert result.failed_seeds[("rate", 1000.0, c)] == () and result.failed_seeds[("rate", 250.0, c)]
    assert result.predicted[("rate", 400.0, "pid")] and not result.failed_seeds[("rate", 400.0, "pid")]


@pytest.mark.xfail(strict=True, reason="the boundary layer's reduced model misses a divergence near its edge")
def test_the_rnlpid_layer_misses_seed_0_at_300_hz(two_link):
    """At 300 Hz (the layer's edge is at about 305 Hz for seed 0) the RNL PID diverges at 0.067 s, its robust
    term flipping sign every period from the first sample and growing; the reduced model gives an excess of
    1.013 at 0.75 s and calls the layer stable. Kept as a strict xfail: a model that learns this case passes."""
    sc = dataclasses.replace(two_link, duration=1.0)
    v = dataclasses.replace(variant(sc, "rate", 300.0, 0), stability_action="warn")
    design = prepare(v)[0]
    tape = simulate(scenario=v, controller="rnlpid", seed=0, design=design)
    verdict = predicted_layer(v, design, (0,))[0]
    assert tape.diverged == (verdict.verdict == "diverges")


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("delay", "give NAME=V1"),
        ("wind=1,2", "is not an axis"),
        ("param:m9=1.1", "no parameter 'm9'"),
        ("noise=a", "levels must be numbers"),
        ("noise=nan", "must be finite"),
    ],
)
def test_bad_axes_are_one_line_errors(two_link, text, fragment):
    with pytest.raises(ScenarioError, match=None) as info:
        parse_axis(text, two_link)
    assert fragment in str(info.value)
