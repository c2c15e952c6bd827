"""nlhinf.control.bounds against an independent closed-form evaluation for the 2-link arm."""

import dataclasses
import itertools

import numpy as np
import pytest

from nlhinf.control.bounds import box_vertices, compute_bounds
from nlhinf.control.controllers import Bounds
from nlhinf.design.checked import cached, design_key
from nlhinf.model.dynamics import NominalModel
from nlhinf.model.robots import Target

from ..model.test_dynamics import paper_terms

NAMES = ("m1", "m2", "l1", "lc1", "lc2", "I1", "I2")
NOMINAL = dict(zip(NAMES, (3.0, 3.0, 1.0, 0.5, 0.5, 0.2536, 0.2536)))


def whole_box_bounds(two_link) -> Bounds:
    """compute_bounds of two_link over the whole +-20 % box (every parameter, not the masses and inertias only),
    kept in this run's design cache (tests/conftest.py): three tests in two files read it, and it costs a
    second (all 256 vertices of the 8 parameters). The cache gives the computed Bounds back bit for bit
    (tests/design/test_design.py)."""
    whole = two_link.replace(uncertainty=dict(bound_parameters=two_link.uncertainty.parameters))
    compute = lambda: compute_bounds(whole, NominalModel.from_robot(two_link.robot))  # noqa: E731
    return cached("test-bounds", design_key(whole), compute, Bounds)


def closed_form_bounds(scenario):
    t = np.linspace(0.0, scenario.timing.duration, scenario.uncertainty.bound_configurations)
    qs = np.unique(np.round(scenario.reference.sample(t)[0], 12), axis=0)
    a = np.linspace(0.0, np.pi, scenario.uncertainty.bound_directions, endpoint=False)
    U = np.stack([np.cos(a), np.sin(a)], axis=1)
    names = scenario.uncertainty.bound_parameters
    nominal = tuple(NOMINAL[k] for k in NAMES)
    alpha = mbar = gv = gg = 0.0
    for signs in itertools.product((-1, 1), repeat=len(names)):
        f = dict(zip(names, 1 + scenario.uncertainty.fraction * np.array(signs)))
        p = tuple(NOMINAL[k] * f.get(k, 1.0) for k in NAMES)
        for q in qs:
            M, _, G = paper_terms(p, q, np.zeros(2))
            Mh, _, Gh = paper_terms(nominal, q, np.zeros(2))
            alpha = max(alpha, np.linalg.norm(np.linalg.solve(M, Mh) - np.eye(2), 2))
            mbar = max(mbar, 1 / np.linalg.eigvalsh(M).min())
            gg = max(gg, np.linalg.norm(G - Gh))
            dc = [paper_terms(p, q, u)[1] @ u - paper_terms(nominal, q, u)[1] @ u for u in U]
            gv = max(gv, np.linalg.norm(dc, axis=1).max())
    return alpha, mbar, gv, gg


def test_bounds_equal_closed_form_sup_over_the_same_samples(two_link):
    b = compute_bounds(two_link, NominalModel.from_robot(two_link.robot))
    alpha, mbar, gv, gg = closed_form_bounds(two_link)
    assert b.alpha == pytest.approx(alpha, abs=1e-9)
    assert b.M_bar == pytest.approx(mbar, abs=1e-9)
    assert b.gamma_v == pytest.approx(gv, abs=1e-9)
    assert b.gamma_g == pytest.approx(gg, abs=1e-9)
    assert b.gamma_d == 0.0
    # the design box (masses and inertias) satisfies hypothesis 2 of Section 5.1
    assert b.alpha < 1


def test_Q_max_is_the_quintic_peak_acceleration(two_link):
    b = compute_bounds(two_link, NominalModel.from_robot(two_link.robot))
    # |qdd| peaks at s = 1/2 - sqrt(3)/6 with value 10 d / (sqrt(3) T^2) per joint
    d, T = np.pi / 4, 2.0
    exact = np.sqrt(2) * 10 * d / (np.sqrt(3) * T**2)
    # sampled at 1 kHz: the grid misses the peak by at most (Ts/2)^2 |qdddd| / 2
    assert b.Q_max == pytest.approx(exact, abs=1e-5)
    assert b.Q_max <= exact + 1e-12


def test_whole_box_violates_alpha_below_one(two_link):
    """Why the shipped scenarios bound over masses and inertias only (README)."""

    assert whole_box_bounds(two_link).alpha > 1


