"""nlhinf.sweep.converge: every shipped scenario runs at the cheapest physics that agrees with a 16x finer RK4."""

import numpy as np
import pytest

from nlhinf.app.scenario_files import load_scenario
from nlhinf.design.checked import make_design
from nlhinf.sweep.converge import CANDIDATES, EVALUATIONS, TOLERANCE, converge


@pytest.mark.parametrize(
    "name, seeds, controllers",
    [
        # a check of the shipped data (each case runs a 16x finer reference): make test-all
        pytest.param("two_link", (0,), ("nlpid", "rnlpid"), marks=pytest.mark.slow),
        pytest.param("rm10_rule", (0,), ("pid", "nlpid", "rnlpid"), marks=pytest.mark.slow),
        pytest.param("rm10", (0,), ("pid", "nlpid"), marks=pytest.mark.slow),
        pytest.param("rm10_gearless", (0,), ("pid", "nlpid"), marks=pytest.mark.slow),
        # the real arms, with the controller that decided each one's setting (their files say which)
        pytest.param("arm_ur5", (0,), ("pid", "nlpid"), marks=pytest.mark.slow),
        pytest.param("arm_z1", (0,), ("pid", "nlpid"), marks=pytest.mark.slow),
        pytest.param("arm_ur10", (0,), ("pid", "nlpid"), marks=pytest.mark.slow),
        pytest.param("arm_panda", (0,), ("nlpd",), marks=pytest.mark.slow),
        pytest.param("arm_so101", (0,), ("pid",), marks=pytest.mark.slow),
        pytest.param("arm_gen3", (0,), ("pid",), marks=pytest.mark.slow),
        pytest.param("arm_iiwa14", (0,), ("pid",), marks=pytest.mark.slow),
        pytest.param("arm_lite6", (0,), ("nlpd",), marks=pytest.mark.slow),
        pytest.param("arm_wx250s", (0,), ("nlpd",), marks=pytest.mark.slow),
        pytest.param("arm_xarm7", (0,), ("rnlpid",), marks=pytest.mark.slow),
    ],
)
def test_the_shipped_physics_is_the_cheapest_converged_setting(name, seeds, controllers):
    sc = load_scenario(name)
    shipped = (sc.timing.integrator, sc.timing.physics_substeps)
    cheaper = tuple(c for c in CANDIDATES if EVALUATIONS[c[0]] * c[1] < EVALUATIONS[shipped[0]] * shipped[1])
    result = converge(sc, make_design(sc), seeds=seeds, candidates=(*cheaper, shipped), controllers=controllers)
    assert result.worst(shipped) <= TOLERANCE, result.errors[shipped]
    for c in cheaper:  # nothing cheaper agrees as well
        assert result.worst(c) > TOLERANCE, (c, result.errors[c])


def test_converge_announces_its_runs_and_force_evaluations_before_any_work(tmp_path, capsys):
    """A scenario whose reference costs hours says so first (issue 18, K-list: converge without a word)."""
    from nlhinf.app.cli import main

    from ..app.test_cli import GOOD, write

    path = write(tmp_path, GOOD.replace("duration = 0.2", "duration = 0.02").replace("start = 0.1", "start = 0.01"))
    assert main(["converge", path, "--seeds", "1"]) == 0
    err = capsys.readouterr().err.splitlines()
    # 4 controllers x 1 seed x (the RK4 x 32 reference + 9 candidates); 20 periods each;
    # force evaluations per period: 4 * 32 + (1 + 1 + 1 + 2 + 4 + 4 + 8 + 12 + 16) = 177, times 4 runs of 20 periods
    assert err[0].startswith("converge s: 40 runs of 20 control periods (800 in all), 1.42e+04 MuJoCo force")
    assert [line.split(":")[0].strip() for line in err[1:]] == [f"{i}/10" for i in range(1, 11)]
    assert err[1].endswith("rk4 x 32 done")


