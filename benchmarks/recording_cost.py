"""What a recording costs per control period, beside the physics it records (issue 22, item 2).

For each scenario: one run (seed 0, one controller) is simulated once; then

* physics: a bare ``mujoco.mj_step`` loop on the same plant, the scenario's
  substeps per control period, no controller (the floor a recording is compared with);
* write: :func:`nlhinf.sweep.recording.write_mcap` of the run's tape into a
  temporary folder (fsync and rename included, as a sweep writes it);
* bytes: the file's size per recorded period.

Each figure is the median of ``--repeats`` timings, wall clock and this
process's CPU time (on a loaded machine the wall time counts the waits for a
core; the CPU time is closer to the cost, the ratio of CPU times the figure to compare). The machine may be shared:
compare two versions of the code by running this script for each in turn, a
few times, interleaved (``PYTHONPATH=OTHER_CHECKOUT python benchmarks/recording_cost.py``).
``--compression`` picks the chunk compression where the installed
``write_mcap`` offers it; ``--profile`` prints cProfile's top functions of one write.
``--compare`` measures every setting of :data:`SETTINGS`, interleaved, and
with ``--json PATH`` writes them, per recorded period, beside the physics.

Usage: ``python benchmarks/recording_cost.py [SCENARIO ...] [--repeats 7] [--controller rnlpid]
[--compression zstd|lz4|none] [--profile] [--compare [--json PATH]]``
"""

from __future__ import annotations

import argparse
import cProfile
import inspect
import json
import math
import pstats
import statistics
import tempfile
import time
from pathlib import Path

import mujoco

from nlhinf import load_scenario, make_design, simulate
from nlhinf.sweep import recording
from nlhinf.sweep.recording import DEFAULT_COMPRESSION


def _median_us(times: list[tuple[float, float]], periods: int) -> tuple[float, float]:
    """Median wall and CPU (this process) times of the repeats, us per period."""
    return tuple(1e6 * statistics.median(t[i] for t in times) / periods for i in (0, 1))


def _clock() -> tuple[float, float]:
    return time.perf_counter(), time.process_time()


def physics_us_per_period(scenario, periods: int, repeats: int) -> tuple[float, float]:
    """``periods`` control periods of bare ``mj_step`` on the seed-0 plant: median wall and CPU us per period."""
    plant = scenario.plant(0)
    substeps = scenario.timing.physics_substeps
    times = []
    for _ in range(repeats):
        mujoco.mj_resetData(plant.model, plant.data)
        w0, c0 = _clock()
        for _ in range(periods):
            for _ in range(substeps):
                mujoco.mj_step(plant.model, plant.data)
        w1, c1 = _clock()
        times.append((w1 - w0, c1 - c0))
    return _median_us(times, periods)


def write_us_per_period(tape, scenario, folder: Path, repeats: int, options: dict) -> tuple[float, float, int]:
    """``write_mcap`` of ``tape``: median wall and CPU us per recorded period, and the file's size in bytes."""
    path = folder / "run.mcap"
    meta = {"scenario": scenario.name, "seed": tape.seed, "plant_parameters": tape.plant_parameters}
    recording.write_mcap(path, tape, scenario.robot, meta, **options)  # warm: imports, first allocations
    times = []
    for _ in range(repeats):
        w0, c0 = _clock()
        recording.write_mcap(path, tape, scenario.robot, meta, **options)
        w1, c1 = _clock()
        times.append((w1 - w0, c1 - c0))
    return (*_median_us(times, len(tape.t)), path.stat().st_size)


#: The settings ``--compare`` measures: (compression, zstd level).
SETTINGS = [("zstd", 3), ("zstd", 1), ("zstd", -1), ("zstd", -3), ("lz4", None), ("none", None)]
#: The writer's own zstd level, restored after ``--compare``.
DEFAULT_LEVEL = recording.ZSTD_LEVEL


