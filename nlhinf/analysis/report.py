"""The benchmark report (``report.md``): its sections assembled, the plots drawn, from one sweep.

Everything in it is computed from one :class:`~nlhinf.sweep.bench.Sweep`: the verdicts on the paper's claims
(:mod:`nlhinf.analysis.claims`), the summary, the arms and the ablations, then per scenario the tables of
:func:`nlhinf.analysis.compare.format_report` and of :mod:`nlhinf.analysis.tables` and the error-trace and
ratio plots of :mod:`nlhinf.analysis.plots` (:func:`bench_report`).

The claims' and the tables' names, and the statistics', stay importable from here, where they were defined
before (issue 32).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..control.registry import CONTROLLERS
from ..sweep.bench import Sweep
from .claims import CLAIMS as CLAIMS  # re-exported, as each name below: defined in claims, tables, statistics
from .claims import KINDS as KINDS
from .claims import MAX_SEEDS_LIMIT as MAX_SEEDS_LIMIT
from .claims import PAPER_ROUNDING as PAPER_ROUNDING
from .claims import Claim as Claim
from .claims import Rule, load_rule
from .claims import Verdict as Verdict
from .claims import claimed_scenarios as claimed_scenarios
from .claims import evaluate_claim as evaluate_claim
from .claims import load_claims as load_claims
from .claims import nominal_figure as nominal_figure
from .claims import nominal_plant_scenarios as nominal_plant_scenarios
from .claims import paired_ratio as paired_ratio
from .claims import read_claims as read_claims
from .compare import format_report, from_sweep, ratio_pairs
from .statistics import CVAR_LEVEL as CVAR_LEVEL
from .statistics import cvar as cvar
from .statistics import wilson_interval as wilson_interval
from .tables import (
    ARM_PREFIX,
    SATURATION_FAILURE,
    ablation_groups,
    ablation_table,
    arms_table,
    sensitivity_ranking,
    sensitivity_table,
    summary_table,
    verdict_table,
    win_rate_table,
    worst_case_table,
)
from .tables import failed_seeds as failed_seeds
from .tables import failure_count as failure_count
from .tables import sensitivity as sensitivity
from .tables import win_rates as win_rates

__all__ = ["bench_header", "bench_report", "import_dependencies"]


def _rule_text(rule: Rule) -> str:
    """The paragraph before the verdict table: the rule, each column, and the bound on a false pass."""
    return (
        "Each row is computed from this sweep (`benchmarks/claims/paper.toml` lists the claims and fixes the rule). "
        "A ratio claim is *reproduced* when the whole distribution-free interval of the median (order statistics, "
        f"{rule.level:.0%} or the achieved coverage shown) lies within the paper's figure ×/÷ {1 + rule.margin:g}, "
        "narrowed (symmetric in log) for a figure below one so that the band stops at one; *larger* / *smaller "
        "improvement* "
        "when it lies wholly below / above that band (*not reproduced* if it reaches one); *inconclusive* "
        f"otherwise; *too few seeds* below {rule.min_seeds}. *power*: the probability that the rule says "
        "*reproduced* at this many seeds if the population were the observed one with its median moved to the "
        "paper's figure (a bootstrap of the log-ratios, seeded), with its 95 % percentile interval over "
        "resamples of the seeds; where the interval lies wholly outside the band the figure is far from the "
        f"paper and no power is given. *seeds for {rule.power_target:.0%} power*: for a row the seeds leave "
        f"open, the fewest seeds from which on that power stays at {rule.power_target:.0%} (the same bootstrap); "
        f'"> {rule.max_seeds}" on any row where {rule.max_seeds} seeds, the most the bench is taken to run, '
        "would not: that claim cannot read *reproduced* at its spread. *interval to the band*: the gap from "
        "the interval's nearer end to the band, or how far inside it or past its edge the interval reaches. "
        "Where the population's median lies outside the band the rule says *reproduced* with probability at "
        f"most (1 − coverage)/2 ≤ {(1 - rule.level) / 2:.1%}, whatever the distribution: the interval would "
        "have to miss the median wholly on one side (`nlhinf.analysis.statistics`). *nominal plant*: the same "
        "ratio on the one plant whose every parameter is nominal, as the paper simulated it, against the "
        "paper's figure at its rounding (± 0.025)."
    )


def _opening(sweep: Sweep, robustness: dict[str, str] | None, nominal: Sweep | None = None) -> list[str]:
    """The report's first sections: the verdicts, the robustness summaries, the summary, the ablations, failures."""
    sections: list[str] = []
    verdicts = verdict_table(sweep, nominal=nominal)
    if verdicts:
        sections += [
            "## Verdicts on the paper's claims",
            "",
            _rule_text(load_rule()),
            "",
            verdicts,
            "",
        ]
    for section in (robustness or {}).values():
        sections += [section, ""]
    sections += [
        "## Summary",
        "",
        "Median (distribution-free 95 % interval, order statistics; its coverage where fewer seeds cannot reach "
        "95 %) over seeds of the paired peak-error ratio, the largest peak over the joints (dimensionless; below "
        "one: the first controller's peak error is smaller). Per-joint tables follow.",
        "",
        summary_table(sweep),
        "",
    ]
    if any(name.startswith(ARM_PREFIX) for name in sweep.scenarios):
        sections += [
            "## The paper's ranking on each arm",
            "",
            "Per real arm, the ratios above with whether the RNL PID could be designed (alpha over the bound box "
            "below one), the control weight R and, ratio by ratio, whether the paper's ordering holds (the "
            "interval below one), is reversed (above one) or is not shown (the interval holds one).",
            "",
            arms_table(sweep),
            "",
        ]
    for base, names in ablation_groups(sweep).items():
        sections += [
            f"## Ablation: `{base}`",
            "",
            "Each row changes one ingredient of the first (`base = ...` in its file); a controller that a row does "
            "not run contributes its runs of the first row, which are the same bit for bit. *predicted*: the "
            "boundary-layer check of the RNL PID at the states each seed's run is predicted to visit "
            "(`python -m nlhinf check SCENARIO --seeds N`); *marginal* seeds lie within 5 % of the edge. "
            "Ratios: median (order-statistic 95 % interval) over the seeds where neither run diverged.",
            "",
            ablation_table(sweep, names),
            "",
        ]
    if sweep.failed:
        sections += [f"{len(sweep.failed)} runs failed:", ""]
        sections += [f"- {r.scenario} {r.controller} seed {r.seed}: {r.error}" for r in sweep.failed] + [""]
    sections += _diverged_at_start(sweep)
    return sections


