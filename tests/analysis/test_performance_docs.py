"""The performance blocks of docs/performance.md, rendered from a hand-made ``benchmarks/data/performance.json``.

Every figure of a block must be one the test computes from the hand-made data by the definitions of
docs/performance.md (efficiency = bare plants' one-thread wall over the sweep's wall; its ceiling = bare
plants' CPU times the workers over the profile's physics and controllers; ``make bench``'s floor = (bare
plants' + recordings' CPU) over the cores; Drake ratios = the suite's speed over Drake's fastest), and each
verdict must follow from its target. The numbers are chosen so that every derived figure is exact in decimal.
"""

import copy
import importlib.util
import json
import math
import re
from pathlib import Path

import pytest

from nlhinf.analysis.performance import TARGETS, performance_block

ROOT = Path(__file__).resolve().parent.parent.parent
#: A figure as the blocks print them: digits with a decimal point (counts and years are left out).
DECIMAL = re.compile(r"(?<![\w.])\d[\d,]*\.\d+")

#: sweep_profile.py's parts, in the order its --json gives them.
PARTS = ["start-up", "design", "plants", "physics", "controllers", "metrics", "recording", "journal", "speed"]
PARTS += ["robustness", "report", "plots", "other"]

MACHINE = dict(cpu="Test CPU", cores=2, python="3.11.9", mujoco="4.2.0", numpy="2.4.6")
MACHINE.update(load_start=[1.25, 1.0, 1.0], load_end=[2.5, 1.0, 1.0])


def _part(command: str, **data) -> dict:
    return dict(command=command, date="2026-01-02 03:04 UTC", commit="0123456789abcdef", machine=MACHINE, **data)


def _profile_cpu(**parts) -> dict:
    names = ("design", "plants", "physics", "controllers", "metrics", "recording", "journal", "speed", "robustness")
    cpu = dict.fromkeys((*names, "report", "plots", "other"), 0.0)
    cpu.update(parts)
    cpu["total"] = sum(cpu.values())
    return cpu


def performance(
    bench_s: float | None = None,
    wall_s: float = 10.0,
    drake: float = 20.0,
    floor: float | None = None,
    floor_batched: float | None = None,
    equal: float | None = 5.0,
) -> dict:
    """A hand-made performance.json: every part, the bench's wall ``bench_s`` (None: not measured), Drake's
    fastest speed ``drake`` and its equal-accuracy one ``equal`` (None: no row came within the criterion), the
    speeds ``floor`` of the bare plant with the nominal model's calls and ``floor_batched`` of the batched loop's
    counterpart (None: the row is absent, as in a file written before peer_drake.py measured it)."""
    prof = _profile_cpu(physics=6.0, controllers=4.0, recording=1.5, other=0.5)  # 12 s, start-up 0 below
    eff_profile = dict(
        seeds=16, parts=PARTS, startup_cpu_s=0.0, cpu_s={"two_link": prof}, run_periods={"two_link": 200000}
    )
    floor_one = dict(runs=64, bare_wall_s=9.0, bare_cpu_s=8.0, recording_cpu_s=1.5, recorded_periods=128000)
    parts = {
        "profile": _part(
            "python benchmarks/sweep_profile.py two_link --seeds 2",
            seeds=2,
            parts=PARTS,
            startup_cpu_s=1.0,
            cpu_s={"two_link": _profile_cpu(physics=3.0, controllers=4.0, other=2.0)},  # 9 s + 1 s start-up
            run_periods={"two_link": 40000},
        ),
        "recording": _part(
            "python benchmarks/recording_cost.py two_link --compare",
            controller="rnlpid",
            repeats=5,
            default_compression="zstd",
            default_level=1,
            scenarios={
                "two_link": dict(
                    periods=2000,
                    recorded_periods=2000,
                    physics_wall_us=5.0,
                    physics_cpu_us=4.0,
                    settings=[
                        dict(compression="zstd", level=1, wall_us=7.5, cpu_us=3.0, bytes=199.0),
                        dict(compression="none", level=None, wall_us=6.5, cpu_us=2.0, bytes=688.0),
                    ],
                )
            },
        ),
        "efficiency": _part(
            "python -m nlhinf bench two_link --seeds 16 --workers 2",
            workers=2,
            wall_s=wall_s,
            cpu_s=19.5,
            floor_command="python benchmarks/bench_floor.py two_link --seeds 16",
            floor=floor_one,
            profile_command="python benchmarks/sweep_profile.py two_link --seeds 16",
            profile=eff_profile,
        ),
        "floor": _part(
            "python benchmarks/bench_floor.py",
            seeds=None,
            scenarios={"two_link": floor_one},
            all=dict(floor_one, bare_cpu_s=150.0, recording_cpu_s=50.0),
        ),
        "drake": _part(
            "PYTHONPATH=$PWD /tmp/drakevenv/bin/python benchmarks/peer_drake.py",
            versions=dict(drake="1.51.1"),
            agreement=[dict(seed=0, rel=2.5e-9), dict(seed=1, rel=1e-9)],
            equal_peaks=1e-3,
            clock="cpu",
            fastest="Drake, C++ Euler",
            equal_accuracy=None if equal is None else "Drake, C++ RK2",
            throughput=[
                dict(how="suite, one run", kind="suite_single", peak=[0.0125, 0.005], rel=0.0, speed=25.0),
                dict(how="suite, batched", kind="suite_batched", peak=[0.0125, 0.005], rel=0.0, speed=110.0),
                dict(how="Drake, Python", kind="drake", peak=[0.0125, 0.005], rel=2.5e-9, speed=drake / 4),
                dict(how="Drake, C++ Euler", kind="drake", peak=[0.01375, 0.0045], rel=0.1, speed=drake),
                dict(how="Drake, C++ hold", kind="drake_other", peak=[0.015, 0.00625], rel=0.25, speed=drake / 2),
                dict(how="bare plant", kind="bare", peak=None, rel=None, speed=500.0),
            ],
        ),
    }
    parts["kernels"] = kernels_part()
    if equal is not None:
        row = dict(how="Drake, C++ RK2", kind="drake", peak=[0.0125, 0.005], rel=7.5e-5, speed=equal)
        parts["drake"]["throughput"].insert(4, row)
    if floor is not None:
        parts["drake"]["throughput"].append(dict(how="bare plant + nominal calls", kind="floor", speed=floor))
    if floor_batched is not None:
        row = dict(how="bare plants, rollout + stacked calls", kind="floor_batched", speed=floor_batched)
        parts["drake"]["throughput"].append(row)
    if bench_s is not None:
        parts["bench"] = _part("python -m nlhinf bench", wall_s=bench_s, cpu_s=230.0, sweep_wall_s=90.0)
    return {"schema": 1, "parts": parts}


