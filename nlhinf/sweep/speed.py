"""Speed of the loop: simulated seconds per wall-clock second, per controller and robot.

The floor is the bare plant: the same MuJoCo model stepped with zero torque
at the scenario's physics step and substeps, with no controller and no
recording. The ratio controller / floor says how much of the run the
controller costs. Measured in one process, one run at a time (timing belongs
in benchmarks, not tests).
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence

import mujoco

from ..control.design import Design
from ..control.registry import CONTROLLERS
from ..loop.sim import simulate
from ..model.scenario import Scenario
from ..table import Table
from .executor import ordered_map

__all__ = ["bare_plant_speed", "format_speed", "measure_batch_speed", "measure_speed", "speed_section"]


def bare_plant_speed(scenario: Scenario, duration: float) -> float:
    """Simulated seconds per wall second of the plant of seed 0 stepped with zero torque (the floor)."""
    plant = scenario.plant(0)
    m, d = plant.model, plant.data
    steps = int(round(duration / m.opt.timestep))
    t0 = time.perf_counter()
    for _ in range(steps):
        mujoco.mj_step(m, d)
    return duration / (time.perf_counter() - t0)


def measure_speed(
    scenario: Scenario, design: Design, *, duration: float = 2.0, repeats: int = 1
) -> dict[str, float | None]:
    """Simulated seconds per wall second for the bare plant and each designable controller, best of ``repeats``.

    A controller whose run diverges (and so ends early) maps to None.
    """

    def one_run(sc: Scenario, name: str) -> float | None:
        t0 = time.perf_counter()
        tape = simulate(scenario=sc, controller=name, seed=0, design=design)
        return None if tape.diverged else duration / (time.perf_counter() - t0)

    return _best_of(scenario, design, duration, repeats, one_run)


def measure_batch_speed(
    scenario: Scenario, design: Design, *, duration: float = 2.0, runs: int = 32, repeats: int = 3
) -> dict[str, float]:
    """As :func:`measure_speed`, for the lockstep batched loop: ``runs`` seeds of each controller in one batch.

    Simulated seconds per wall second per run (the simulated time of the
    batch's runs, up to where any diverged, over its wall time, plant
    building and tapes included),
    and the bare plant measured between the batches; each the best of
    ``repeats`` (the machines are noisy; the best is the least disturbed).
    """
    from ..loop.batch import simulate_batch

    def one_batch(sc: Scenario, name: str) -> float:
        t0 = time.perf_counter()
        tapes = simulate_batch(scenario=sc, runs=[(name, s) for s in range(runs)], design=design)
        wall = time.perf_counter() - t0
        return sum(len(t.t) for t in tapes) * sc.timing.period / wall  # a run that diverged ends early

    return _best_of(scenario, design, duration, repeats, one_batch)


def _best_of(scenario: Scenario, design: Design, duration: float, repeats: int, measure) -> dict:
    """The bare plant, then ``measure(scenario, controller)`` for each designable controller, ``repeats`` times
    over ``duration`` s runs; the best of each (None, a run that diverged, stays None)."""
    sc = scenario.replace(timing=dict(duration=duration))
    best: dict[str, float | None] = {"bare plant": 0.0}
    for _ in range(repeats):
        best["bare plant"] = max(best["bare plant"], bare_plant_speed(sc, duration))
        for name, cls in CONTROLLERS.items():
            if cls.undesignable(design) is not None:
                continue
            speed = measure(sc, name)
            best[name] = None if speed is None else max(best.get(name) or 0.0, speed)
    return best


def format_speed(results: dict[str, dict[str, float | None]]) -> str:
    """Markdown table: scenario rows, simulated s per wall s and the ratio to the bare plant."""
    rows = []
    for sc, r in results.items():
        floor = r["bare plant"]
        cells = [f"{floor:.1f}"] + [
            "-" if c not in r else "diverged" if r[c] is None else f"{r[c]:.2f} ({r[c] / floor:.2f})"
            for c in CONTROLLERS
        ]
        rows.append((sc, *cells))
    return Table(("scenario", "bare plant", *CONTROLLERS), tuple(rows)).markdown()


def speed_section(scenarios: Sequence[Scenario], designs: Mapping[str, Design], workers: int = 1) -> str:
    """The speed section of a bench report: a short measurement of both loops on each scenario (markdown).

    ``workers`` processes measure the scenarios side by side, each its own scenarios one run at a time (a core
    each: the sweep's workers are done by then); the figures are each process's own wall clock.
    """
    measured = ordered_map(lambda sc: _both_loops(sc, designs[sc.name]), list(scenarios), workers)
    single = {sc.name: m[0] for sc, m in zip(scenarios, measured)}
    batched = {sc.name: m[1] for sc, m in zip(scenarios, measured)}
    return "\n\n".join(
        [
            "One run at a time (a batch of one, `nlhinf run`), seed 0, 2 s runs (0.5 s above 10 kHz)"
            + (
                f"; {min(workers, len(measured))} scenarios measured side by side, a process each:"
                if workers > 1 and len(measured) > 1
                else ":"
            ),
            format_speed(single),
            "Batched (the lockstep loop of the sweeps): 16 seeds of one controller advanced together, "
            "1 s runs (0.1 s above 10 kHz), simulated seconds per wall second per run:",
            format_speed(batched),
        ]
    )


#: The speed section's run lengths (s): one run at a time, and batched; above 10 kHz, each shorter.
SECTION_S = {"single": (2.0, 0.5), "batched": (1.0, 0.1)}


def _both_loops(sc: Scenario, design: Design) -> tuple[dict, dict]:
    """One scenario's figures of :func:`speed_section`: one run at a time, and 16 seeds batched."""
    fast = int(sc.timing.control_rate > 1e4)
    single = measure_speed(sc, design, duration=SECTION_S["single"][fast])
    return single, measure_batch_speed(sc, design, duration=SECTION_S["batched"][fast], runs=16, repeats=1)
