"""nlhinf.design.boundary_layer: the RNL PID's boundary layer at the visited states predicts what the simulation does.

Every row of the 50 kHz ablation and the 1 kHz scenarios: the verdict of the
reduced model for a seed's plant equals the outcome of that seed's run. The
printed design's rows are the costly ones (a stable 50 kHz run of the RNL PID
takes ~35 s); the fast suite cuts them at 0.8 s, 50 ms past the first disturbance
step (0.75 s): the robust term of the first second peaks on the sample after
that step and falls after it, so 0.8 s checks the peaks a 1 s cut did; make
test-all runs them whole.

One call of visited_layer costs seconds whatever the number of plants (its
reduced runs are over a grid of the reference, the plants are a batch), so a
scenario's verdicts are computed once per test process for every seed or corner a
test of this file asks about (:func:`_verdicts`), each then read by its seed.
The slow runs (the phi_qd ablation's runaway takes half a second of 50 kHz
samples; rm10_rule's stable 12 s) are in make test-all.
"""

import functools

import numpy as np
import pytest

from nlhinf.app.scenario_files import load_scenario
from nlhinf.design.boundary_layer import visited_layer
from nlhinf.design.checked import make_design
from nlhinf.loop.sim import simulate
from nlhinf.model.plant import draw_factors

from ..conftest import thin_layer

ABLATION = ("two_link_paper_bounds", "two_link_paper_gradient", "two_link_paper_phi_qd", "two_link_paper_computed")


#: the seeds whose verdicts a module computes at once, per scenario (a superset of what any test asks)
SEEDS = (0, 1, 2, 3)


@functools.cache
def _design(name, duration=None):
    sc = load_scenario(name)
    sc = sc.replace(timing=dict(duration=duration)) if duration else sc
    return sc, make_design(sc)


@functools.cache
def _verdicts(name, duration=None, seeds=SEEDS):
    """visited_layer of scenario ``name`` for the plants of ``seeds``, once per process: seed -> verdict."""
    sc, design = _design(name, duration)
    plants = [draw_factors(sc.uncertainty.parameters, sc.uncertainty.fraction, s) for s in seeds]
    return dict(zip(seeds, visited_layer(sc, design, plants)))


def _predict_and_run(scenario, seeds, design=None, verdicts=None):
    design = make_design(scenario) if design is None else design
    if verdicts is None:
        plants = [draw_factors(scenario.uncertainty.parameters, scenario.uncertainty.fraction, s) for s in seeds]
        verdicts = visited_layer(scenario, design, plants)
    else:
        verdicts = [verdicts[s] for s in seeds]
    tapes = [simulate(scenario=scenario, controller="rnlpid", seed=s, design=design) for s in seeds]
    return verdicts, tapes


def _shared(name, seeds, duration=None):
    sc, design = _design(name, duration)
    return _predict_and_run(sc, seeds, design, _verdicts(name, duration))


def _ablation_cases():
    """Seeds 0 and 1 of each change fast, 2 and 3 slow; phi_qd (a runaway over 0.5 s of 50 kHz samples per seed)
    slow on every seed."""
    for name in ABLATION:
        for seeds in ((0, 1), (2, 3)):
            slow = seeds == (2, 3) or name == "two_link_paper_phi_qd"
            marks = (pytest.mark.slow,) if slow else ()
            yield pytest.param(name, seeds, marks=marks, id=f"{name}-seeds{seeds[0]}{seeds[1]}")


@pytest.mark.parametrize("name, seeds", list(_ablation_cases()))
def test_every_single_change_of_the_printed_design_is_predicted_to_diverge_and_does(name, seeds):
    verdicts, tapes = _shared(name, seeds)
    for seed, v, tape in zip(seeds, verdicts, tapes):
        assert v.verdict == "diverges", (name, seed, v)
        assert tape.diverged, (name, seed)
        # a runaway of the robust term, caught at the sample where the torque leaves any physical range
        assert "limits.max_torque" in tape.reason, tape.reason