def _kernel_row(scenario, controller, n, batch, numpy_us, compiled_us, nominal_us, rel_diff, solve_us=None):
    label = {"pid": "linear PID", "rnlpid": "RNL PID"}[controller]
    return dict(scenario=scenario, controller=controller, label=label, n=n, batch=batch, numpy_us=numpy_us,
                compiled_us=compiled_us, nominal_us=nominal_us, solve_us=solve_us, rel_diff=rel_diff)  # fmt: skip


def kernels_part(six: float = 80.0, nominal: float = 28.0, schur: float = 44.0) -> dict:
    """A hand-made kernel_cost.py --json: the linear PID and the RNL PID on 2 and 6 joints, batches 1 and 4;
    the 6-joint RNL PID's compiled µs ``six`` at batch 1 (the 2-link's is 16), its nominal model's ``nominal``
    and its Schur solve's ``schur`` µs per state (timed in its rounds; the solve table's apart is 46 µs)."""
    rows = [
        _kernel_row("two_link", "pid", 2, 1, 12.0, 8.0, 6.0, 2e-16),
        _kernel_row("two_link", "rnlpid", 2, 1, 40.0, 16.0, 8.0, 3e-15, 2.0),
        _kernel_row("two_link", "rnlpid", 2, 4, 10.0, 4.0, 1.0, 1e-15, 1.5),
        _kernel_row("rm10_rule", "pid", 6, 1, 9.0, 6.0, 5.5, 1e-16),
        _kernel_row("rm10_rule", "rnlpid", 6, 1, 160.0, six, nominal, 4e-13, schur),
        _kernel_row("rm10_rule", "rnlpid", 6, 4, 108.0, 72.0, 5.0, 2e-13, 40.0),
    ]
    solve = [
        dict(scenario="two_link", n=2, path="reduced", reduced_us=1.5, schur_us=5.0),
        dict(scenario="rm10_rule", n=6, path="schur", reduced_us=150.0, schur_us=46.0),
    ]
    return _part(
        "python benchmarks/kernel_cost.py two_link rm10_rule --compile",
        scenarios=["two_link", "rm10_rule"],
        batches=[1, 4],
        periods=1000,
        rounds=5,
        clock="process_time",
        rows=rows,
        solve=solve,
        solve_batch=32,
        first_use=dict(compile_s=22.5, cache_s=2.25, numpy_s=1.75),
        load=[[1.25, 1.0, 1.0], [2.5, 1.0, 1.0]],
    )


def _figures(text: str) -> set[str]:
    """The decimals of a block's text, the line naming command and machine left out (checked on its own)."""
    body = "\n".join(line for line in text.splitlines() if not line.startswith("Measured by"))
    return set(DECIMAL.findall(body))


def test_each_block_names_its_command_machine_and_date():
    data = performance(bench_s=100.0)
    for kind in ("profile", "recording", "efficiency", "bench", "drake", "kernels"):
        text = performance_block(kind, data)
        assert "on Test CPU (2 cores; Python 3.11.9, MuJoCo 4.2.0, numpy 2.4.6" in text, kind
        assert "load average 1.25 → 2.50), 2026-01-02 03:04 UTC, commit `012345678`." in text, kind
    assert "Drake 1.51.1" in performance_block("drake", data)
    assert "`python benchmarks/sweep_profile.py two_link --seeds 2`" in performance_block("profile", data)


def test_the_profile_block_shares_are_each_part_over_the_cpu_time_with_start_up():
    text = performance_block("profile", performance())
    row = next(line for line in text.splitlines() if line.startswith("| `two_link`"))
    cells = row.strip("| ").split(" | ")
    # start-up 1 s, physics 3, controllers 4, other 2 of 10 s; 4 s of controllers over 40000 run-periods
    assert cells[1:] == ["10.0 %", "0.0 %", "0.0 %", "30.0 %", "40.0 %"] + ["0.0 %"] * 7 + ["20.0 %", "10.0", "100.0"]
    assert _figures(text) == {"0.0", "10.0", "30.0", "40.0", "20.0", "100.0"}


def test_the_recording_block_is_cpu_and_bytes_per_recorded_period_beside_the_physics():
    text = performance_block("recording", performance())
    assert "| `two_link` | zstd level 1 (the writer's) | 3.0 | 7.5 | 199 | 0.75 |" in text
    assert "| `two_link` | none | 2.0 | 6.5 | 688 | 0.50 |" in text  # 2.0 / 4.0 µs of physics
    assert "`two_link` 4.0 µs" in text
    assert _figures(text) == {"3.0", "7.5", "0.75", "2.0", "6.5", "0.50", "4.0"}


def test_the_efficiency_is_the_bare_plants_wall_over_the_sweeps_wall_with_its_ceiling():
    text = performance_block("efficiency", performance(wall_s=10.0))
    # 9.0 / 10.0 = 0.90 >= 0.8; ceiling 8.0 * 2 / (6.0 + 4.0) = 1.60; with the recordings (start-up 0)
    # 8.0 / ((6.0 + 4.0 + 1.5) / 2) = 1.391; with the report (none here) the same, 1.39
    assert "| 64 | 2 | 10.0 | 19.5 | 9.0 | 8.0 | 1.5 | 0.90 | ≥ 0.8: **met** | 1.60 | 1.391 | 1.39 |" in text
    assert "not met" not in text and "floor that stops it" not in text
    profile = {"0.0", "50.0", "33.3", "12.5", "4.2", "12.0", "20.0"}  # shares of 12 s; 4 s / 200000 run-periods
    assert _figures(text) == {"10.0", "19.5", "9.0", "8.0", "1.5", "0.90", "0.8", "1.60", "1.391", "1.39"} | profile


