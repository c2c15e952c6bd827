"""The floor of `make bench`: what its runs cost before any controller computes a torque, and their recordings.

    .venv/bin/python benchmarks/bench_floor.py [SCENARIO ...] [--seeds N] [--json PATH]

For each shipped scenario (or those named), the runs `make bench` makes of it
(its `[bench]` seeds, default 32, or ``--seeds``, times the controllers that
can be designed and that it runs):

* bare plants: what one thread takes to step their bare plants (zero torque,
  a 2 s stretch scaled to the time the runs last, best of 3), in wall seconds
  and in CPU seconds of this process (``time.process_time``: on a shared
  machine the wall time also counts the waits for a core);
* recordings: the CPU seconds of writing their recordings
  (``write_mcap`` of each controller's 2 s run of seed 0, scaled to the
  bench's duration);
* recorded periods (at most 1 kHz, as the recorder strides faster loops).

A run of seed 0 that diverges within the 2 s stretch ends there, and so do
its bench runs (every seed of it taken to end alike): neither its plant nor
its recording is scaled to the whole duration.

The speed issue's targets are measured against these sums: the efficiency
of a sweep is the bare plants' time over its wall time, and `make bench`'s
two minutes cannot beat (bare plants + recordings) / cores.
"""

import argparse
import json
import math
import tempfile
import time
from pathlib import Path

from nlhinf.control.controllers import CONTROLLERS
from nlhinf.design.checked import make_design
from nlhinf.io.cli import DEFAULT_SEEDS
from nlhinf.io.scenario_files import available_scenarios, load_scenario
from nlhinf.loop.sim import simulate
from nlhinf.sweep.recording import write_mcap
from nlhinf.sweep.speed import bare_plant_speed


def bare_plant_cpu(sc, duration: float) -> tuple[float, float]:
    """Wall and CPU seconds per simulated second of the seed-0 bare plant, each the best of 3."""
    walls, cpus = [], []
    for _ in range(3):
        c0 = time.process_time()
        walls.append(1.0 / bare_plant_speed(sc, duration))
        cpus.append((time.process_time() - c0) / duration)
    return min(walls), min(cpus)


def run_lengths(sc, design, names, stretch: float) -> list[tuple[float, float, int]]:
    """Per controller, seed 0 over a ``stretch`` s run: (simulated s, CPU s of writing its recording (best of 3),
    recorded periods), each scaled to the bench's duration when the run lasts the stretch; a run that diverges
    within it ends there, in the bench too (the same seed; the other seeds are taken to end alike)."""
    short = sc.replace(timing=dict(duration=stretch))
    stride = max(1, math.ceil(sc.timing.control_rate / 1000.0))  # write_mcap's: at most 1 kHz
    out = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            tape = simulate(scenario=short, controller=name, seed=0, design=design)
            best = float("inf")
            for i in range(3):
                c0 = time.process_time()
                write_mcap(Path(tmp) / f"{i}.mcap", tape, sc.robot, {"seed": 0})
                best = min(best, time.process_time() - c0)
            scale = sc.timing.duration / stretch if len(tape.t) >= short.timing.steps else 1.0
            recorded = len(range(0, len(tape.t), stride))
            out.append((len(tape.t) * sc.timing.period * scale, best * scale, round(recorded * scale)))
    return out


def floor(name: str, seeds: int | None) -> dict:
    sc = load_scenario(name)
    design = make_design(sc)
    names = [c for c in (sc.bench.controllers or tuple(CONTROLLERS)) if CONTROLLERS[c].undesignable(design) is None]
    n = seeds or sc.bench.seeds or DEFAULT_SEEDS
    stretch = min(2.0, sc.timing.duration)
    wall, cpu = bare_plant_cpu(sc, stretch)
    lengths = run_lengths(sc, design, names, stretch)
    simulated = n * sum(r[0] for r in lengths)
    return dict(
        runs=n * len(names),
        bare_wall_s=simulated * wall,
        bare_cpu_s=simulated * cpu,
        recording_cpu_s=n * sum(r[1] for r in lengths),
        recorded_periods=n * sum(r[2] for r in lengths),
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenarios", nargs="*")
    ap.add_argument("--seeds", type=int, default=None, help="seeds per scenario (default: its [bench] seeds)")
    ap.add_argument("--json", default=None, help="also write the figures here")
    args = ap.parse_args()
    rows = {name: floor(name, args.seeds) for name in args.scenarios or available_scenarios()}
    keys = ("runs", "bare_wall_s", "bare_cpu_s", "recording_cpu_s", "recorded_periods")
    print("| scenario | runs | bare plants, one thread: wall s | CPU s | recordings: CPU s | recorded periods |")
    print("|---|---|---|---|---|---|")
    for name, r in rows.items():
        print(
            f"| `{name}` | {r['runs']} | {r['bare_wall_s']:.1f} | {r['bare_cpu_s']:.1f} | "
            f"{r['recording_cpu_s']:.1f} | {r['recorded_periods']:,} |"
        )
    total = {k: sum(r[k] for r in rows.values()) for k in keys}
    print(
        f"| all | {total['runs']} | {total['bare_wall_s']:.1f} | {total['bare_cpu_s']:.1f} | "
        f"{total['recording_cpu_s']:.1f} | {total['recorded_periods']:,} |"
    )
    if args.json:
        with open(args.json, "w") as f:
            json.dump(dict(seeds=args.seeds, scenarios=rows, all=total), f, indent=1)


if __name__ == "__main__":
    main()