def test_the_printed_constants_against_the_computed_ones(two_link):
    """The README's reading of Section 6's printed bounds, each from a computed value.

    * the printed gamma_v = 26.683 is the gravity bound sup ||Delta G|| over the
      whole +-20 % box (26.695), not a velocity bound: the two constants are
      evidently swapped;
    * the printed M_bar = 3.5981 lies below the nominal ||Mhat^-1|| at q2 = 0
      alone, so it is no supremum over the configurations the arm visits;
    * the printed Q_max = 6.505 is four times the quintic's peak ||qdd_r||.
    """

    nominal = NominalModel.from_robot(two_link.robot)
    b = whole_box_bounds(two_link)
    assert b.gamma_g == pytest.approx(26.683, rel=1e-3)
    nominal.update(np.zeros(2), np.zeros(2))
    inv_norm = 1 / np.linalg.eigvalsh(nominal.M).min()
    assert inv_norm == pytest.approx(4.983, abs=5e-4) and inv_norm > 3.5981
    assert b.Q_max == pytest.approx(1.603, abs=5e-4) and 6.505 / b.Q_max > 4


@pytest.mark.parametrize("name", ["two_link", "arm_ur5"])
def test_box_alpha_is_the_bounds_alpha_bit_for_bit(name):
    """The docs' designability column reads box_alpha: the same vertices, configurations and matrix functions
    as compute_bounds, so the same float (not merely close)."""
    from nlhinf.app.scenario_files import load_scenario
    from nlhinf.control.bounds import box_alpha

    sc = load_scenario(name)
    assert box_alpha(sc, sc.nominal_model()) == compute_bounds(sc, sc.nominal_model()).alpha


def _with_friction(sc, value):
    """``sc`` with every joint's Coulomb friction (frictionloss) set to ``value``, N m."""
    return sc.replace(robot=dataclasses.replace(sc.robot, overrides=((Target.parse("joint:*.frictionloss"), value),)))


def test_gamma_g_carries_the_coulomb_friction_of_the_box_on_the_rm10(rm10_rule):
    """phi must cover ||Delta N||, and N holds the plant's Coulomb friction, which the nominal model does not:
    gamma_g is sup ||Delta G|| plus the largest ||frictionloss|| over the box's vertices. On the RM-10 (30, 40,
    25, 8, 6, 4 N m, each scaled by its fc factor) gamma_g less that of the same arm without friction is the
    friction's norm at the vertex that scales it most, to 1e-12 (a few vertices and configurations: the
    decomposition holds for any sample, and it costs milliseconds)."""
    small = rm10_rule.replace(uncertainty=dict(bound_configurations=3, bound_vertices=4, bound_directions=4))
    u = small.uncertainty
    friction = small.robot.spec().compile().dof_frictionloss
    np.testing.assert_array_equal(friction, [30.0, 40.0, 25.0, 8.0, 6.0, 4.0])
    coulomb = max(
        np.linalg.norm(friction * [v[f"fc{i + 1}"] for i in range(6)])
        for v in box_vertices(u.bound_parameters, u.fraction, u.bound_vertices)
    )
    with_friction = compute_bounds(small, small.nominal_model()).gamma_g
    frictionless = compute_bounds(_with_friction(small, 0.0), small.nominal_model()).gamma_g
    assert with_friction - frictionless == pytest.approx(coulomb, rel=1e-12)
    assert coulomb > 50.0 and frictionless > 100.0  # both parts weigh: neither hides the other


def test_gamma_g_of_the_two_link_grows_by_the_norm_of_a_friction_added_to_it(two_link):
    """The 2-link has no friction (gamma_g is sup ||Delta G|| alone, as the closed form above); a frictionloss
    of 0.7 N m on both joints, not a bound parameter, adds sqrt(2) 0.7 exactly."""
    rough = _with_friction(two_link, 0.7)
    assert rough.robot.spec().compile().dof_frictionloss.tolist() == [0.7, 0.7]
    plain = compute_bounds(two_link, two_link.nominal_model()).gamma_g
    assert compute_bounds(rough, rough.nominal_model()).gamma_g == pytest.approx(plain + np.hypot(0.7, 0.7), rel=1e-12)


@pytest.mark.parametrize("p, limit, every", [(8, 256, True), (8, 255, False), (3, 8, True), (3, 7, False)])
def test_the_box_is_walked_whole_up_to_the_vertex_limit_itself(p, limit, every):
    """All 2^p vertices when 2^p <= bound_vertices (8 parameters and the default 256: the whole box, each
    vertex once, in sign order); one fewer allowed, that many seeded random vertices instead."""
    names = tuple(f"x{i}" for i in range(p))
    vertices = box_vertices(names, 0.2, limit)
    signs = [tuple(np.sign(v[k] - 1.0) for k in names) for v in vertices]
    if every:
        assert signs == list(itertools.product((-1.0, 1.0), repeat=p))
    else:
        assert len(vertices) == limit and set(signs) < set(itertools.product((-1.0, 1.0), repeat=p))
    assert all(v[k] in (0.8, 1.2) for v in vertices for k in names)
