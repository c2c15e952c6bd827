"""A robustness profile as a library call: :func:`run_profile` (what ``python -m nlhinf robustness`` runs).

:class:`ProfileOptions` holds what the command's options mean; :func:`run_profile` checks the results folder,
the axes and every level's design before the folder is created or overwritten, runs every controller
against one departure from the ideal at a time (:func:`nlhinf.analysis.robustness.profile`, journalled in
the folder so that ``resume`` continues it), writes ``robustness.json``, ``summary.md`` and one figure per
axis, and returns :class:`ProfileOutputs`. It prints no results: ``note`` gets what a Ctrl-C kept (a line of
the command's stderr; a level predicted unstable is warned there by the design check). In the application
layer, beside :mod:`nlhinf.app.pipeline`, whose checks of a sweep and of a folder's writes it shares; no run
folder's hash covers it (:data:`nlhinf.model.data.RUN_FOLDERS`).
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import ScenarioError
from ..sweep.journal import ResultsFolder
from .pipeline import validate_sweep, write_or_refuse
from .progress import phase

if TYPE_CHECKING:
    from ..analysis.robustness import ProfileResult
    from ..model.scenario import Scenario

__all__ = ["ProfileOptions", "ProfileOutputs", "run_profile"]

#: An axis as the options give it: ``"NAME=V1,V2,..."`` (``--axis``) or (name, levels).
_Axis = str | tuple[str, tuple[float, ...]]


@dataclasses.dataclass(frozen=True)
class ProfileOptions:
    """What ``robustness``'s options mean (``python -m nlhinf robustness --help``); checked as it is made.

    Parameters
    ----------
    out : str or path-like
        The profile's folder (``--out``).
    axes : tuple
        Each ``"NAME=V1,V2,..."`` as ``--axis`` takes it, or a (name, levels) pair (levels in the axis's unit:
        s of delay, rad of noise, ...); empty: the scenario's ``[robustness]`` axes.
    seeds : int, optional
        Seeds 0..N-1 (default: the scenario's ``robustness.seeds``).
    workers : int
        Worker processes (0: all cores).
    controllers : tuple of str, optional
        Registry names (plugins loaded; default: all registered).
    resume, overwrite : bool
        Continue the profile in ``out``; replace it (they exclude each other).

    Raises
    ------
    ScenarioError
        If ``resume`` and ``overwrite`` are both set.
    """

    out: str | os.PathLike = "results/robustness"
    axes: tuple[_Axis, ...] = ()
    seeds: int | None = None
    workers: int = 0
    controllers: tuple[str, ...] | None = None
    resume: bool = False
    overwrite: bool = False

    def __post_init__(self) -> None:
        if self.resume and self.overwrite:
            raise ScenarioError("--resume and --overwrite exclude each other")

    @property
    def mode(self) -> str:
        """The results folder's mode: ``"resume"``, ``"overwrite"`` or ``"new"``."""
        return "resume" if self.resume else "overwrite" if self.overwrite else "new"


@dataclasses.dataclass(frozen=True)
class ProfileOutputs:
    """What :func:`run_profile` ran and wrote, and how it ended.

    Attributes
    ----------
    out : Path
        The profile's folder, as the options name it.
    scenario : Scenario
        The scenario profiled.
    axes : tuple of (str, tuple of float)
        The axes and their levels, in the order run.
    seeds : range
        The seeds each level ran.
    result : ProfileResult, optional
        Per (axis, level, controller): the peak errors (rad, per joint) and failures; None if interrupted.
    files : tuple of Path
        ``robustness.json``, the figures and ``summary.md`` (empty if interrupted).
    interrupted : bool
        A Ctrl-C (or SIGTERM) cut the runs: the finished ones are in ``out/runs.jsonl``, nothing else written.
    """

    out: Path
    scenario: Scenario
    axes: tuple[tuple[str, tuple[float, ...]], ...]
    seeds: range
    result: ProfileResult | None
    files: tuple[Path, ...] = ()
    interrupted: bool = False

    @property
    def status(self) -> int:
        """The command's exit status: 130 if interrupted, else 0."""
        return 130 if self.interrupted else 0

    def summary(self) -> str:
        """The summary table (markdown, :func:`nlhinf.analysis.robustness.summary_table`): one row per controller,
        one column per axis, each cell the tolerance (the axis's unit) up to which it holds; "" if interrupted."""
        from ..analysis.robustness import summary_table

        return "" if self.result is None else summary_table(self.result, self.scenario)


def _axes(scenario: Scenario, given: tuple[_Axis, ...]) -> tuple[tuple[str, tuple[float, ...]], ...]:
    """The axes to run: ``given`` parsed (and checked as ``--axis`` is), else the scenario's own; one each."""
    from ..analysis.robustness import parse_axis

    axes = tuple(parse_axis(a, scenario) if isinstance(a, str) else (a[0], tuple(a[1])) for a in given) or tuple(
        scenario.robustness.axes
    )
    names = [a for a, _ in axes]
    if len(set(names)) < len(names):  # two flags of one axis would file two profiles under one key
        twice = next(a for i, a in enumerate(names) if a in names[:i])
        raise ScenarioError(f"--axis {twice} is given twice: give all its levels in one --axis {twice}=V1,V2,...")
    if not axes:
        raise ScenarioError(f"give at least one --axis NAME=V1,V2,... (scenario {scenario.name} has no [robustness])")
    return axes


def run_profile(
    scenario: Scenario, options: ProfileOptions, *, note: Callable[[str], object] | None = None
) -> ProfileOutputs:
    """The robustness profile of ``scenario``: every controller, each axis's levels one at a time.

    Parameters
    ----------
    scenario : Scenario
        The scenario whose departures from the ideal are profiled.
    options : ProfileOptions
        What the command's options mean.
    note : callable, optional
        Receives where the finished runs are after a Ctrl-C (a line of the command's stderr).

    Returns
    -------
    ProfileOutputs
        The axes, seeds and result, the files written and whether a Ctrl-C cut it.

    Raises
    ------
    ScenarioError, SynthesisError, ResultsFolderError
        If the folder is not one nlhinf made (or is refused for ``options.mode``), an axis is refused or
        given twice, there is no axis, a controller is unknown or a level cannot be designed (all before the
        folder is created or overwritten), or the outputs cannot be written.
    """
    from ..analysis.robustness import profile, write_profile

    ResultsFolder.check(options.out, options.mode, kind="profile")
    axes = _axes(scenario, options.axes)
    seeds = range(options.seeds if options.seeds is not None else scenario.robustness.seeds)
    levels = sum(len(lv) for _, lv in axes)
    phase(f"designing and checking {scenario.name} and its {levels} levels")
    validate_sweep(
        [scenario.replace(robustness=dict(axes=axes))], options.controllers, warn=True, seeds=lambda sc: len(seeds)
    )
    out = Path(options.out)
    phase(f"profile of {scenario.name}: {levels} levels x {len(seeds)} seeds (designing each level, then its runs)")
    with ResultsFolder(out, options.mode, kind="profile") as folder:
        try:
            result = profile(
                scenario, axes, seeds=seeds, workers=options.workers, controllers=options.controllers,
                out=folder, resume=options.resume,
            )  # fmt: skip
        except KeyboardInterrupt:
            if note is not None:
                note(f"interrupted: the finished runs are in {out / 'runs.jsonl'} (--resume continues)")
            return ProfileOutputs(out, scenario, axes, seeds, None, interrupted=True)
        files: list[Path] = []
        write_or_refuse(folder.path, lambda: files.extend(write_profile(result, scenario, folder.path)))
    return ProfileOutputs(out, scenario, axes, seeds, result, tuple(files))
