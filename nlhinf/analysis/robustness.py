"""The robustness profile: every controller against one departure from the ideal at a time, paired over seeds.

An *axis* is one knob turned through *levels*: a realism field (measurement
noise, encoder, filtered velocity, delay, torque noise, actuator lag; see
:class:`nlhinf.model.scenario.Realism`), the control rate, or one plant parameter's
factor with the others nominal. At each level the scenario's seeds are run by
every controller (the same plants for all, the same noise for all), and per
controller and joint the median peak error with its order-statistic interval and
the failure rate with its Wilson interval are kept. The level that leaves the
scenario as it is (0 for the realism fields, the scenario's own rate)
reproduces the plain scenario's runs bit for bit.

For the control-rate and delay axes the sampled-data check
(:func:`nlhinf.design.stability.predict`) predicts each level's stability over the
box (:attr:`ProfileResult.predicted`) and on each seed's own plant
(:attr:`ProfileResult.predicted_seeds`), beside the seeds that failed (``docs/robustness.md``).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..codec import fields_from_plain, from_plain, strict_json
from ..control.registry import CONTROLLERS
from ..design.stability import predict_seeds, refuse_slow_check
from ..errors import ScenarioError
from ..model.robots import number_text
from ..model.scenario import (
    MAX_AXIS_LEVELS,
    MAX_CONTROL_RATE,
    REALISM_AXES,
    REALISM_AXIS_TITLES,
    REALISM_DESCENDING,
    REALISM_PLAIN,
    REALISM_POSITIVE,
    Realism,
    Scenario,
    validate,
)
from ..sweep.bench import refuse_large_run, run_sweep
from ..table import Table
from .compare import from_sweep
from .statistics import finite_median, median_ci, wilson_interval
from .tables import SATURATION_FAILURE, failed_seeds

__all__ = ["AXES", "PLAIN_LEVELS", "ProfileCell", "ProfileResult", "check_axis", "parse_axis", "profile", "variant"]

#: Every axis: the realism fields, the control rate, the plants' deviation from nominal as a multiple of
#: the scenario's draw (the design still assumes its box), and one parameter's factor with the others nominal.
AXES = (*REALISM_AXES, "rate", "deviation", "param:NAME")
#: The level of each axis that leaves the scenario as it is (the rate's is the scenario's own).
PLAIN_LEVELS = {**REALISM_PLAIN, "deviation": 1.0}


def parse_axis(text: str, scenario: Scenario) -> tuple[str, tuple[float, ...]]:
    """``NAME=V1,V2,...`` into (name, levels); raises ScenarioError with one line.

    The levels are held to the same checks as the scenario's own ``[robustness]`` table (:func:`check_axis`).
    """
    name, sep, values = text.partition("=")
    where = f"--axis {_show(text)}"
    if not sep or not values:
        raise ScenarioError(f"{where}: give NAME=V1,V2,... (axes: {', '.join(AXES)})")
    try:
        levels = tuple(float(v) for v in values.split(","))
    except ValueError:
        raise ScenarioError(f"{where}: levels must be numbers") from None
    check_axis(name, levels, scenario, where=where)
    return name, levels


def _show(text: str) -> str:
    """``repr(text)``, cut short so that an error stays one readable line."""
    shown = repr(text)
    return shown if len(shown) <= 60 else shown[:57] + "..."


def check_axis(name: str, levels: tuple[float, ...], scenario: Scenario, *, where: str) -> None:
    """Raise ScenarioError (one line, starting with ``where``) unless ``name`` is an axis of ``scenario``
    and every level a valid setting of it.

    Each level's variant must pass :func:`nlhinf.model.scenario.validate`, the checks a scenario file passes (the
    file's limits: the run's size, the realism ranges), so a level cannot leave a run with no control
    period, or run what the file could not say; a level given twice is refused (it would run twice).
    """
    if name not in REALISM_AXES and name not in ("rate", "deviation") and not name.startswith("param:"):
        raise ScenarioError(f"{where}: {_show(name)} is not an axis ({', '.join(AXES)})")
    if name.startswith("param:") and name[6:] not in scenario.robot.parameters:
        raise ScenarioError(f"{where}: robot {scenario.robot.name} has no parameter {_show(name[6:])}")
    if not 0 < len(levels) <= MAX_AXIS_LEVELS:
        raise ScenarioError(f"{where}: give 1 to {MAX_AXIS_LEVELS} levels, not {len(levels)}")
    if not all(np.isfinite(levels)):
        raise ScenarioError(f"{where}: levels must be finite")
    repeated = sorted({lv for lv in levels if levels.count(lv) > 1})
    if repeated:
        raise ScenarioError(f"{where}: level {repeated[0]:g} is given twice")
    if name == "torque_limit" and not scenario.robot.spec().compile().actuator_ctrllimited.any():
        raise ScenarioError(f"{where}: robot {scenario.robot.name} has no torque limits")
    for i, level in enumerate(levels):
        try:
            variant(scenario, name, level, i)  # raises for a level the axis cannot take
        except ScenarioError as exc:
            raise ScenarioError(f"{where}: {str(exc).removeprefix(f'--axis {name}: ')}") from None


def variant(scenario: Scenario, axis: str, level: float, index: int) -> Scenario:
    """The scenario with ``axis`` at ``level`` (a copy with its own name), held to the checks a scenario
    file is (:func:`nlhinf.model.scenario.validate`); raises ScenarioError for a level the axis cannot take."""
    v = _variant(scenario, axis, level, index)
    try:
        validate(v)
        refuse_slow_check(v)  # a level whose check cannot end (delay=1000: 315 GiB of maps) is refused here
        refuse_large_run(v)  # and one whose runs cannot be held (a rate of MHz on a long run)
    except ScenarioError as exc:
        raise ScenarioError(f"--axis {axis}: level {level:g}: {exc}") from None
    return v


def _variant(scenario: Scenario, axis: str, level: float, index: int) -> Scenario:
    """:func:`variant` before the scenario's checks."""
    name = f"{scenario.name}-{axis.replace(':', '_')}-{index}"
    if axis in REALISM_AXES:
        field = REALISM_AXES[axis]
        integer = type(getattr(Realism(), field)) is int
        if integer and not float(level).is_integer():
            raise ScenarioError(f"--axis {axis}: level {level:g} is not a valid {field} (a whole number)")
        value = int(level) if integer else float(level)
        if value < 0 or (field in REALISM_POSITIVE and not value > 0):
            raise ScenarioError(f"--axis {axis}: level {level:g} is not a valid {field}")
        changes = {field: value}
        if field == "velocity_cutoff" and value > 0:
            changes["velocity"] = "difference"  # level 0: the true velocity, as the plain scenario
        realism = dataclasses.replace(scenario.realism, **changes)
        return dataclasses.replace(scenario, name=name, realism=realism)
    if axis == "rate":
        if not 0 < level <= MAX_CONTROL_RATE:
            raise ScenarioError(f"--axis rate: {level:g} Hz is not a control rate")
        return scenario.replace(name=name, timing=dict(control_rate=level))
    if axis == "deviation":
        fraction = scenario.uncertainty.fraction
        if not 0 <= level * fraction < 1:
            raise ScenarioError(
                f"--axis deviation: {level:g} times the ±{fraction:.0%} draw leaves no parameter positive"
            )
        return scenario.replace(name=name, uncertainty=dict(deviation_scale=float(level)))
    factor = float(level)
    if not 0 < factor < 2:
        raise ScenarioError(f"--axis {axis}: factor {number_text(level)} is not within (0, 2)")
    # one parameter at a time: the others nominal (nothing drawn), this one scaled
    return scenario.replace(name=name, uncertainty=dict(parameters=(), fixed_factors=((axis[6:], factor),)))


