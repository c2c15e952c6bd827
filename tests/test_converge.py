"""nlhinf.converge: every shipped scenario runs at the cheapest physics that agrees with a 16x finer RK4."""

import pytest

from nlhinf.converge import CANDIDATES, TOLERANCE, converge
from nlhinf.design import make_design
from nlhinf.scenarios import load_scenario


@pytest.mark.parametrize(
    "name, seeds, controllers",
    [
        ("two_link", (0,), ("nlpid", "rnlpid")),
        pytest.param("rm10_rule", (0,), ("pid", "nlpid", "rnlpid"), marks=pytest.mark.slow),
        pytest.param("rm10", (0,), ("pid", "nlpid"), marks=pytest.mark.slow),
        pytest.param("rm10_gearless", (0,), ("pid", "nlpid"), marks=pytest.mark.slow),
    ],
)
def test_the_shipped_physics_is_the_cheapest_converged_setting(name, seeds, controllers):
    sc = load_scenario(name)
    shipped = (sc.timing.integrator, sc.timing.physics_substeps)
    cost = {"euler": 1, "implicitfast": 1, "rk4": 4}
    cheaper = tuple(c for c in CANDIDATES if cost[c[0]] * c[1] < cost[shipped[0]] * shipped[1])
    result = converge(sc, make_design(sc), seeds=seeds, candidates=(*cheaper, shipped), controllers=controllers)
    assert result.worst(shipped) <= TOLERANCE, result.errors[shipped]
    for c in cheaper:  # nothing cheaper agrees as well
        assert result.worst(c) > TOLERANCE, (c, result.errors[c])
