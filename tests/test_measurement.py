"""The speed tools measure what they say (issue 33, item 4): sweep_profile.py counts every MuJoCo step as physics,
bench_floor.py takes each run's own end from a bench's journal."""

import importlib.util
from pathlib import Path

import pytest

from nlhinf.loop.batch import simulate_batch
from nlhinf.loop.sim import simulate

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
