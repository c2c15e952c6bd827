"""nlhinf.design.stability: the sampled-data prediction against simulation, both ways, and the design rules."""

import dataclasses

import numpy as np
import pytest

from nlhinf.app.scenario_files import load_scenario
from nlhinf.control.controllers import BUILTIN
from nlhinf.design.checked import make_design, min_boundary_layer, min_control_weight, prepare, rule_context
from nlhinf.design.stability import predict, zoh_error_map
from nlhinf.errors import ScenarioError
from nlhinf.loop.batch import simulate_batch
from nlhinf.loop.sim import simulate

from ..conftest import thin_layer
from ..control.test_bounds import whole_box_bounds


def test_zoh_map_is_the_exact_discretisation_of_the_double_integrator():
    from scipy.linalg import expm

    n, Ts = 2, 1e-3
    rng = np.random.default_rng(0)
    K, E = rng.normal(size=(n, 3 * n)), np.eye(n) + 0.1 * rng.normal(size=(n, n))
    # continuous [ed, e] with held input u = -E K x_k: augment and take expm
    A = np.zeros((3 * n, 3 * n))
    A[n : 2 * n, :n] = np.eye(n)
    Bu = np.vstack([np.eye(n), np.zeros((2 * n, n))])
    aug = np.zeros((4 * n, 4 * n))
    aug[: 3 * n, : 3 * n] = A
    aug[: 3 * n, 3 * n :] = Bu
    Phi = expm(aug * Ts)
    Ad, Bd = Phi[: 3 * n, : 3 * n], Phi[: 3 * n, 3 * n :]
    Ad[2 * n :] = 0
    Ad[2 * n :, n : 2 * n] = Ts * np.eye(n)  # the controller's Euler integral
    Ad[2 * n :, 2 * n :] = np.eye(n)
    Bd[2 * n :] = 0
    np.testing.assert_allclose(zoh_error_map(K, E, Ts), Ad - Bd @ E @ K, rtol=0, atol=1e-14)


def test_paper_weights_at_1khz_predicted_unstable_and_diverge(paper):
    sc = paper.replace(timing=dict(control_rate=1000.0, physics_substeps=4))
    # prepare without its policy: make_design(sc) and predict(sc, design) for every registered controller, kept
    # in this run's design cache, from which the refusing prepare below reads them (its key leaves out the policy)
    design, pred = prepare(sc, policy=False)
    assert set(pred.unstable()) == set(BUILTIN)
    for c in ("pid", "nlpd", "nlpid", "rnlpid"):
        tape = simulate(scenario=sc, controller=c, seed=0, design=design)
        assert tape.diverged, c
    with pytest.raises(ScenarioError, match="predicted unstable"):
        prepare(sc.replace(stability=dict(action="refuse")))


def test_shipped_1khz_scenario_predicted_stable_and_stays_bounded(two_link, two_link_design):
    # prepare's prediction is predict(two_link, make_design(two_link)) for every registered controller, kept in
    # this run's design cache (the sweeps and the cache's own tests ask for it too)
    pred = prepare(two_link)[1]
    assert not pred.unstable() and not pred.chattering()
    assert min(pred.min_real.values()) >= 0
    # Bound on a stable run: even without integral action (NL PD) a persistent
    # torque d settles at e = wu^2 w1/w2 d (test_sim); the plant's gravity error
    # over the whole +-20 % box adds at most gamma_g(box) to the 7 N m step.
    gamma_g = whole_box_bounds(two_link).gamma_g  # compute_bounds over the whole box, once per run
    bound = two_link.weights.R[0, 0] * np.sqrt(two_link.weights.Q1[0, 0] / two_link.weights.Q2[0, 0]) * (7.0 + gamma_g)
    # one lockstep batch: each run's numbers are its single run's to the bit (tests/loop/test_batch.py)
    runs = [(c, seed) for seed in (0, 1) for c in BUILTIN]
    for (c, seed), tape in zip(runs, simulate_batch(scenario=two_link, runs=runs, design=two_link_design)):
        assert not tape.diverged, (c, seed)
        assert np.abs(tape.e).max() < bound, (c, seed, bound)


def test_paper_rate_linear_loops_stable_and_the_computed_rnl_pid_predicted_to_diverge(paper):
    design = make_design(paper)
    pred = predict(paper, design)
    # at 50 kHz every loop is stable, the printed RNL PID's boundary layer included (at x = 0; the check at the
    # states a run visits is in tests/design/test_boundary_layer.py)
    assert pred.unstable() == [] and pred.chattering() == []
    assert max(pred.radius.values()) < 1 and pred.layer_radius["rnlpid"] < 1
    computed = load_scenario("two_link_paper_computed")
    cdesign = make_design(computed)
    cpred = predict(computed, cdesign, controllers=("rnlpid",))
    assert cpred.unstable() == ["rnlpid"] and cpred.chattering() == ["rnlpid"] and cpred.relay_growth["rnlpid"] > 1
    # it does: the relay runs away within milliseconds
    short = computed.replace(timing=dict(duration=0.05))
    tape = simulate(scenario=short, controller="rnlpid", seed=0, design=cdesign)
    assert tape.diverged and tape.diverged_time < 0.001
    slower = paper.replace(timing=dict(control_rate=40000.0))
    assert "pid" in predict(slower, make_design(slower), controllers=("pid",)).unstable()


