"""The benchmark as a library call: :func:`run_bench` (what ``python -m nlhinf bench`` runs, argv parsed away).

:class:`BenchOptions` holds what the command's options mean; :func:`run_bench` validates every input before
the results folder is created or overwritten, then runs the sweep (:func:`nlhinf.sweep.bench.run_sweep`), the
robustness profiles of the scenarios' ``[robustness]``, the speed table, the report (with its plain fallback
after a Ctrl-C or a failure in the plots) and ``verdicts.json``, and returns :class:`BenchOutputs`: the files
written and the state an exit status is made of. It prints nothing itself: ``echo`` gets what the command
prints on stdout (the speed table, the report's tables as they are made), ``note`` the lines of stderr (the
sweep's progress line is shown only with a ``note``). The application layer: it imports the report and the
docs' verdict data, so it sits beside the command line, not in a folder that a run's hash covers
(:data:`nlhinf.model.data.RUN_FOLDERS`).
"""

from __future__ import annotations

import dataclasses
import importlib.util
import os
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from ..control.registry import CONTROLLERS, capable
from ..errors import ResultsFolderError, ScenarioError, SchedulerError
from ..sweep.executor import check_scheduler, local_workers, ordered_map
from ..sweep.journal import ResultsFolder
from .progress import phase

if TYPE_CHECKING:  # the sweep's module is imported when a bench runs, not with the command line
    from ..model.scenario import Scenario
    from ..sweep.bench import Sweep

__all__ = [
    "DEFAULT_SEEDS",
    "MAX_SEED",
    "BenchOptions",
    "BenchOutputs",
    "run_bench",
    "seed_range",
    "stability_warnings",
    "validate_sweep",
    "write_or_refuse",
]

#: Seeds per scenario in a benchmark sweep unless the scenario file sets fewer ([bench] seeds).
DEFAULT_SEEDS = 32
#: The largest seed: numpy's generator takes more, but the journal and the recordings store an int64.
MAX_SEED = 2**63 - 1

#: A receiver of printed lines (``print``, or one that writes to stderr); None: the lines are dropped.
_Lines = Callable[[str], object] | None


def seed_range(first: int, n: int) -> range:
    """Seeds ``first .. first + n - 1``.

    Raises
    ------
    ScenarioError
        Unless the last is a seed too, at most :data:`MAX_SEED` (K10).
    """
    if first + n - 1 > MAX_SEED:
        raise ScenarioError(f"--first-seed {first} with {n} seeds goes past the largest seed, {MAX_SEED}")
    return range(first, first + n)


@dataclasses.dataclass(frozen=True)
class BenchOptions:
    """What ``bench``'s options mean (``python -m nlhinf bench --help``); checked as it is made.

    Parameters
    ----------
    out : str or path-like
        The results folder (``--out``).
    seeds : int, optional
        Seeds per scenario, and of each robustness profile (default: the scenario's own, else
        :data:`DEFAULT_SEEDS`; a profile's default is its table's ``seeds``).
    first_seed : int
        The sweep's first seed.
    workers : int
        Worker processes (0: all cores).
    controllers : tuple of str, optional
        Registry names (plugins loaded; default: all registered, or the scenario's ``bench.controllers``).
    record, record_every : bool, int
        MCAP recordings, of every ``record_every``-th seed of each scenario.
    batch : int
        Runs of a scenario advanced together by the batched loop, at most.
    speed, robustness : bool
        Measure the speed table; run the robustness profiles of the scenarios' ``[robustness]``.
    executor, scheduler : str, str or None
        ``"local"`` or ``"dask"``; with dask, the scheduler's address (default: a local cluster).
    resume, overwrite : bool
        Continue the sweep in ``out``; remove it first (they exclude each other).
    command : str, optional
        The command line the report's header names (default: ``python -m nlhinf bench NAMES [--seeds N]``).

    Raises
    ------
    ScenarioError
        If ``resume`` and ``overwrite`` are both set, a scheduler is given without dask, or dask is asked
        for and not installed.
    """

    out: str | os.PathLike = "results"
    seeds: int | None = None
    first_seed: int = 0
    workers: int = 0
    controllers: tuple[str, ...] | None = None
    record: bool = True
    record_every: int = 1
    batch: int = 64
    speed: bool = True
    robustness: bool = True
    executor: str = "local"
    scheduler: str | None = None
    resume: bool = False
    overwrite: bool = False
    command: str | None = None

    def __post_init__(self) -> None:
        if self.resume and self.overwrite:
            raise ScenarioError("--resume and --overwrite exclude each other")
        if self.scheduler is not None and self.executor != "dask":
            raise ScenarioError("--scheduler needs --executor dask")
        if self.executor == "dask" and importlib.util.find_spec("distributed") is None:
            raise ScenarioError("--executor dask needs the dask extra: pip install 'nlhinf[dask]'")

    @property
    def mode(self) -> str:
        """The results folder's mode: ``"resume"``, ``"overwrite"`` or ``"new"``."""
        return "resume" if self.resume else "overwrite" if self.overwrite else "new"

    def sweep_seeds(self, scenario: Scenario) -> range:
        """The sweep's seeds of ``scenario`` (:func:`seed_range`: ScenarioError past :data:`MAX_SEED`)."""
        n = self.seeds if self.seeds is not None else (scenario.bench.seeds or DEFAULT_SEEDS)
        return seed_range(self.first_seed, n)

    def profile_seeds(self, scenario: Scenario) -> int:
        """How many seeds (0..N-1) the robustness profile of ``scenario`` runs."""
        return self.seeds if self.seeds is not None else scenario.robustness.seeds

    def header_command(self, scenarios: Sequence[Scenario]) -> str:
        """The command line the report's header names: :attr:`command`, else the scenarios' names."""
        if self.command is not None:
            return self.command
        names = " ".join(sc.name for sc in scenarios)
        return f"python -m nlhinf bench {names}" + (f" --seeds {self.seeds}" if self.seeds is not None else "")


