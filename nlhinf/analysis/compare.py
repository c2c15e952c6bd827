"""Paired comparison of the controllers over randomised plants of one scenario, from a sweep's results.

Every seed is one perturbed plant, driven by every controller (a paired
design: ratios are taken seed by seed, then summarised by their median). This
module only reads results (:func:`from_sweep`); running them is
:func:`nlhinf.sweep.bench.run_sweep`'s.
"""

from __future__ import annotations

import re
import tomllib
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..control.registry import CONTROLLERS, capable
from ..design.stability import Prediction
from ..model.data import CLAIMS_DIR
from ..model.scenario import Scenario
from ..sweep.bench import Sweep, run_sweep
from ..sweep.journal import RunResult
from ..table import Table
from .statistics import finite_median as finite_median  # moved to statistics.py; importable here as before
from .statistics import interval_note, median_ci

__all__ = [
    "METRICS",
    "RATIOS",
    "Comparison",
    "compare",
    "divergence_line",
    "format_report",
    "from_sweep",
    "metric_table",
    "paper_figures",
    "ratio_pairs",
    "ratio_table",
]


def ratio_pairs() -> tuple[tuple[str, str], ...]:
    """The paired peak-error ratios reported, as (numerator, denominator), from the registry's capabilities.

    First each controller over the one it :attr:`~nlhinf.control.protocol.Controller.extends`, then
    each such controller over the paper's :attr:`~nlhinf.control.protocol.Controller.baseline`, in
    registry order: for the built-ins NL PID / NL PD, RNL PID / NL PID, NL PID / linear PID, RNL PID /
    linear PID. A plugin joins them by declaring ``extends``.
    """
    steps = [(c, cls.extends) for c, cls in CONTROLLERS.items() if cls.extends in CONTROLLERS]
    return tuple(dict.fromkeys(steps + [(c, b) for c, _ in steps for b in capable("baseline") if c != b]))


#: :func:`ratio_pairs` of the built-ins (taken at import, before any plugin registers): the fixed set of
#: ratios that the regression baselines (:mod:`nlhinf.app.regression`) store.
RATIOS = ratio_pairs()


def paper_figures(path: str | Path | None = None) -> dict[str, dict[tuple[str, str], str]]:
    """The paper's figures for the ratios where it gives them, by robot: the ``[[figure]]`` tables of the
    claims file (default ``benchmarks/claims/paper.toml``), as robot -> (num, den) -> text."""
    with Path(CLAIMS_DIR / "paper.toml" if path is None else path).open("rb") as f:
        rows = tomllib.load(f).get("figure", [])
    figures: dict[str, dict[tuple[str, str], str]] = {}
    for row in rows:
        figures.setdefault(row["robot"], {})[(row["num"], row["den"])] = row["text"]
    return figures


@dataclass(frozen=True)
class Comparison:
    """The finished runs of one scenario, by (controller, seed): their results and metrics."""

    scenario: Scenario
    seeds: tuple[int, ...]
    runs: dict[tuple[str, int], RunResult]
    prediction: Prediction
    layer: dict = field(default_factory=dict)  # seed -> LayerVerdict of the RNL PID (nlhinf.design.boundary_layer)
    errors: dict = field(default_factory=dict)  # (controller, seed) -> RunResult of a run that raised

    def failures(self, controller: str) -> tuple[int, int, str]:
        """(runs that raised, runs attempted, the first one's error) of a controller over this comparison's seeds."""
        failed = [self.errors[(controller, s)] for s in self.seeds if (controller, s) in self.errors]
        ran = sum((controller, s) in self.runs for s in self.seeds)
        return len(failed), len(failed) + ran, failed[0].error if failed else ""

    @property
    def undesignable(self) -> dict[str, str]:
        """Controllers not run because they cannot be designed for the scenario, with the reason."""
        return self.prediction.undesignable

    def metric(self, controller: str, name: str) -> np.ndarray:
        """Per-seed values of a per-joint metric, shape (seeds, n); NaN for diverged or absent runs."""
        joints = self.scenario.robot.joints
        rows = []
        for s in self.seeds:
            run = self.runs.get((controller, s))
            rows.append(
                np.full(len(joints), np.nan) if run is None or run.diverged else run.metrics.array(name, joints)
            )
        return np.array(rows, dtype=float)

    def diverged(self, controller: str) -> int:
        return sum(self.runs[(controller, s)].diverged for s in self.seeds if (controller, s) in self.runs)

    def ratio(self, num: str, den: str, name: str = "peak_error") -> np.ndarray:
        """Paired per-seed ratio of a metric, shape (seeds, n)."""
        return self.metric(num, name) / self.metric(den, name)


