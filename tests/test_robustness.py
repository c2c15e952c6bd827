"""nlhinf.robustness: level 0 is the plain scenario; the check's delay boundary is where runs start failing."""

import dataclasses

import numpy as np
import pytest

from nlhinf.robustness import parse_axis, profile
from nlhinf.scenario import ScenarioError
from nlhinf.sim import simulate


def test_level_zero_of_every_axis_reproduces_the_plain_scenario_bit_for_bit(two_link, two_link_design):
    sc = dataclasses.replace(two_link, duration=1.3)
    axes = [("delay", (0.0,)), ("noise", (0.0,)), ("velocity_cutoff", (0.0,)), ("lag", (0.0,)), ("rate", (1000.0,))]
    result = profile(sc, axes, seeds=(0,), workers=1, controllers=("nlpid",))
    plain = np.abs(simulate(scenario=sc, controller="nlpid", seed=0, design=two_link_design).e).max(axis=0)
    for axis, (level,) in axes:
        assert result.median[(axis, level, "nlpid")] == plain.tolist(), axis


def test_the_predicted_delay_boundary_is_where_runs_start_to_fail(two_link):
    """The sampled-data map with the delay line (stability.predict) is a worst case over the box: where it
    predicts a stable loop no seed fails, where it predicts an unstable one some do, and well past it all."""
    sc = dataclasses.replace(two_link, duration=2.0)
    result = profile(sc, [("delay", (0.0, 1.0, 2.0, 4.0))], seeds=range(4), controllers=("pid", "nlpd", "nlpid"))
    for c in ("pid", "nlpd", "nlpid"):
        for level in (0.0, 1.0, 2.0, 4.0):
            failed, runs = result.failures[("delay", level, c)][:2]
            if result.predicted[("delay", level, c)]:
                assert failed > 0, (c, level)
            else:
                assert failed == 0, (c, level)
        assert result.failures[("delay", 4.0, c)][0] == 4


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
