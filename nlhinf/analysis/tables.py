"""The report's tables, computed from a sweep (or one scenario's comparison): as data (:class:`Table`), or
its markdown.

* the **verdict table** (:func:`verdict_table`): each claim of the paper
  listed in ``benchmarks/claims/paper.toml`` (:mod:`nlhinf.analysis.claims`), the paper's figure, this sweep's
  figure (median, order-statistic interval, seeds, scenario) and a verdict under the equivalence rule;
* the **ablation tables** (:func:`ablation_table`): a scenario and every
  scenario of the sweep derived from it by changing only its robust term
  (``base = ...``), with the RNL PID's diverged count, what the boundary-layer
  check (:mod:`nlhinf.design.boundary_layer`) predicted seed by seed, and the RNL PID
  / NL PID peak ratio;
* the **summary** (:func:`summary_table`) and the cross-robot table of the real arms (:func:`arms_table`);
* per scenario, the worst cases (:func:`worst_case_table`), the paired win rates (:func:`win_rate_table`) and
  the sensitivity to the plant's parameters (:func:`sensitivity_table`).

Their statistics are :mod:`nlhinf.analysis.statistics`'; :mod:`nlhinf.analysis.report` assembles them.
Each is a :class:`~nlhinf.table.Table`, rendered to markdown in one place; its columns are selected as data.
"""

from __future__ import annotations

import numpy as np

from ..control.controllers import CONTROLLERS, capable
from ..control.design import alpha_holds
from ..model.scenario import Scenario
from ..sweep.bench import Sweep
from ..table import Table as Table  # moved to nlhinf/table.py; importable here as before
from .claims import (
    Claim,
    Rule,
    Verdict,
    comparison_for,
    diverged_count,
    evaluate_claim,
    load_claims,
    load_rule,
    nominal_figure,
    paired_ratio,
    ratio_text,
)
from .compare import Comparison, from_sweep, ratio_pairs
from .statistics import CVAR_LEVEL, cvar, median_ci, ratio_band, wilson_interval

__all__ = [
    "ablation",
    "ablation_table",
    "summary",
    "summary_table",
    "arms_table",
    "ARM_PREFIX",
    "sensitivity_table",
    "strongest_parameters",
    "verdict_table",
    "verdicts",
    "win_rate_table",
    "win_rates",
    "wins",
    "worst_case_table",
    "worst_cases",
]


def _percent(x: float) -> str:
    return f"{x:.0%}" if np.isfinite(x) else "–"


def _power_cells(v: Verdict, rule: Rule) -> tuple[str, str, str]:
    """A ratio row's power (with its interval), seeds for the target and distance to the band, as cells."""
    if v.claim.kind != "ratio" or not v.side:
        return "–", "–", "–"
    power = (
        "far from the paper"
        if v.far
        else f"{v.power:.0%} ({v.power_low:.0%}–{v.power_high:.0%})"
        if np.isfinite(v.power)
        else "–"
    )
    seeds = (
        f"> {rule.max_seeds}: the band is too narrow for the spread"
        if not v.reachable
        else str(v.seeds_needed)
        if v.seeds_needed is not None
        else "–"
    )
    return power, seeds, f"{v.distance:.2g} {v.side}"


def verdict_table(
    sweep: Sweep, claims: list[Claim] | None = None, rule: Rule | None = None, nominal: Sweep | None = None
) -> str:
    """:func:`verdicts` in markdown ("" where the sweep tests no claim)."""
    table = verdicts(sweep, claims, rule, nominal)
    return "" if table is None else table.markdown()