@pytest.mark.parametrize(
    "duration, seeds",
    [(0.8, (1,)), pytest.param(None, (0, 1, 2, 3), marks=pytest.mark.slow)],
)
def test_the_printed_design_is_predicted_to_hold_and_does(duration, seeds):
    sc, design = _design("two_link_paper", duration)
    verdicts, tapes = _predict_and_run(sc, seeds, design, _verdicts("two_link_paper", duration, seeds))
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
    (v,), (tape,) = _shared("two_link", (0,))
    assert v.verdict == "stable" and not tape.diverged
    np.testing.assert_allclose(v.peak_error, np.abs(tape.e).max(axis=0), rtol=0.03)


@pytest.mark.parametrize(
    "name, seed, diverges",
    [("two_link", 1, False), ("rm10", 0, True), pytest.param("rm10_rule", 0, False, marks=pytest.mark.slow)],
)
def test_the_1khz_scenarios_predictions_equal_their_outcomes(name, seed, diverges):
    """two_link (stable) and rm10 (diverges) fast; rm10_rule's stable 12 s of the 6-DOF arm in make test-all."""
    (v,), (tape,) = _shared(name, (seed,))
    assert v.verdict == ("diverges" if diverges else "stable"), v
    assert tape.diverged == diverges, tape.reason


@pytest.mark.parametrize("wu, verdict", [(1.0, "chatters"), (0.3, "diverges")])
def test_a_layer_too_thin_for_the_rate_chatters_or_diverges_as_the_relay_growth_says(two_link, wu, verdict):
    sc = thin_layer(two_link, wu)
    (v,), (tape,) = _predict_and_run(sc, (0,))
    assert v.verdict == verdict, v
    assert tape.diverged == (verdict == "diverges")


CORNERS = ("00000000", "01010101", "10101010", "11111111")


def _corner(sc, signs):
    return {
        p: 1.0 + (sc.uncertainty.fraction if s == "1" else -sc.uncertainty.fraction)
        for p, s in zip(sc.uncertainty.parameters, signs)
    }


@functools.cache
def _corner_verdicts():
    """The verdicts at every corner this file checks, in one visited_layer call."""
    sc, design = _design("two_link_paper")
    return dict(zip(CORNERS, visited_layer(sc, design, [_corner(sc, signs) for signs in CORNERS])))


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
    sc, design = _design("two_link_paper")
    factors = _corner(sc, signs)
    v = _corner_verdicts()[signs]
    assert v.verdict == ("stable" if holds else "diverges"), v
    tape = simulate(scenario=sc, controller="rnlpid", seed=0, design=design, plant=sc.plant_from_factors(factors))
    assert tape.diverged == (not holds), tape.reason


def _bisected(g, lo, hi):
    """The reference: plain bisection of each row to two adjacent floats (what the fixed point did before ITP);
    the upper ends and the number of steps."""
    lo, hi = lo.copy(), hi.copy()
    for k in range(5000):
        mid = 0.5 * (lo + hi)
        if ((mid == lo) | (mid == hi)).all():
            return hi, k
        up = g(mid) > 0
        lo, hi = np.where(up, mid, lo), np.where(up, hi, mid)


@pytest.mark.parametrize(
    "g, smooth",
    [
        (lambda x: 312.48874125 + 1e-3 * np.sin(x) - x, True),  # the layer's: xi_law nearly flat in xi
        (lambda x: np.exp(-x) - 0.1 * x, True),  # curved: regula falsi alone would creep from one side
        (lambda x: np.where(x < 1.75, 1.0, -1.0) * (1.0 + x), False),  # a jump: no secant helps
    ],
)
def test_the_narrowing_ends_on_the_float_bisection_ends_on_in_fewer_steps(g, smooth):
    from nlhinf.design.boundary_layer import _narrow

    lo = np.array([0.0, 0.5, 1.0, 1.5])
    hi = np.full(4, 400.0)
    calls = []

    def counted(x):
        calls.append(1)
        return g(x)

    got = _narrow(counted, lo, hi, g(lo), g(hi), 2000)
    bisected, steps = _bisected(g, lo, hi)
    assert np.array_equal(got, bisected)  # the same float, bit for bit
    below = np.nextafter(got, -np.inf)
    assert np.all(g(got) <= 0) and np.all(g(below) > 0)  # adjacent floats on either side of the root
    # ITP's guarantee: one step beyond bisection's at most; on a smooth g under half (bisection: 53 to 61 here)
    assert len(calls) <= steps + 1
    assert not smooth or len(calls) <= steps // 2