def test_a_missed_efficiency_names_the_gap_or_the_floor_that_stops_it():
    gap = performance_block("efficiency", performance(wall_s=15.0))  # 9 / 15 = 0.60, ceiling 1.60
    assert "| 0.60 | ≥ 0.8: **not met** | 1.60 | 1.391 | 1.39 |" in gap
    assert "ceiling of 1.60, above the target" in gap and "2.0 s, the largest part recording, 1.5 s" in gap
    slow = copy.deepcopy(performance(wall_s=15.0))
    slow["parts"]["efficiency"]["profile"]["cpu_s"]["two_link"]["controllers"] = 30.0  # 16 / 36 = 0.44
    text = performance_block("efficiency", slow)
    assert "| 0.60 | ≥ 0.8: **not met** | 0.44 | 0.427 | 0.43 |" in text  # 8 / ((6 + 30 + 1.5) / 2) = 0.427
    assert "The measured floor that stops it: the controllers' 150.0 µs of CPU per run-period" in text
    assert "ceiling of 0.44 even with no other cost" in text


def test_a_missed_efficiency_names_start_up_and_recordings_when_they_alone_stop_it():
    late = copy.deepcopy(performance(wall_s=15.0))
    late["parts"]["efficiency"]["profile"]["startup_cpu_s"] = 6.25  # 8 / (6.25 + 11.5 / 2) = 0.67 < 0.8 <= 1.60
    late["parts"]["efficiency"]["profile"]["cpu_s"]["two_link"].update(report=1.25, plots=0.75)
    text = performance_block("efficiency", late)
    assert "| 0.60 | ≥ 0.8: **not met** | 1.60 | 0.667 | 0.62 |" in text  # with the report 8 / (12 + 2 / 2)
    assert (
        "The measured floor that stops it: start-up (6.25 s) and the runs' physics, controllers and recordings"
        " over the 2 workers (5.75 s), each a part of any recorded sweep, leave a ceiling of 0.67" in text
    )
    assert "the report after the last run (1.2 s of CPU, its figures 0.8 s)" in text


def test_a_ceiling_just_below_the_target_is_not_called_the_floor_and_the_report_is():
    """Start-up and recordings leave 7.92 / (4.25 + 11.5 / 2) = 0.792, 1 % below 0.8: within the profile's
    noise, said so; with the report (1 s of CPU, figures 1 s, over 2 workers) 7.92 / 11 = 0.72 is the floor."""
    near = copy.deepcopy(performance(wall_s=15.0))
    eff = near["parts"]["efficiency"]
    eff["floor"] = dict(eff["floor"], bare_cpu_s=7.92)
    eff["profile"]["startup_cpu_s"] = 4.25
    eff["profile"]["cpu_s"]["two_link"].update(report=1.0, plots=1.0)
    text = performance_block("efficiency", near)
    assert "| 0.60 | ≥ 0.8: **not met** | 1.58 | 0.792 | 0.72 |" in text  # 7.92 * 2 / 10 = 1.584
    assert "leave a ceiling of 0.792, within 1.0 % of the target: too close to call from CPU times" in text
    assert (
        "The measured floor that stops it: start-up (4.25 s) and the runs' physics, controllers and recordings"
        " over the 2 workers (5.75 s), each a part of any recorded sweep, and the report after the last run"
        " (1.0 s of CPU, its figures 1.0 s) over the workers leave a ceiling of 0.72, below the target" in text
    )


@pytest.mark.parametrize(
    ("bench_s", "expect"),
    [
        (None, "is not measured in benchmarks/data/performance.json"),
        (100.0, "`make bench`: 100.0 s wall (230.0 s CPU; the sweep 90.0 s of it), target ≤ 120 s: **met**"),
        (
            130.0,
            "target ≤ 120 s: **not met**; its floor (bare plants + recordings) / cores is 100.0 s. Over its floor:"
            " 1.30×, target ≤ 1.3× (issue 33): **met**.",
        ),
        (
            150.0,
            "cores is 100.0 s. Over its floor: 1.50×, target ≤ 1.3× (issue 33): **not met**; the 50.0 s above the"
            " floor are the bench's other parts (their shares measured in *Where a sweep's time goes*).",
        ),
    ],
)
def test_make_bench_is_held_against_two_minutes_and_its_floor(bench_s, expect):
    text = performance_block("bench", performance(bench_s=bench_s))
    assert expect in text
    assert "floor (bare plants + recordings) / cores is 100.0 s" in text  # (150 + 50) / 2
    assert "| all | 64 | 9.0 | 150.0 | 50.0 | 128,000 |" in text and "| `two_link` | 64 | 9.0 | 8.0 | 1.5 |" in text


@pytest.mark.parametrize("bench_s", [None, 160.0])
def test_a_bench_floor_above_the_target_is_what_stops_it(bench_s):
    data = performance(bench_s=bench_s)
    data["parts"]["floor"]["all"]["bare_cpu_s"] = 250.0  # (250 + 50) / 2 = 150 s > 120 s
    text = performance_block("bench", data)
    assert "cores is 150.0 s. The floor is above the target: it is what stops it." in text
    # a bench of 160 s is 1.07x a floor of 150 s: within issue 33's 1.3x, though the floor misses two minutes
    assert text.endswith("stops it.") if bench_s is None else text.endswith("1.07×, target ≤ 1.3× (issue 33): **met**.")