@dataclass(frozen=True)
class ProfileCell:
    """One controller at one level of one axis of a profile: what its runs gave and what was predicted.

    Attributes
    ----------
    median : list of float
        Per joint, the median peak error over the runs that finished (rad).
    failures : tuple
        ``(failed, runs, low, high)``: the failed runs, the runs, and the 95 % Wilson interval of the rate.
    ci_low, ci_high : list of float, optional
        Per joint, the distribution-free 95 % interval of the median (rad).
    failed_seeds : tuple of int
        The seeds whose run failed.
    saturation, integral : list of float, optional
        Per-joint medians, over the runs that finished, of the fraction of periods clipped by a torque limit
        and of the peak ``|int e dt|`` (rad s): what the integral does under saturation.
    predicted : bool, optional
        Rate and delay axes only: whether the sampled-data check predicts the loop unstable somewhere in
        the box.
    predicted_seeds : tuple of int, optional
        Rate and delay axes only: the seeds whose own plant the check calls unstable
        (:func:`nlhinf.design.stability.predict_seeds`; for the RNL PID without delay also the seeds whose
        boundary layer :mod:`nlhinf.design.boundary_layer` predicts to diverge).

    Data read back from a file that lacks a table (the docs' extract keeps the medians and failures) have
    None there.
    """

    median: list[float]
    failures: tuple[int, int, float, float]
    ci_low: list[float] | None = None
    ci_high: list[float] | None = None
    failed_seeds: tuple[int, ...] | None = None
    saturation: list[float] | None = None
    integral: list[float] | None = None
    predicted: bool | None = None
    predicted_seeds: tuple[int, ...] | None = None