def _diverged_at_start(sweep: Sweep) -> list[str]:
    """The runs that diverged at their first sample, by name and reason: they have no metrics and no trace."""
    rows = [r for r in sweep.rows if r.diverged and r.metrics.diverged_time == 0.0]
    if not rows:
        return []
    lines = [f"{len(rows)} runs diverged at their first sample (t = 0; no metrics, no error trace):", ""]
    lines += [f"- {r.scenario} {r.controller} seed {r.seed}: {r.metrics.diverged_reason}" for r in rows]
    return lines + [""]


def _scenario_tables(comp, ranked, echo: Callable[[str], None] | None) -> list[str]:
    """One scenario's tables: per metric and joint, worst cases, win rates and the sensitivity ranking."""
    text = format_report(comp, ci=True)
    if echo is not None:
        echo(text + "\n")
    sections = [
        text,
        "",
        f"Worst cases over the seeds (all joints' largest peak; a failure is a divergence or more than "
        f"{SATURATION_FAILURE:.0%} of the periods clipped by a torque limit):",
        "",
        worst_case_table(comp),
        "",
        "Paired outcomes: seeds where the row's controller has the lower all-joint peak (a run that diverges "
        "loses), with 95 % Wilson intervals:",
        "",
        win_rate_table(comp),
        "",
    ]
    sens = sensitivity_table(comp, ranked=ranked)
    if sens:
        sections += [
            "Sensitivity: the plant parameters whose drawn factor most orders each controller's all-joint peak "
            "error over the seeds (Spearman rank correlation, p-value; few seeds give wide uncertainty):",
            "",
            sens,
            "",
        ]
    return sections