def test_the_drake_table_sets_every_row_beside_both_drake_references_with_its_peaks():
    text = performance_block("drake", performance(drake=10.0, equal=5.0))
    header = (
        "| how | peak error, seed 0 (rad) | relative to the suite's | sim s / CPU s | over Drake's fastest"
        " | over Drake at equal accuracy |"
    )
    assert header + "\n|---|---|---|---|---|---|\n" in text
    # 25 / 10 = 2.50 and 25 / 5 = 5.00; the Python controller 2.5 / 10 = 0.25 and 2.5 / 5 = 0.50
    assert "| suite, one run | 0.0125, 0.005 | 0 | 25.0 | 2.50 | 5.00 |" in text
    assert "| Drake, Python | 0.0125, 0.005 | 2.5e-09 | 2.5 | 0.25 | 0.50 |" in text
    assert "| Drake, C++ Euler | 0.01375, 0.0045 | 0.1 | 10.0 | 1.00 | 2.00 |" in text
    assert "| Drake, C++ RK2 | 0.0125, 0.005 | 7.5e-05 | 5.0 | 0.50 | 1.00 |" in text
    assert "| Drake, C++ hold | 0.015, 0.00625 | 0.25 | 5.0 | 0.50 | 1.00 |" in text
    assert "| bare plant | – | – | 500.0 | 50.00 | 100.00 |" in text
    assert text.endswith(
        "Peak errors of seeds 0..1 (the Python LeafSystem's against the suite's) agree within a relative 2.5e-09."
    )
    speeds = {"25.0", "110.0", "2.5", "10.0", "5.0", "500.0"}
    ratios = {"2.50", "5.00", "11.00", "22.00", "0.25", "0.50", "1.00", "2.00", "50.00", "100.00"}
    peaks = {"0.0125", "0.005", "0.01375", "0.0045", "0.015", "0.00625", "0.1", "7.5", "0.25", "2.5"}
    assert _figures(text) == speeds | ratios | peaks | {"1.5"}  # and the one-run target


def test_the_targets_are_stated_against_drakes_fastest_and_against_drake_at_equal_accuracy():
    text = performance_block("drake", performance(drake=10.0, equal=5.0))
    # against the fastest (10): batched 110 / 10 = 11.00 >= 3, one run 25 / 10 = 2.50 >= 1.5
    assert (
        "Against Drake's fastest (Drake, C++ Euler, peaks within a relative 0.1 of the suite's): the linear PID"
        " batched (per core) 11.00×, target ≥ 3×: **met**; one run at a time 2.50×, target ≥ 1.5×: **met**."
    ) in text
    assert (
        "Against Drake at equal accuracy (Drake, C++ RK2, peaks within a relative 7.5e-05 of the suite's): the linear"
        " PID batched (per core) 22.00×, target ≥ 3×: **met**; one run at a time 5.00×, target ≥ 1.5×: **met**."
    ) in text
    # Drake's fastest 40: batched 2.75 < 3, one run 0.625 < 1.5, the bare plant 12.50 above both; at equal
    # accuracy (20): batched 5.50 met, one run 1.25 not
    slow = performance_block("drake", performance(drake=40.0, equal=20.0))
    assert (
        "batched (per core) 2.75×, target ≥ 3×: **not met** (the bare MuJoCo plant alone is 12.50×: the controller"
        " and the loop are the gap); one run at a time 0.62×, target ≥ 1.5×: **not met** (the bare MuJoCo plant"
        " alone is 12.50×: the controller and the loop are the gap)."
    ) in slow
    assert "22.00" not in slow and "batched (per core) 5.50×, target ≥ 3×: **met**; one run at a time 1.25×" in slow
    # bare 500 / 200 = 2.50 < 3: the bare plant is the floor that stops the batched target
    floor = performance_block("drake", performance(drake=200.0, equal=None))
    assert (
        "batched (per core) 0.55×, target ≥ 3×: **not met** (the measured floor that stops it: the bare MuJoCo" in floor
    )
    assert "plant alone is 2.50×)" in floor
    # no row within the criterion: the fastest alone, no equal-accuracy column or sentence
    assert "equal accuracy" not in floor and "| bare plant | – | – | 500.0 | 2.50 |" in floor


def test_a_missed_drake_target_names_its_own_floor_row_when_that_is_below_it():
    # Drake's fastest 40: batched 110 / 40 = 2.75 < 3, one run 25 / 40 = 0.625 < 1.5, bare 500 / 40 = 12.5;
    # the one-run floor 50 / 40 = 1.25 < 1.5 and the batched floor 100 / 40 = 2.50 < 3
    below = performance_block("drake", performance(drake=40.0, floor=50.0, floor_batched=100.0, equal=None))
    assert "| bare plant + nominal calls | – | – | 50.0 | 1.25 |" in below
    assert "| bare plants, rollout + stacked calls | – | – | 100.0 | 2.50 |" in below
    assert (
        "batched (per core) 2.75×, target ≥ 3×: **not met** (the measured floor that stops it: the bare plants"
        " stepped as the batched loop steps them plus the stacked nominal model's calls are 2.50× per run: the least"
        " the batched computed-torque loop can reach)" in below
    )
    assert (
        "one run at a time 0.62×, target ≥ 1.5×: **not met** (the measured floor that stops it: the bare plant plus"
        " the nominal model's calls is 1.25×: the least any computed-torque loop in Python that steps one MuJoCo call"
        " at a time can reach)" in below
    )
    # the floors above their targets (180 / 40 = 4.50 >= 1.5, 300 / 40 = 7.50 >= 3): the controller and the loop
    above = performance_block("drake", performance(drake=40.0, floor=180.0, floor_batched=300.0, equal=None))
    assert (
        "batched (per core) 2.75×, target ≥ 3×: **not met** (the bare MuJoCo plant alone is 12.50×, with the"
        " nominal model's calls 7.50×: the controller and the loop are the gap)" in above
    )
    assert (
        "one run at a time 0.62×, target ≥ 1.5×: **not met** (the bare MuJoCo plant alone is 12.50×, with the" in above
    )
    assert "the measured floor" not in above
    # no batched floor row (a file written before it was measured): the bare plant's verdict
    absent = performance_block("drake", performance(drake=40.0, floor=180.0, equal=None))
    assert "target ≥ 3×: **not met** (the bare MuJoCo plant alone is 12.50×: the controller and the loop" in absent


def test_a_file_without_the_choice_or_clock_holds_the_targets_against_its_fastest_drake_row_in_wall_s():
    data = performance(drake=10.0, equal=5.0)
    for key in ("fastest", "equal_accuracy", "clock"):
        del data["parts"]["drake"][key]
    text = performance_block("drake", data)
    assert "| sim s / wall s | over Drake's fastest |\n" in text  # written before --clock: wall seconds
    assert (
        "over Drake at equal accuracy" not in text
        and "| Drake, C++ Euler | 0.01375, 0.0045 | 0.1 | 10.0 | 1.00 |" in text
    )
    assert "Against Drake's fastest (Drake, C++ Euler, peaks within a relative 0.1 of the suite's)" in text