@dataclasses.dataclass(frozen=True)
class BenchOutputs:
    """What :func:`run_bench` wrote and how it ended.

    Attributes
    ----------
    out : Path
        The results folder (a symbolic link given as ``out`` resolved).
    sweep : Sweep
        The sweep's results (``sweep.failed``: the runs that raised; ``sweep.reused``: taken from the journal).
    files : tuple of Path
        ``report.md``, ``summary.json``, ``summary.csv`` and ``verdicts.json`` (the plots and recordings
        beside them are the report's and the sweep's).
    profiles : tuple of Path
        The folders of the robustness profiles written (``out/robustness/NAME``).
    interrupted : bool
        A Ctrl-C (or SIGTERM) cut the sweep, the profiles or the report.
    report_error : str
        The first line of what made the report or its plots fail ("" if nothing did).
    error : SchedulerError, optional
        A Dask cluster that lost its workers during the profiles: the outputs are written, the bench failed.
    """

    out: Path
    sweep: Sweep
    files: tuple[Path, ...]
    profiles: tuple[Path, ...] = ()
    interrupted: bool = False
    report_error: str = ""
    error: SchedulerError | None = None

    @property
    def report(self) -> Path:
        """``out/report.md``."""
        return self.out / "report.md"

    @property
    def status(self) -> int:
        """The command's exit status: 130 if interrupted, 1 if the report or a run failed, else 0."""
        return 130 if self.interrupted else 1 if self.report_error or self.sweep.failed else 0


def stability_warnings(scenario: Scenario, prediction, controllers: Iterable[str], layer=None) -> list[str]:
    """The stability warnings (``nlhinf: warning: ...`` lines) that concern ``controllers``.

    Parameters
    ----------
    scenario : Scenario
        The scenario the prediction is of.
    prediction : Prediction
        Its sampled-data prediction (:func:`nlhinf.design.checked.prepare`).
    controllers : iterable of str
        The controllers warned about.
    layer : dict, optional
        Seed -> LayerVerdict of the boundary-layer controller (:func:`nlhinf.design.boundary_layer.visited_layer`).
    """
    controllers = tuple(controllers)
    lines = []
    bad = {s: v for s, v in (layer or {}).items() if v.verdict != "stable"}
    for c in capable("boundary_layer", controllers) if bad else ():
        seeds = ", ".join(f"{s} ({v.verdict})" for s, v in bad.items())
        lines.append(
            f"nlhinf: warning: {scenario.name}: the boundary-layer check predicts that {c} is not stable on "
            f"seed {seeds} (python -m nlhinf check {scenario.name} --seeds N)"
        )
    for c in [c for c in prediction.unstable() if c in controllers]:
        lines.append(f"nlhinf: warning: {scenario.name}: {c} predicted unstable ({prediction.why_unstable(c)})")
    for c in [c for c in prediction.chattering() if c in controllers]:
        lines.append(
            f"nlhinf: warning: {scenario.name}: {c}'s boundary layer epsilon = {scenario.robust.epsilon:g} is too thin "
            f"for {scenario.timing.control_rate:g} Hz; its robust term chatters (layer radius "
            f"{prediction.layer_radius[c]:.3g}, relay growth {prediction.relay_growth[c]:.3g} per sample)"
        )
    return lines