def compare(names: list[str], controller: str, repeats: int) -> dict:
    """Write time and size per recorded period of each compression setting, runs interleaved, and the physics.

    Returns, per scenario, its periods and recorded periods, the bare physics' median wall and CPU us per
    period, and per setting ``{"compression", "level", "wall_us", "cpu_us", "bytes"}`` per recorded period.
    """
    print(f"write_mcap from {recording.__file__}, median of {repeats} (runs of the settings interleaved)")
    print("| scenario | compression | write us/period (wall) | (CPU) | bytes/period |")
    print("|---|---|---:|---:|---:|")
    data = {}
    for name in names:
        sc = load_scenario(name)
        tape = simulate(scenario=sc, controller=controller, seed=0, design=make_design(sc))
        times: dict = {s: [] for s in SETTINGS}
        sizes = {}
        with tempfile.TemporaryDirectory() as tmp:
            for _ in range(repeats):
                for setting in SETTINGS:
                    recording.ZSTD_LEVEL = setting[1] or 1
                    *t, sizes[setting] = write_us_per_period(tape, sc, Path(tmp), 1, {"compression": setting[0]})
                    times[setting].append(t)
        recording.ZSTD_LEVEL = DEFAULT_LEVEL
        n = len(tape.t)
        recorded = len(range(0, n, max(1, math.ceil(sc.timing.control_rate / 1000.0))))  # write_mcap's 1 kHz stride
        rows = []
        for (comp, level), t in times.items():
            label = comp if level is None else f"{comp} level {level}"
            wall, cpu = (statistics.median(x[i] for x in t) for i in (0, 1))
            print(f"| `{name}` | {label} | {wall:.1f} | {cpu:.1f} | {sizes[comp, level] / n:.0f} |")
            per = n / recorded  # write_us_per_period divides by the run's periods
            rows.append(dict(compression=comp, level=level, wall_us=wall * per, cpu_us=cpu * per))
            rows[-1]["bytes"] = sizes[comp, level] / recorded
        physics = physics_us_per_period(sc, n, repeats)
        data[name] = dict(periods=n, recorded_periods=recorded, physics_wall_us=physics[0], physics_cpu_us=physics[1])
        data[name]["settings"] = rows
    return data


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenarios", nargs="*", default=["two_link", "rm10_rule"])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--controller", default="rnlpid", help="the run recorded (rnlpid: every topic)")
    parser.add_argument("--compression", default=None, help="zstd, lz4 or none (the writer's default if omitted)")
    parser.add_argument("--profile", action="store_true", help="cProfile one write of each scenario")
    parser.add_argument("--compare", action="store_true", help="time and size of each compression (and zstd level)")
    parser.add_argument("--json", default=None, help="with --compare: also write the figures here")
    args = parser.parse_args()
    if args.json and not args.compare:
        parser.error("--json goes with --compare")
    if args.compare:
        data = compare(args.scenarios, args.controller, args.repeats)
        if args.json:
            doc = dict(controller=args.controller, repeats=args.repeats, default_compression=DEFAULT_COMPRESSION)
            doc.update(default_level=DEFAULT_LEVEL, scenarios=data, clock="median of wall and process_time")
            Path(args.json).write_text(json.dumps(doc, indent=1) + "\n")
        return
    options = {}
    if args.compression is not None:
        if "compression" not in inspect.signature(recording.write_mcap).parameters:
            parser.error("this write_mcap has no compression option")
        options["compression"] = args.compression
    print(f"write_mcap from {recording.__file__}, options {options or 'default'}, median of {args.repeats}")
    print("us per control period, wall (CPU of this process: what a loaded machine's wall time inflates)")
    print("| scenario | periods | physics | write | write / physics (CPU) | bytes/period |")
    print("|---|---:|---:|---:|---:|---:|")
    for name in args.scenarios:
        sc = load_scenario(name)
        tape = simulate(scenario=sc, controller=args.controller, seed=0, design=make_design(sc))
        with tempfile.TemporaryDirectory() as tmp:
            *write, size = write_us_per_period(tape, sc, Path(tmp), args.repeats, options)
            if args.profile:
                prof = cProfile.Profile()
                prof.runcall(recording.write_mcap, Path(tmp) / "p.mcap", tape, sc.robot, {"seed": 0}, **options)
        physics = physics_us_per_period(sc, len(tape.t), args.repeats)
        n = len(tape.t)
        cells = " | ".join(f"{w:.1f} ({c:.1f})" for w, c in (physics, write))
        print(f"| `{name}` | {n} | {cells} | {write[1] / physics[1]:.2f} | {size / n:.0f} |", flush=True)
        if args.profile:
            pstats.Stats(prof).sort_stats("tottime").print_stats(15)


if __name__ == "__main__":
    main()