def test_the_targets_are_issue_22s_and_the_drake_and_kernel_ones_issue_33s():
    assert TARGETS == {
        "efficiency": 0.8,
        "bench_s": 120.0,
        "bench_over_floor": 1.3,
        "drake_batched": 3.0,
        "drake_single": 1.5,
        "kernels_ratio": 3.0,
    }


def test_a_part_not_measured_names_the_command_that_measures_it_and_an_unknown_kind_is_refused():
    data = performance()
    del data["parts"]["drake"]
    assert performance_block("drake", data) == "Not measured yet: `python benchmarks/performance.py --only drake`."
    with pytest.raises(ValueError, match="unknown performance block 'speed'"):
        performance_block("speed", data)


def test_the_committed_performance_json_fills_every_block_of_the_page():
    """docs/performance.md holds one block of each kind, each what benchmarks/data/performance.json gives."""
    import json

    from nlhinf.analysis.performance import PERFORMANCE_KINDS
    from nlhinf.app.docs import PERFORMANCE, Bench, block, blocks_in

    text = (ROOT / "docs" / "performance.md").read_text()
    keys = [k for k in blocks_in(text) if k.startswith("performance ")]
    assert sorted(keys) == sorted(f"performance {k}" for k in PERFORMANCE_KINDS)
    data = json.loads(PERFORMANCE.read_text())
    for key in keys:
        assert block(key, Bench({})) in text, key
        assert "Not measured yet" not in performance_block(key.split()[1], data), key


def test_the_driver_refuses_an_unknown_part_in_one_line(capsys):
    spec = importlib.util.spec_from_file_location("performance", ROOT / "benchmarks" / "performance.py")
    driver = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(driver)
    with pytest.raises(SystemExit) as exit_:
        driver.main(["--only", "efficiency,nope", "--out", "/nonexistent/never-written.json"])
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert (
        err
        == "performance: unknown part nope; parts: profile, recording, efficiency, floor, drake, kernels, bench, work\n"
    )


def test_the_committed_profiles_carry_the_parts_of_sweep_profile_in_its_order():
    """The profile tables take their columns from the json, which sweep_profile.py writes from its PARTS: the
    committed file's order is the script's, and the hand-made one here is too."""
    spec = importlib.util.spec_from_file_location("sweep_profile", ROOT / "benchmarks" / "sweep_profile.py")
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    parts = json.loads((ROOT / "benchmarks" / "data" / "performance.json").read_text())["parts"]
    assert parts["profile"]["parts"] == list(script.PARTS) == PARTS
    assert parts["efficiency"]["profile"]["parts"] == list(script.PARTS)


def _step(x: float, side: int) -> float:
    """``x`` (side 0), or the next float below (-1) or above (+1) it."""
    return x if side == 0 else math.nextafter(x, math.copysign(math.inf, side))


@pytest.mark.parametrize("side, verdict", [(-1, "**met**"), (0, "**met**"), (1, "**not met**")])
def test_an_efficiency_of_exactly_the_target_meets_it(side, verdict):
    """The efficiency target is ≥ 0.8: 9.0 s of bare plants over a sweep of 11.25 s is 0.8 exactly and meets it;
    the sweep one float longer misses it (and names what stops it), one float shorter meets it. The seconds are
    figures of a hand-made performance.json, not a clock read here."""
    recorded_s = _step(11.25, side)
    efficiency = 9.0 / recorded_s
    assert (efficiency > 0.8, efficiency == 0.8, efficiency < 0.8)[side + 1]  # the case sits where it says
    text = performance_block("efficiency", performance(wall_s=recorded_s))
    assert f"| 0.80 | ≥ 0.8: {verdict} |" in text
    assert ("floor that stops it" in text or "the gap is" in text) == (side == 1)


def _missed(bare_cpu: float, startup: float, cpu: dict) -> dict:
    """performance() with the efficiency missed (9 / 15 = 0.60) and its floor's bare CPU, start-up and profile
    CPU set, so that one ceiling of the gap sits where a case puts it."""
    data = copy.deepcopy(performance(wall_s=15.0))
    eff = data["parts"]["efficiency"]
    eff["floor"] = dict(eff["floor"], bare_cpu_s=bare_cpu)
    eff["profile"]["startup_cpu_s"] = startup
    eff["profile"]["cpu_s"]["two_link"].update(cpu)
    return data


SMALL = dict(physics=0.5, controllers=0.5, recording=0.5)  # with 0.25 s of start-up: 1.0 s per worker


@pytest.mark.parametrize("side", [-1, 0, 1])
def test_a_physics_and_controllers_ceiling_of_exactly_the_target_is_not_the_floor_that_stops_it(side):
    """The first floor named is the ceiling of physics and controllers alone when it lies below the target:
    8.0 s of bare CPU x 2 workers over 6 + 14 s is 0.8 exactly, not below, so the start-up and recordings
    (0.74) are named; one float less of bare CPU puts that ceiling below and names it."""
    bare = _step(8.0, side)
    text = performance_block("efficiency", _missed(bare, 0.0, dict(controllers=14.0)))
    alone = "leave a ceiling of 0.80 even with no other cost, below the target"
    assert (alone in text) == (side == -1)
    assert ("start-up (0.00 s) and the runs' physics, controllers and recordings" in text) == (side != -1)


@pytest.mark.parametrize("side", [-1, 0, 1])
def test_a_start_up_and_recordings_ceiling_of_exactly_the_close_margin_is_too_close_to_call(side):
    """Start-up and recordings are named the floor only below 0.98 of the target: a ceiling of exactly
    0.98 x 0.8 (bare CPU 0.784 s over 1.0 s per worker) is too close to call, one float below is the floor."""
    bare = _step(0.98 * 0.8, side)
    text = performance_block("efficiency", _missed(bare, 0.25, SMALL))
    floor = "each a part of any recorded sweep, leave a ceiling of 0.78, below the target, with no report"
    assert (floor in text) == (side == -1)
    assert ("within 2.0 % of the target: too close to call" in text) == (side != -1)


