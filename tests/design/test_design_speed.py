"""The design phase's shortcuts give what the long way gives, bit for bit.

plant_inertia_ratios is memoised per process by the robot's content, the plants, the checked states and
the nominal inertia (never by object identity): a repeat returns the same numbers, and a changed robot
file or box is a new entry. visited_layer marches its three gain scales side by side: each scale's rows
are those of a march of its own.
"""

import dataclasses
import shutil

import numpy as np
import pytest

from nlhinf.design.boundary_layer import visited_layer
from nlhinf.design.checked import make_design
from nlhinf.design.stability import PLANT_MEMO, RATIO_MEMO, frozen_states, plant_inertia_ratios
from nlhinf.model.data import MJCF_DIR
from nlhinf.model.dynamics import RigidBodyDynamics
from nlhinf.model.plant import compile_perturbed
from nlhinf.model.robots import load_robot


def _plants(scenario, count=4):
    return [scenario.factors(s) for s in range(count)]


def _ratios_the_long_way(scenario, q, plants, nominal_scenario=None):
    """E = M^-1 Mhat with a freshly compiled plant per factors (what the memo stands in for)."""
    nominal, zero = (nominal_scenario or scenario).nominal_model(), np.zeros(scenario.robot.n)
    Mh = []
    for qi in q:
        nominal.update(qi, zero)
        Mh.append(nominal.M.copy())
    out = []
    for f in plants:
        plant = RigidBodyDynamics(scenario.robot, compile_perturbed(scenario.robot, f))
        Ms = []
        for qi in q:
            plant.update(qi, zero)
            Ms.append(plant.M.copy())
        out.append(np.linalg.solve(np.array(Ms), np.array(Mh)))
    return np.array(out)


def test_memoised_ratios_are_the_long_ways_bit_for_bit(two_link):
    q = frozen_states(two_link)[1]
    plants = _plants(two_link)
    RATIO_MEMO.clear()
    PLANT_MEMO.clear()
    first = plant_inertia_ratios(two_link, two_link.nominal_model(), q, plants)
    assert len(RATIO_MEMO.keys()) == 1 and len(PLANT_MEMO.keys()) == len(plants)
    first[...] = np.nan  # a caller's copy: the memo keeps its own
    again = plant_inertia_ratios(two_link, two_link.nominal_model(), q, plants)
    assert len(RATIO_MEMO.keys()) == 1
    assert again.tobytes() == _ratios_the_long_way(two_link, q, plants).tobytes()
    # other states, same plants: a new ratio entry from the same compiled plants, still the long way's numbers
    fewer = plant_inertia_ratios(two_link, two_link.nominal_model(), q[::2], plants)
    assert len(RATIO_MEMO.keys()) == 2 and len(PLANT_MEMO.keys()) == len(plants)
    assert fewer.tobytes() == _ratios_the_long_way(two_link, q[::2], plants).tobytes()


def test_a_changed_box_is_a_new_entry(two_link):
    q = frozen_states(two_link)[1]
    wide = plant_inertia_ratios(two_link, two_link.nominal_model(), q)
    keys = set(RATIO_MEMO.keys())
    narrow_box = dataclasses.replace(two_link.uncertainty, fraction=two_link.uncertainty.fraction / 2)
    narrow = plant_inertia_ratios(dataclasses.replace(two_link, uncertainty=narrow_box), two_link.nominal_model(), q)
    assert set(RATIO_MEMO.keys()) - keys
    # the box's vertices move inwards: the inertia ratios' spread about one shrinks
    assert np.abs(narrow - np.eye(2)).max() < np.abs(wide - np.eye(2)).max()


def test_a_changed_robot_file_is_a_new_entry(two_link, tmp_path):
    for name in ("two_link.toml", "two_link.xml"):
        shutil.copy(MJCF_DIR / name, tmp_path / name)
    xml = tmp_path / "two_link.xml"
    text = xml.read_text()
    assert text.count('mass="3"') == 2
    xml.write_text(text.replace('mass="3"', 'mass="4"', 1))  # link1 heavier
    heavier = dataclasses.replace(two_link, robot=load_robot(str(tmp_path / "two_link.toml")))
    q = frozen_states(two_link)[1]
    plants = _plants(two_link, 2)
    base = plant_inertia_ratios(two_link, two_link.nominal_model(), q, plants)
    ratio_keys, plant_keys = set(RATIO_MEMO.keys()), set(PLANT_MEMO.keys())
    # the nominal model keeps the shipped file's inertia: only the plants differ
    other = plant_inertia_ratios(heavier, two_link.nominal_model(), q, plants)
    assert set(RATIO_MEMO.keys()) - ratio_keys and len(set(PLANT_MEMO.keys()) - plant_keys) == len(plants)
    assert other.tobytes() == _ratios_the_long_way(heavier, q, plants, two_link).tobytes()
    assert not np.array_equal(other, base)


@pytest.mark.parametrize("field", ["excess", "growth", "worst_time", "xi_max", "layer_max", "relay_growth"])
def test_the_side_by_side_march_is_the_nominal_march_bit_for_bit(paper, field, _layer_pair):
    banded, alone = _layer_pair
    for b, a in zip(banded, alone):
        assert np.float64(getattr(b, field)).tobytes() == np.float64(getattr(a, field)).tobytes()
        assert b.peak_error.tobytes() == a.peak_error.tobytes()
        assert b.verdict in (a.verdict, "marginal")


@pytest.fixture(scope="module")
def _layer_pair(paper):
    design = make_design(paper)
    plants = [paper.factors(s) for s in (0, 3)]
    return visited_layer(paper, design, plants), visited_layer(paper, design, plants, band=0)


def test_the_bounds_and_alpha_compile_each_vertex_of_the_box_once_between_them(two_link):
    """Issue 32: one memoised builder of a perturbed plant's dynamics (nlhinf.model.perturbed): the Section 5
    bounds, the box's alpha and its top drivers read the same vertices' plants, compiled once per process."""
    from nlhinf.control.bounds import box_alpha, box_vertices, compute_bounds

    u = two_link.uncertainty
    vertices = box_vertices(u.bound_parameters, u.fraction, u.bound_vertices)
    nominal = two_link.nominal_model()
    PLANT_MEMO.clear()
    bounds = compute_bounds(two_link, nominal)
    assert len(PLANT_MEMO.keys()) == len(vertices)
    assert box_alpha(two_link, nominal) == bounds.alpha  # the same plants, the same figure to the bit
    assert len(PLANT_MEMO.keys()) == len(vertices)
