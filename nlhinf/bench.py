"""The benchmark runner: every controller on the same randomised plants, in parallel, recorded.

A sweep is a list of (scenario, controller, seed) runs: for each scenario and
seed the plant is the same for every controller (a paired design). Runs
execute in worker processes; each returns one summary row (all metrics,
flattened per joint) and, with an output folder, writes one MCAP recording
(:mod:`nlhinf.recording`). A run that diverges is a result; a run that raises
is recorded with its error and the sweep goes on. Ctrl-C stops the sweep and
keeps what finished; a worker that dies loses only its own runs.

Outputs under ``out`` (see :func:`write_outputs`): ``runs/SCENARIO/CONTROLLER-seedNNNN.mcap``,
``summary.json``, ``summary.csv``, ``report.md`` and PNG plots.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import math
import os
import sys
import time
import traceback
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path

from . import __version__
from .boundary_layer import LayerVerdict, visited_layer
from .controllers import CONTROLLERS, Design
from .metrics import compute_metrics
from .plant import draw_factors
from .scenarios import Scenario, ScenarioError
from .stability import Prediction, prepare

__all__ = ["Job", "Sweep", "run_sweep", "summary_rows", "write_outputs"]

#: Control samples between points of the error traces kept for plots.
TRACE_EVERY = 10


@dataclass(frozen=True)
class Job:
    scenario: str
    controller: str
    seed: int


@dataclass
class Sweep:
    """What a sweep produced: one row per finished run, plus plot traces and the designs' predictions."""

    scenarios: dict[str, Scenario]
    seeds: dict[str, tuple[int, ...]]
    predictions: dict[str, Prediction]
    designs: dict[str, Design]
    layer: dict[str, dict[int, LayerVerdict]] = field(default_factory=dict)
    rows: list[dict] = field(default_factory=list)
    traces: dict[tuple[str, str], dict] = field(default_factory=dict)
    interrupted: bool = False
    wall_s: float = 0.0


_worker: dict = {}


def _init_worker(
    scenarios: dict[str, Scenario], designs: dict[str, Design], out: str | None, trace_seeds: dict
) -> None:
    _worker.update(scenarios=scenarios, designs=designs, out=out, trace_seeds=trace_seeds)


def _metadata(scenario: Scenario, design: Design, tape, controller: str) -> dict:
    w = scenario.weights
    from .controllers import LinearPID

    meta = {
        "scenario": scenario.name,
        "scenario_file": str(scenario.path),
        "robot": scenario.robot.name,
        "controller": controller,
        "seed": tape.seed,
        "control_rate_hz": scenario.control_rate,
        "physics_timestep_s": scenario.physics_timestep,
        "joint_names": list(scenario.robot.joints),
        "plant_parameters": tape.plant_parameters,
        "plant_factors": tape.plant_factors,
        "weights": {k: getattr(w, k).tolist() for k in ("Q1", "Q2", "Q3", "R", "Q12", "Q13", "Q23", "S1", "S2", "S3")},
        "gamma": w.gamma if math.isfinite(w.gamma) else "inf",
        "epsilon": scenario.robust.epsilon,
        "payload": None if scenario.payload is None else dataclasses.asdict(scenario.payload),
        "disturbances": [dataclasses.asdict(d) for d in scenario.disturbances],
        "bounds": design.bounds.as_dict(),
        "version": __version__,
        "git_revision": _worker.get("git", "unknown"),
        "diverged": tape.diverged,
        "diverged_reason": tape.reason,
    }
    if controller == LinearPID.name:
        from .dynamics import NominalModel

        meta["linear_pid_gains"] = LinearPID(NominalModel.from_robot(scenario.robot), design).K.tolist()
    return meta