def validate_sweep(
    scenarios, controllers, profiles: bool = True, warn: bool = False, seeds=None, workers: int = 1
) -> None:
    """Refuse, before any folder is created or removed, what the sweep would refuse at its start.

    Every scenario is designed and checked as the sweep does it
    (:func:`nlhinf.design.checked.prepare`; cached, so the sweep does not pay twice), over ``workers``
    processes (0: one per core), the first refused scenario's error in their order;
    and the levels of its robustness profile (``profiles``) are built;
    ``warn``: as a robustness profile runs it, an unstable prediction warned. ``seeds(scenario)``: the
    profile's seed count, whose own plants the rate and delay levels are checked on too (estimated first).
    """

    seen: set[str] = set()
    for sc in scenarios:
        if sc.name in seen:
            raise ScenarioError(f"two scenarios of this sweep are named {sc.name!r}: names must differ")
        seen.add(sc.name)
    ordered_map(lambda sc: _validate_one(sc, profiles, warn, seeds), list(scenarios), local_workers(workers))
    for c in controllers or ():
        if c not in CONTROLLERS:
            raise ScenarioError(f"unknown controller {c!r}")


def _validate_one(sc: Scenario, profiles: bool, warn: bool, seeds) -> None:
    """One scenario's part of :func:`validate_sweep`."""
    from ..analysis.robustness import variant
    from ..design.checked import prepare
    from ..design.stability import refuse_slow_check
    from ..sweep.bench import refuse_large_run

    prepare(sc.replace(stability=dict(action="warn")) if warn else sc)
    refuse_large_run(sc)
    for axis, levels in sc.robustness.axes if profiles else ():
        for i, level in enumerate(levels):
            v = variant(sc, axis, level, i)
            if axis in ("rate", "delay") and seeds is not None:
                try:
                    refuse_slow_check(v, plants=seeds(sc))
                except ScenarioError as exc:
                    raise ScenarioError(f"--axis {axis}: level {level:g} with {seeds(sc)} seeds: {exc}") from None


def write_or_refuse(out: Path, write: Callable[[], object]) -> None:
    """``write()``; a folder that became read-only or full meanwhile is one line, not a traceback.

    Raises
    ------
    ResultsFolderError
        If ``write()`` raised an OSError: every finished run is in the journal already, and ``--resume``
        writes the outputs from it.
    """
    try:
        write()
    except OSError as exc:
        raise ResultsFolderError(
            f"cannot write the outputs to {out}: {exc.strerror or exc}; the finished runs are in its journal "
            "(--resume writes them once the folder can be written)"
        ) from None


def _check_inputs(scenarios: list[Scenario], options: BenchOptions) -> None:
    """Refuse, creating and removing nothing, every input the bench would refuse later."""
    ResultsFolder.check(options.out, options.mode)
    phase(f"designing and checking {len(scenarios)} scenarios")
    workers = local_workers(options.workers, options.executor)
    validate_sweep(
        scenarios, options.controllers, profiles=options.robustness, seeds=options.profile_seeds, workers=workers
    )
    for sc in scenarios if options.robustness else ():  # the profiles' folders, before the sweep's hours
        if sc.robustness.axes:
            profile_folder = ResultsFolder.check(options.out, options.mode) / "robustness" / sc.name
            ResultsFolder.check(profile_folder, "resume" if options.resume else options.mode, kind="bench-profile")
    if options.scheduler is not None:
        check_scheduler(options.scheduler)
    for sc in scenarios:
        options.sweep_seeds(sc)  # every scenario's seeds valid before the output folder is touched


