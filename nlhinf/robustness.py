"""The robustness profile: every controller against one departure from the ideal at a time, paired over seeds.

An *axis* is one knob turned through *levels*: a realism field (measurement
noise, encoder, filtered velocity, delay, torque noise, actuator lag; see
:class:`nlhinf.scenario.Realism`), the control rate, or one plant parameter's
factor with the others nominal. At each level the scenario's seeds are run by
every controller (the same plants for all, the same noise for all), and per
controller and joint the median peak error with its bootstrap interval and
the failure rate with its Wilson interval are kept. The level that leaves the
scenario as it is (0 for the realism fields, the scenario's own rate)
reproduces the plain scenario's runs bit for bit.

For the control-rate and delay axes the sampled-data check
(:func:`nlhinf.stability.predict`, whose map carries the delay line) predicts
each level's stability over the parameter box (:attr:`Profile.predicted`, a
worst case: a vertex of the box need not be among the drawn plants) and on
each seed's own plant (:attr:`Profile.predicted_seeds`, with the boundary
layer's verdict for the RNL PID), kept beside the seeds that failed.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .bench import run_sweep
from .compare import bootstrap_median_ci, from_sweep
from .controllers import CONTROLLERS
from .report import failed_seeds, wilson_interval
from .scenario import Scenario, ScenarioError
from .stability import predict_seeds

__all__ = ["AXES", "Profile", "parse_axis", "profile", "variant"]

#: Realism axes: command-line name -> Realism field.
REALISM_AXES = {
    "noise": "position_noise",
    "encoder": "encoder_counts",
    "velocity_cutoff": "velocity_cutoff",
    "delay": "delay",
    "torque_noise": "torque_noise",
    "lag": "actuator_lag",
}
AXES = (*REALISM_AXES, "rate", "param:NAME")


def parse_axis(text: str, scenario: Scenario) -> tuple[str, tuple[float, ...]]:
    """``NAME=V1,V2,...`` into (name, levels); raises ScenarioError with one line."""
    name, sep, values = text.partition("=")
    if not sep or not values:
        raise ScenarioError(f"--axis {text!r}: give NAME=V1,V2,... (axes: {', '.join(AXES)})")
    if name not in REALISM_AXES and name != "rate" and not name.startswith("param:"):
        raise ScenarioError(f"--axis {name!r} is not an axis ({', '.join(AXES)})")
    if name.startswith("param:") and name[6:] not in scenario.robot.parameters:
        raise ScenarioError(f"--axis {name}: robot {scenario.robot.name} has no parameter {name[6:]!r}")
    try:
        levels = tuple(float(v) for v in values.split(","))
    except ValueError:
        raise ScenarioError(f"--axis {text!r}: levels must be numbers") from None
    if not all(np.isfinite(levels)):
        raise ScenarioError(f"--axis {text!r}: levels must be finite")
    return name, levels


def variant(scenario: Scenario, axis: str, level: float, index: int) -> Scenario:
    """The scenario with ``axis`` at ``level`` (a copy with its own name)."""
    name = f"{scenario.name}-{axis.replace(':', '_')}-{index}"
    if axis in REALISM_AXES:
        field = REALISM_AXES[axis]
        value = int(level) if field in ("delay", "encoder_counts") else float(level)
        if value < 0 or (field in ("delay", "encoder_counts") and value != level):
            raise ScenarioError(f"--axis {axis}: level {level:g} is not a valid {field}")
        changes = {field: value}
        if field == "velocity_cutoff" and value > 0:
            changes["velocity"] = "difference"  # level 0: the true velocity, as the plain scenario
        realism = dataclasses.replace(scenario.realism, **changes)
        return dataclasses.replace(scenario, name=name, realism=realism)
    if axis == "rate":
        if not 0 < level <= 1e7:
            raise ScenarioError(f"--axis rate: {level:g} Hz is not a control rate")
        return dataclasses.replace(scenario, name=name, control_rate=level)
    factor = float(level)
    if not 0 < factor < 2:
        raise ScenarioError(f"--axis {axis}: factor {level:g} is not within (0, 2)")
    # one parameter at a time: the others nominal (nothing drawn), this one scaled
    return dataclasses.replace(scenario, name=name, randomised=(), fixed_factors=((axis[6:], factor),))


@dataclass(frozen=True)
class Profile:
    """Per axis and level, per controller: peak errors by joint and the failure rate, and what was predicted.

    ``levels[axis]`` are the levels; ``median``, ``ci_low``, ``ci_high`` map
    ``(axis, level, controller)`` to per-joint arrays (rad); ``failures`` to
    ``(failed, runs, low, high)``; ``predicted`` (rate and delay axes only) to
    whether the sampled-data check predicts the loop unstable somewhere in the box.
    ``failed_seeds`` are the seeds whose run failed; ``predicted_seeds`` (rate
    and delay axes) the seeds whose own plant the check calls unstable
    (:func:`nlhinf.stability.predict_seeds`; for the RNL PID without delay also
    the seeds whose boundary layer :mod:`nlhinf.boundary_layer` predicts to diverge).
    """

    scenario: str
    joints: tuple[str, ...]
    seeds: tuple[int, ...]
    levels: dict[str, tuple[float, ...]]
    median: dict[tuple[str, float, str], list[float]]
    ci_low: dict[tuple[str, float, str], list[float]]
    ci_high: dict[tuple[str, float, str], list[float]]
    failures: dict[tuple[str, float, str], tuple[int, int, float, float]]
    predicted: dict[tuple[str, float, str], bool]
    failed_seeds: dict[tuple[str, float, str], tuple[int, ...]] = dataclasses.field(default_factory=dict)
    predicted_seeds: dict[tuple[str, float, str], tuple[int, ...]] = dataclasses.field(default_factory=dict)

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
) -> Profile:
    """Run every level of every axis (module docstring); the plain scenario's seeds, every controller."""
    names = tuple(controllers or CONTROLLERS)
    # a level the sampled-data check calls unstable is run (warned), so that its failures are observed
    variants = {
        (axis, lv): dataclasses.replace(variant(scenario, axis, lv, i), stability_action="warn")
        for axis, levels in axes
        for i, lv in enumerate(levels)
    }
    sweep = run_sweep(list(variants.values()), lambda sc: tuple(seeds), workers=workers, controllers=names)
    median, lo, hi, failures, predicted, failed, per_seed = {}, {}, {}, {}, {}, {}, {}
    for (axis, lv), sc in variants.items():
        comp = from_sweep(sweep, sc.name)
        run = [c for c in names if c not in comp.undesignable]
        seed_predictions = (
            predict_seeds(sc, sweep.designs[sc.name], comp.seeds, controllers=tuple(run))
            if axis in ("rate", "delay")
            else {}
        )
        for c in run:
            peaks = comp.metric(c, "peak_error")
            stats = [
                (np.median(col[np.isfinite(col)]) if np.isfinite(col).any() else np.nan, *bootstrap_median_ci(col))
                for col in peaks.T
            ]
            median[(axis, lv, c)] = [float(s[0]) for s in stats]
            lo[(axis, lv, c)] = [float(s[1]) for s in stats]
            hi[(axis, lv, c)] = [float(s[2]) for s in stats]
            bad, n = failed_seeds(comp, c)
            failures[(axis, lv, c)] = (len(bad), n, *wilson_interval(len(bad), n))
            failed[(axis, lv, c)] = tuple(bad)
            if axis in ("rate", "delay"):
                predicted[(axis, lv, c)] = c in sweep.predictions[sc.name].unstable()
                layer = sweep.layer.get(sc.name, {}) if c == "rnlpid" and not sc.realism.delay else {}
                per_seed[(axis, lv, c)] = tuple(
                    s
                    for s in comp.seeds
                    if c in seed_predictions[s].unstable() or (s in layer and layer[s].verdict == "diverges")
                )
    return Profile(
        scenario.name,
        scenario.robot.joints,
        tuple(seeds),
        {axis: levels for axis, levels in axes},
        median,
        lo,
        hi,
        failures,
        predicted,
        failed,
        per_seed,
    )