#: ProfileCell's fields as ``robustness.json`` names its tables, in the file's order.
_TABLES = {
    "median": "median_peak_error", "ci_low": "ci_low", "ci_high": "ci_high", "failures": "failures",
    "predicted": "predicted_unstable", "saturation": "median_saturation", "integral": "median_peak_integral_error",
    "failed_seeds": "failed_seeds", "predicted_seeds": "predicted_failing_seeds",
}  # fmt: skip


@dataclass(frozen=True)
class ProfileResult:
    """Per axis and level, per controller: a :class:`ProfileCell`.

    ``levels[axis]`` are the levels; ``cells`` maps ``(axis, level, controller)`` to its cell. The tables
    ``median``, ``ci_low``, ``ci_high``, ``failures``, ``predicted``, ``failed_seeds``, ``predicted_seeds``,
    ``saturation`` and ``integral`` map the same keys to that field of each cell that has it.
    """

    scenario: str
    joints: tuple[str, ...]
    seeds: tuple[int, ...]
    levels: dict[str, tuple[float, ...]]
    cells: dict[tuple[str, float, str], ProfileCell]

    def table(self, name: str) -> dict[tuple[str, float, str], object]:
        """Field ``name`` of every cell that has it, by ``(axis, level, controller)``."""
        return {k: v for k, cell in self.cells.items() if (v := getattr(cell, name)) is not None}

    median = property(lambda self: self.table("median"))
    ci_low = property(lambda self: self.table("ci_low"))
    ci_high = property(lambda self: self.table("ci_high"))
    failures = property(lambda self: self.table("failures"))
    predicted = property(lambda self: self.table("predicted"))
    failed_seeds = property(lambda self: self.table("failed_seeds"))
    predicted_seeds = property(lambda self: self.table("predicted_seeds"))
    saturation = property(lambda self: self.table("saturation"))
    integral = property(lambda self: self.table("integral"))

    @classmethod
    def from_json(cls, data: dict) -> ProfileResult:
        """The profile :meth:`to_json` wrote (or an extract of its tables: a table it lacks is None in every
        cell)."""
        found: dict[tuple, dict] = {}
        for name, key in _TABLES.items():
            for i, r in enumerate(data.get(key, ())):
                where = f"{key}[{i}]"
                cell = from_plain([r["axis"], r["level"], r["controller"]], tuple[str, float, str], where)
                found.setdefault(cell, {})[name] = r["value"]
        return cls(
            from_plain(data["scenario"], str, "scenario"),
            from_plain(data["joints"], tuple[str, ...], "joints"),
            from_plain(data["seeds"], tuple[int, ...], "seeds"),
            from_plain(data["levels"], dict[str, tuple[float, ...]], "levels"),
            {k: fields_from_plain(fields, ProfileCell, f"cell {k}") for k, fields in found.items()},
        )

    def to_json(self) -> dict:
        def rows(table):
            return [
                {"axis": a, "level": lv, "controller": c, "value": v}
                for (a, lv, c), v in sorted(table.items(), key=lambda kv: (kv[0][0], kv[0][1], kv[0][2]))
            ]

        return {
            "scenario": self.scenario,
            "joints": list(self.joints),
            "seeds": list(self.seeds),
            "levels": {a: list(v) for a, v in self.levels.items()},
            "median_peak_error": rows(self.median),
            "ci_low": rows(self.ci_low),
            "ci_high": rows(self.ci_high),
            "failures": rows({k: list(v) for k, v in self.failures.items()}),
            "predicted_unstable": rows(self.predicted),
            "median_saturation": rows(self.saturation),
            "median_peak_integral_error": rows(self.integral),
            "failed_seeds": rows({k: list(v) for k, v in self.failed_seeds.items()}),
            "predicted_failing_seeds": rows({k: list(v) for k, v in self.predicted_seeds.items()}),
        }


