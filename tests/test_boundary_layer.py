"""nlhinf.design.boundary_layer: the RNL PID's boundary layer at the visited states predicts what the simulation does.

Every row of the 50 kHz ablation and the 1 kHz scenarios: the verdict of the
reduced model for a seed's plant equals the outcome of that seed's run. The
printed design's rows are the costly ones (a stable 50 kHz run of the RNL PID
takes ~35 s); the fast suite cuts them at 1 s, past the first disturbance step
where the layer is closest to its edge, and make test-all runs them whole.
"""

import numpy as np
import pytest

from nlhinf.design.boundary_layer import visited_layer
from nlhinf.design.checked import make_design
from nlhinf.io.scenario_files import load_scenario
from nlhinf.loop.sim import simulate
from nlhinf.model.plant import draw_factors

from .conftest import thin_layer

ABLATION = ("two_link_paper_bounds", "two_link_paper_gradient", "two_link_paper_phi_qd", "two_link_paper_computed")


def _predict_and_run(scenario, seeds):
    design = make_design(scenario)
    plants = [draw_factors(scenario.uncertainty.parameters, scenario.uncertainty.fraction, s) for s in seeds]
    verdicts = visited_layer(scenario, design, plants)
    tapes = [simulate(scenario=scenario, controller="rnlpid", seed=s, design=design) for s in seeds]
    return verdicts, tapes


@pytest.mark.parametrize("seeds", [(0, 1), pytest.param((2, 3), marks=pytest.mark.slow)])
@pytest.mark.parametrize("name", ABLATION)
def test_every_single_change_of_the_printed_design_is_predicted_to_diverge_and_does(name, seeds):
    sc = load_scenario(name)
    verdicts, tapes = _predict_and_run(sc, seeds)
    for seed, v, tape in zip(seeds, verdicts, tapes):
        assert v.verdict == "diverges", (name, seed, v)
        assert tape.diverged, (name, seed)
        # a runaway of the robust term, caught at the sample where the torque leaves any physical range
        assert "limits.max_torque" in tape.reason, tape.reason


def _printed_cases(duration):
    sc = load_scenario("two_link_paper")
    return sc.replace(timing=dict(duration=duration)) if duration else sc


@pytest.mark.parametrize(
    "duration, seeds",
    [(1.0, (1,)), pytest.param(None, (0, 1, 2, 3), marks=pytest.mark.slow)],
)
def test_the_printed_design_is_predicted_to_hold_and_does(duration, seeds):
    sc = _printed_cases(duration)
    verdicts, tapes = _predict_and_run(sc, seeds)
    for seed, v, tape in zip(seeds, verdicts, tapes):
        assert not tape.diverged, (seed, tape.reason)
        assert v.verdict in ("stable", "marginal"), (seed, v)
        if v.verdict == "stable":
            assert v.layer_max < 1 and v.excess < 1.001
        # the robust term stays deep in its layer, as predicted (||w|| / eps ~ 0.02): ||Delta v|| = xi ||w|| / eps
        assert v.layer_max < 0.05 and tape.robust.max() < 0.1 * v.xi_max
    # seed 0 sits within 5 % of the layer's edge (it holds): the check calls it marginal rather than guess
    if 0 in seeds:
        assert verdicts[seeds.index(0)].verdict == "marginal"


def test_reduced_model_peaks_agree_with_the_simulation(two_link):
    """The reduced model (ed at its fast equilibrium, e and int e on a coarse grid) predicts the run's peaks.

    It neglects the fast mode's transients, which decay within a few periods
    (rate ~ 1/w_u^2 = 120 per ms here): peaks agree to a few per cent.
    """
    (v,), (tape,) = _predict_and_run(two_link, (0,))
    assert v.verdict == "stable" and not tape.diverged
    np.testing.assert_allclose(v.peak_error, np.abs(tape.e).max(axis=0), rtol=0.03)


@pytest.mark.parametrize("name, seed, diverges", [("two_link", 1, False), ("rm10", 0, True), ("rm10_rule", 0, False)])
def test_the_1khz_scenarios_predictions_equal_their_outcomes(name, seed, diverges):
    sc = load_scenario(name)
    (v,), (tape,) = _predict_and_run(sc, (seed,))
    assert v.verdict == ("diverges" if diverges else "stable"), v
    assert tape.diverged == diverges, tape.reason


@pytest.mark.parametrize("wu, verdict", [(1.0, "chatters"), (0.3, "diverges")])
def test_a_layer_too_thin_for_the_rate_chatters_or_diverges_as_the_relay_growth_says(two_link, wu, verdict):
    sc = thin_layer(two_link, wu)
    (v,), (tape,) = _predict_and_run(sc, (0,))
    assert v.verdict == verdict, v
    assert tape.diverged == (verdict == "diverges")


@pytest.mark.parametrize(
    "signs, holds",
    [
        ("00000000", False),
        ("01010101", False),
        ("10101010", False),
        pytest.param("11111111", True, marks=pytest.mark.slow),
    ],
)
def test_the_printed_design_fails_at_box_corners_as_predicted(signs, holds):
    """The printed design holds on random draws but not on the whole +-20 % box: each corner as predicted."""
    sc = load_scenario("two_link_paper")
    design = make_design(sc)
    factors = {
        p: 1.0 + (sc.uncertainty.fraction if s == "1" else -sc.uncertainty.fraction)
        for p, s in zip(sc.uncertainty.parameters, signs)
    }
    (v,) = visited_layer(sc, design, [factors])
    assert v.verdict == ("stable" if holds else "diverges"), v
    tape = simulate(scenario=sc, controller="rnlpid", seed=0, design=design, plant=sc.plant_from_factors(factors))
    assert tape.diverged == (not holds), tape.reason