def from_sweep(sweep: Sweep, scenario: str) -> Comparison:
    """The comparison of one scenario of a sweep (failed runs are left out of ``runs``, kept in ``errors``)."""
    runs = {(r.controller, r.seed): r for r in sweep.rows if r.scenario == scenario and r.finished}
    errors = {(r.controller, r.seed): r for r in sweep.rows if r.scenario == scenario and r.status == "error"}
    return Comparison(
        sweep.scenarios[scenario],
        sweep.seeds[scenario],
        runs,
        sweep.predictions[scenario],
        sweep.layer.get(scenario, {}),
        errors,
    )


def _fmt(values: np.ndarray, spec: str = ".3g") -> str:
    v = values[np.isfinite(values)]
    if not len(v):
        return "n/a"
    q1, med, q3 = np.percentile(v, [25, 50, 75])
    return f"{med:{spec}} [{q1:{spec}}, {q3:{spec}}]"


def _fmt_ratio(values: np.ndarray, ci: bool) -> str:
    if not ci:
        return _fmt(values, ".3f")
    m, lo, hi, n = median_ci(values)
    if not n:
        return "n/a"
    if n == 1:
        return f"{m:.3f} (one seed)"
    return f"{m:.3f} ({lo:.3f}–{hi:.3f}{interval_note(n)})"


def _metric_row(result: Comparison, c: str, name: str, ran: set[str]) -> tuple[str, ...] | None:
    """One controller's row of a metric's table (None for a controller that neither ran nor failed)."""
    cls, joints = CONTROLLERS[c], result.scenario.robot.joints
    dashes = tuple("-" for _ in joints)
    if c in result.undesignable:
        return (cls.label, *dashes, "not designable")
    if c not in ran:
        k, n, _ = result.failures(c)
        return (cls.label, *dashes, f"failed in {k} of {n}") if k else None
    vals = result.metric(c, name)
    return (cls.label, *(_fmt(vals[:, j]) for j in range(len(joints))), str(result.diverged(c)))


#: The metrics of a comparison's tables, in their order, with their units.
METRICS = (
    ("peak_error", "rad"),
    ("steady_state_error", "rad"),
    ("peak_torque", "N m"),
    ("torque_variation", "N m"),
    ("saturation", "fraction of periods"),
    ("peak_integral_error", "rad s"),
)


def metric_table(result: Comparison, name: str) -> Table:
    """The median [IQR] of metric ``name`` (one of :data:`METRICS`) per controller and joint, and the diverged
    count: a row per controller that ran, failed or cannot be designed."""
    unit = dict(METRICS)[name]
    ran = {c for c, _ in result.runs}
    rows = tuple(row for c in CONTROLLERS if (row := _metric_row(result, c, name, ran)) is not None)
    return Table((f"{name} ({unit})", *result.scenario.robot.joints, "diverged"), rows)


def ratio_table(result: Comparison, *, ci: bool = False, figures: dict | None = None) -> Table:
    """The paired peak-error ratios (:func:`ratio_pairs`) per joint and over all joints, median with its
    interquartile range (``ci``: its distribution-free 95 % interval), beside the paper's figure for the
    scenario's robot where ``figures`` (default :func:`paper_figures`) has one."""
    joints = result.scenario.robot.joints
    ran = {c for c, _ in result.runs}
    paper = (paper_figures() if figures is None else figures).get(result.scenario.robot.name, {})
    rows = []
    for num, den in ratio_pairs():
        if num not in ran or den not in ran:
            continue
        r = result.ratio(num, den)
        overall = result.metric(num, "peak_error").max(axis=1) / result.metric(den, "peak_error").max(axis=1)
        label = f"{CONTROLLERS[num].label} / {CONTROLLERS[den].label}"
        cells = [_fmt_ratio(r[:, j], ci) for j in range(len(joints))] + [_fmt_ratio(overall, ci)]
        rows.append((label, *cells, paper.get((num, den)) or "-"))
    return Table(("ratio", *joints, "all joints", "paper"), tuple(rows))


