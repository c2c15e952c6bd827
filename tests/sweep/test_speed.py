"""nlhinf.sweep.speed: the bench's speed section, measured over the workers, reads as measured in one process.

The figures are timings (benchmarks/performance.py measures them); what is tested is which figures the
section holds, for which scenarios, in which order, and what its text says of how they were taken.
"""

import re

import numpy as np
import pytest

from nlhinf.app.scenario_files import load_scenario
from nlhinf.design.checked import prepare
from nlhinf.sweep.speed import speed_section

#: Above 10 kHz the section runs 0.5 s and 0.1 s: the cheapest scenario that measures both loops.
FAST = 'base = "two_link"\nname = "{name}"\ncontrol_rate = 20000.0\n[uncertainty]\nbound_configurations = 3\n'
FAST += "bound_vertices = 4\n"


def _rows(table: str) -> list[list[str]]:
    return [[c.strip() for c in ln.strip("|").split("|")] for ln in table.splitlines() if ln.startswith("| ")]


def test_the_speed_section_over_two_workers_holds_every_scenarios_figures_in_their_order(tmp_path, monkeypatch):
    import nlhinf.sweep.speed

    monkeypatch.setitem(nlhinf.sweep.speed.SECTION_S, "single", (0.1, 0.02))  # timings are not what is tested
    monkeypatch.setitem(nlhinf.sweep.speed.SECTION_S, "batched", (0.05, 0.01))
    scenarios, designs = [], {}
    for name in ("b", "a"):
        path = tmp_path / f"{name}.toml"
        path.write_text(FAST.format(name=name))
        sc = load_scenario(str(path))
        scenarios.append(sc)
        designs[name] = prepare(sc)[0]
    side_by_side = "; 2 scenarios measured side by side, a process each:"
    for workers, chosen, clause in ((1, scenarios[:1], ":"), (2, scenarios, side_by_side)):
        text = speed_section(chosen, designs, workers=workers)
        first = text.splitlines()[0]
        assert first.endswith("(0.5 s above 10 kHz)" + clause), first
        tables = [t for t in text.split("\n\n") if t.startswith("| scenario")]
        assert len(tables) == 2
        for table in tables:
            rows = _rows(table)
            assert [r[0] for r in rows[1:]] == ["b", "a"][: len(chosen)]  # the scenarios' order, not the workers'
            for r in rows[1:]:
                assert float(r[1]) > 0  # the bare plant, simulated s per wall s
                for cell in r[2:]:  # each controller's speed and its ratio to the bare plant
                    assert re.fullmatch(r"\d+\.\d\d \(\d+\.\d\d\)", cell), cell


@pytest.mark.parametrize(
    ("workers", "count", "clause"),
    [(1, 1, ":"), (1, 2, ":"), (2, 1, ":"), (2, 2, "; 2 scenarios measured side by side, a process each:")],
)
def test_the_speed_section_says_side_by_side_only_for_two_workers_and_two_scenarios(
    monkeypatch, workers, count, clause
):
    """speed_section's workers > 1 and len(measured) > 1: one worker, or one scenario, is measured alone (the
    first line ends in a colon); two of each, side by side. The measurement and its tables are stubbed: the
    sentence is what is tested."""
    from types import SimpleNamespace

    import nlhinf.sweep.speed as speed

    monkeypatch.setattr(speed, "_both_loops", lambda sc, design: ({}, {}))
    monkeypatch.setattr(speed, "format_speed", lambda figures: "| scenario |")
    scenarios = [SimpleNamespace(name=f"s{i}") for i in range(count)]
    text = speed_section(scenarios, {sc.name: None for sc in scenarios}, workers=workers)
    assert text.splitlines()[0].endswith("(0.5 s above 10 kHz)" + clause)


@pytest.mark.parametrize(("step", "single", "batched"), [(-1, 2.0, 1.0), (0, 2.0, 1.0), (1, 0.5, 0.1)])
def test_the_speed_sections_runs_are_shorter_only_above_10_khz(monkeypatch, step, single, batched):
    """_both_loops' control_rate > 1e4: at exactly 10 kHz (and one float below) the section runs 2 s one at a
    time and 1 s batched; one float above, 0.5 s and 0.1 s (SECTION_S), as the section's sentence says."""
    from types import SimpleNamespace

    import nlhinf.sweep.speed as speed

    taken = []
    monkeypatch.setattr(speed, "measure_speed", lambda sc, design, duration: taken.append(duration))
    monkeypatch.setattr(speed, "measure_batch_speed", lambda sc, design, duration, **kw: taken.append(duration))
    rate = float(np.nextafter(1e4, step * np.inf)) if step else 1e4
    speed._both_loops(SimpleNamespace(timing=SimpleNamespace(control_rate=rate)), None)
    assert taken == [single, batched]