@pytest.mark.parametrize("side", [-1, 0, 1])
def test_a_start_up_and_recordings_ceiling_of_exactly_the_target_is_not_said_to_be_close_to_it(side):
    """The sentence "within x % of the target" is for a ceiling below it: 0.8 s of bare CPU over 1.0 s per
    worker is 0.8 exactly, said of nothing; one float less is within 0.0 % (the report, 0.25 s per worker,
    is the floor named in each case)."""
    text = performance_block("efficiency", _missed(_step(0.8, side), 0.25, dict(SMALL, report=0.25, plots=0.25)))
    assert ("leave a ceiling of 0.800, within 0.0 % of the target" in text) == (side == -1)
    assert "the report after the last run (0.2 s of CPU, its figures 0.2 s) over the workers leave a ceiling" in text


@pytest.mark.parametrize("side", [-1, 0, 1])
def test_a_ceiling_with_the_report_of_exactly_the_target_is_not_the_floor_that_stops_it(side):
    """The report is named the floor when the ceiling with it lies below the target: 1.0 s of bare CPU over
    1.25 s per worker is 0.8 exactly, so the gap is the sweep's other CPU; one float less names the report."""
    text = performance_block("efficiency", _missed(_step(1.0, side), 0.25, dict(SMALL, report=0.25, plots=0.25)))
    assert ("over the workers leave a ceiling of 0.80, below the target" in text) == (side == -1)
    assert ("the gap is the sweep's other CPU" in text) == (side != -1)


@pytest.mark.parametrize("side", [-1, 0, 1])
def test_make_bench_of_exactly_two_minutes_meets_its_target_and_a_floor_of_exactly_it_does_not_stop_it(side):
    """``make bench`` meets its target at ≤ 120 s; its floor is said to stop it only above 120 s: (190 + 50) / 2
    cores is 120 s exactly, with the bench's wall 120 s exactly; one float more of each is past."""
    data = performance(bench_s=_step(120.0, side))
    data["parts"]["floor"]["all"]["bare_cpu_s"] = _step(190.0, side)
    text = performance_block("bench", data)
    assert ("target ≤ 120 s: **met**" in text) == (side != 1)
    assert ("The floor is above the target: it is what stops it." in text) == (side == 1)


def _drake_speeds(data: dict, **speeds: float) -> dict:
    """``data`` with the speed of each throughput row of the given kinds set (every such row)."""
    for row in data["parts"]["drake"]["throughput"]:
        row["speed"] = speeds.get(row["kind"], row["speed"])
    return data


@pytest.mark.parametrize("side", [-1, 0, 1])
def test_a_drake_ratio_of_exactly_its_target_meets_it(side):
    """The one-run target is ≥ 1.5x Drake's fastest: 48 over 32 is 1.5 exactly (a division by a power of two);
    one float slower misses it."""
    data = _drake_speeds(performance(drake=32.0, equal=None), suite_single=_step(48.0, side))
    text = performance_block("drake", data)
    verdict = "**not met**" if side == -1 else "**met**"
    assert f"one run at a time 1.50×, target ≥ 1.5×: {verdict}" in text


@pytest.mark.parametrize("side", [-1, 0, 1])
def test_a_floor_or_bare_plant_of_exactly_the_target_is_not_what_stops_it(side):
    """A missed Drake target names as its floor the floor row, else the bare plant, only below the target:
    each at 48 over 32 = 1.5 exactly is not below, so the controller and the loop are the gap; one float
    less names it (the one-run suite 25 / 32 misses 1.5 in every case)."""
    floor = performance_block("drake", performance(drake=32.0, floor=_step(48.0, side), equal=None))
    named = "(the measured floor that stops it: the bare plant plus the nominal model's calls is 1.50×"
    assert (named in floor) == (side == -1)
    assert ("with the nominal model's calls 1.50×: the controller and the loop are the gap" in floor) == (side != -1)
    bare = performance_block("drake", _drake_speeds(performance(drake=32.0, equal=None), bare=_step(48.0, side)))
    one_run = "one run at a time 0.78×, target ≥ 1.5×: **not met** ("
    assert one_run + "the measured floor that stops it: the bare MuJoCo plant alone is 1.50×)" in bare or side != -1
    assert (one_run + "the bare MuJoCo plant alone is 1.50×: the controller and the loop are the gap" in bare) == (
        side != -1
    )


@pytest.mark.parametrize("bench_s", [None, 130.0])
@pytest.mark.parametrize("side", [-1, 0, 1])
def test_a_bench_floor_of_exactly_the_target_is_not_what_stops_it(bench_s, side):
    """The floor is said to stop ``make bench`` only above its 120 s target: (190 + 50) / 2 cores is 120 s
    exactly, not above, whether the bench is not measured or missed its target (then the excess over the
    floor is within issue 33's 1.3x of it); one float more of bare CPU is above."""
    data = performance(bench_s=bench_s)
    data["parts"]["floor"]["all"]["bare_cpu_s"] = _step(190.0, side)
    text = performance_block("bench", data)
    assert ("The floor is above the target: it is what stops it." in text) == (side == 1)
    if bench_s is not None:
        assert "Over its floor: 1.08×, target ≤ 1.3× (issue 33): **met**." in text


@pytest.mark.parametrize("side", [-1, 0, 1])
def test_a_bench_of_exactly_its_floors_target_meets_it(side):
    """Issue 33: ``make bench`` within 1.3x its floor: 130 s over a floor of (150 + 50) / 2 = 100 s is 1.3 (the
    double nearest 1.3, as the target's), and meets it; one float longer misses it and names the excess."""
    text = performance_block("bench", performance(bench_s=_step(130.0, side)))
    assert ("target ≤ 1.3× (issue 33): **met**." in text) == (side != 1)
    assert ("target ≤ 1.3× (issue 33): **not met**; the 30.0 s above the floor are" in text) == (side == 1)