def profile(
    scenario: Scenario,
    axes: Sequence[tuple[str, tuple[float, ...]]],
    *,
    seeds: Sequence[int],
    workers: int = 0,
    controllers: Sequence[str] | None = None,
    out: Path | None = None,
    resume: bool = False,
    executor: str = "local",
    scheduler: str | None = None,
) -> ProfileResult:
    """Run every level of every axis (module docstring); the plain scenario's seeds, every controller.

    With ``out`` the runs are journalled there (a results folder of their own,
    without recordings), so an interrupted profile resumes with ``resume``.
    Raises KeyboardInterrupt if the sweep was interrupted.
    """
    names = tuple(controllers or CONTROLLERS)
    # a level the sampled-data check calls unstable is run (warned), so that its failures are observed
    variants = {
        (axis, lv): variant(scenario, axis, lv, i).replace(stability=dict(action="warn"))
        for axis, levels in axes
        for i, lv in enumerate(levels)
    }
    # levels that give the same runs (every axis's plain level is the plain scenario) run once
    unique: dict[str, Scenario] = {}
    runs_of = {key: unique.setdefault(sc.content_hash, sc).name for key, sc in variants.items()}
    sweep = run_sweep(
        list(unique.values()),
        lambda sc: tuple(seeds),
        workers=workers,
        controllers=names,
        out=out,
        resume=resume,
        record=False,
        executor=executor,
        scheduler=scheduler,
    ).complete()
    cells: dict[tuple[str, float, str], ProfileCell] = {}
    for axis, lv in variants:  # each level from the runs of its unique variant
        cells.update(_level_cells(sweep, sweep.scenarios[runs_of[(axis, lv)]], axis, lv, names))
    return ProfileResult(scenario.name, scenario.robot.joints, tuple(seeds), dict(axes), cells)


def _level_cells(sweep, sc: Scenario, axis: str, lv: float, names: tuple[str, ...]) -> dict:
    """One level's cells of the profile, ``(axis, lv, controller)`` -> :class:`ProfileCell`, for every
    controller it ran."""
    comp = from_sweep(sweep, sc.name)
    run = [c for c in names if c not in comp.undesignable]
    sampled = axis in ("rate", "delay")
    seed_predictions = predict_seeds(sc, sweep.designs[sc.name], comp.seeds, controllers=tuple(run)) if sampled else {}
    cells = {}
    for c in run:
        stats = [median_ci(col) for col in comp.metric(c, "peak_error").T]
        saturation, integral = ([finite_median(col) for col in comp.metric(c, m).T] for m in _MEDIANS)
        bad, n = failed_seeds(comp, c)
        predicted = per_seed = None
        if sampled:
            predicted = c in sweep.predictions[sc.name].unstable()
            checked = getattr(CONTROLLERS.get(c), "boundary_layer", False) and not sc.realism.delay
            layer = sweep.layer.get(sc.name, {}) if checked else {}
            per_seed = tuple(
                s
                for s in comp.seeds
                if c in seed_predictions[s].unstable() or (s in layer and layer[s].verdict == "diverges")
            )
        cells[(axis, lv, c)] = ProfileCell(
            median=[float(s[0]) for s in stats],
            failures=(len(bad), n, *wilson_interval(len(bad), n)),
            ci_low=[float(s[1]) for s in stats],
            ci_high=[float(s[2]) for s in stats],
            failed_seeds=tuple(bad),
            saturation=saturation,
            integral=integral,
            predicted=predicted,
            predicted_seeds=per_seed,
        )
    return cells