def verdicts(
    sweep: Sweep, claims: list[Claim] | None = None, rule: Rule | None = None, nominal: Sweep | None = None
) -> Table | None:
    """The paper's claims that this sweep tests, under the equivalence ``rule`` (None where it tests none).

    Columns: the paper's figure and the rule's band, this sweep's median with its order-statistic interval
    and that interval's achieved coverage, the rule's power at these seeds with its interval (or "far from
    the paper"), the seeds that reach the power target (an open row's; "> max_seeds" on any row that cannot),
    the distance of the interval to the band, the verdict, and the claim on the nominal plant
    (``nominal``: a sweep of :func:`nominal_plant_scenarios`, one seed).
    """
    rule = rule or load_rule()
    rows = [v for c in (claims if claims is not None else load_claims()) if (v := evaluate_claim(c, sweep, rule))]
    if not rows:
        return None
    columns = (
        "claim of the paper (section)", "paper (band)", "this benchmark: median (interval)", "coverage",
        "power (interval)", f"seeds for {rule.power_target:.0%} power", "interval to the band", "verdict",
        "nominal plant", "why",
    )  # fmt: skip
    cells = []
    for v in rows:
        c = v.claim
        if c.kind == "ratio":
            a, b = ratio_band(c.paper, rule.margin if c.margin is None else c.margin)
            paper = f"{c.paper:g} ({a:.3g}–{b:.3g})"
        else:
            paper = "fails" if c.kind == "fails" else "every joint < 1"
        why = c.reason if v.verdict == c.expect else f"(differs from the committed results' verdict, {c.expect!r})"
        row = (paper, v.figure, _percent(v.coverage), *_power_cells(v, rule))
        cells.append((f"{c.claim} ({c.section})", *row, f"**{v.verdict}**", nominal_figure(c, nominal), why))
    return Table(columns, tuple(cells))


def _predicted(sweep: Sweep, scenario: str, checked: str) -> tuple[str, bool]:
    """Predicted outcomes of a scenario's seeds by the boundary-layer check, and whether every decided seed
    agrees with its run of ``checked`` (the controller the check predicts: the RNL PID)."""
    comp = from_sweep(sweep, scenario)
    verdicts = sweep.layer.get(scenario, {})
    if not verdicts:
        return "-", True
    counts: dict[str, int] = {}
    agree = True
    for seed, v in verdicts.items():
        counts[v.verdict] = counts.get(v.verdict, 0) + 1
        run = comp.runs.get((checked, seed))
        if run is not None and v.verdict in ("stable", "diverges", "chatters"):
            agree &= (v.verdict == "diverges") == run.diverged
    order = ("diverges", "stable", "chatters", "marginal")
    return ", ".join(f"{counts[k]} {k}" for k in order if k in counts), agree


def ablation_groups(sweep: Sweep) -> dict[str, list[str]]:
    """Base scenario -> [base, its derived scenarios that change only the robust term], for bases in the sweep."""
    groups: dict[str, list[str]] = {}
    for name, sc in sorted(sweep.scenarios.items(), key=lambda item: item[1].description):
        if sc.base in sweep.scenarios:
            groups.setdefault(sc.base, [sc.base]).append(name)
    return groups


def ablation_table(sweep: Sweep, names: list[str]) -> str:
    """:func:`ablation` in markdown."""
    return ablation(sweep, names).markdown()


def ablation(sweep: Sweep, names: list[str]) -> Table:
    """The table of one ablation: a base scenario, then each scenario derived from it.

    Per row: the RNL PID's diverged count and what the boundary-layer check
    predicted, the RNL PID / NL PID ratio over all joints, and the NL PID /
    linear PID ratio at the first joint and over all joints. A controller a
    row does not run (it changes nothing that controller reads) contributes
    its runs in the base.
    """
    first = sweep.scenarios[names[0]].robot.joints[0]
    # the controller the boundary-layer check predicts, the one it extends, and the paper's baseline
    r = capable("boundary_layer")[0]
    p, base = CONTROLLERS[r].extends, capable("baseline")[0]
    R, P, B = (CONTROLLERS[c].label for c in (r, p, base))
    columns = (
        "scenario", "what changes", "seeds", f"{R} diverged", "predicted (boundary-layer check)", "agrees",
        f"{R} / {P}, all joints", f"{P} / {B}, {first}", f"{P} / {B}, all joints",
    )  # fmt: skip
    rows = []
    for name in names:
        sc = sweep.scenarios[name]
        comp = comparison_for(sweep, name, r)
        k, n = diverged_count(comp, r)
        predicted, agree = _predicted(sweep, name, r) if n else ("-", True)
        cells = [
            "as the base"
            if sc.base is not None and all(sc.runs_as_base(CONTROLLERS[c].reads) for c in (a, b))
            else ratio_text(*median_ci(paired_ratio(sweep, name, a, b, j)))
            for a, b, j in ((r, p, "all"), (p, base, first), (p, base, "all"))
        ]
        what = "the base" if sc.base is None or sc.base not in sweep.scenarios else sc.description
        diverged, agrees = (f"{k} of {n}" if n else "-"), ("yes" if agree else "**no**")
        rows.append((f"`{name}`", what, str(len(sweep.seeds[name])), diverged, predicted, agrees, *cells))
    return Table(columns, tuple(rows))


