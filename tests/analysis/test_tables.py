"""nlhinf.analysis.tables: the tables' rules at their edges, from hand-made bench data."""

import math

import pytest

from ..app.test_arms import ur5_bench_data


@pytest.mark.parametrize("alpha, cell", [(math.nextafter(1.0, 0.0), "yes, α = 1"), (1.0, "no: α = 1"),
                                         (math.nextafter(1.0, 2.0), "no: α = 1")])  # fmt: skip
def test_an_arm_is_designable_only_for_an_alpha_below_one(monkeypatch, alpha, cell):
    """The RNL PID's bounds need alpha < 1 over the box (hypothesis 2): the cross-robot table calls an arm
    designable one float below 1 and not at 1 itself, though both print as 1 (alpha stood in for the box's:
    what is tested is the column's rule)."""
    import nlhinf.analysis.tables as tables
    import nlhinf.control.bounds
    from nlhinf.app.docs import block

    monkeypatch.setattr(nlhinf.control.bounds, "box_alpha", lambda sc, nominal: alpha)
    monkeypatch.setattr(tables, "_ALPHA", {})
    (row,) = [line for line in block("arms", ur5_bench_data()).splitlines() if "`ur5`" in line]
    designable = row.split(" | ")[7]
    assert designable == f"{cell} over the box of 7 parameters" + ("" if alpha < 1 else " (≥ 1)")