def run_job(job: Job) -> tuple[dict, dict | None]:
    """Run one job in a worker: returns its summary row and, for a trace seed, its decimated error trace."""
    from .recording import git_revision, write_mcap
    from .sim import simulate

    if "git" not in _worker:
        _worker["git"] = git_revision()
    scenario: Scenario = _worker["scenarios"][job.scenario]
    design: Design = _worker["designs"][job.scenario]
    row: dict = {"scenario": job.scenario, "controller": job.controller, "seed": job.seed}
    t0 = time.perf_counter()
    trace = None
    try:
        tape = simulate(scenario=scenario, controller=job.controller, seed=job.seed, design=design)
        row["wall_s"] = time.perf_counter() - t0
        row["status"] = "diverged" if tape.diverged else "ok"
        row["metrics"] = compute_metrics(tape)
        if _worker["out"] is not None:
            folder = Path(_worker["out"]) / "runs" / job.scenario
            folder.mkdir(parents=True, exist_ok=True)
            path = folder / f"{job.controller}-seed{job.seed:04d}.mcap"
            write_mcap(path, tape, scenario.robot, _metadata(scenario, design, tape, job.controller))
            row["mcap"] = str(path.relative_to(_worker["out"]))
        if job.seed == _worker["trace_seeds"].get(job.scenario):
            trace = {"t": tape.t[::TRACE_EVERY], "e": tape.e[::TRACE_EVERY]}
    except Exception as exc:  # recorded, and the sweep goes on
        row["wall_s"] = time.perf_counter() - t0
        row["status"] = "error"
        row["error"] = f"{type(exc).__name__}: {exc}"
        row["traceback"] = traceback.format_exc(limit=5)
    return row, trace


class _Progress:
    """One status line on stderr: runs done, diverged, failed, elapsed and ETA."""

    def __init__(self, total: int, enabled: bool) -> None:
        self.total, self.enabled, self.t0 = total, enabled, time.monotonic()
        self.done = self.diverged = self.failed = 0

    def update(self, row: dict) -> None:
        self.done += 1
        self.diverged += row.get("status") == "diverged"
        self.failed += row.get("status") == "error"
        if not self.enabled:
            return
        el = time.monotonic() - self.t0
        eta = el / self.done * (self.total - self.done)
        bar = "#" * int(30 * self.done / self.total)
        sys.stderr.write(
            f"\r[{bar:<30s}] {self.done}/{self.total} runs  diverged {self.diverged}  failed {self.failed}"
            f"  {el:5.0f} s  ETA {eta:5.0f} s "
        )
        sys.stderr.flush()

    def close(self) -> None:
        if self.enabled:
            sys.stderr.write("\n")


def _run_pool(jobs: list[Job], workers: int, init_args: tuple, take: Callable) -> list[Job]:
    """Run ``jobs`` in one process pool, passing results to ``take``; return the jobs lost to a dead worker."""
    pool = ProcessPoolExecutor(workers, initializer=_init_worker, initargs=init_args)
    pending = {pool.submit(run_job, job): job for job in jobs}
    broken = []
    try:
        while pending:
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                job = pending.pop(fut)
                try:
                    take(*fut.result())
                except BrokenProcessPool:
                    broken.append(job)
    finally:
        pool.shutdown(wait=False, cancel_futures=True)
    return broken