#: A run fails when it diverges or when its torque limit clips more than this fraction of its periods.
SATURATION_FAILURE = 0.05


def _overall_peak(comp: Comparison, controller: str) -> np.ndarray:
    """Largest peak |e| over the joints, per seed; NaN for a run that diverged or is absent."""
    return comp.metric(controller, "peak_error").max(axis=1)


def failed_seeds(comp: Comparison, controller: str) -> tuple[list[int], int]:
    """(seeds whose run failed, runs) of a controller: diverged, or saturated more than :data:`SATURATION_FAILURE`."""
    failed, n = [], 0
    for s in comp.seeds:
        run = comp.runs.get((controller, s))
        if run is None:
            continue
        n += 1
        sat = max((v for v in run.metrics.of("saturation").values() if v is not None), default=0.0)
        if run.diverged or sat > SATURATION_FAILURE:
            failed.append(s)
    return failed, n


def failure_count(comp: Comparison, controller: str) -> tuple[int, int]:
    """(failed runs, runs) of a controller (:func:`failed_seeds`)."""
    failed, n = failed_seeds(comp, controller)
    return len(failed), n


def worst_case_table(comp: Comparison) -> str:
    """:func:`worst_cases` in markdown."""
    return worst_cases(comp).markdown()


def worst_cases(comp: Comparison) -> Table:
    """Per controller: median, max and CVaR (10 %) of the all-joint peak error, and the failure rate."""
    columns = (
        "controller", "median peak (rad)", "max (rad)", f"CVaR {CVAR_LEVEL:.0%} (rad)", "failures (95 % interval)",
    )  # fmt: skip
    rows = []
    for c, cls in CONTROLLERS.items():
        if not any(k[0] == c for k in comp.runs):
            continue
        peaks = _overall_peak(comp, c)
        finite = peaks[np.isfinite(peaks)]
        k, n = failure_count(comp, c)
        lo, hi = wilson_interval(k, n)
        med = f"{np.median(finite):.3g}" if len(finite) else "n/a"
        mx = f"{finite.max():.3g}" if len(finite) else "n/a"
        tail = f"{cvar(peaks):.3g}" if len(finite) else "n/a"
        rows.append((cls.label, med, mx, tail, f"{k} of {n} ({lo:.2f}–{hi:.2f})"))
    return Table(columns, tuple(rows))


def win_rates(comp: Comparison, a: str, b: str) -> tuple[int, int]:
    """Seeds where ``a`` beats ``b`` (finished with a lower all-joint peak, or finished where ``b`` diverged),
    of the seeds where both ran and at least one finished."""
    pa, pb = _overall_peak(comp, a), _overall_peak(comp, b)
    wins = n = 0
    for s, x, y in zip(comp.seeds, pa, pb):
        if (a, s) not in comp.runs or (b, s) not in comp.runs or (np.isnan(x) and np.isnan(y)):
            continue
        n += 1
        wins += bool(np.isfinite(x) and (np.isnan(y) or x < y))
    return wins, n


def win_rate_table(comp: Comparison) -> str:
    """:func:`wins` in markdown."""
    return wins(comp).markdown()


