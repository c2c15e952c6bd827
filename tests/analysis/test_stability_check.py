"""nlhinf.analysis.stability_check: the stability check as a library call, without argv (issue 32).

``python -m nlhinf check`` is the command line's face of :func:`check_stability`; test_cli.py, test_rule.py and
test_cli_run_view.py pin what it prints. These call it from Python and check what it returns.
"""

import pytest

from nlhinf.analysis.stability_check import CheckOptions, StabilityCheck, check_stability, design_rules, layer_check
from nlhinf.control.registry import capable
from nlhinf.design.checked import prepare


@pytest.fixture
def short(two_link):
    """two_link cut to 0.2 s with a small sample of its bound box."""
    return two_link.replace(timing=dict(duration=0.2), uncertainty=dict(bound_configurations=3, bound_vertices=4))


def test_check_stability_returns_the_prediction_the_layer_check_and_the_rules(short, capsys):
    check = check_stability(short, CheckOptions(rule=True, seeds=2, vertices=True))
    assert isinstance(check, StabilityCheck) and check.status == 0 and check.findings == ()
    design, pred = prepare(short, policy=False)
    assert check.prediction.radius == pred.radius and all(r < 1 for r in pred.radius.values())
    assert not pred.chattering()
    for c in pred.radius:  # stable, and the relay's runaway named where it is predicted
        runaway = ", relay runs away should the error leave the layer" if c in pred.runaway() else ""
        assert check.verdict(c) == "stable" + runaway
    (robust,) = capable("boundary_layer", pred.radius)[:1]
    layer = check.layer
    assert (layer.controller, layer.seeds, len(layer.verdicts)) == (robust, range(2), 2)
    assert layer.n_vertices == sum(layer.vertices.values()) > 0
    again = layer_check(short, design, robust, range(2), vertices=True)
    assert again.vertices == layer.vertices and [v.excess for v in again.verdicts] == [v.excess for v in layer.verdicts]
    assert all(v.verdict == "stable" and v.peak_error.shape == (2,) for v in layer.verdicts)
    rules = check.rule.rules
    assert rules.scalar.value > 0 and rules.epsilon is not None and check.rule.r_below_rule is False
    again = design_rules(short, design, pred).rules
    values = [(r.scalar.value, r.per_joint.value, r.epsilon.value) for r in (rules, again)]
    assert values[0] == values[1] and all(v > 0 for v in values[0])
    assert capsys.readouterr() == ("", "")


def test_check_stability_at_another_rate_and_without_the_layer_check(short):
    check = check_stability(short, CheckOptions(rate=100.0, seeds=0))
    assert check.scenario.timing.control_rate == 100.0 and (check.layer, check.rule) == (None, None)
    assert check.status == (1 if check.prediction.unstable() else 0)
    assert all(
        check.verdict(c).startswith("UNSTABLE") == (c in check.prediction.unstable()) for c in check.prediction.radius
    )


@pytest.mark.parametrize("seeds, vertices", [(1, False), (0, True)])
def test_the_layer_check_runs_when_either_seeds_or_vertices_ask_for_it(short, seeds, vertices):
    """``check``'s layer table is there with seeds alone (its default, 4, and no ``--vertices``) and with the
    vertices alone (``--seeds 0 --vertices``); each part only where asked (neither: no check, above)."""
    layer = check_stability(short, CheckOptions(seeds=seeds, vertices=vertices)).layer
    assert layer is not None and (layer.seeds, len(layer.verdicts)) == (range(seeds), seeds)
    assert (layer.vertices is not None, layer.n_vertices > 0) == (vertices, vertices)