def run_sweep(
    scenarios: Sequence[Scenario],
    seeds: Callable[[Scenario], Iterable[int]],
    *,
    workers: int = 0,
    out: str | os.PathLike | None = None,
    progress: bool = False,
    controllers: Sequence[str] | None = None,
) -> Sweep:
    """Run every designable controller on every seed of every scenario.

    Parameters
    ----------
    scenarios : sequence of Scenario
    seeds : callable
        ``seeds(scenario)`` gives that scenario's seeds.
    workers : int
        Worker processes (0: one per core; 1: in this process).
    out : path-like, optional
        Folder for the MCAP recordings; none are written without it.
    progress : bool
        Show a progress line on stderr.
    controllers : sequence of str, optional
        Restrict to these controllers (default: all registered, or the
        scenario's ``bench.controllers``).

    Before any run, the RNL PID of every scenario is predicted seed by seed
    (:func:`nlhinf.boundary_layer.visited_layer`), into :attr:`Sweep.layer`.
    """
    t0 = time.monotonic()
    designs, predictions, seed_lists, layer = {}, {}, {}, {}
    chosen = {}
    for sc in scenarios:
        designs[sc.name], predictions[sc.name] = prepare(sc)
        seed_lists[sc.name] = tuple(seeds(sc))
        names = tuple(controllers or sc.bench_controllers or CONTROLLERS)
        unknown = [c for c in names if c not in CONTROLLERS]
        if unknown:
            raise ScenarioError(f"scenario {sc.name}: unknown controller {unknown[0]!r} in bench.controllers")
        chosen[sc.name] = [c for c in names if c not in predictions[sc.name].undesignable]
        if "rnlpid" in chosen[sc.name] and seed_lists[sc.name]:
            plants = [draw_factors(sc.randomised, sc.fraction, s) for s in seed_lists[sc.name]]
            layer[sc.name] = dict(zip(seed_lists[sc.name], visited_layer(sc, designs[sc.name], plants)))
    jobs = [Job(sc.name, c, s) for sc in scenarios for s in seed_lists[sc.name] for c in chosen[sc.name]]
    sweep = Sweep({sc.name: sc for sc in scenarios}, seed_lists, predictions, designs, layer)
    trace_seeds = {name: s[0] for name, s in seed_lists.items() if s}
    init_args = ({sc.name: sc for sc in scenarios}, designs, None if out is None else str(out), trace_seeds)
    bar = _Progress(len(jobs), progress)

    def take(row: dict, trace: dict | None) -> None:
        sweep.rows.append(row)
        if trace is not None:
            sweep.traces[(row["scenario"], row["controller"])] = trace
        bar.update(row)

    try:
        if (workers or os.cpu_count() or 1) == 1:
            _init_worker(*init_args)
            for job in jobs:
                take(*run_job(job))
        else:
            # A worker that dies breaks its pool and every run still pending in it. Those runs are
            # retried each in a pool of its own, so that only the run that kills its worker is lost.
            broken = _run_pool(jobs, workers or os.cpu_count(), init_args, take)
            for job in broken:
                if _run_pool([job], 1, init_args, take):
                    take({**job.__dict__, "status": "error", "error": "worker process died"}, None)
    except KeyboardInterrupt:
        sweep.interrupted = True
    finally:
        bar.close()
    sweep.rows.sort(key=lambda r: (r["scenario"], r["seed"], list(CONTROLLERS).index(r["controller"])))
    sweep.wall_s = time.monotonic() - t0
    return sweep


def summary_rows(sweep: Sweep) -> list[dict]:
    """Flat rows (one per run) for CSV: metrics as ``metric.joint`` columns."""
    flat = []
    for row in sweep.rows:
        r = {k: v for k, v in row.items() if k not in ("metrics", "traceback")}
        for name, value in row.get("metrics", {}).items():
            if isinstance(value, dict):
                for joint, v in value.items():
                    r[f"{name}.{joint}"] = v
            else:
                r[name] = value
        flat.append(r)
    return flat


def _atomic_write(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".partial")
    tmp.write_text(text)
    os.replace(tmp, path)


def write_outputs(sweep: Sweep, out: str | os.PathLike, report: str) -> None:
    """``summary.json``, ``summary.csv`` and ``report.md`` under ``out`` (each written atomically)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    doc = {
        "version": __version__,
        "interrupted": sweep.interrupted,
        "wall_s": sweep.wall_s,
        "seeds": {k: list(v) for k, v in sweep.seeds.items()},
        "runs": sweep.rows,
    }
    _atomic_write(out / "summary.json", json.dumps(doc, indent=1, allow_nan=True))
    rows = summary_rows(sweep)
    columns: list[str] = []
    for r in rows:
        columns += [k for k in r if k not in columns]
    tmp = out / "summary.csv.partial"
    with tmp.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns)
        w.writeheader()
        w.writerows(rows)
    os.replace(tmp, out / "summary.csv")
    _atomic_write(out / "report.md", report)
