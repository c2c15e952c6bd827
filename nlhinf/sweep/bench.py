"""The benchmark runner: every controller on the same randomised plants, in parallel, recorded, resumable.

A sweep is a list of (scenario, controller, seed) runs: for each scenario and
seed the plant is the same for every controller (a paired design). Runs
execute in worker processes (:class:`nlhinf.sweep.executor.LocalPool`); each returns
a :class:`~nlhinf.sweep.journal.RunResult` and, with a results folder, writes one
MCAP recording (:mod:`nlhinf.sweep.recording`) under a temporary name. The sweep's
own process is the only writer of the folder: as each run finishes it gives
the recording its final name and appends the result to the journal
``runs.jsonl`` (fsynced), from which the summary and report are derived.
A run that diverges is a result; one that raises, or whose worker dies, is an
error and the sweep goes on. What a long sweep relies on (Ctrl-C and SIGTERM,
``resume=True`` and what it reuses, the folder's lock) is stated, with the tests
that check it, in ``docs/reliability.md``.
"""

from __future__ import annotations

import csv
import dataclasses
import itertools
import math
import os
import signal
import sys
import threading
import time
import traceback
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NamedTuple

from .. import interrupt
from .._version import __version__
from ..atomic import PARTIAL, atomic_write_text
from ..codec import strict_json
from ..control.design import Design
from ..control.registry import CONTROLLERS, capable, controller_code, plugin_sources, resolve_controller
from ..design.boundary_layer import LayerVerdict, predicted_layer
from ..design.checked import prepare
from ..design.stability import Prediction
from ..errors import ScenarioError, WorkerDied
from ..loop.metrics import compute_metrics
from ..model.data import code_version, library_versions, machine
from ..model.scenario import Scenario
from .executor import DaskPool, LocalPool, local_workers, ordered_map
from .journal import Job, ResultsFolder, RunResult

__all__ = [
    "LOG_EVERY_S",
    "Sweep",
    "SweepOptions",
    "refuse_large_run",
    "run_bytes",
    "run_sweep",
    "summary_rows",
    "write_outputs",
]

#: Control samples between points of the error traces kept for plots.
TRACE_EVERY = 10
#: Seconds between the progress bar's lines when stderr is a log, not a terminal.
LOG_EVERY_S = 30.0


@dataclass
class Sweep:
    """What a sweep produced: one result per run of its job set, the designs and their predictions."""

    scenarios: dict[str, Scenario]
    seeds: dict[str, tuple[int, ...]]
    predictions: dict[str, Prediction]
    designs: dict[str, Design]
    layer: dict[str, dict[int, LayerVerdict]] = field(default_factory=dict)
    rows: list[RunResult] = field(default_factory=list)
    interrupted: bool = False
    reused: int = 0
    wall_s: float = 0.0
    #: One seed of each scenario's nominal plant (``run_sweep(nominal=...)``), run with the sweep; None when
    #: none was asked for or the sweep was interrupted.
    nominal: Sweep | None = None

    @property
    def traces(self) -> dict[tuple[str, str], dict]:
        """(scenario, controller) -> decimated error trace of the scenario's first seed, for the plots.

        Only that seed's: a resumed journal may hold the traces of another sweep's first seed.
        """
        first = {name: s[0] for name, s in self.seeds.items() if s}
        return {
            (r.scenario, r.controller): r.trace
            for r in self.rows
            if r.trace is not None and r.seed == first.get(r.scenario)
        }

    def complete(self) -> Sweep:
        """This sweep if it ran to its end; KeyboardInterrupt if a Ctrl-C (or SIGTERM) cut it, for a caller
        whose output of the runs that finished would read as one of every run (a comparison, a baseline)."""
        if self.interrupted:
            raise KeyboardInterrupt
        return self

    @property
    def failed(self) -> list[RunResult]:
        return [r for r in self.rows if r.status == "error"]


_worker: dict = {}


class _Task(NamedTuple):
    """A job as a worker gets it: the job, its recording's temporary path (None: not recorded) and whether it
    runs on its scenario's nominal plant (``run_sweep(nominal=...)``: never recorded; journalled apart, in
    ``nominal.jsonl``)."""

    job: Job
    tmp: str | None
    nominal: bool = False