def run_bench(
    scenarios: Iterable[Scenario], options: BenchOptions, *, echo: _Lines = None, note: _Lines = None
) -> BenchOutputs:
    """The benchmark of ``scenarios``: sweep, profiles, speed table, report, summaries and verdicts.

    Parameters
    ----------
    scenarios : iterable of Scenario
        Their names must differ (they name the recordings' folders).
    options : BenchOptions
        What the command's options mean.
    echo : callable, optional
        Receives what the command prints on stdout: the speed table and the report's tables as they are made.
    note : callable, optional
        Receives the command's lines on stderr (progress, warnings, what an interruption or failure kept);
        with it the sweep shows its progress line on stderr.

    Returns
    -------
    BenchOutputs
        The files written and the state the exit status is made of (:attr:`BenchOutputs.status`).

    Raises
    ------
    ScenarioError, SynthesisError, ResultsFolderError, SchedulerError
        If an input is refused (before the results folder is created or overwritten; a scenario predicted
        unstable, a folder nlhinf did not make, a scheduler that does not answer), or the outputs cannot be
        written. A Dask cluster lost during the profiles is :attr:`BenchOutputs.error` instead, once the
        outputs are written.
    """
    from ..analysis.claims import nominal_plant_scenarios
    from ..analysis.report import import_dependencies
    from ..sweep.bench import run_sweep

    scenarios = list(scenarios)
    _check_inputs(scenarios, options)
    # the claims' scenarios on their nominal plants: one seed each, run in the sweep's batches (report's column)
    variants = nominal_plant_scenarios({sc.name: sc for sc in scenarios})
    phase("sweeping (its progress line follows the design of each scenario)")
    with ResultsFolder(options.out, options.mode) as folder:
        if variants and note is not None:
            note(f"the paper's claims on the nominal plant: {len(variants)} scenarios, in the sweep")
        sweep = run_sweep(
            scenarios,
            options.sweep_seeds,
            workers=options.workers,
            out=folder,
            progress=note is not None,
            resume=options.resume,
            record=options.record and options.record_every,
            controllers=options.controllers,
            executor=options.executor,
            scheduler=options.scheduler,
            batch=options.batch,
            nominal=variants,
            meanwhile=import_dependencies,  # the report's imports, while this process waits for the workers
        )
        return _after_sweep(scenarios, sweep, folder.path, options, echo, note)


def _after_sweep(scenarios, sweep: Sweep, out: Path, options: BenchOptions, echo: _Lines, note: _Lines) -> BenchOutputs:
    """The profiles and the outputs of a sweep; a Dask cluster that lost its workers during the profiles still
    gets the sweep's summary and report written (:attr:`BenchOutputs.error`)."""
    lost = None
    try:
        robustness, interrupted = (
            _profiles(scenarios, sweep, out, options, note) if options.robustness else ({}, sweep.interrupted)
        )
    except SchedulerError as exc:
        lost, robustness, interrupted = exc, {}, True
    return _outputs(scenarios, sweep, out, options, robustness, interrupted, echo, note, lost)


def _profiles(scenarios, sweep: Sweep, out: Path, options: BenchOptions, note: _Lines) -> tuple[dict[str, str], bool]:
    """The robustness profile of every scenario with a ``[robustness]`` table, after the sweep.

    Seeds 0..N-1 with N :meth:`BenchOptions.profile_seeds`. Its runs are
    journalled in ``robustness/SCENARIO/`` (a results folder of its own,
    without recordings), so ``resume`` continues them; a Ctrl-C here stops
    the profiles but not the report of the sweep. Returns the summary tables
    by scenario and whether the bench was interrupted.
    """
    from ..analysis.robustness import profile, summary_section, write_profile

    say = note or (lambda line: None)
    tables: dict[str, str] = {}
    if sweep.interrupted:
        return tables, True
    try:
        for sc in scenarios:
            if not sc.robustness.axes:
                continue
            say(f"robustness profile of {sc.name}: {', '.join(a for a, _ in sc.robustness.axes)}")
            phase(f"robustness profile of {sc.name} (designing each level, then its runs)")
            # the bench's overwrite has removed robustness/: "new" there, unless resuming
            where, how = out / "robustness" / sc.name, "resume" if options.resume else "new"
            with ResultsFolder(where, how, kind="bench-profile") as folder:
                result = profile(
                    sc,
                    sc.robustness.axes,
                    seeds=range(options.profile_seeds(sc)),
                    workers=options.workers,
                    controllers=options.controllers,
                    out=folder,
                    resume=options.resume,
                    executor=options.executor,
                    scheduler=options.scheduler,
                )
                write_or_refuse(folder.path, lambda: write_profile(result, sc, folder.path))  # noqa: B023
            tables[sc.name] = summary_section(result, sc)
    except KeyboardInterrupt:
        say("interrupted: the robustness profiles stop; the sweep's report is written")
        return tables, True
    return tables, False