_ONE_BELOW = float(np.nextafter(1.0, 0.0))


@pytest.mark.parametrize(
    ("layer_max", "growth", "relay", "verdict"),
    [
        (_ONE_BELOW, 1.0, 0.5, "stable"),  # inside its layer, undamped: the product one float below 1
        (1.0, 1.0, 0.5, "chatters"),  # on the layer's edge: it leaves it
        (0.5, float(np.nextafter(2.0, 0.0)), 0.5, "stable"),  # amplified to one float below the edge
        (0.5, 2.0, 0.5, "chatters"),  # amplified exactly onto the edge
        (1.0, 1.0, _ONE_BELOW, "chatters"),  # a relay one float short of growing
        (1.0, 1.0, 1.0, "diverges"),  # a relay of growth 1: the run diverges
    ],
)
def test_the_layer_verdicts_at_the_layers_edge_and_a_relay_growth_of_one(layer_max, growth, relay, verdict):
    """_verdicts: stable where layer_max < 1 and growth x layer_max < 1 (the visited state, and the deviation
    the sampled loop amplifies, stay strictly inside the layer), else diverges where the relay's growth is
    >= 1 and chatters below; each figure at its edge and one float inside."""
    from nlhinf.design.boundary_layer import _verdicts

    a = lambda x: np.array([x])  # noqa: E731
    (v,) = _verdicts(a(relay), a(1.5), a(growth), a(0.25), a(3.0), a(layer_max), np.zeros((1, 2)))
    assert (v.verdict, v.layer_max, v.growth, v.relay_growth) == (verdict, layer_max, growth, relay)


def test_the_layer_grid_runs_from_zero_to_the_duration_itself(two_link):
    """_grid's 0 <= t <= duration: the first grid time is 0 and the last the duration itself; the refined
    times past the duration (an event plus 2^k periods) are left out."""
    from nlhinf.design.boundary_layer import _grid

    t = _grid(two_link)
    assert t[0] == 0.0 and t[-1] == two_link.timing.duration and np.all(np.diff(t) > 0)
    assert two_link.timing.period * 2.0**39 > two_link.timing.duration  # some refined times were cut


@pytest.mark.parametrize(("step", "torque"), [(-1, 0.0), (0, 3.0), (1, 3.0)])
def test_a_disturbance_acts_on_the_layer_grid_from_1e12_s_before_its_start(step, torque):
    """_disturbance_torques' t >= start - 1e-12: a grid time exactly 1e-12 s before a step's start (1 s) carries
    its 3 N m on its joint, as one float after; one float before it does not."""
    from types import SimpleNamespace

    from nlhinf.design.boundary_layer import _disturbance_torques
    from nlhinf.model.scenario import Disturbance

    edge = 1.0 - 1e-12
    t = np.array([float(np.nextafter(edge, step * np.inf)) if step else edge])
    sc = SimpleNamespace(robot=SimpleNamespace(n=2), disturbances=(Disturbance(joint=1, torque=3.0, start=1.0),))
    assert _disturbance_torques(sc, t).tolist() == [[0.0, torque]]