def _traces(sweep: Sweep, name: str, joints: int) -> tuple[int | None, dict[str, dict]]:
    """The error traces of one seed of a scenario, by controller, and that seed (None if no run kept one).

    The seed is read from the runs that carry the traces (a resumed sweep may hold traces of more than one
    seed: the one traced for the most controllers is shown, the smallest of a tie). Each trace's error is
    shaped (samples, joints): a run that diverged at its first sample keeps an empty trace, which is left out.
    """
    held = [r for r in sweep.rows if r.scenario == name and r.trace is not None and r.controller in CONTROLLERS]
    if not held:
        return None, {}
    count: dict[int, int] = {}
    for r in held:
        count[r.seed] = count.get(r.seed, 0) + 1
    seed = min(count, key=lambda s: (-count[s], s))
    traces = {}
    for r in held:
        if r.seed != seed:
            continue
        t = np.asarray(r.trace["t"], dtype=float).reshape(-1)
        if len(t):
            traces[r.controller] = {"t": t, "e": np.asarray(r.trace["e"], dtype=float).reshape(len(t), joints)}
    return seed, {c: traces[c] for c in CONTROLLERS if c in traces}


def _scenario_figures(sweep: Sweep, name: str, sc, comp, ranked, out: Path) -> list[tuple[str, Callable, tuple]]:
    """One scenario's figures (error traces of its first seed, the ratios, the sensitivity), each as
    (markdown alt text, the plotting function, its arguments), for :func:`_draw`."""
    from . import plots

    joints, figures = sc.robot.joints, []
    seed, traces = _traces(sweep, name, len(joints))
    if len(traces) > 1:
        args = (traces, joints, f"{name}: tracking error, seed {seed}", out / f"{name}-errors.png")
        figures.append((f"tracking error, {name}", plots.error_traces, args))
    ratios = {f"{CONTROLLERS[a].label} / {CONTROLLERS[b].label}": comp.ratio(a, b) for a, b in ratio_pairs()}
    ratios = {k: v for k, v in ratios.items() if np.isfinite(v).any()}
    if ratios:
        args = (ratios, joints, f"{name}: paired peak-error ratios", out / f"{name}-ratios.png")
        figures.append((f"peak-error ratios, {name}", plots.ratio_boxplots, args))
    if ranked:
        args = (ranked, f"{name}: sensitivity to the plant's parameters", out / f"{name}-sensitivity.png")
        figures.append((f"sensitivity, {name}", plots.sensitivity_bars, args))
    return figures