def _init_worker(
    scenarios: dict[str, Scenario],
    designs: dict[str, Design],
    trace_seeds: dict,
    code: str,
    plugins: tuple = (),
    nominal: dict[str, Scenario] | None = None,
) -> None:
    from .recording import git_revision

    for spec in plugins:  # a worker that was not forked from the sweep loads its plugins itself
        resolve_controller(spec)
    _worker.update(
        scenarios=scenarios,
        designs=designs,
        trace_seeds=trace_seeds,
        code=code,
        git=git_revision(),
        nominal=nominal or {},
    )


def _scenario_of(task: _Task) -> Scenario:
    """The scenario a task's plant is drawn from: the sweep's, or its nominal-plant variant."""
    return (_worker["nominal"] if task.nominal else _worker["scenarios"])[task.job.scenario]


def _metadata(scenario: Scenario, design: Design, tape, controller: str) -> dict:
    w = scenario.weights
    from ..control.controllers import LinearPID

    meta = {
        "scenario": scenario.name,
        "scenario_file": str(scenario.path),
        "robot": scenario.robot.name,
        "robot_card": str(scenario.robot.card_path),
        "controller": controller,
        "seed": tape.seed,
        "control_rate_hz": scenario.timing.control_rate,
        "physics_timestep_s": scenario.timing.physics_timestep,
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
        "scenario_hash": scenario.content_hash,
        "code": controller_code(_worker.get("code", ""), controller),
        "diverged": tape.diverged,
        "diverged_reason": tape.reason,
        "diverged_time": tape.diverged_time,
    }
    if controller == LinearPID.name:
        from ..model.dynamics import NominalModel

        meta["linear_pid_gains"] = LinearPID(NominalModel.from_robot(scenario.robot), design).K.tolist()
    return meta


def _file(task: _Task, scenario: Scenario, design: Design, tape, result: RunResult) -> None:
    """Metrics, recording and trace (the plotted seed's, not on the nominal plant) of a finished tape into
    ``result``."""
    from .recording import write_mcap

    job, tmp = task.job, task.tmp
    result.metrics = compute_metrics(tape)
    if tmp is not None:
        write_mcap(tmp, tape, scenario.robot, _metadata(scenario, design, tape, job.controller))
        result.mcap = tmp
        result.mcap_sha256, result.messages = _recording_digest(tmp)  # what --resume checks it against
    if not task.nominal and job.seed == _worker["trace_seeds"].get(job.scenario):
        result.trace = strict_json({"t": tape.t[::TRACE_EVERY], "e": tape.e[::TRACE_EVERY]})
    result.status = "diverged" if tape.diverged else "ok"


def _new_result(job: Job, scenario: Scenario, code: str | None = None, error: str = "") -> RunResult:
    """A result of ``job`` that is an error until it is filed (``code``: the worker's by default)."""
    return RunResult(
        job.scenario,
        job.controller,
        job.seed,
        "error",
        scenario_hash=scenario.content_hash,
        code=controller_code(_worker["code"] if code is None else code, job.controller),
        error=error,
    )


def _failed(result: RunResult, exc: BaseException) -> None:
    result.error = f"{type(exc).__name__}: {exc}"
    result.traceback = traceback.format_exc(limit=5)


def run_job(task: _Task) -> RunResult:
    """Run one job (in a worker) as a batch of one: its result, the recording at the given temporary path."""
    from ..loop import sim

    job = task.job
    scenario = _scenario_of(task)
    design: Design = _worker["designs"][job.scenario]
    result = _new_result(job, scenario)
    t0 = time.perf_counter()
    try:
        tape = sim.simulate(scenario=scenario, controller=job.controller, seed=job.seed, design=design)
        _file(task, scenario, design, tape, result)
    except Exception as exc:  # recorded, and the sweep goes on
        _failed(result, exc)
    result.wall_s = time.perf_counter() - t0
    return result