def wins(comp: Comparison) -> Table:
    """Paired win rate of each controller (row) over each other (column), with 95 % Wilson intervals."""
    names = [c for c in CONTROLLERS if any(k[0] == c for k in comp.runs)]
    rows = []
    for a in names:
        cells = []
        for b in names:
            if a == b:
                cells.append("–")
                continue
            k, n = win_rates(comp, a, b)
            lo, hi = wilson_interval(k, n)
            cells.append(f"{k}/{n} ({lo:.2f}–{hi:.2f})" if n else "n/a")
        rows.append((CONTROLLERS[a].label, *cells))
    return Table(("wins of ↓ over →", *(CONTROLLERS[c].label for c in names)), tuple(rows))


def sensitivity(comp: Comparison, controller: str) -> list[tuple[str, float, float]]:
    """Plant parameters ranked by how strongly their drawn factor orders the controller's all-joint peak error.

    Spearman's rank correlation between each randomised parameter's factor and
    the peak over the seeds that finished: ``(parameter, rho, p-value)``,
    strongest first (empty with fewer than four finished seeds).
    """
    from scipy.stats import spearmanr

    sc = comp.scenario
    peaks = _overall_peak(comp, controller)
    keep = np.isfinite(peaks)
    if keep.sum() < 4 or not sc.uncertainty.parameters:
        return []
    factors = np.array([[sc.factors(s)[p] for p in sc.uncertainty.parameters] for s in comp.seeds])[keep]
    out = []
    for j, name in enumerate(sc.uncertainty.parameters):
        rho, p = spearmanr(factors[:, j], peaks[keep])
        out.append((name, float(rho), float(p)))
    return sorted(out, key=lambda r: -abs(r[1]) if np.isfinite(r[1]) else 0.0)


def sensitivity_ranking(comp: Comparison) -> dict[str, list[tuple[str, float, float]]]:
    """:func:`sensitivity` of every controller that has one, by controller (for the table and the plot)."""
    ranked = {c: sensitivity(comp, c) for c in CONTROLLERS}
    return {c: r for c, r in ranked.items() if r}


def sensitivity_table(comp: Comparison, top: int = 3, ranked: dict | None = None) -> str:
    """:func:`strongest_parameters` in markdown ("" where no controller has a ranking)."""
    table = strongest_parameters(comp, top, ranked)
    return table.markdown() if table.rows else ""


def strongest_parameters(comp: Comparison, top: int = 3, ranked: dict | None = None) -> Table:
    """Per controller, the ``top`` parameters that most order its peak error (Spearman rho, p-value).

    ``ranked`` is :func:`sensitivity_ranking` of ``comp`` if already computed.
    """
    if ranked is None:
        ranked = sensitivity_ranking(comp)
    rows = []
    for c, ranking in ranked.items():
        n = int(np.isfinite(_overall_peak(comp, c)).sum())
        cells = ", ".join(f"{name} {rho:+.2f} ({p:.2g})" for name, rho, p in ranking[:top])
        rows.append((CONTROLLERS[c].label, str(n), cells))
    return Table(("controller", "seeds", "strongest parameters: rho (p)"), tuple(rows))


def summary_table(sweep: Sweep) -> str:
    """:func:`summary` in markdown."""
    return summary(sweep).markdown()


#: The summary's last column.
DIVERGED = "diverged (of each controller's runs)"


def _pair_intervals(sweep: Sweep, name: str) -> list[tuple | None]:
    """Per pair of :func:`~nlhinf.analysis.compare.ratio_pairs`, the median and interval of its paired ratio over
    all joints on scenario ``name`` (:func:`~nlhinf.analysis.statistics.median_ci`), or None where a controller
    of the pair did not run there (by its own runs or its base's)."""
    out = []
    for a, b in ratio_pairs():
        ran = all(any(k[0] == c for k in comparison_for(sweep, name, c).runs) for c in (a, b))  # own or the base's
        out.append(median_ci(paired_ratio(sweep, name, a, b)) if ran else None)
    return out