@pytest.mark.parametrize("wu, diverges", [(1.0, False), (0.3, True)])
def test_relay_growth_predicts_whether_a_chattering_rnl_pid_diverges(two_link, wu, diverges):
    sc = thin_layer(two_link, wu)
    design = make_design(sc)
    pred = predict(sc, design, controllers=("rnlpid",))
    assert pred.chattering() == ["rnlpid"]
    assert ("rnlpid" in pred.unstable()) == diverges
    tape = simulate(scenario=sc, controller="rnlpid", seed=0, design=design)
    assert tape.diverged == diverges
    if not diverges:  # bounded, but it is chatter: the torque flips every sample
        assert np.abs(np.diff(np.sign(np.diff(tape.tau[:, 0])))).mean() > 1.0


def test_shipped_1khz_weights_and_epsilon_follow_the_rule(two_link, two_link_design):
    # both rules at the same checked states: their context computed once (as rule_values shares it)
    context = rule_context(two_link, two_link_design.bounds)
    wu = min_control_weight(two_link, two_link_design.bounds, context=context)
    assert two_link.weights.R == pytest.approx(wu**2 * np.eye(2), rel=1e-12)
    eps = min_boundary_layer(two_link, two_link_design, context=context)
    assert two_link.robust.epsilon == pytest.approx(eps, rel=1e-12)
    # the rule is tight: one step of rounding below it, a mode flips sign
    smaller = dataclasses.replace(
        two_link, weights=dataclasses.replace(two_link.weights, R=(wu - 0.001) ** 2 * np.eye(2))
    )
    pred = predict(smaller, make_design(smaller, bounds=two_link_design.bounds), controllers=("nlpid", "pid", "nlpd"))
    assert min(pred.min_real.values()) < 0


def _prediction(radius, excess, layer_radius=0.5, layer_excess=0.5, relay_growth=0.5):
    """A Prediction of one controller ("c") with the given figures (the rest irrelevant to the verdicts)."""
    from nlhinf.design.stability import LayerPrediction, LoopPrediction, Prediction

    layer = LayerPrediction(layer_radius, 0.0, layer_excess, relay_growth)
    return Prediction({"c": LoopPrediction(radius, 0.0, excess, 0.0, layer)}, 1000.0)


_TOL = 1.0 + 1e-3  # 1 + EXCESS_TOL, the transient growth a loop may show and still be called stable
_BELOW = lambda x: float(np.nextafter(x, 0.0))  # noqa: E731


@pytest.mark.parametrize(
    "figures, unstable, chattering, runaway",
    [
        ((1.0, _TOL), True, False, False),  # radius 1 and the excess at its tolerance: unstable
        ((_BELOW(1.0), 5.0), False, False, False),  # a radius below one is stable whatever the excess
        ((1.0, _BELOW(_TOL)), False, False, False),  # an excess below the tolerance is stable whatever the radius
        ((0.5, 0.5, 1.0, _TOL, 1.0), True, True, True),  # a chattering layer whose relay grows (factor 1)
        ((0.5, 0.5, 1.0, _TOL, _BELOW(1.0)), False, True, False),  # chatters, the relay decays: not unstable
        ((0.5, 0.5, _BELOW(1.0), _TOL, 1.0), False, False, True),  # a relay that would grow, in a layer that
        ((0.5, 0.5, 1.0, _BELOW(_TOL), 1.0), False, False, True),  # does not chatter: stable
    ],
)
def test_the_stability_verdicts_at_radius_one_growth_one_and_the_excess_tolerance(
    figures, unstable, chattering, runaway
):
    """Stable means radius < 1 or excess < 1 + EXCESS_TOL; a layer chatters by the same test on its own
    figures; the relay runs away at growth >= 1; a loop is unstable if it is not stable, or if it chatters with
    a relay that runs away. Each figure exactly at its edge and one ulp below."""
    from nlhinf.design.stability import EXCESS_TOL

    assert _TOL == 1.0 + EXCESS_TOL
    p = _prediction(*figures)
    assert (p.unstable(), p.chattering(), p.runaway()) == (["c"] * unstable, ["c"] * chattering, ["c"] * runaway)


