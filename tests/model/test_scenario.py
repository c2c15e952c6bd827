"""nlhinf.model.scenario: what a scenario's numbers mean (its timing's periods)."""

import pytest

from nlhinf.app.scenario_files import load_scenario
from nlhinf.design.checked import make_design
from nlhinf.loop.sim import simulate
from nlhinf.model.scenario import Timing


@pytest.mark.parametrize(
    ("duration", "rate", "steps"),
    [(1.001, 1000.0, 1001), (0.41, 300.0, 123), (0.29, 50000.0, 14500)],
)
def test_a_runs_periods_are_its_duration_times_its_rate_rounded_not_cut(duration, rate, steps):
    """1.001 s at 1 kHz is 1001 periods though the product is 1000.9999999999999 in floats (fresh set 6, M1:
    int() instead of round() cut a period off every such run, and no shipped scenario's product falls below
    its integer); 0.41 s at 300 Hz gives 122.99999999999999, 0.29 s at 50 kHz 14499.999999999998."""
    assert duration * rate < steps  # the float product below its integer: where a cut loses the last period
    assert Timing(duration=duration, control_rate=rate).steps == steps


def test_a_run_of_such_a_duration_lasts_it():
    """A two_link run of 1.001 s at 1 kHz samples 1001 periods, its last at 1.000 s."""
    scenario = load_scenario("two_link").replace(timing=dict(duration=1.001))
    tape = simulate(scenario=scenario, controller="pid", seed=0, design=make_design(scenario))
    assert len(tape.t) == 1001 and tape.t[-1] == pytest.approx(1.0, abs=1e-12)