def _why(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {exc}".splitlines()[0]


def _draw_one(figure: tuple[str, Callable, tuple]) -> tuple[str | None, str]:
    """Draw one figure: the PNG's file name and "", or None and why it could not be drawn."""
    _, fn, args = figure
    try:
        return Path(fn(*args)).name, ""
    except Exception as exc:  # the runs are computed: a plot that cannot be drawn must not lose the report
        return None, _why(exc)


def _draw_share(conn, figures: list) -> None:
    """A forked process's share of :func:`_draw`: the outcomes, or None if a Ctrl-C (or SIGTERM) cut it."""
    try:
        outcomes = [_draw_one(f) for f in figures]
    except BaseException:  # noqa: BLE001 - the parent raises the interrupt itself
        outcomes = None
    conn.send(outcomes)
    conn.close()


def _draw(figures: list[tuple[str, Callable, tuple]]) -> list[tuple[str | None, str]]:
    """:func:`_draw_one` of every figure, in order. Where the platform forks and has cores to spare, forked
    processes draw a share each beside this one (matplotlib draws on one core; the figures are independent).

    Raises
    ------
    KeyboardInterrupt
        If a Ctrl-C (or SIGTERM) cut the drawing here or in a drawing process.
    """
    import multiprocessing as mp
    import os

    n = min(len(figures), os.cpu_count() or 1)
    if n < 2 or "fork" not in mp.get_all_start_methods() or mp.current_process().daemon:
        return [_draw_one(f) for f in figures]
    ctx, shares, children = mp.get_context("fork"), [list(range(i, len(figures), n)) for i in range(n)], []
    try:
        for share in shares[1:]:
            recv, send = ctx.Pipe(duplex=False)
            child = ctx.Process(target=_draw_share, args=(send, [figures[i] for i in share]), daemon=True)
            child.start()
            send.close()
            children.append((child, recv))
        outcomes = dict(zip(shares[0], [_draw_one(figures[i]) for i in shares[0]]))
        for share, (_, recv) in zip(shares[1:], children):
            try:
                got = recv.recv()
            except EOFError:
                got = [(None, "the process that drew it died")] * len(share)
            if got is None:
                raise KeyboardInterrupt
            outcomes.update(zip(share, got))
        return [outcomes[i] for i in range(len(figures))]
    except BaseException:  # a Ctrl-C here: the shares still drawing are abandoned
        for child, _ in children:
            child.kill()
        raise
    finally:
        for child, recv in children:
            child.join()
            recv.close()


def _plot_sections(names: list[str], figures: dict[str, list], failures: list[str] | None) -> dict[str, list[str]]:
    """Each scenario's markdown images, drawn together (:func:`_draw`); a note in their place where one failed
    (``figures[name]`` a string: why its figures could not be listed), its line appended to ``failures``."""
    listed = [(name, f) for name in names if not isinstance(figures[name], str) for f in figures[name]]
    drawn = dict(zip(range(len(listed)), _draw([f for _, f in listed])))
    sections: dict[str, list[str]] = {name: [] for name in names}
    why: dict[str, str] = {name: figures[name] for name in names if isinstance(figures[name], str)}
    for i, (name, (alt, _, _)) in enumerate(listed):
        png, error = drawn[i]
        if error:
            why.setdefault(name, error)
        sections[name] += [f"![{alt}]({png})", ""]
    for name in names:
        if name in why:
            sections[name] = [f"(The plots of {name} could not be drawn: {why[name]}.)", ""]
            if failures is not None:
                failures.append(f"the plots of {name} could not be drawn ({why[name]})")
    return sections


def import_dependencies() -> None:
    """Import what :func:`bench_report` computes and draws with (``scipy.stats``, matplotlib), ahead of it.

    For a caller with time to spare before the report (the bench, while its
    workers run the sweep): the report's own imports then find them loaded.
    """
    import scipy.stats  # noqa: F401

    from . import plots  # noqa: F401


def bench_header(command: str, sweep: Sweep, workers: int) -> str:
    """The report's first line: the command, the runs and their wall time, and the machine that ran them."""
    import os
    import platform

    import mujoco

    from .._version import __version__

    return (
        f"Command: `{command}`; {len(sweep.rows)} runs in {sweep.wall_s:.0f} s with {workers or os.cpu_count()} "
        f"workers on {platform.machine()} ({os.cpu_count()} cores), Python {platform.python_version()}, "
        f"MuJoCo {mujoco.__version__}, nlhinf {__version__}."
        + (" **Interrupted: partial results.**" if sweep.interrupted else "")
    )


def bench_report(
    sweep: Sweep,
    *,
    header: str,
    out: Path,
    plots: bool = True,
    speed: str | None = None,
    echo: Callable[[str], None] | None = None,
    robustness: dict[str, str] | None = None,
    nominal: Sweep | None = None,
    plot_failures: list[str] | None = None,
) -> str:
    """The whole report.md text (and its PNG plots under ``out``) for a sweep.

    Parameters
    ----------
    header : str
        The command and machine line(s) that open the report.
    out : Path
        Folder for the plots.
    speed : str, optional
        The speed table (markdown), appended at the end.
    echo : callable, optional
        Receives each scenario's tables as they are made (the CLI prints them).
    robustness : dict of str to str, optional
        Robustness summaries by scenario (:func:`nlhinf.analysis.robustness.summary_section`), set near the top.
    nominal : Sweep, optional
        One seed of :func:`nominal_plant_scenarios`: the verdict table's nominal-plant column.
    plot_failures : list, optional
        Receives one line per scenario whose plots raised (the report holds a note in their place), so that
        the caller can say so and exit non-zero.
    """
    sections = ["# nlhinf benchmark report", "", header, "", *_opening(sweep, robustness, nominal)]
    tables: dict[str, list[str]] = {}
    figures: dict[str, list | str] = {}
    for name, sc in sweep.scenarios.items():
        comp = from_sweep(sweep, name)
        ranked = sensitivity_ranking(comp)
        tables[name] = _scenario_tables(comp, ranked, echo)
        if plots:
            try:
                figures[name] = _scenario_figures(sweep, name, sc, comp, ranked, out)
            except Exception as exc:  # as a figure that cannot be drawn (_plot_sections)
                figures[name] = _why(exc)
    images = _plot_sections(list(tables), figures, plot_failures) if plots else {}  # every scenario's at once
    for name in tables:
        sections += tables[name] + images.get(name, [])
    if speed:
        sections += [
            "## Speed",
            "",
            "Simulated seconds per wall-clock second, one process; in parentheses the fraction of the bare "
            "plant's speed (MuJoCo stepping the same model with zero torque, one `mj_step` call at a time, "
            "measured in the same process). Reproduce: `python benchmarks/speed.py` (best of 3 repeats).",
            "",
            speed,
            "",
        ]
    return "\n".join(sections)