def _kernels(**kw) -> str:
    return performance_block("kernels", {"parts": {"kernels": kernels_part(**kw)}})


def test_the_kernels_block_sets_each_law_and_batch_beside_its_nominal_model_and_the_paths_difference():
    text = _kernels()
    header = (
        "| scenario | law | joints | batch | numpy | compiled | numpy / compiled | nominal model alone"
        " | solve of eq. (28) alone | largest relative difference |\n|---|---|---|---|---|---|---|---|---|---|\n"
    )
    assert header in text
    assert "| `two_link` | linear PID | 2 | 1 | 12.0 | 8.0 | 1.50 | 6.0 | – | 2e-16 |" in text
    assert "| `two_link` | RNL PID | 2 | 1 | 40.0 | 16.0 | 2.50 | 8.0 | 2.0 | 3e-15 |" in text
    assert "| `rm10_rule` | RNL PID | 6 | 1 | 160.0 | 80.0 | 2.00 | 28.0 | 44.0 | 4e-13 |" in text
    assert "| `rm10_rule` | RNL PID | 6 | 4 | 108.0 | 72.0 | 1.50 | 5.0 | 40.0 | 2e-13 |" in text
    assert "alternated in 5 rounds of 1000 periods in one process, median" in text
    # the worst difference is the RNL PID's (4e-13), the others' the linear PID's (at most 2e-16); the linear
    # PID costs its nominal model plus 8 - 6 = 2.0 and 6 - 5.5 = 0.5 µs; the RNL PID 40 / 16 = 10 / 4 = 2.5
    # times cheaper on two_link, 108 / 72 = 1.5 and 160 / 80 = 2.0 on rm10_rule
    assert (
        "differs from the numpy path's by at most 4e-13 of its largest entry (the RNL PID's on `rm10_rule`,"
        " 6 joints); the other laws' at most 2e-16." in text
    )
    assert "The laws other than the RNL PID cost their nominal model's calls plus 0.5 to 2.0 µs." in text
    assert "cheaper than the numpy path's by 2.5 times on `two_link`, 1.5 to 2.0 times on `rm10_rule`." in text
    assert "| `two_link` | 2 | 1.5 | 5.0 | reduced |" in text and "| `rm10_rule` | 6 | 150.0 | 46.0 | Schur |" in text
    assert text.endswith(
        "every law on `two_link` and `rm10_rule`: 22.5 s with an empty numba cache (the compile), 2.25 s with the"
        " cache it left, 1.75 s on the numpy path."
    )


def test_a_missed_kernels_ratio_names_the_nominal_model_and_the_solve_as_its_floor_or_the_rest_as_the_gap():
    # 80 / 16 = 5.00 > 3; the nominal model's 28 µs and the Schur solve's 44 (55 % of 80) are 72 / 16 = 4.50
    # above the target: the floor; batched 72 / 4 = 18.00
    floor = _kernels()
    assert (
        "The RNL PID's compiled period one run at a time on 6 joints (`rm10_rule`, 80.0 µs) over 2 (`two_link`,"
        " 16.0 µs): 5.00×, target ≤ 3×: **not met** (the measured floor that stops it: the nominal model's calls"
        " (28.0 µs) and the Schur solve of eq. (28) (44.0 µs, 55 % of the 6-joint period; the reduced system"
        " 150.0 µs per state) together are 4.50× the 2-link's period); batched (4 runs) 18.00× per run." in floor
    )
    # the nominal model's 20 and the solve's 20 are 40 / 16 = 2.50, within 3: the other 40 µs are the gap
    gap = _kernels(nominal=20.0, schur=20.0)
    # a file written without the solve timed in the rounds: the solve table's figure (46 µs, 74 / 16 = 4.62)
    old = {"parts": {"kernels": kernels_part()}}
    for row in old["parts"]["kernels"]["rows"]:
        del row["solve_us"]
    text = performance_block("kernels", old)
    assert "the Schur solve of eq. (28) (46.0 µs, 58 % of the 6-joint period" in text and "4.62×" in text
    assert "5.00×, target ≤ 3×: **not met** (the nominal model's calls (20.0 µs) and the Schur solve" in gap
    assert "together are 2.50× the 2-link's period, within the target: the rest of the 6-joint period, 40.0 µs" in gap
    assert "floor that stops it" not in gap


@pytest.mark.parametrize("side, verdict", [(-1, "**met**"), (0, "**met**"), (1, "**not met**")])
def test_a_kernels_ratio_of_exactly_three_meets_its_target(side, verdict):
    """The issue's rule: the RNL PID's cost per run-period on a 6-joint arm within 3× the 2-link's, i.e. met at
    ≤ 3: 48 µs over 16 (a division by a power of two) is 3 exactly and meets it; one float more misses it."""
    six = _step(48.0, side)
    assert (six / 16.0 < 3.0, six / 16.0 == 3.0, six / 16.0 > 3.0)[side + 1]  # the case sits where it says
    text = _kernels(six=six)
    assert f"16.0 µs): 3.00×, target ≤ 3×: {verdict}" in text
    assert ("together are 4.50× the 2-link's period" in text) == (side == 1)


@pytest.mark.parametrize("side", [-1, 0, 1])
def test_a_kernels_floor_of_exactly_the_target_is_not_what_stops_it(side):
    """The nominal model and the solve are the floor that stops the missed ratio only above 3×: 8 + 40 µs over
    16 is 3 exactly (each sum exact: 40 and 48 share their float spacing), so the rest of the period is the gap;
    one float more of the solve is the floor, one less is within the target."""
    schur = _step(40.0, side)
    assert ((8.0 + schur) / 16.0 < 3.0, (8.0 + schur) / 16.0 == 3.0, (8.0 + schur) / 16.0 > 3.0)[side + 1]
    text = _kernels(nominal=8.0, schur=schur)
    assert ("(the measured floor that stops it: the nominal model's calls (8.0 µs)" in text) == (side == 1)
    assert ("together are 3.00× the 2-link's period, within the target" in text) == (side != 1)