def plot_axis(result: Profile, axis: str, path) -> None:
    """Peak error (all joints' largest median, with the interval as a band) and failure rate against the level."""
    import warnings

    from matplotlib.figure import Figure

    from .plots import COLOURS, _save

    warnings.filterwarnings("ignore", "All-NaN", RuntimeWarning)  # levels where every run failed
    levels = np.array(result.levels[axis])
    fig = Figure(figsize=(7.5, 5.0))
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    for c in CONTROLLERS:
        if (axis, levels[0], c) not in result.median:
            continue
        med = np.array([np.nanmax(result.median[(axis, lv, c)]) for lv in levels])
        low = np.array([np.nanmax(result.ci_low[(axis, lv, c)]) for lv in levels])
        high = np.array([np.nanmax(result.ci_high[(axis, lv, c)]) for lv in levels])
        colour = COLOURS.get(c, "#444444")
        ax1.plot(levels, med, "o-", color=colour, label=CONTROLLERS[c].label)
        ax1.fill_between(levels, low, high, color=colour, alpha=0.2)
        rate = np.array(
            [result.failures[(axis, lv, c)][0] / max(1, result.failures[(axis, lv, c)][1]) for lv in levels]
        )
        flo = np.array([result.failures[(axis, lv, c)][2] for lv in levels])
        fhi = np.array([result.failures[(axis, lv, c)][3] for lv in levels])
        ax2.plot(levels, rate, "o-", color=colour)
        ax2.fill_between(levels, flo, fhi, color=colour, alpha=0.15)
        pred = [lv for lv in levels if result.predicted.get((axis, lv, c))]
        if pred:
            ax2.plot(pred, [1.05] * len(pred), "v", color=colour, ms=5)
        if (axis, levels[0], c) in result.predicted_seeds:  # the check on each seed's own plant
            predicted_rate = [
                len(result.predicted_seeds[(axis, lv, c)]) / max(1, result.failures[(axis, lv, c)][1]) for lv in levels
            ]
            ax2.plot(levels, predicted_rate, "x--", color=colour, ms=6, lw=0.8)
    ax1.set_yscale("log")
    ax1.set_ylabel("median peak |e|, worst joint (rad)")
    ax1.grid(alpha=0.3)
    ax1.legend(fontsize=8)
    ax2.set_ylabel("failure rate")
    ax2.set_ylim(-0.05, 1.12)
    ax2.set_xlabel(
        axis
        + (
            " (dashed: failures predicted seed by seed; markers at the top: predicted unstable over the box)"
            if axis in ("rate", "delay")
            else ""
        )
    )
    ax2.grid(alpha=0.3)
    fig.suptitle(f"{result.scenario}: robustness along {axis}, {len(result.seeds)} seeds", fontsize=10)
    fig.tight_layout()
    _save(fig, path)