#: The per-joint medians of a cell beside the peak error: saturation and the integral's peak.
_MEDIANS = ("saturation", "peak_integral_error")


def plot_axis(result: ProfileResult, axis: str, path) -> None:
    """Peak error (all joints' largest median, with the interval as a band) and failure rate against the level."""
    import warnings

    from matplotlib.figure import Figure

    from .plots import COLOURS, save_figure

    warnings.filterwarnings("ignore", "All-NaN", RuntimeWarning)  # levels where every run failed
    levels = np.array(result.levels[axis])
    windup = axis == "torque_limit"  # what the integral does under saturation
    fig = Figure(figsize=(7.5, 7.0 if windup else 5.0))
    axes = fig.subplots(3 if windup else 2, 1, sharex=True)
    positive = [False, False]  # whether the error and windup panels drew a value a log scale can show
    for c in CONTROLLERS:
        if (axis, levels[0], c) not in result.median:
            continue
        colour = COLOURS.get(c, "#444444")
        positive[0] |= _plot_error(axes[0], result, axis, levels, c, colour)
        _plot_failures(axes[-1], result, axis, levels, c, colour)
        if windup:
            positive[1] |= _plot_windup(axes[1], result, axis, levels, c, colour)
    _label_axes(axes, axis, windup, positive)
    fig.suptitle(f"{result.scenario}: robustness along {axis}, {len(result.seeds)} seeds", fontsize=10)
    fig.tight_layout()
    save_figure(fig, path)


def _positive(values) -> bool:
    """Whether ``values`` hold a finite positive number (a log scale of none raises in matplotlib)."""
    values = np.asarray(values, dtype=float)
    return bool(np.any(np.isfinite(values) & (values > 0)))


def _plot_error(ax, result: ProfileResult, axis: str, levels: np.ndarray, c: str, colour: str) -> bool:
    """Controller c's median peak error (worst joint) along the axis, its interval as a band; whether any
    level had a finite positive median (not every run failed)."""
    med = np.array([np.nanmax(result.median[(axis, lv, c)]) for lv in levels])
    low = np.array([np.nanmax(result.ci_low[(axis, lv, c)]) for lv in levels])
    high = np.array([np.nanmax(result.ci_high[(axis, lv, c)]) for lv in levels])
    ax.plot(levels, med, "o-", color=colour, label=CONTROLLERS[c].label)
    ax.fill_between(levels, low, high, color=colour, alpha=0.2)
    return _positive(med)


def _plot_failures(ax, result: ProfileResult, axis: str, levels: np.ndarray, c: str, colour: str) -> None:
    """Controller c's failure rate with its interval, the box-wide check's verdict (markers) and the
    rate predicted seed by seed (dashed), where the profile has them."""
    failures = [result.failures[(axis, lv, c)] for lv in levels]
    ax.plot(levels, [f[0] / max(1, f[1]) for f in failures], "o-", color=colour)
    ax.fill_between(levels, [f[2] for f in failures], [f[3] for f in failures], color=colour, alpha=0.15)
    pred = [lv for lv in levels if result.predicted.get((axis, lv, c))]
    if pred:
        ax.plot(pred, [1.05] * len(pred), "v", color=colour, ms=5)
    if (axis, levels[0], c) in result.predicted_seeds:  # the check on each seed's own plant
        predicted_rate = [len(result.predicted_seeds[(axis, lv, c)]) / max(1, f[1]) for lv, f in zip(levels, failures)]
        ax.plot(levels, predicted_rate, "x--", color=colour, ms=6, lw=0.8)