def test_the_payload_is_on_the_plant_from_its_pickup_time_itself():
    """_plant_terms' t >= payload.time: at the pickup time (3 s on arm_ur5) the plant's inertia holds the
    payload, as one float after; one float before it, the plant's M is the bare arm's."""
    from nlhinf.design.boundary_layer import _plant_terms

    sc = load_scenario("arm_ur5")
    at = sc.payload.time
    M = {}
    for name, time in (("before", np.nextafter(at, 0.0)), ("at", at), ("after", np.nextafter(at, np.inf))):
        t = np.array([float(time)])
        q, qd, _ = sc.reference.sample(t)
        M[name] = _plant_terms(sc, {}, t, q, qd)[0][0]
    np.testing.assert_allclose(M["at"], M["after"], rtol=0, atol=1e-12)
    assert M["at"][1, 1] > M["before"][1, 1] + 0.1  # the shoulder lift carries 5 kg more


@pytest.mark.parametrize("slope", [0.0, 1.0])
def test_the_fixed_point_is_its_lower_bound_where_g_is_zero_there(slope):
    """_fixed_point's doubling while g(hi) > 0: a law xi(x) = 2 + slope |ed| gives, at slope 0, g(lo) = 0 at
    lo = 2 itself, so no doubling is done and the fixed point is 2 exactly (at g >= 0, doubling past it, the
    narrowing of [2, 4] ends one float above); at slope 1, g(lo) > 0 and the fixed point lies above 2, the
    first float where g <= 0."""
    from nlhinf.design.boundary_layer import _fixed_point

    def law(x, n):
        return 2.0 + slope * np.abs(x[:, 0])

    EK0, EBP = np.array([[[10.0, 100.0, 0.0]]]), np.array([[[1.0, 0.0, 0.0]]])
    eta, e, z = np.ones((1, 1)), np.zeros((1, 1)), np.zeros((1, 1))
    xi, x = _fixed_point(EK0, EBP, eta, e, z, law, 2000)

    def g(v):
        return law(np.array([[1.0 / (10.0 + v), 0.0, 0.0]]), 1)[0] - v

    if slope == 0.0:
        assert xi.tolist() == [2.0]
    else:
        assert xi[0] > 2.0 and g(xi[0]) <= 0.0 < g(float(np.nextafter(xi[0], 0.0)))
    assert x[0, 0] == pytest.approx(1.0 / (10.0 + xi[0]), rel=1e-15)


@pytest.mark.parametrize("seed", [None, 0])
def test_the_reduced_models_unmodelled_acceleration_is_the_plants_own_friction_included(seed):
    """The reduced model's eta, at a grid point where every joint moves, is the acceleration error MuJoCo
    itself gives the plant under the nominal computed torque ``Mh qdd_r + Nh`` and the disturbances (fresh
    set 5, d1: Coulomb friction added instead of subtracted passed every test, since no test held eta to the
    plant with friction). The RM-10 has friction on every joint; sliding, MuJoCo's friction constraint is
    saturated at exactly the frictionloss, so the two agree to rounding (the nominal plant, and seed 0's)."""
    import mujoco

    from nlhinf.control.controllers import RNLPID
    from nlhinf.control.frozen import frozen_terms
    from nlhinf.design.boundary_layer import _disturbance_torques, _setup

    sc, design = _design("rm10")
    factors = {} if seed is None else draw_factors(sc.uncertainty.parameters, sc.uncertainty.fraction, seed)
    setup = _setup(sc, design, [factors], RNLPID)
    q, qd, qdd = sc.reference.sample(setup.t)
    i = int(np.argmax(np.abs(qd).min(axis=1)))  # every joint sliding
    assert np.abs(qd[i]).min() > 0.5
    terms = frozen_terms(sc.nominal_model(), design, q[i : i + 1], qd[i : i + 1])
    model = sc.plant_from_factors(factors).model
    data = mujoco.MjData(model)
    data.qpos[:], data.qvel[:] = q[i], qd[i]
    data.qfrc_applied[:] = terms.M[0] @ qdd[i] + terms.N[0] + _disturbance_torques(sc, setup.t)[i]
    mujoco.mj_forward(model, data)
    assert np.abs(data.qfrc_constraint).tolist() == model.dof_frictionloss.tolist()  # saturated: exactly fc
    np.testing.assert_allclose(setup.eta[0, i], data.qacc - qdd[i], rtol=1e-9, atol=1e-9)