def summary(sweep: Sweep, intervals: dict[str, list] | None = None) -> Table:
    """One row per scenario: seeds, the paired ratios over all joints with their intervals, diverged runs
    (``intervals``: :func:`_pair_intervals` of each scenario, if the caller has them)."""
    pairs = ratio_pairs()
    columns = ("scenario", "seeds", *(f"{CONTROLLERS[a].label} / {CONTROLLERS[b].label}" for a, b in pairs), DIVERGED)
    rows = []
    for name in sweep.scenarios:
        found = intervals[name] if intervals is not None else _pair_intervals(sweep, name)
        cells = ["-" if iv is None else ratio_text(*iv) for iv in found]
        comp = from_sweep(sweep, name)
        diverged = ", ".join(
            f"{CONTROLLERS[c].label} {k}/{n}" for c in CONTROLLERS for k, n in [diverged_count(comp, c)] if n and k
        )
        rows.append((f"`{name}`", str(len(sweep.seeds[name])), *cells, diverged or "none"))
    return Table(columns, tuple(rows))


#: The bench scenarios of the real arms (one per arm, ``benchmarks/scenarios/arm_ROBOT.toml``) start so.
ARM_PREFIX = "arm_"
#: Each arm scenario's alpha over its bound box, by the scenario's content hash.
_ALPHA: dict[str, float] = {}


def _weight(sc: Scenario) -> str:
    """The scenario's R as written: ``r I`` for a scalar weight, ``diag(r1, ..., rn)`` otherwise (3 digits)."""
    R = sc.weights.R
    d = np.diag(R)
    if np.array_equal(R, np.diag(d)) and np.all(d == d[0]):
        return f"{d[0]:.3g} I"
    if np.array_equal(R, np.diag(d)):
        return "diag(" + ", ".join(f"{r:.3g}" for r in d) + ")"
    return "full matrix"


def _ordering(intervals: list[tuple | None]) -> str:
    """Whether the paper's ordering holds on an arm, ratio by ratio (NL PID / NL PD, RNL PID / NL PID, NL PID /
    linear PID, each below 1 in the paper): "holds" where the ratio's interval lies below 1, "reversed" where it
    lies above, "not shown" where it holds 1, "–" where the ratio was not measured (a controller not run, or no
    seed finished both). Decided on the intervals' numbers (an arm's :func:`_pair_intervals`), not on their
    rounded text (an upper end of 0.9996 prints as 1.000 and still lies below one)."""
    said = []
    for iv in intervals[:3]:
        _, low, high, n = (0.0, 0.0, 0.0, 0) if iv is None else iv
        said.append("–" if n == 0 else "holds" if high < 1 else "reversed" if low > 1 else "not shown")
    return ", ".join(said)


def arms_table(sweep: Sweep) -> str:
    """The cross-robot table: per real arm (each ``arm_*`` scenario of the sweep) the summary's paired ratios
    of the peak errors over all joints, whether the RNL PID could be designed (alpha over the scenario's bound
    box, :func:`nlhinf.control.bounds.box_alpha`), the control weight R the design used (per joint where the
    scenario gives a diagonal R), whether the paper's ordering holds ratio by ratio, and the diverged runs;
    empty where the sweep has no arm."""
    from ..control.bounds import box_alpha

    intervals = {name: _pair_intervals(sweep, name) for name in sweep.scenarios}  # the summary's and the order's
    table = summary(sweep, intervals)
    order = "the paper's ordering (NL PID < NL PD, RNL PID < NL PID, NL PID < linear PID)"
    columns = ("robot (joints)", *table.columns[:-1], "RNL PID designable", "control weight R", order, DIVERGED)
    rows = []
    for name, row in zip(sweep.scenarios, table.rows, strict=True):
        if not name.startswith(ARM_PREFIX):
            continue
        sc = sweep.scenarios[name]
        key = sc.content_hash  # every file the scenario reads: alpha is a function of it (docs rebuild often)
        a = _ALPHA[key] if key in _ALPHA else _ALPHA.setdefault(key, box_alpha(sc, sc.nominal_model()))
        box = f"α = {a:.3g} over the box of {len(sc.uncertainty.bound_parameters)} parameters"
        designable = f"yes, {box}" if alpha_holds(a) else f"no: {box} (≥ 1)"
        robot = f"`{sc.robot.name}` ({sc.robot.n})"
        rows.append((robot, *row[:-1], designable, _weight(sc), _ordering(intervals[name]), row[-1]))
    return Table(columns, tuple(rows)).markdown()
