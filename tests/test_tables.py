"""nlhinf.analysis.tables: the tables' rules at their edges, from hand-made bench data."""

import math

import pytest

from nlhinf.io.scenario_files import load_scenario


@pytest.mark.parametrize("alpha, cell", [(math.nextafter(1.0, 0.0), "yes, α = 1"), (1.0, "no: α = 1"),
                                         (math.nextafter(1.0, 2.0), "no: α = 1")])  # fmt: skip
def test_an_arm_is_designable_only_for_an_alpha_below_one(monkeypatch, alpha, cell):
    """The RNL PID's bounds need alpha < 1 over the box (hypothesis 2): the cross-robot table calls an arm
    designable one float below 1 and not at 1 itself, though both print as 1 (alpha stood in for the box's:
    what is tested is the column's rule)."""
    import nlhinf.analysis.tables as tables
    import nlhinf.control.bounds
    from nlhinf.io.docs import block

    monkeypatch.setattr(nlhinf.control.bounds, "box_alpha", lambda sc, nominal: alpha)
    monkeypatch.setattr(tables, "_ALPHA", {})
    sc = load_scenario("arm_ur5")
    runs = [
        ["arm_ur5", c, s, "ok", {"peak_error": [k * (1 + s) * 0.01] * 6, "steady_state_error": [0.001] * 6}]
        for c, k in {"nlpd": 2.0, "nlpid": 1.0, "pid": 1.0, "rnlpid": 0.5}.items()
        for s in range(4)
    ]
    data = {"schema": 1, "seeds": {"arm_ur5": [0, 1, 2, 3]}, "joints": {"arm_ur5": list(sc.robot.joints)}}
    (row,) = [line for line in block("arms", {**data, "runs": runs, "robustness": {}}).splitlines() if "`ur5`" in line]
    designable = row.split(" | ")[7]
    assert designable == f"{cell} over the box of 7 parameters" + ("" if alpha < 1 else " (≥ 1)")