def _divergence(run: RunResult) -> str:
    """Why one diverged run ended: its reason, joint, seed, time and the share of its periods saturated there."""
    m = run.metrics
    joint = m.diverged_joint  # None in a journal written before it was recorded
    when = f"seed {run.seed} at {m.diverged_time or 0.0:.3g} s"
    if joint is None:
        return f"{m.diverged_reason or 'diverged'} ({when})"
    sat = float(m.array("saturation", [joint])[0])
    share = "no period run" if np.isnan(sat) else f"{100 * sat:.0f} % of periods saturated at {joint!r}"
    return f"{m.diverged_reason or 'diverged'} at joint {joint!r} ({when}, {share})"


def divergence_line(result: Comparison, controller: str) -> str | None:
    """One line on why ``controller``'s runs diverged, or None if none did.

    The runs are grouped by the kind of their reason (its text up to the first digit: the limit crossed) and
    their joint; each group is told by its first seed's run (reason, joint, when,
    and the share of the control periods before the end in which the torque limit clipped that joint), e.g.
    ``NL PID diverged in 2 of 4: tracking error above limits.max_error = 1 rad at joint 'j2' (seed 0 at 0.41 s,
    100 % of periods saturated at 'j2'); ...``.
    """
    runs = [result.runs[(controller, s)] for s in result.seeds if (controller, s) in result.runs]
    diverged = [r for r in runs if r.diverged]
    if not diverged:
        return None
    groups: dict[tuple, list[RunResult]] = {}
    for r in diverged:
        kind = re.split("[0-9]", r.metrics.diverged_reason or "", maxsplit=1)[0]
        groups.setdefault((kind, r.metrics.diverged_joint), []).append(r)
    parts = [_divergence(g[0]) + (f", and {len(g) - 1} more such" if len(g) > 1 else "") for g in groups.values()]
    return f"{CONTROLLERS[controller].label} diverged in {len(diverged)} of {len(runs)}: " + "; ".join(parts)


def compare(
    scenario: Scenario, seeds: Sequence[int], controllers: Sequence[str] | None = None, workers: int = 0
) -> Comparison:
    """``python -m nlhinf compare`` as a library call: a sweep of ``scenario``'s ``seeds`` with
    ``controllers`` (default: every registered one) over ``workers`` processes, compared.

    Raises
    ------
    KeyboardInterrupt
        If a Ctrl-C (or SIGTERM) cut the sweep: a comparison of the runs that finished would read as one of
        every seed.
    """
    chosen = tuple(controllers or CONTROLLERS)
    sweep = run_sweep([scenario], lambda sc: tuple(seeds), workers=workers, controllers=chosen).complete()
    return from_sweep(sweep, scenario.name)


def format_report(result: Comparison, *, ci: bool = False, figures: dict | None = None) -> str:
    """Markdown tables: medians [IQR] per controller and joint, then the paired ratios (:func:`ratio_pairs`),
    beside the paper's figure for the scenario's robot where ``figures`` (default :func:`paper_figures`) has one."""
    sc = result.scenario
    ran = {c for c, _ in result.runs}
    raised = {c for c, _ in result.errors}
    skipped = [CONTROLLERS[c].label for c in CONTROLLERS if c not in ran | raised and c not in result.undesignable]
    lines = [
        f"## {sc.name}: {len(result.seeds)} seeds ({result.seeds[0]}..{result.seeds[-1]}), "
        f"control at {sc.timing.control_rate:g} Hz, physics step {sc.timing.physics_timestep * 1e3:g} ms",
        "",
        f"Median [interquartile range] over seeds; diverged runs are counted, not included. "
        f"Each row rests on the runs that finished without diverging, of {len(result.seeds)}.",
        "",
    ]
    for name, _ in METRICS:
        lines += [metric_table(result, name).markdown(), ""]
    why = [line for c in CONTROLLERS if c in ran and (line := divergence_line(result, c)) is not None]
    lines += [*why, ""] if why else []
    for c, reason in result.undesignable.items():
        lines.append(f"{CONTROLLERS[c].label} not designable: {reason}")
        lines.append("")
    for c in [c for c in CONTROLLERS if c in raised]:
        k, n, first = result.failures(c)
        lines += [f"{CONTROLLERS[c].label} failed in {k} of {n} runs: {first}", ""]
    if skipped:
        lines += [f"Not run in this sweep: {', '.join(skipped)}.", ""]
    lines.append(
        "Paired peak-error ratios, seed by seed: median "
        + ("(distribution-free 95 % interval of the median, from order statistics)" if ci else "[interquartile range]")
        + ". 'all joints' compares the largest peak over the joints."
    )
    lines.append("")
    lines.append(ratio_table(result, ci=ci, figures=figures).markdown())
    return "\n".join(lines)