@pytest.mark.parametrize("alpha, refused", [(1.0, True), (float(np.nextafter(1.0, 0.0)), False)])
def test_the_rnl_pid_is_undesignable_from_alpha_one(two_link_design, alpha, refused):
    """Hypothesis 2 of Section 5.1 is alpha < 1: at alpha = 1 the RNL PID is refused with the figure, one ulp
    below it is designed."""
    from nlhinf.control.controllers import CONTROLLERS

    design = dataclasses.replace(two_link_design, bounds=dataclasses.replace(two_link_design.bounds, alpha=alpha))
    why = CONTROLLERS["rnlpid"].undesignable(design)
    assert (why is not None) == refused
    if refused:
        assert why.startswith("alpha = sup ||M^-1 Mhat - I|| = 1 >= 1 over the uncertainty box")


@pytest.mark.parametrize(
    "radius, excess, says",
    [
        (1.0, _TOL, "spectral radius 1; raise control_rate"),  # unstable as a linear loop: its radius
        (_BELOW(1.0), _TOL, "its boundary layer chatters"),  # a stable linear loop: the layer is why
        (1.0, _BELOW(_TOL), "its boundary layer chatters"),
    ],
)
def test_why_unstable_names_the_radius_from_radius_one_and_the_excess_tolerance(radius, excess, says):
    """why_unstable's radius < 1 or excess < 1 + EXCESS_TOL: a loop exactly at radius 1 and the excess
    tolerance is unstable by its radius and the phrase says so; one ulp below either, the linear loop is
    stable and the phrase blames the chattering layer (its relay growth 1.5)."""
    p = _prediction(radius, excess, 1.0, _TOL, 1.5)
    assert p.why_unstable("c").startswith(says)
    assert p.unstable() == ["c"]


@pytest.mark.parametrize("above, refused", [(-1, False), (0, False), (1, True)])
def test_the_sampled_data_check_is_refused_only_above_its_cap(two_link, monkeypatch, above, refused):
    """refuse_slow_check's seconds > MAX_CHECK_SECONDS: an estimate of exactly the 600 s cap is taken, as is one
    float below it; one float above it is refused in a ScenarioError giving the estimate and the cap."""
    from nlhinf.design import stability

    cap = stability.MAX_CHECK_SECONDS
    seconds = {-1: np.nextafter(cap, 0.0), 0: cap, 1: np.nextafter(cap, np.inf)}[above]
    monkeypatch.setattr(stability, "check_seconds", lambda scenario, plants=0: (float(seconds), 7, 6))
    if refused:
        with pytest.raises(ScenarioError, match=r"solve 7 eigenvalue problems of size 6 .* about 600 s .* 600 s cap"):
            stability.refuse_slow_check(two_link)
    else:
        assert stability.refuse_slow_check(two_link) is None


@pytest.mark.parametrize("second, state", [(np.nextafter(0.5, 0.0), 1), (0.5, 0), (np.nextafter(0.5, 1.0), 0)])
def test_the_largest_excess_reports_the_first_state_that_reaches_it(second, state):
    """_largest_excess's pruning, flat[idx] >= best: a map whose radius equals the largest excess found so far
    is still examined (its excess, stable continuous loops: its radius, may tie), so a tie at state 0 found
    in a later chunk is reported as the first state with it; one float below it, state 1 alone holds it."""
    from nlhinf.design.stability import _largest_excess

    rho = np.array([[0.1, 0.5], [second, 0.1]])  # (vertices, states); one map per chunk, largest radius first
    cont = np.broadcast_to(-np.eye(2), (2, 2, 2, 2))  # continuous loops at -1: excess = radius
    assert _largest_excess(rho, cont, 1e-3, chunk=1) == (max(0.5, float(second)), state)


@pytest.mark.parametrize("second, state", [(np.nextafter(0.5, 0.0), 0), (0.5, 0), (np.nextafter(0.5, 1.0), 1)])
def test_the_largest_excess_keeps_the_states_that_tie_it(second, state):
    """_largest_excess's ex.max() > best: a later chunk that only ties the largest excess adds its states to
    those with it (state 0 found first stays the answer); one float above it replaces them (state 1)."""
    from nlhinf.design.stability import _largest_excess

    rho = np.array([[0.5, second]])
    cont = np.broadcast_to(-np.eye(2), (1, 2, 2, 2))
    assert _largest_excess(rho, cont, 1e-3, chunk=1) == (max(0.5, float(second)), state)


@pytest.mark.parametrize("side", [-1, 0, 1])
def test_min_real_part_stops_early_only_strictly_below_its_threshold(side):
    """min_real_part's worst < below: a first vertex whose smallest real part equals ``below`` (or is one float
    above it) does not stop the search, and the second vertex's smaller real part is returned; ``below`` one
    float above the first vertex's, the search stops there (any value below it answers the question)."""
    from nlhinf.design.stability import min_real_part

    gains = np.array([[[20.0, 100.0, 50.0]]])
    ratios = np.array([[[[1.0]]], [[[10.0]]]])
    first, both = min_real_part(gains, ratios[:1], 1e-3), min_real_part(gains, ratios, 1e-3)
    assert both < first
    below = float(np.nextafter(first, side * np.inf)) if side else first
    assert min_real_part(gains, ratios, 1e-3, below=below) == (first if side > 0 else both)