def _plot_windup(ax, result: ProfileResult, axis: str, levels: np.ndarray, c: str, colour: str) -> bool:
    """Controller c's median peak integral error, each point labelled with the fraction of periods saturated;
    whether any was finite and positive."""
    integral = [np.nanmax(result.integral[(axis, lv, c)]) for lv in levels]
    sat = [np.nanmax(result.saturation[(axis, lv, c)]) for lv in levels]
    ax.plot(levels, integral, "o-", color=colour)
    for lv, value, fraction in zip(levels, integral, sat):
        if np.isfinite(value) and fraction > 0:
            ax.annotate(f"{fraction:.0%}", (lv, value), fontsize=6, color=colour)
    return _positive(integral)


def _label_axes(axes, axis: str, windup: bool, positive: Sequence[bool] = (True, True)) -> None:
    """Scales, labels and grids of the profile figure's panels; a panel with no positive value (every run of
    every level failed) stays linear, with a note, where a log scale would raise."""
    ax1, ax2 = axes[0], axes[-1]
    for ax, drawn in zip(axes[:-1], positive):
        if drawn:
            ax.set_yscale("log")
        else:
            ax.text(0.5, 0.5, "no run finished at any level", transform=ax.transAxes, ha="center", fontsize=8)
    ax1.set_ylabel("median peak |e|, worst joint (rad)")
    ax1.grid(alpha=0.3)
    ax1.legend(fontsize=8)
    if windup:
        axes[1].set_ylabel("median peak |∫e dt|, worst joint (rad s)\n(labels: periods saturated)", fontsize=8)
        axes[1].grid(alpha=0.3)
    ax2.set_ylabel("failure rate")
    ax2.set_ylim(-0.05, 1.12)
    marks = "   (× dashed: predicted seed by seed;  ▼: unstable somewhere in the box)"
    ax2.set_xlabel(axis + (marks if axis in ("rate", "delay") else ""))
    ax2.grid(alpha=0.3)


#: A level is tolerated while a controller's failure rate stays at most this ...
TOLERATED_FAILURE = 0.10
#: ... and its median peak error (worst joint) stays below this multiple of the plain level's.
TOLERATED_GROWTH = 2.0

#: Axes along which a smaller level is the larger departure from the plain scenario (the realism's: their
#: schema, :data:`nlhinf.model.scenario.REALISM_DESCENDING`).
_DESCENDING = {"rate", *REALISM_DESCENDING}

#: How the summary names each axis and its unit.
_AXIS_TITLES = {
    **REALISM_AXIS_TITLES,
    "rate": "control rate (Hz)",
    "deviation": "parameter deviation (± of nominal)",
}


def plain_level(scenario: Scenario, axis: str) -> float:
    """The level of ``axis`` that is the plain scenario."""
    if axis == "rate":
        return scenario.timing.control_rate
    if axis.startswith("param:"):
        return 1.0
    return PLAIN_LEVELS[axis]


def _departures(axis: str, levels: Sequence[float], plain: float) -> list[float]:
    """The levels other than the plain one, from the smallest departure to the largest."""
    others = [lv for lv in levels if lv != plain]
    if axis.startswith("param:"):
        return sorted(others, key=lambda lv: abs(math.log(lv)))
    return sorted(others, reverse=axis in _DESCENDING)


def _level_text(scenario: Scenario, axis: str, level: float) -> str:
    if axis == "deviation":
        return f"±{level * scenario.uncertainty.fraction:.0%}"
    if axis == "delay":
        return f"{level:g} ({level * scenario.timing.period * 1e3:.3g} ms)"
    return f"{level:g}"