def _outputs(scenarios, sweep: Sweep, out: Path, options: BenchOptions, robustness: dict[str, str],
             interrupted: bool, echo: _Lines, note: _Lines, lost: SchedulerError | None) -> BenchOutputs:  # fmt: skip
    """Summary, report and plots of a sweep (the report only, without plots or speed, if it was interrupted).

    A Ctrl-C (or SIGTERM) or an error while the speed is measured or the plots
    are drawn still writes summary.json, summary.csv and a report without
    plots. ``interrupted``: an earlier phase (the robustness profiles) was cut.
    summary.json's ``interrupted`` says whether the bench ran to its end.
    """
    from ..analysis.report import bench_header

    say = note or (lambda line: None)
    header = bench_header(options.header_command(scenarios), sweep, options.workers)
    for sc in scenarios:
        for line in stability_warnings(sc, sweep.predictions[sc.name], CONTROLLERS, sweep.layer.get(sc.name)):
            say(line)
    phase("measuring the speed, drawing the plots and writing the report")
    report, failed, cut = _report(scenarios, sweep, out, options, header, robustness, echo, say)
    interrupted = interrupted or cut
    sweep.interrupted = sweep.interrupted or interrupted
    if report is None:
        why = failed or "interrupted before the plots were drawn"
        report = _plain_report(sweep, header, robustness, why, sweep.nominal)
    write_or_refuse(out, lambda: _write_files(sweep, sweep.nominal, out, report))
    files = tuple(out / name for name in ("report.md", "summary.json", "summary.csv", "verdicts.json"))
    profiles = tuple(out / "robustness" / name for name in robustness)
    return BenchOutputs(out, sweep, files, profiles, interrupted, failed, lost)


def _report(scenarios, sweep: Sweep, out: Path, options: BenchOptions, header: str, robustness: dict[str, str],
            echo: _Lines, say: Callable[[str], object]) -> tuple[str | None, str, bool]:  # fmt: skip
    """The speed table and the report with its plots: (its text or None, what failed or "", whether a Ctrl-C
    cut it). Any failure here leaves the runs to the plain report (:func:`_plain_report`)."""
    from ..analysis.report import bench_report

    report, failed, plot_failures = None, "", []
    try:
        speed_table = None
        if options.speed and not sweep.interrupted:
            from ..sweep.speed import speed_section

            workers = local_workers(options.workers, options.executor)
            speed_table = speed_section(
                [sc for sc in scenarios if sc.bench.controllers is None], sweep.designs, workers=workers
            )
            if echo is not None:
                echo(speed_table)
        report = bench_report(
            sweep,
            header=header,
            out=out,
            plots=not sweep.interrupted,
            speed=speed_table,
            echo=None if sweep.interrupted else echo,
            robustness=robustness,
            nominal=sweep.nominal,
            plot_failures=plot_failures,
        )
        if plot_failures:
            failed = plot_failures[0]
            say(f"nlhinf: error: {'; '.join(plot_failures)}; the summary and the report are written")
    except KeyboardInterrupt:
        say("nlhinf: interrupted: the summary and a report without plots are written")
        return report, failed, True
    except Exception as exc:  # noqa: BLE001 - the runs are kept whatever the plots do
        failed = f"{type(exc).__name__}: {exc}".splitlines()[0]
        say(f"nlhinf: error: the report failed ({failed}); the summary and a report without plots are written")
    return report, failed, False


def _write_files(sweep: Sweep, nominal: Sweep | None, out: Path, report: str) -> None:
    """summary.json, summary.csv, report.md and verdicts.json of a finished (or interrupted) sweep."""
    from ..sweep.bench import write_outputs
    from .docs import write_verdicts

    write_outputs(sweep, out, report)
    write_verdicts(sweep, nominal, out)


def _plain_report(sweep: Sweep, header: str, robustness: dict[str, str] | None, why: str, nominal=None) -> str:
    """The report without plots or speed (after a Ctrl-C or a failure in them); its header only, should the
    tables fail too. The summary.json beside it holds every run either way."""
    from ..analysis.report import bench_report

    note = f"\n\n**Report without plots: {why}.**"
    try:
        return bench_report(
            sweep, header=header + note, out=Path(), plots=False, robustness=robustness, nominal=nominal
        )
    except Exception as exc:  # noqa: BLE001
        return f"# nlhinf benchmark report\n\n{header}{note}\n\nThe tables failed too: {type(exc).__name__}: {exc}\n"