def run_batch(tasks: tuple[_Task, ...]) -> list[RunResult]:
    """Run jobs of one scenario (in a worker) with the lockstep batched loop (:mod:`nlhinf.loop.batch`).

    Each result's ``wall_s`` is its share of the batch's loop plus its own
    filing. If the batch raises, its jobs run again one by one
    as batches of one, so only a run that raises alone is an error. A run on
    the nominal plant is a row of the batch with that plant: the scenario's
    variant differs only in the plants' draw, which the loop does not read.
    """
    from ..loop import batch

    scenario: Scenario = _worker["scenarios"][tasks[0].job.scenario]
    design: Design = _worker["designs"][tasks[0].job.scenario]
    t0 = time.perf_counter()
    try:
        # plants given only where a row's is not the scenario's own draw (the batch builds the others alike)
        plants = [_scenario_of(t).plant(t.job.seed) for t in tasks] if any(t.nominal for t in tasks) else None
        tapes = batch.simulate_batch(
            scenario=scenario, runs=[(t.job.controller, t.job.seed) for t in tasks], design=design, plants=plants
        )
    except Exception:
        return [run_job(t) for t in tasks]
    share = (time.perf_counter() - t0) / len(tasks)
    results = []
    for task, tape in zip(tasks, tapes):
        result = _new_result(task.job, _scenario_of(task))
        t1 = time.perf_counter()
        try:
            _file(task, _scenario_of(task), design, tape, result)
        except Exception as exc:
            _failed(result, exc)
        result.wall_s = share + time.perf_counter() - t1
        results.append(result)
    return results


#: Batches per worker and scenario, at least: more, smaller batches balance the workers' load at a sweep's end
#: and file results sooner; fewer, larger ones stack more runs per controller (per-run cost levels off near 32).
BATCHES_PER_WORKER = 2


#: Arrays of (control periods x joints) doubles that one run holds in the batched loop and in its tape (the
#: records, the sensing's, the tape's own copies and the metrics' work): what a run's memory is estimated by.
RUN_ARRAYS = 16
#: Bytes one batch of runs may hold: a batch is cut to fit (a run's numbers do not depend on its batch).
BATCH_BYTES = 4 * 2**30  # no shipped scenario's batch of 64 is cut (two_link_paper: 49 MiB a run)


def run_bytes(scenario: Scenario) -> int:
    """Estimated bytes one run of ``scenario`` holds (:data:`RUN_ARRAYS` arrays of periods x joints)."""
    return scenario.timing.steps * scenario.robot.n * 8 * RUN_ARRAYS


def available_memory() -> int | None:
    """Bytes of memory available now (``MemAvailable`` of /proc/meminfo), or None where it cannot be read."""
    try:
        with open("/proc/meminfo") as f:
            return next(int(line.split()[1]) * 1024 for line in f if line.startswith("MemAvailable:"))
    except (OSError, StopIteration, ValueError, IndexError):
        return None


def refuse_large_run(scenario: Scenario) -> None:
    """Raise ScenarioError (one line, with the estimate) if one run of ``scenario`` needs more than half the
    memory available now (:func:`run_bytes`): it would be killed, or push the machine into swap, mid-sweep."""
    need, free = run_bytes(scenario), available_memory()
    if free is not None and need > free / 2:
        raise ScenarioError(
            f"one run of {scenario.name} would hold about {need / 2**30:.3g} GiB ({scenario.timing.steps} control "
            f"periods x {scenario.robot.n} joints x {RUN_ARRAYS} arrays of doubles), more than half the "
            f"{free / 2**30:.3g} GiB available: give a lower control rate or a shorter duration"
        )


