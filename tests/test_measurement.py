"""The speed tools measure what they say (issue 33, item 4): sweep_profile.py counts every MuJoCo step as physics,
bench_floor.py takes each run's own end from a bench's journal."""

import importlib.util
from pathlib import Path

import pytest

from nlhinf.loop.batch import simulate_batch
from nlhinf.loop.metrics import RunMetrics
from nlhinf.loop.sim import simulate
from nlhinf.sweep.journal import Journal, RunResult

ROOT = Path(__file__).resolve().parent.parent


def _script(name: str):
    """A benchmarks/ script as a module (they are not a package)."""
    spec = importlib.util.spec_from_file_location(name, ROOT / "benchmarks" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture
def timers():
    """sweep_profile.py's timers, installed as for a profiled bench, and removed after the test."""
    profile = _script("sweep_profile")
    t = profile.Timers()
    profile._install(t)
    yield t
    t.restore()


@pytest.mark.parametrize("substeps", [1, 3])
def test_a_single_plant_run_counts_every_physics_step(timers, two_link, two_link_design, substeps):
    """A batch of one steps through the loop's own binding of mj_step (and plain mj_step in the periods with
    events): every step is physics, none is "other". 0.8 s takes in the elbow's step torque at 0.75 s."""
    sc = two_link.replace(timing=dict(duration=0.8, physics_substeps=substeps))
    tape = simulate(scenario=sc, controller="pid", seed=0, design=two_link_design)
    assert not tape.diverged
    assert timers.steps == len(tape.t) * substeps == sc.timing.steps * substeps
    assert timers.cpu["physics"] > 0.0


def test_a_batch_counts_each_plant_of_its_rollout(timers, two_link, two_link_design):
    """Batched, the constraint-free 2-link steps in one rollout per period: its plants' steps each count."""
    sc = two_link.replace(timing=dict(duration=0.3, physics_substeps=2))
    tapes = simulate_batch(scenario=sc, runs=[("pid", 0), ("pid", 1), ("nlpd", 2)], design=two_link_design)
    assert timers.steps == sum(len(tape.t) for tape in tapes) * 2 == 3 * sc.timing.steps * 2
    assert timers.cpu["physics"] > 0.0


def _row(seed: int, status: str, end: float | None = None, mcap: str | None = None, **kw) -> RunResult:
    metrics = None if status == "error" else RunMetrics({}, diverged=status == "diverged", diverged_time=end)
    return RunResult(kw.get("scenario", "two_link"), kw.get("controller", "pid"), seed, status, metrics, mcap=mcap)


def test_the_floor_takes_each_run_s_own_end_from_the_journal(tmp_path, monkeypatch):
    """Seeds of one controller that end at different times each count to their own end: seed 0 diverges at
    0.1 s and the others last, so taking seed 0's end for all (the old floor) would give 0.3 s, not 7.6 s."""
    floor = _script("bench_floor")
    journal = Journal(tmp_path / "runs.jsonl")
    for r in (
        _row(0, "diverged", 0.1),
        _row(1, "ok", mcap="runs/two_link/pid-seed0001.mcap"),  # the scenario's 5 s
        _row(2, "diverged", 2.5, mcap="runs/two_link/pid-seed0002.mcap"),
        _row(3, "error"),  # raised: no end to take
        _row(9, "ok"),  # left out by --seeds 4
        _row(0, "ok", scenario="rm10"),
    ):
        journal.append(r)
    journal.close()
    runs = floor.journal_runs(tmp_path)
    assert sorted(runs) == ["rm10", "two_link"] and len(runs["two_link"]) == 4
    monkeypatch.setattr(floor, "bare_plant_cpu", lambda sc, stretch: (2.0, 3.0))  # s per simulated s
    priced = []
    monkeypatch.setattr(floor, "recording_cost", lambda sc, design, r, stretch: priced.append(r.seed) or 1e-6)
    row = floor.floor("two_link", runs["two_link"], seeds=4)
    assert row["runs"] == 3
    assert row["simulated_s"] == pytest.approx(0.1 + 5.0 + 2.5, rel=1e-12)
    assert row["bare_wall_s"] == pytest.approx(2.0 * 7.6, rel=1e-12)
    assert row["bare_cpu_s"] == pytest.approx(3.0 * 7.6, rel=1e-12)
    assert priced == [1]  # the controller's longest recorded run prices its recordings
    assert row["recorded_periods"] == 5000 + 2500  # the recorded runs only, each to its own end, at 1 kHz
    assert row["recording_cpu_s"] == pytest.approx(7500 * 1e-6, rel=1e-12)


def test_the_floor_refuses_without_a_journal(tmp_path):
    with pytest.raises(SystemExit, match="no journal at .*runs.jsonl: name a bench's results folder"):
        _script("bench_floor").journal_runs(tmp_path)
