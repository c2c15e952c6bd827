"""Wall time of a sweep against its seeds and workers, and its efficiency against the bare plant.

    python benchmarks/scaling.py [SCENARIO] [--seeds 8,32,128] [--workers 1,2] [--batch 64,1] [--executor local|dask]

For each (seeds, workers) the sweep of every controller on seeds 0..N-1 runs
without recordings (``run_sweep``, as ``bench --no-record`` does, after the
design is cached); its wall time is set beside the time one thread takes to
step the bare plants of all its runs (the same MuJoCo model with zero torque
at the scenario's physics step, the floor of :mod:`nlhinf.sweep.speed`). Efficiency
= bare-plant time / sweep wall time: above one, the sweep with its workers
beats one thread doing only the physics. Linear cost shows as a constant
wall time per run along the seeds. ``--batch`` is the sweep's (runs advanced
together by the batched loop; 1: one run at a time), a list to compare them
against one bare-plant measurement.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from nlhinf.app.scenario_files import load_scenario
from nlhinf.design.checked import prepare  # noqa: E402
from nlhinf.errors import ModelError, ScenarioError
from nlhinf.sweep.bench import run_sweep  # noqa: E402
from nlhinf.sweep.speed import bare_plant_speed  # noqa: E402


def _ints(text: str) -> list[int]:
    values = [int(v) for v in text.split(",")]
    if not values or min(values) < 1:
        raise ValueError
    return values


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="?", default="two_link")
    parser.add_argument("--seeds", default="8,32,128")
    parser.add_argument("--workers", default="1,2")
    parser.add_argument("--batch", default="64")
    parser.add_argument("--executor", choices=("local", "dask"), default="local")
    args = parser.parse_args(argv)
    try:
        seeds, workers, batches = _ints(args.seeds), _ints(args.workers), _ints(args.batch)
        scenario = load_scenario(args.scenario)
    except ValueError:
        print("scaling: --seeds, --workers and --batch are comma-separated integers >= 1", file=sys.stderr)
        return 2
    except (ScenarioError, ModelError) as exc:
        print(f"scaling: {exc}", file=sys.stderr)
        return 2
    prepare(scenario)  # the design, cached: the sweeps below time the runs
    # the floor, best of 3: a single measurement of a few ms of stepping is as noisy as the machine
    bare_per_run = min(
        scenario.timing.duration / bare_plant_speed(scenario, scenario.timing.duration) for _ in range(3)
    )
    print(
        f"{scenario.name}: bare plant {bare_per_run * 1e3:.1f} ms per {scenario.timing.duration:g} s run, one thread"
        " (best of 3)"
    )
    print("| seeds | workers | batch | runs | wall (s) | per run (ms) | bare plants, one thread (s) | efficiency |")
    print("|---|---|---|---|---|---|---|---|")
    for n in seeds:
        for w in workers:
            for b in batches:
                t0 = time.perf_counter()
                sweep = run_sweep(
                    [scenario],
                    lambda sc, n=n: range(n),
                    workers=w,
                    record=False,
                    executor=args.executor,
                    batch=b,
                )
                wall = time.perf_counter() - t0
                runs = len(sweep.rows)
                bare = runs * bare_per_run
                per_run = wall / runs * 1e3
                print(f"| {n} | {w} | {b} | {runs} | {wall:.1f} | {per_run:.0f} | {bare:.1f} | {bare / wall:.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