def _batches(tasks: list, batch: int, workers: int, scenarios: dict[str, Scenario]) -> list[tuple]:
    """The tasks as batches, the costliest first.

    Per scenario and controller, by seed (a controller's nominal-plant run
    after its seeds, so that it joins their batch), in chunks of at most
    ``batch`` runs. Handing out the costliest first (longest processing time
    first; a chunk's cost is its runs' periods times joints times the
    controller's ``period_cost``) leaves the cheap ones for the end, where the
    workers finish together rather than one running the last costly batch
    alone. The chunks are not made smaller for a costly controller: a batch's
    cost per run falls with its size (most for the RNL PID). A run's numbers
    do not depend on its batch or its order.
    """
    order = list(CONTROLLERS)
    by_scenario: dict[str, list] = {}
    for t in tasks:
        by_scenario.setdefault(t.job.scenario, []).append(t)
    out = []
    for group in by_scenario.values():
        group.sort(key=lambda t: (order.index(t.job.controller), t.nominal, t.job.seed))
        size = max(1, min(batch, math.ceil(len(group) / (BATCHES_PER_WORKER * workers))))
        size = max(1, min(size, BATCH_BYTES // run_bytes(scenarios[group[0].job.scenario])))  # a batch that fits
        for _, runs in itertools.groupby(group, key=lambda t: t.job.controller):
            runs = list(runs)
            out.extend(tuple(runs[k : k + size]) for k in range(0, len(runs), size))

    def cost(chunk: tuple) -> float:
        sc, c = scenarios[chunk[0].job.scenario], chunk[0].job.controller
        return len(chunk) * sc.timing.duration / sc.timing.period * sc.robot.n * CONTROLLERS[c].period_cost

    return sorted(out, key=cost, reverse=True)  # stable: equal costs keep the order above


class _Progress:
    """The sweep's progress on stderr (tqdm): runs done, diverged, failed, elapsed and ETA.

    On a terminal it redraws a few times a second; in a log (stderr not a
    terminal) it writes a line every 30 s instead of one per run.
    """

    def __init__(self, total: int, enabled: bool) -> None:
        from tqdm import tqdm

        tty = sys.stderr.isatty()
        self.done = self.diverged = self.failed = 0
        self._bar = tqdm(
            total=total,
            unit="run",
            file=sys.stderr,
            disable=not enabled,
            dynamic_ncols=True,
            mininterval=0.2 if tty else LOG_EVERY_S,
            maxinterval=LOG_EVERY_S,
            smoothing=0.05,
        )

    def update(self, result: RunResult) -> None:
        self.done += 1
        self.diverged += result.status == "diverged"
        self.failed += result.status == "error"
        self._bar.set_postfix_str(f"diverged {self.diverged}, failed {self.failed}", refresh=False)
        self._bar.update(1)

    def close(self) -> None:
        self._bar.close()


class _Stop:
    """SIGINT/SIGTERM while a sweep runs: the first stops it, the second exits the process at once.

    A stop asked for before the sweep, whose KeyboardInterrupt was lost (:mod:`nlhinf.interrupt`), stops
    it before its first run; the sweep reports it as interrupted, and the note is cleared as it ends.
    """

    def __init__(self, inline: bool) -> None:
        self.inline, self.critical, self._previous = inline, False, {}
        self.requested = interrupt.requested()
        self.exit_after_filing = False

    def __call__(self, signum, frame) -> None:
        if self.requested:
            if self.critical:  # a recording renamed but not yet journalled: exit once the row is in
                self.exit_after_filing = True
                return
            os._exit(130)  # the journal is fsynced run by run: nothing finished is lost
        self.requested = True
        interrupt.request()
        # A run in this process is abandoned where it stands; a finished run being filed is not.
        if self.inline and not self.critical:
            raise KeyboardInterrupt

    def __enter__(self) -> _Stop:
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                self._previous[sig] = signal.signal(sig, self)
        return self

    def __exit__(self, *exc) -> None:
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)
        interrupt.clear()  # delivered: the sweep returns interrupted


def _reusable(
    result: RunResult | None, scenario: Scenario, code: str, folder: ResultsFolder | None, trace: bool = False
) -> bool:
    """A journal row that stands for this job: same scenario content and code (the plugin's source included),
    its recording intact if the sweep records the job (``folder`` given), its trace if the job is the
    scenario's plotted seed (``trace``)."""
    if result is None or not result.finished or result.scenario_hash != scenario.content_hash:
        return False
    if result.code != controller_code(code, result.controller) or (trace and result.trace is None):
        return False
    return folder is None or _recording_intact(folder.path, result)


def _recording_intact(root: Path, result: RunResult) -> bool:
    """Whether a row's recording is the file that was filed with it: same bytes (SHA-256), and a complete
    MCAP whose summary counts the row's messages (a run without a recording has none to reuse)."""
    if result.mcap is None or result.messages is None or result.mcap_sha256 is None:
        return False
    path = root / result.mcap
    try:
        return path.is_file() and _recording_digest(path) == (result.mcap_sha256, result.messages)
    except Exception:  # unreadable, truncated or not an MCAP: the run is redone
        return False


def _recording_digest(path: str | os.PathLike) -> tuple[str, int]:
    """SHA-256 of a recording's bytes and the message count of its summary (raises if it has none)."""
    import hashlib

    from mcap.reader import make_reader

    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
        f.seek(0)
        summary = make_reader(f).get_summary()
    if summary is None or summary.statistics is None:
        raise ValueError(f"{path}: an MCAP without its summary")
    return h.hexdigest(), int(summary.statistics.message_count)


@dataclass(frozen=True)
class SweepOptions:
    """How a sweep runs: :func:`run_sweep`'s keywords as one value (a caller keeps one and passes it on).

    Attributes
    ----------
    workers : int
        Worker processes (0: one per core, at most one per run; 1: in this process).
    progress : bool
        Show a progress line on stderr.
    controllers : sequence of str, optional
        Restrict to these controllers (default: all registered, or the
        scenario's ``bench.controllers``).
    resume : bool
        Reuse the runs of the folder's journal that match (module docstring).
    record : bool or int
        Write an MCAP recording of every run into the folder (the journal and
        summary are written either way); an integer K records every run of
        every K-th seed of each scenario (the first, the (K+1)-th, ...), for
        sweeps too large to keep every recording.
    executor : str
        ``"local"``: worker processes on this machine
        (:class:`nlhinf.sweep.executor.LocalPool`); ``"dask"``: a Dask cluster
        (:class:`nlhinf.sweep.executor.DaskPool`), the same runs, journal and numbers.
    scheduler : str, optional
        The Dask scheduler's address (default: a local cluster of ``workers``).
    batch : int
        Runs of one scenario advanced together by the lockstep batched loop
        (:mod:`nlhinf.loop.batch`), at most; 1 runs each job alone (a batch of
        one). The numbers are the same bit for bit either way.
    nominal : sequence of Scenario
        Variants of some of ``scenarios`` (same names) whose plants are the
        nominal one (``deviation_scale = 0``): seed 0 of each runs, with the
        same controllers and design, as rows of the sweep's batches, into
        :attr:`Sweep.nominal`; never recorded, journalled apart in the
        folder's ``nominal.jsonl`` (what ``docs`` checks them against), and
        redone by a resumed sweep.
    meanwhile : callable, optional
        Work for this process while local worker processes run the sweep
        (:class:`nlhinf.sweep.executor.LocalPool`'s ``meanwhile``: the
        bench imports what its report draws with); not called otherwise.
    """

    workers: int = 0
    progress: bool = False
    controllers: Sequence[str] | None = None
    resume: bool = False
    record: bool | int = True
    executor: str = "local"
    scheduler: str | None = None
    batch: int = 64
    nominal: Sequence[Scenario] = ()
    meanwhile: Callable[[], object] | None = None


def run_sweep(
    scenarios: Sequence[Scenario],
    seeds: Callable[[Scenario], Iterable[int]],
    *,
    out: ResultsFolder | str | os.PathLike | None = None,
    options: SweepOptions | None = None,
    **keywords: Any,
) -> Sweep:
    """Run every designable controller on every seed of every scenario (module docstring).

    Parameters
    ----------
    scenarios : sequence of Scenario
        Their names must differ (they name the recordings' folders).
    seeds : callable
        ``seeds(scenario)`` gives that scenario's seeds.
    out : ResultsFolder or path-like, optional
        The results folder for the recordings and the journal; none are
        written without it. A path is opened as a new folder.
    options : SweepOptions, optional
        How it runs (default: :class:`SweepOptions`'s defaults).
    **keywords
        Fields of :class:`SweepOptions` (``workers=2``, ``record=False``, ...), in place of those of ``options``.

    Raises
    ------
    nlhinf.app.scenario_files.ScenarioError
        For two scenarios of one name, an unknown controller, or a scenario
        that :func:`nlhinf.design.checked.prepare` refuses.

    Before any run, the RNL PID of every scenario is predicted seed by seed
    (:func:`nlhinf.design.boundary_layer.visited_layer`), into :attr:`Sweep.layer`.
    """
    t0 = time.monotonic()
    o = dataclasses.replace(options or SweepOptions(), **keywords)
    if len({sc.name for sc in scenarios}) < len(scenarios):
        twice = next(sc.name for i, sc in enumerate(scenarios) if sc.name in {other.name for other in scenarios[:i]})
        raise ScenarioError(f"two scenarios of this sweep are named {twice!r}: names must differ")
    if out is not None and not isinstance(out, ResultsFolder):  # a path: the sweep owns the folder for its time
        with ResultsFolder(out, "resume" if o.resume else "new") as owned:
            return _sweep(scenarios, seeds, owned, o, t0)
    return _sweep(scenarios, seeds, out, o, t0)


def _sweep(
    scenarios: Sequence[Scenario], seeds: Callable, folder: ResultsFolder | None, o: SweepOptions, t0: float
) -> Sweep:
    """:func:`run_sweep` into ``folder`` (None: no recordings, no journal), begun at ``t0`` (monotonic s)."""
    designs, predictions, seed_lists, layer, chosen = _plan(
        scenarios, seeds, o.controllers, o.progress, workers=local_workers(o.workers, o.executor)
    )
    jobs = [Job(sc.name, c, s) for sc in scenarios for s in seed_lists[sc.name] for c in chosen[sc.name]]
    by_name = {sc.name: sc for sc in scenarios}
    sweep = Sweep(by_name, seed_lists, predictions, designs, layer)
    code = code_version()
    recorded = _recorded(seed_lists, o.record)
    trace_seeds = {name: s[0] for name, s in seed_lists.items() if s}
    results = _reused(folder, jobs, by_name, code, recorded, trace_seeds) if o.resume and folder is not None else {}
    sweep.reused = len(results)
    todo = [j for j in jobs if j not in results]
    variants = {v.name: v for v in o.nominal if v.name in by_name}
    plugins = plugin_sources(sorted({j.controller for j in jobs}))
    init_args = (by_name, designs, trace_seeds, code, plugins, variants)
    filer = _Filer(folder, recorded, results, _Progress(len(todo), o.progress), by_name, code)
    tasks = [filer.task(j) for j in todo] + [_Task(Job(v, c, 0), None, True) for v in variants for c in chosen[v]]
    n = min(o.workers or os.cpu_count() or 1, max(1, len(tasks)))
    if o.batch > 1:
        work, fn = _batches(tasks, o.batch, n, by_name), run_batch
        n = min(n, max(1, len(work)))
    else:
        work, fn = tasks, run_job
    sweep.interrupted = _execute(work, fn, n, init_args, filer, o.executor, o.scheduler, o.meanwhile)
    order = list(CONTROLLERS)
    sweep.rows = sorted(results.values(), key=lambda r: (r.scenario, r.seed, order.index(r.controller)))
    if variants and not sweep.interrupted:  # the design is the sweep's: the plants' draw is not in its key
        rows = sorted(filer.nominal.values(), key=lambda r: (r.scenario, r.seed, order.index(r.controller)))
        sweep.nominal = Sweep(
            variants,
            {v: (0,) for v in variants},
            {v: predictions[v] for v in variants},
            {v: designs[v] for v in variants},
            rows=rows,
        )
    sweep.wall_s = time.monotonic() - t0
    return sweep


def _reused(
    folder: ResultsFolder, jobs: list[Job], by_name: dict[str, Scenario], code: str, recorded: set, trace_seeds: dict
) -> dict[Job, RunResult]:
    """The journalled runs of ``folder`` that ``--resume`` keeps: same scenario content and code, their
    recording intact where the sweep records them and their trace on the plotted seed (:func:`_reusable`)."""
    previous = folder.journal.read()
    kept = {}
    for job in jobs:
        keeps = (job.scenario, job.seed) in recorded
        plotted = job.seed == trace_seeds.get(job.scenario)
        if _reusable(previous.get(job), by_name[job.scenario], code, folder if keeps else None, plotted):
            kept[job] = previous[job]
    return kept


def _execute(
    work: list, fn: Callable, n: int, init_args: tuple, filer: _Filer, executor: str, scheduler, meanwhile=None
) -> bool:
    """Run ``fn`` on every item of ``work`` (in this process for one local worker, else on a pool) and file
    each outcome as it comes; True if Ctrl-C (or SIGTERM) stopped it first. The partial recordings of
    abandoned runs are removed either way."""
    stop = _Stop(inline=n == 1)
    filer.stop = stop
    with stop:
        try:
            if n == 1 and executor == "local":
                _init_worker(*init_args)
                for item in work:
                    if stop.requested:
                        break
                    filer.file(item, fn(item))
            else:
                pool = (
                    DaskPool(fn, n, _init_worker, init_args, scheduler=scheduler)
                    if executor == "dask"
                    else LocalPool(fn, n, _init_worker, init_args, meanwhile=meanwhile)
                )
                for item, outcome in pool.run(work, stop=lambda: stop.requested):
                    filer.file(item, outcome)
        except KeyboardInterrupt:
            stop.requested = True
        finally:
            filer.bar.close()
            if filer.folder is not None:
                filer.folder.remove_partials()  # the abandoned runs' recordings
    return stop.requested


def _plan(
    scenarios: Sequence[Scenario],
    seeds: Callable,
    controllers: Sequence[str] | None,
    progress: bool = False,
    workers: int = 1,
) -> tuple[dict, ...]:
    """Per scenario: its design and prediction, its seeds, the controllers that run, the RNL PID's layer verdicts.

    With ``workers`` > 1 the scenarios are designed and checked over that many processes (a cold design of the
    bench's scenarios is a minute of CPU), the same designs to the bit; an error is the first scenario's in
    their order, as one process would meet it. With ``progress``, one line per scenario, in their order, says
    what is being prepared: a sweep of many seeds spends its first seconds (the layer check of every seed)
    before the progress bar has anything to count.
    """
    seed_lists = {sc.name: tuple(seeds(sc)) for sc in scenarios}
    names = {sc.name: tuple(resolve_controller(c) for c in (controllers or sc.bench.controllers or CONTROLLERS))
             for sc in scenarios}  # fmt: skip
    announce = (
        (lambda sc: print(f"{sc.name}: designing and checking ({len(seed_lists[sc.name])} seeds to run)",
                          file=sys.stderr))
        if progress else (lambda sc: None)
    )  # fmt: skip
    plans = [(sc, seed_lists[sc.name], names[sc.name]) for sc in scenarios]
    outcomes = ordered_map(_design_one, plans, workers, lambda plan: announce(plan[0]))
    designs, predictions, layer, chosen = {}, {}, {}, {}
    for sc, outcome in zip(scenarios, outcomes):
        designs[sc.name], predictions[sc.name], chosen[sc.name], verdicts = outcome
        if verdicts is not None:
            layer[sc.name] = verdicts
    return designs, predictions, seed_lists, layer, chosen


def _design_one(plan: tuple) -> tuple:
    """One scenario's part of :func:`_plan`: (design, prediction, controllers that run, layer verdicts or None)."""
    sc, seed_list, names = plan
    design, prediction = prepare(sc)
    chosen = [c for c in names if c not in prediction.undesignable]
    layered = capable("boundary_layer", chosen)  # the report compares the first one's verdicts
    verdicts = predicted_layer(sc, design, seed_list, controller=layered[0]) if layered and seed_list else None
    return design, prediction, chosen, verdicts


def _recorded(seed_lists: dict[str, tuple[int, ...]], record: bool | int) -> set[tuple[str, int]]:
    """The (scenario, seed) pairs whose runs are recorded: all, none, or every K-th seed of each scenario."""
    if not record:
        return set()
    every = 1 if record is True else int(record)
    return {(name, s) for name, seeds_ in seed_lists.items() for i, s in enumerate(seeds_) if i % every == 0}


class _Filer:
    """The sweep's own process filing results: temporary recording names out, results into the journal.

    A recording is written by a worker under a temporary name in the folder
    and gets its final name here, with its journal row, as one step that a
    Ctrl-C does not cut (``stop.critical``).
    """

    def __init__(self, folder, recorded, results, bar: _Progress, by_name: dict[str, Scenario], code: str) -> None:
        self.folder, self.recorded, self.results, self.bar = folder, recorded, results, bar
        self.by_name, self.code = by_name, code
        self.stop: _Stop | None = None
        self.nominal: dict[Job, RunResult] = {}  # the nominal-plant runs, journalled apart (nominal.jsonl)

    def task(self, job: Job) -> _Task:
        """The job and the temporary path of its recording (None if it is not recorded)."""
        if self.folder is None or (job.scenario, job.seed) not in self.recorded:
            return _Task(job, None)
        final = self.folder.recording(job)
        self.folder.recording_folder(job.scenario)
        return _Task(job, str(final.with_name(f".{final.name}.{os.getpid()}-{id(job)}{PARTIAL}")))

    def file(self, item, outcome) -> None:
        """File what a job or a batch gave: its result(s), or a dead worker's error for each of its jobs.

        A batch's results are filed together: a Ctrl-C in between waits until
        the last is in the journal (``stop.critical``).
        """
        tasks = list(item) if isinstance(item[0], tuple) else [item]
        if isinstance(outcome, WorkerDied):
            outcome = [self._lost(t.job, outcome) for t in tasks]
        self.stop.critical = True  # each recording's final name and its journal row go together
        try:
            for task, result in zip(tasks, outcome if isinstance(outcome, list) else [outcome]):
                if task.nominal:
                    self.nominal[task.job] = result
                    if self.folder is not None:  # what `docs` checks verdicts.json's nominal part against
                        self.folder.nominal_journal.append(result)
                else:
                    self.take(result)
        finally:
            self.stop.critical = False
            if self.stop.exit_after_filing:
                os._exit(130)  # the second Ctrl-C, deferred until the batch's rows were journalled

    def _lost(self, job: Job, died: WorkerDied) -> RunResult:
        return _new_result(job, self.by_name[job.scenario], self.code, str(died))

    def take(self, result: RunResult) -> None:
        """Give a result's recording its final name (or remove it) and append the result to the journal."""
        folder = self.folder
        if folder is not None and result.mcap is not None:
            final = folder.recording(result.job)
            if result.finished:
                os.replace(result.mcap, final)
                result.mcap = str(final.relative_to(folder.path))
            else:
                Path(result.mcap).unlink(missing_ok=True)
                result.mcap = result.mcap_sha256 = result.messages = None
        if folder is not None:
            folder.journal.append(result)
        self.results[result.job] = result
        self.bar.update(result)


#: Fields of a journal row that the summaries leave out: the plots' traces, and the recording's digest (which
#: names the scenario file, so that two equal sweeps from two files differ in it).
_JOURNAL_ONLY = ("trace", "mcap_sha256")


def summary_rows(sweep: Sweep) -> list[dict]:
    """Flat rows (one per run) for CSV: metrics as ``metric.joint`` columns."""
    flat = []
    for result in sweep.rows:
        r = {k: v for k, v in result.to_json().items() if k not in ("metrics", "traceback", *_JOURNAL_ONLY)}
        for name, value in ({} if result.metrics is None else result.metrics.to_json()).items():
            if isinstance(value, dict):
                for joint, v in value.items():
                    r[f"{name}.{joint}"] = v
            else:
                r[name] = value
        flat.append(r)
    return flat


def write_outputs(sweep: Sweep, out: str | os.PathLike, report: str) -> None:
    """``summary.json``, ``summary.csv`` and ``report.md`` under ``out`` (each written atomically, strict JSON)."""
    import json

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    doc = {
        "version": __version__,
        "versions": library_versions(),
        "machine": machine(),
        "interrupted": sweep.interrupted,
        "wall_s": sweep.wall_s,
        "seeds": {k: list(v) for k, v in sweep.seeds.items()},
        "runs": [{k: v for k, v in r.to_json().items() if k not in _JOURNAL_ONLY} for r in sweep.rows],
    }
    atomic_write_text(out / "summary.json", json.dumps(doc, indent=1, allow_nan=False))
    rows = summary_rows(sweep)
    columns: list[str] = []
    for r in rows:
        columns += [k for k in r if k not in columns]
    import io

    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=columns)
    w.writeheader()
    w.writerows(rows)
    atomic_write_text(out / "summary.csv", buf.getvalue())
    atomic_write_text(out / "report.md", report)