@pytest.mark.parametrize(
    "euler, cheapest",
    [
        (TOLERANCE, ("euler", 1)),  # exactly at the tolerance: within it, and the cheapest
        (float(np.nextafter(TOLERANCE, 0.0)), ("euler", 1)),
        (float(np.nextafter(TOLERANCE, np.inf)), ("rk4", 1)),  # one ulp past it: the next cheapest that agrees
    ],
)
def test_a_candidate_exactly_at_the_tolerance_is_within_it(euler, cheapest):
    """ "Within TOLERANCE" is ``worst <= TOLERANCE``: Euler x 1 (1 force evaluation per period) at the tolerance
    itself is the cheapest converged setting, and the table marks it; one ulp past it, RK4 x 1 (4 evaluations,
    difference 0) is. The differences are given, not computed, so the edge is hit exactly."""
    from nlhinf.sweep.converge import Convergence, format_convergence

    result = Convergence(
        "s", ("rk4", 16), {("euler", 1): {"pid": euler, "nlpid": 0.0}, ("rk4", 1): {"pid": 0.0, "nlpid": 0.0}}
    )
    assert result.cheapest() == cheapest
    rows = {line.split(" | ")[0]: line for line in format_convergence(result, ("rk4", 1)).splitlines()}
    assert rows[f"| {cheapest[0]} x 1"].endswith(
        f"cheapest within {TOLERANCE:g}" + (", shipped |" if cheapest[0] == "rk4" else " |")
    )


def test_run_converge_returns_the_table_it_announced(tmp_path, capsys):
    """The command's library call (issue 32): the plan and each setting's line go to ``note``, the result back."""
    from nlhinf.sweep.converge import Convergence, ConvergeOptions, run_converge

    from ..app.test_cli import GOOD

    sc = load_scenario(write_short(tmp_path, GOOD))
    notes = []
    result = run_converge(sc, ConvergeOptions(seeds=1), note=notes.append)
    assert isinstance(result, Convergence) and set(result.errors) == set(CANDIDATES)
    assert result.reference == ("rk4", 16 * sc.timing.physics_substeps)
    assert notes[0].startswith("converge s: 40 runs of 20 control periods (800 in all)")
    assert notes[1:] == [f"  {i}/10: {s[0]} x {s[1]} done" for i, s in enumerate([result.reference, *CANDIDATES], 1)]
    best = result.cheapest()
    assert best in CANDIDATES and result.worst(best) <= TOLERANCE
    assert capsys.readouterr() == ("", "")


def write_short(tmp_path, good: str) -> str:
    """``good`` cut to 20 ms (its step torque at 10 ms), written to ``tmp_path/s.toml``."""
    path = tmp_path / "s.toml"
    path.write_text(good.replace("duration = 0.2", "duration = 0.02").replace("start = 0.1", "start = 0.01"))
    return str(path)


def test_a_candidates_difference_is_relative_to_the_references_peak_joint_by_joint():
    """The table's figure, recomputed from the two runs' tapes: the largest over the joints of
    |peak - reference peak| / |reference peak|, relative to the 16x finer RK4's peak (not the candidate's:
    a coarse setting whose peak doubles would read 0.5 against its own and 1 against the reference)."""
    from nlhinf.loop.sim import simulate

    sc = load_scenario("two_link").replace(timing=dict(duration=0.5))
    design = make_design(sc)
    cand = ("euler", 1)
    got = converge(sc, design, seeds=(0,), candidates=(cand,), controllers=("pid",)).errors[cand]["pid"]
    peaks = []
    for integrator, substeps in (("rk4", 16 * sc.timing.physics_substeps), cand):
        run = sc.replace(timing=dict(integrator=integrator, physics_substeps=substeps))
        peaks.append(np.abs(simulate(scenario=run, controller="pid", seed=0, design=design).e).max(axis=0))
    ref, peak = peaks
    want = float(np.max(np.abs(peak - ref) / np.abs(ref)))
    assert got == want and want != float(np.max(np.abs(peak - ref) / np.abs(peak)))
