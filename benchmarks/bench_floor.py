"""The floor of `make bench`: what its runs cost before any controller computes a torque, and their recordings.

    .venv/bin/python benchmarks/bench_floor.py [SCENARIO ...] [--journal FOLDER] [--seeds N] [--json PATH]

For each scenario of a bench's journal (``--journal``: a results folder or
its ``runs.jsonl``, default ``results``, what `make bench` writes), or those
named, the runs the bench made of it, each lasting to its own end (its
divergence time if it diverged, else the scenario's duration; ``--seeds N``
keeps seeds below N):

* bare plants: what one thread takes to step their bare plants (zero torque,
  a 2 s stretch scaled to each run's own simulated time, best of 3), in wall
  seconds and in CPU seconds of this process (``time.process_time``: on a
  shared machine the wall time also counts the waits for a core);
* recordings: the CPU seconds of writing the recordings the journal names
  (``write_mcap`` of each controller's longest run, up to 2 s, per recorded
  period, times each recorded run's own periods);
* recorded periods (at most 1 kHz, as the recorder strides faster loops).

Each run's own end, not seed 0's: an ablation whose seed 0 diverges at once
(``two_link_paper_gradient``) still pays for its seeds that last.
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

from nlhinf.app.scenario_files import load_scenario
from nlhinf.design.checked import make_design
from nlhinf.loop.sim import simulate
from nlhinf.sweep.journal import Journal, RunResult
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


def journal_runs(path: str | Path) -> dict[str, list[RunResult]]:
    """The finished runs of a bench's journal (a results folder or its ``runs.jsonl``), by scenario.

    Raises
    ------
    SystemExit
        If there is no journal there.
    """
    path = Path(path)
    path = path / "runs.jsonl" if path.is_dir() else path
    if not path.is_file():
        raise SystemExit(f"bench_floor: no journal at {path}: name a bench's results folder with --journal")
    out: dict[str, list[RunResult]] = {}
    for r in Journal(path).read().values():
        if r.finished:  # a run that raised left no end to take
            out.setdefault(r.scenario, []).append(r)
    return out


def run_end(sc, r: RunResult) -> float:
    """Run ``r``'s own simulated seconds: its divergence time if it diverged, else the scenario's duration."""
    t = r.metrics.diverged_time
    return float(t) if r.diverged and t is not None else sc.timing.duration


def recorded_periods(sc, seconds: float) -> int:
    """The periods the recorder keeps of ``seconds`` simulated (``write_mcap``'s stride: at most 1 kHz)."""
    stride = max(1, math.ceil(sc.timing.control_rate / 1000.0))
    return len(range(0, round(seconds / sc.timing.period), stride))


def recording_cost(sc, design, r: RunResult, stretch: float) -> float:
    """CPU seconds of ``write_mcap`` per recorded period, from run ``r`` up to ``stretch`` s (best of 3)."""
    short = sc.replace(timing=dict(duration=min(stretch, max(run_end(sc, r), sc.timing.period))))
    tape = simulate(scenario=short, controller=r.controller, seed=r.seed, design=design)
    best = float("inf")
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(3):
            c0 = time.process_time()
            write_mcap(Path(tmp) / f"{i}.mcap", tape, sc.robot, {"seed": r.seed})
            best = min(best, time.process_time() - c0)
    return best / max(1, recorded_periods(sc, len(tape.t) * sc.timing.period))


def floor(name: str, runs: list[RunResult], seeds: int | None) -> dict:
    """The floor of the bench's ``runs`` of scenario ``name``, each to its own end (module docstring)."""
    sc = load_scenario(name)
    runs = [r for r in runs if seeds is None or r.seed < seeds]
    if not runs:
        below = "" if seeds is None else f" below seed {seeds}"
        raise SystemExit(f"bench_floor: the journal has no finished run of {name}{below}")
    stretch = min(2.0, sc.timing.duration)
    wall, cpu = bare_plant_cpu(sc, stretch)
    ends = [run_end(sc, r) for r in runs]
    recorded = [(r, end) for r, end in zip(runs, ends) if r.mcap]
    design = make_design(sc) if recorded else None
    per_period = {}
    for r, end in recorded:  # each controller's longest recorded run prices its recordings
        best = per_period.get(r.controller)
        if best is None or end > run_end(sc, best):
            per_period[r.controller] = r
    per_period = {c: recording_cost(sc, design, r, stretch) for c, r in per_period.items()}
    periods = [(r.controller, recorded_periods(sc, end)) for r, end in recorded]
    return dict(
        runs=len(runs),
        simulated_s=sum(ends),
        bare_wall_s=sum(ends) * wall,
        bare_cpu_s=sum(ends) * cpu,
        recording_cpu_s=sum(per_period[c] * k for c, k in periods),
        recorded_periods=sum(k for _, k in periods),
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenarios", nargs="*", help="default: every scenario of the journal")
    ap.add_argument("--journal", default="results", help="a bench's results folder or its runs.jsonl")
    ap.add_argument("--seeds", type=int, default=None, help="only the journal's seeds below this")
    ap.add_argument("--json", default=None, help="also write the figures here")
    args = ap.parse_args()
    runs = journal_runs(args.journal)
    rows = {name: floor(name, runs.get(name, []), args.seeds) for name in args.scenarios or sorted(runs)}
    keys = ("runs", "simulated_s", "bare_wall_s", "bare_cpu_s", "recording_cpu_s", "recorded_periods")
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
            json.dump(dict(seeds=args.seeds, journal=str(args.journal), scenarios=rows, all=total), f, indent=1)


if __name__ == "__main__":
    main()