def test_a_kernels_part_without_a_six_joint_row_says_the_ratio_is_not_measured():
    data = {"parts": {"kernels": kernels_part()}}
    data["parts"]["kernels"]["rows"] = [r for r in data["parts"]["kernels"]["rows"] if r["n"] != 6]
    assert "ratio is not measured (no RNL PID row of 6 or 2 joints at batch 1)." in performance_block("kernels", data)


def _with_work(data: dict, **cpu: float) -> dict:
    """``data`` with a ``work`` part: the runs of two scenarios profiled, their CPU per part split between them."""
    half = {k: v / 2 for k, v in cpu.items()}
    rows = {"two_link": _profile_cpu(**half), "rm10": _profile_cpu(**half)}
    # sweep_profile.py keys only the parts a bench entered: a scenario without profiles has no "robustness"
    rows["rm10_rule_exact"] = {"physics": 0.0, "controllers": 0.0, "other": 0.25, "total": 0.25}
    data["parts"]["work"] = _part(
        "python benchmarks/sweep_profile.py", parts=PARTS, startup_cpu_s=0.5, cpu_s=rows, run_periods={}
    )
    return data


WORK = dict(physics=150.0, controllers=100.0, recording=10.0, design=1.0, speed=2.0, robustness=3.0, report=4.0)


def test_a_missed_bench_over_floor_is_held_against_the_runs_own_work():
    """Issue 33: a ``make bench`` above 1.3x its floor names the measured floor above the physics, the runs' own
    work (physics + controllers + recordings of every scenario's profile) over the cores: (150 + 100 + 10) / 2 =
    130 s, 1.30x the floor of 100 s, the bound itself, so not above it; the gap is the bench's other 150 - 130 s,
    with the CPU of the parts the profile names beside it (the report and its plots summed)."""
    text = performance_block("bench", _with_work(performance(bench_s=150.0), **WORK, plots=2.0))
    assert "Over its floor: 1.50×, target ≤ 1.3× (issue 33): **not met**. Measured by `python benchmarks/sweep" in text
    assert (
        "The runs' own work (each scenario's bench in one worker): physics 150.0, the controllers 100.0 and the"
        " recordings 10.0 CPU s, over 2 cores 130.0 s, 1.30× the floor, within the target's 130.0 s: the gap is"
        " the bench's other 20.0 s (CPU s: design 1.0, speed 2.0, robustness 3.0, report and plots 6.0)." in text
    )
    assert "the bench's other parts (their shares" not in text  # the excess is measured, not left unnamed


@pytest.mark.parametrize("side", [-1, 0, 1])
def test_runs_work_of_exactly_the_bench_bound_is_not_what_stops_it(side):
    """The runs' work stops ``make bench`` only above 1.3x the floor: 130 s of work over a floor of exactly 100 s
    is at the bound (1.3 * 100.0 is 130.0 in floats), within it; the work one float of its total more is above,
    and the controllers' arithmetic on the physics is then the floor named; one float less keeps it within. The
    recordings carry the step, the last term of the sum."""
    total = _step(260.0, side)
    work = dict(WORK, recording=total - 250.0)  # 150 + 100 + this is ``total`` exactly
    data = _with_work(performance(bench_s=150.0), **work)
    rows = data["parts"]["work"]["cpu_s"].values()
    w = sum(sum(r.get(p, 0.0) for r in rows) for p in ("physics", "controllers", "recording"))
    bound = TARGETS["bench_over_floor"] * ((150.0 + 50.0) / 2)  # as the page computes it: the floor, then the bound
    assert bound == 130.0 and (w / 2 < bound, w / 2 == bound, w / 2 > bound)[side + 1]  # the case sits where it says
    text = performance_block("bench", data)
    stops = "the measured floor that stops it is the runs' work, the controllers' arithmetic on top of the physics."
    assert (stops in text) == (side == 1)
    assert ("130.0 s, 1.30× the floor, within the target's 130.0 s: the gap is the bench's other 20.0 s" in text) == (
        side != 1
    )
    assert ("The bench's 20.0 s above that work are its other parts (CPU s: design 1.0," in text) == (side == 1)


def test_a_bench_within_its_bound_does_not_name_the_runs_work():
    """A bench within 1.3x its floor meets the target: the work part, measured or not, adds nothing to it."""
    text = performance_block("bench", _with_work(performance(bench_s=130.0), **WORK))
    assert text.endswith("Over its floor: 1.30×, target ≤ 1.3× (issue 33): **met**.")


def test_the_work_part_deals_the_scenarios_to_two_processes_by_weight_and_merges_their_profiles(tmp_path, monkeypatch):
    """performance.py's work part: the heaviest scenario first to the lighter process (the floor measured before
    weighs them), both run at once, their profiles merged per scenario, the start-up the lesser."""
    spec = importlib.util.spec_from_file_location("performance", ROOT / "benchmarks" / "performance.py")
    driver = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(driver)
    weights = {"a": 10.0, "b": 6.0, "c": 5.0, "d": 1.0}
    out = tmp_path / "performance.json"
    out.write_text(json.dumps({"parts": {"floor": {"scenarios": {k: {"bare_cpu_s": v} for k, v in weights.items()}}}}))
    monkeypatch.setattr("nlhinf.app.scenario_files.available_scenarios", lambda: list("abcd"))
    calls = []

    class Fake:
        def __init__(self, argv, **_kw):
            names, target = argv[2:-2], Path(argv[-1])
            calls.append(names)
            rows = {n: {"total": weights[n]} for n in names}
            steps = {n: 1 for n in names}
            data = dict(seeds=None, startup_cpu_s=0.5 + len(calls), cpu_s=rows, run_periods=steps, physics_steps=steps)
            target.write_text(json.dumps(data))

        def wait(self):
            return 0

    monkeypatch.setattr(driver.subprocess, "Popen", Fake)
    data = driver.work(tmp_path, type("Args", (), {"out": out})())
    assert calls == [["a", "d"], ["b", "c"]]  # 10 | 6, then 5 to the 6, then 1 to the 10: 11 and 11
    assert data["cpu_s"] == {n: {"total": w} for n, w in [("a", 10.0), ("d", 1.0), ("b", 6.0), ("c", 5.0)]}
    assert data["startup_cpu_s"] == 1.5 and data["run_periods"] == dict.fromkeys("adbc", 1)