def tolerance(result: ProfileResult, scenario: Scenario, axis: str, controller: str) -> str:
    """The largest departure along ``axis`` that ``controller`` tolerates, and what happens at the next.

    A level is tolerated while the failure rate is at most :data:`TOLERATED_FAILURE` and the median peak
    error (worst joint) below :data:`TOLERATED_GROWTH` times the plain level's; walking from the plain
    level outwards, the first level that is not ends the walk (what lies beyond it is not claimed).
    """
    plain = plain_level(scenario, axis)
    levels = result.levels[axis]
    if plain not in levels:
        return "n/a (no plain level)"

    def verdict(level: float) -> str | None:
        failed, runs = result.failures[(axis, level, controller)][:2]
        if runs and failed / runs > TOLERATED_FAILURE:
            return f"{failed}/{runs} fail"
        peak = np.nanmax(result.median[(axis, level, controller)])
        base = np.nanmax(result.median[(axis, plain, controller)])
        if peak >= TOLERATED_GROWTH * base:
            return f"median peak ×{peak / base:.3g}"
        return None

    why = verdict(plain)
    if why is not None:
        return f"fails plain ({why})"
    tolerated = None
    for level in _departures(axis, levels, plain):
        why = verdict(level)
        if why is not None:
            got = _level_text(scenario, axis, tolerated) if tolerated is not None else "none"
            return f"{got} (at {_level_text(scenario, axis, level)}: {why})"
        tolerated = level
    if tolerated is None:
        return "n/a (only the plain level)"
    return f"≥ {_level_text(scenario, axis, tolerated)} (every level run)"


def summary_table(result: ProfileResult, scenario: Scenario) -> str:
    """:func:`tolerances` in markdown."""
    return tolerances(result, scenario).markdown()


def tolerances(result: ProfileResult, scenario: Scenario) -> Table:
    """One row per controller, one column per axis: :func:`tolerance`."""
    axes = list(result.levels)
    rows = tuple(
        (CONTROLLERS[c].label, *(tolerance(result, scenario, a, c) for a in axes))
        for c in CONTROLLERS
        if (axes[0], result.levels[axes[0]][0], c) in result.median
    )
    return Table(("controller", *(_AXIS_TITLES.get(a, a) for a in axes)), rows)


def summary_section(result: ProfileResult, scenario: Scenario) -> str:
    """The report's robustness summary of one scenario: a heading, the rule and :func:`summary_table`."""
    name = scenario.name
    return "\n".join(
        [
            f"## Robustness summary: `{name}`",
            "",
            "Per controller, the largest departure from the scenario that it tolerates, one knob at a time with "
            f"the others as the scenario has them, over seeds 0–{len(result.seeds) - 1}: its failure rate stays at "
            f"most {TOLERATED_FAILURE:.0%} (diverged, or more than {SATURATION_FAILURE:.0%} of the periods "
            f"saturated) and its median peak error (worst joint) below {TOLERATED_GROWTH:g} times the plain "
            "scenario's; in brackets the first level that is not tolerated and why. Every level's numbers and "
            f"figures: `robustness/{name}/` (`python -m nlhinf robustness {name}`).",
            "",
            summary_table(result, scenario),
        ]
    )


def write_profile(result: ProfileResult, scenario: Scenario, out: Path) -> list[Path]:
    """``out/robustness.json``, one figure per axis and ``out/summary.md`` (:func:`summary_table`); each
    file written under a temporary name and renamed when complete. Returns the paths written."""
    import json

    from ..atomic import atomic_write_text

    out.mkdir(parents=True, exist_ok=True)
    paths = [out / "robustness.json"]
    atomic_write_text(paths[0], json.dumps(strict_json(result.to_json()), indent=1, allow_nan=False))
    for axis in result.levels:
        paths.append(out / f"robustness-{scenario.name}-{axis.replace(':', '_')}.png")
        plot_axis(result, axis, paths[-1])
    paths.append(out / "summary.md")
    atomic_write_text(paths[-1], summary_section(result, scenario) + "\n")
    return paths
