"""The benchmark report (``report.md``): verdicts on the paper's claims, ablations, tables and plots.

Everything in it is computed from one :class:`~nlhinf.sweep.bench.Sweep`:

* the **verdict table** (:func:`verdict_table`): each claim of the paper
  listed in ``benchmarks/claims/paper.toml``, the paper's figure, this sweep's
  figure (median, order-statistic interval, seeds, scenario) and a verdict under the equivalence rule;
* the **ablation tables** (:func:`ablation_table`): a scenario and every
  scenario of the sweep derived from it by changing only its robust term
  (``base = ...``), with the RNL PID's diverged count, what the boundary-layer
  check (:mod:`nlhinf.design.boundary_layer`) predicted seed by seed, and the RNL PID
  / NL PID peak ratio;
* per scenario, the tables of :func:`nlhinf.analysis.compare.format_report` and the
  error-trace and ratio plots of :mod:`nlhinf.analysis.plots`.
"""

from __future__ import annotations

import dataclasses
import math
import re
import tomllib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..control.registry import CONTROLLERS, capable
from ..errors import ClaimsError
from ..model.data import CLAIMS_DIR, SCENARIO_DIR, toml_file
from ..model.scenario import Scenario
from ..sweep.bench import Sweep
from .compare import Comparison, format_report, from_sweep, interval_note, median_ci, ratio_pairs
from .statistics import (
    band_distance,
    bootstrap_power,
    equivalence_verdict,
    median_interval,
    min_seeds_for_level,
    power_interval,
    ratio_band,
    seeds_for_power,
)

__all__ = [
    "CLAIMS",
    "Claim",
    "Rule",
    "KINDS",
    "MAX_SEEDS_LIMIT",
    "Verdict",
    "ablation_table",
    "bench_header",
    "bench_report",
    "claimed_scenarios",
    "cvar",
    "evaluate_claim",
    "import_dependencies",
    "load_claims",
    "load_rule",
    "read_claims",
    "nominal_figure",
    "nominal_plant_scenarios",
    "summary_table",
    "arms_table",
    "ARM_PREFIX",
    "wilson_interval",
    "win_rate_table",
    "win_rates",
    "worst_case_table",
]

#: The claims file shipped beside the scenarios.
CLAIMS = CLAIMS_DIR / "paper.toml"


@dataclass(frozen=True)
class Rule:
    """The equivalence rule of the ratio claims, fixed in the claims file's ``[rule]`` table before any data.

    Attributes
    ----------
    margin : float
        A claim is *reproduced* when the median's whole interval lies within ``paper / (1 + margin)`` ..
        ``paper * (1 + margin)`` (:func:`nlhinf.analysis.statistics.ratio_band`; a claim's own ``margin``
        overrides it).
    level : float
        Confidence level of the order-statistic interval (:func:`nlhinf.analysis.statistics.median_interval`).
    min_seeds : int
        Fewer finite ratios than this: *too few seeds*.
    power_target : float
        The power asked of a claim: an *inconclusive* row says the seeds that reach it.
    max_seeds : int
        The most seeds the bench is taken to run for a claim: a claim that does not reach
        ``power_target`` by then cannot read *reproduced*, and its row says so.
    """

    margin: float = 0.30
    level: float = 0.95
    min_seeds: int = 6
    power_target: float = 0.8
    max_seeds: int = 256


@dataclass(frozen=True)
class Claim:
    """One claim of the paper (a row of ``benchmarks/claims/paper.toml``; see its header)."""

    claim: str
    section: str
    kind: str
    scenario: str
    paper: float
    expect: str
    reason: str
    num: str = ""
    den: str = ""
    joint: str = "all"
    controller: str = ""
    margin: float | None = None


@dataclass(frozen=True)
class Verdict:
    """A claim evaluated on a sweep: the figure as text, the seeds it rests on, and the verdict.

    For a ratio claim also the interval's achieved coverage, the rule's power at these seeds with its
    interval (NaN where the interval lies wholly outside the band: ``far``), the seeds that reach the
    rule's power target (an *inconclusive* or *too few seeds* row; None otherwise or past ``max_seeds``),
    whether ``max_seeds`` reach it at all, and the distance of the interval to the band with its side
    (:func:`nlhinf.analysis.statistics.band_distance`); NaN for the other kinds.
    """

    claim: Claim
    figure: str
    seeds: int
    verdict: str
    coverage: float = float("nan")
    power: float = float("nan")
    power_low: float = float("nan")
    power_high: float = float("nan")
    far: bool = False
    seeds_needed: int | None = None
    reachable: bool = True
    distance: float = float("nan")
    side: str = ""


#: The kinds of claim (the claims file's header says what each measures).
KINDS = ("ratio", "fails", "all_joints_below_one")
#: The fields every claim has, and those each kind reads besides (no other key is accepted).
_COMMON = ("claim", "section", "kind", "scenario", "paper", "expect", "reason")
_KIND_FIELDS = {
    "ratio": ("num", "den", "joint", "margin"),
    "fails": ("controller",),
    "all_joints_below_one": ("num", "den"),
}
_REQUIRED = {"ratio": ("num", "den"), "fails": ("controller",), "all_joints_below_one": ("num", "den")}
#: The verdicts a claim of each kind can be expected to have.
_VERDICTS = {
    "ratio": ("reproduced", "larger improvement", "smaller improvement", "not reproduced", "inconclusive",
              "too few seeds"),
    "fails": ("reproduced", "not reproduced"),
    "all_joints_below_one": ("reproduced", "not reproduced"),
}  # fmt: skip
_FIGURE_FIELDS = ("robot", "num", "den", "text")
#: The most seeds ``max_seeds`` may name: the bootstrap's cost grows with it.
MAX_SEEDS_LIMIT = 4096


def _number(table: dict, key: str, where: str, default: float | None = None) -> float:
    """``table[key]`` as a finite float (not a boolean or a string), ``default`` where absent (None: required)."""
    value = table.get(key, default)
    if value is None:
        raise ClaimsError(f"{where} lacks the field {key!r}")
    try:
        ok = not isinstance(value, bool) and isinstance(value, (int, float)) and math.isfinite(value)
    except OverflowError:  # an integer beyond any float (TOML allows any length)
        ok = False
    if not ok:
        raise ClaimsError(f"{where}: {key} must be a finite number, not {value!r:.40}")
    return float(value)


def _integer(table: dict, key: str, where: str, default: int) -> int:
    value = table.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int):
        raise ClaimsError(f"{where}: {key} must be an integer, not {value!r:.40}")
    return value


def _only(table: object, keys: tuple[str, ...], where: str) -> dict:
    """``table`` if it is a table of ``keys`` only."""
    if not isinstance(table, dict):
        raise ClaimsError(f"{where} must be a table")
    extra = sorted(set(table) - set(keys))
    if extra:
        raise ClaimsError(f"{where} has unknown field {extra[0]!r}")
    return table


def _rule(table: object, where: str) -> Rule:
    """The ``[rule]`` table, each value within what the rule can mean."""
    table, d = _only(table, tuple(f.name for f in dataclasses.fields(Rule)), where), Rule()
    margin = _number(table, "margin", where, d.margin)
    if not margin > 0:
        raise ClaimsError(f"{where}: margin must be positive, not {margin:g}")
    level, target = _number(table, "level", where, d.level), _number(table, "power_target", where, d.power_target)
    for key, value in (("level", level), ("power_target", target)):
        if not 0.0 < value < 1.0:
            raise ClaimsError(f"{where}: {key} must lie strictly between 0 and 1, not {value:g}")
    least = min_seeds_for_level(level)
    min_seeds = _integer(table, "min_seeds", where, d.min_seeds)
    if min_seeds < least:
        raise ClaimsError(
            f"{where}: min_seeds must be at least {least}, the fewest seeds whose interval reaches the level "
            f"{level:g}, not {min_seeds}"
        )
    max_seeds = _integer(table, "max_seeds", where, d.max_seeds)
    if not min_seeds <= max_seeds <= MAX_SEEDS_LIMIT:
        raise ClaimsError(f"{where}: max_seeds must lie within [min_seeds, {MAX_SEEDS_LIMIT}], not {max_seeds}")
    return Rule(margin, level, min_seeds, target, max_seeds)


def _claim(row: object, where: str) -> Claim:
    """One ``[[claim]]`` table: its kind's fields only, shipped scenario, known controllers, figure in range."""
    kind = row.get("kind") if isinstance(row, dict) else None
    if kind not in KINDS:
        raise ClaimsError(f"{where}: kind must be one of {', '.join(KINDS)}, not {kind!r:.40}")
    row = _only(row, _COMMON + _KIND_FIELDS[kind], f"{where} ({kind})")
    for key in _COMMON + _KIND_FIELDS[kind]:
        if key not in row and (key in _COMMON or key in _REQUIRED[kind]):
            raise ClaimsError(f"{where} lacks the field {key!r}")
        if key in row and key not in ("paper", "margin") and not isinstance(row[key], str):
            raise ClaimsError(f"{where}: {key} must be a string, not {row[key]!r:.40}")
    if not toml_file(row["scenario"], SCENARIO_DIR)[0].is_file():
        raise ClaimsError(f"{where}: no shipped scenario {row['scenario']!r}")
    for key in ("num", "den", "controller"):
        if key in row and row[key] not in CONTROLLERS:
            raise ClaimsError(f"{where}: {key} must be one of {', '.join(CONTROLLERS)}, not {row[key]!r}")
    paper = _number(row, "paper", where)
    if kind == "ratio" and not paper > 0:
        raise ClaimsError(f"{where}: paper must be a positive ratio (its band lies about it), not {paper:g}")
    if kind == "fails" and not 0.0 <= paper <= 1.0:
        raise ClaimsError(f"{where}: paper must be a fraction of runs in [0, 1], not {paper:g}")
    if kind == "all_joints_below_one" and paper != 1.0:
        raise ClaimsError(f"{where}: paper must be 1 (the ratio every joint's interval lies below), not {paper:g}")
    margin = _number(row, "margin", where) if "margin" in row else None
    if margin is not None and not margin > 0:
        raise ClaimsError(f"{where}: margin must be positive, not {margin:g}")
    if row["expect"] not in _VERDICTS[kind]:
        raise ClaimsError(f"{where}: expect must be one of {', '.join(_VERDICTS[kind])}, not {row['expect']!r}")
    return Claim(**{**row, "paper": paper, "margin": margin})


def read_claims(path: str | Path | None = None) -> tuple[Rule, list[Claim]]:
    """The rule and the claims of ``path`` (default :data:`CLAIMS`), the whole file validated as a scenario is.

    Raises
    ------
    ClaimsError
        One line naming the first problem: not TOML, an unknown table or field, a margin that is not
        positive, a level or power target outside (0, 1), ``min_seeds`` below the fewest seeds whose interval
        reaches the level, an unknown kind, controller or scenario, a figure outside its kind's range.
    """
    path = Path(CLAIMS if path is None else path)
    where = f"claims file {path.name}"
    try:
        with path.open("rb") as f:
            data = tomllib.load(f)
    except tomllib.TOMLDecodeError as exc:
        raise ClaimsError(f"{where} is not valid TOML: {exc}") from None
    except (OSError, UnicodeDecodeError, RecursionError) as exc:
        raise ClaimsError(f"cannot read {where}: {type(exc).__name__}") from None
    _only(data, ("rule", "claim", "figure"), where)
    rule = _rule(data.get("rule", {}), f"{where}, [rule]")
    rows, figures = data.get("claim", []), data.get("figure", [])
    if not isinstance(rows, list) or not isinstance(figures, list):
        raise ClaimsError(f"{where}: claim and figure must be arrays of tables ([[claim]], [[figure]])")
    claims = [_claim(row, f"{where}, claim {i}") for i, row in enumerate(rows, 1)]
    for i, row in enumerate(figures, 1):
        _only(row, _FIGURE_FIELDS, f"{where}, figure {i}")
        if sorted(row) != sorted(_FIGURE_FIELDS) or not all(isinstance(v, str) for v in row.values()):
            raise ClaimsError(f"{where}, figure {i} must give robot, num, den and text, each a string")
    return rule, claims


def load_claims(path: str | Path | None = None) -> list[Claim]:
    """The claims of ``path`` (default: the shipped claims file), validated (:func:`read_claims`)."""
    return read_claims(path)[1]


def load_rule(path: str | Path | None = None) -> Rule:
    """The equivalence rule of ``path``'s ``[rule]`` table (the defaults of :class:`Rule` where it has none)."""
    return read_claims(path)[0]


def _pair(sweep: Sweep, scenario: str, controller: str) -> Comparison:
    """The comparison holding ``controller``'s runs of ``scenario``: its own, or, if it did not run them and
    changes nothing the controller reads (:meth:`~nlhinf.io.scenario_files.Scenario.runs_as_base`), its base's."""
    comp = from_sweep(sweep, scenario)
    sc = comp.scenario
    if not any(c == controller for c, _ in comp.runs) and sc.runs_as_base(CONTROLLERS[controller].reads):
        if sc.base in sweep.scenarios:
            return _pair(sweep, sc.base, controller)
    return comp


def paired_ratio(sweep: Sweep, scenario: str, num: str, den: str, joint: str = "all") -> np.ndarray:
    """Per-seed peak-error ratio ``num / den`` on ``scenario``'s plants, shape (seeds,); NaN where either diverged.

    ``joint = "all"`` compares the largest peak over the joints.
    """
    a, b = _pair(sweep, scenario, num), _pair(sweep, scenario, den)
    pa, pb = a.metric(num, "peak_error"), b.metric(den, "peak_error")
    if joint == "all":
        return pa.max(axis=1) / pb.max(axis=1)
    j = a.scenario.robot.joints.index(joint)
    return pa[:, j] / pb[:, j]


def _ratio_text(m: float, lo: float, hi: float, k: int) -> str:
    """``median (low–high)``, with the interval's achieved coverage where ``k`` seeds cannot reach 95 %."""
    if k == 0:
        return "n/a"
    if not np.isfinite(lo):
        return f"{m:.3g} (one seed)"
    return f"{m:.3g} ({lo:.3g}–{hi:.3g}{interval_note(k)})"


def _failed(comp: Comparison, controller: str) -> tuple[int, int]:
    runs = [comp.runs[(controller, s)] for s in comp.seeds if (controller, s) in comp.runs]
    return sum(r.diverged for r in runs), len(runs)


def evaluate_claim(claim: Claim, sweep: Sweep, rule: Rule | None = None) -> Verdict | None:
    """The verdict on ``claim`` from ``sweep``, or None if the sweep did not run its scenario.

    A ratio claim is judged by the equivalence ``rule`` (default: the shipped
    claims file's), a ``fails`` claim by the share of diverged runs, and an
    ``all_joints_below_one`` claim by the order-statistic interval at each joint.
    """
    if claim.scenario not in sweep.scenarios:
        return None
    comp = from_sweep(sweep, claim.scenario)
    where = f"`{claim.scenario}`"
    if claim.kind == "fails":
        k, n = _failed(comp, claim.controller)
        verdict = "reproduced" if n and k > n / 2 else "not reproduced"
        return Verdict(claim, f"{k} of {n} runs fail ({where})", n, verdict)
    if claim.kind == "all_joints_below_one":
        level = (rule or load_rule()).level
        meds = [
            median_interval(paired_ratio(sweep, claim.scenario, claim.num, claim.den, j), level)
            for j in comp.scenario.robot.joints
        ]
        better = sum(mi.high < 1.0 for mi in meds if mi.n >= 2)
        n = max((mi.n for mi in meds), default=0)
        cells = ", ".join(f"{mi.median:.3g}" for mi in meds)
        verdict = "reproduced" if better == len(meds) else "not reproduced"
        text = f"interval below one at {better} of {len(meds)} joints; medians {cells} ({where})"
        return Verdict(claim, text, n, verdict)
    return _ratio_verdict(claim, sweep, rule or load_rule())


def _ratio_verdict(claim: Claim, sweep: Sweep, rule: Rule) -> Verdict:
    """A ratio claim under the equivalence rule, with the interval's coverage and the rule's power."""
    where = f"`{claim.scenario}`"
    k_div, n_runs = _failed(_pair(sweep, claim.scenario, claim.num), claim.num)
    if n_runs and k_div > n_runs / 2:
        return Verdict(
            claim, f"{CONTROLLERS[claim.num].label} diverged in {k_div} of {n_runs} ({where})", n_runs, "not reproduced"
        )
    ratios = paired_ratio(sweep, claim.scenario, claim.num, claim.den, claim.joint)
    mi = median_interval(ratios, rule.level)
    margin = rule.margin if claim.margin is None else claim.margin
    verdict = equivalence_verdict(mi.low, mi.high, claim.paper, margin, n=mi.n, min_seeds=rule.min_seeds)
    joint = "all joints" if claim.joint == "all" else claim.joint
    figure = f"{_ratio_text(mi.median, mi.low, mi.high, mi.n)}, {joint}, {mi.n} seeds ({where})"
    power = _power_fields(ratios, claim.paper, margin, rule, verdict) if mi.n >= 2 else {}
    distance, side = band_distance(mi.low, mi.high, ratio_band(claim.paper, margin))
    return Verdict(claim, figure, mi.n, verdict, mi.coverage, distance=distance, side=side, **power)


def _power_fields(ratios: np.ndarray, paper: float, margin: float, rule: Rule, verdict: str) -> dict:
    """The :class:`Verdict` fields of the rule's power (:mod:`nlhinf.analysis.statistics`'s bootstrap).

    The power and its interval only where the interval does not lie wholly outside the band (there the
    figure is far from the paper: a power at the paper's figure answers no question the row asks); the
    seeds that reach the target for a row the seeds leave open; whether ``rule.max_seeds`` reach it, always.
    """
    args = dict(level=rule.level, min_seeds=rule.min_seeds)
    far = verdict in ("larger improvement", "smaller improvement", "not reproduced")
    fields: dict = {"far": far}
    if not far:
        fields["power"] = bootstrap_power(ratios, paper, margin, **args)
        fields["power_low"], fields["power_high"] = power_interval(ratios, paper, margin, **args)
    needed = seeds_for_power(ratios, paper, margin, rule.power_target, max_seeds=rule.max_seeds, **args)
    fields["reachable"] = needed is not None
    if verdict in ("inconclusive", "too few seeds"):
        fields["seeds_needed"] = needed
    return fields


#: The paper's percentages are rounded to 5 points: the nominal plant's ratio agrees within half of that.
PAPER_ROUNDING = 0.05


def nominal_plant_scenarios(scenarios: dict[str, Scenario], claims: list[Claim] | None = None) -> list[Scenario]:
    """The scenarios of the ratio and failure claims (and their bases) with every plant factor at one.

    ``deviation_scale = 0`` makes each seed's plant the nominal one while the
    design keeps its box: one seed of these is the paper's own comparison, one
    plant with the nominal parameters and the scenario's disturbances.
    """
    names = claimed_scenarios(scenarios, claims, kinds=("ratio", "fails"))
    return [scenarios[n].replace(uncertainty=dict(deviation_scale=0.0)) for n in names]


def claimed_scenarios(
    scenarios: dict[str, Scenario], claims: list[Claim] | None = None, kinds: tuple[str, ...] | None = None
) -> list[str]:
    """The names in ``scenarios`` that the claims (of ``kinds``, default all) read: each claim's scenario and
    the bases it borrows runs from (:func:`_pair`), in the claims' order."""
    names: list[str] = []
    for c in claims if claims is not None else load_claims():
        name = c.scenario
        while name in scenarios and name not in names and (kinds is None or c.kind in kinds):
            names.append(name)
            name = scenarios[name].base or ""
    return names


def nominal_figure(claim: Claim, nominal: Sweep | None) -> str:
    """The claim on the nominal plant: its ratio against the paper's figure at its rounding, or whether it fails."""
    if nominal is None or claim.scenario not in nominal.scenarios:
        return "–"
    if claim.kind == "fails":
        k, n = _failed(_pair(nominal, claim.scenario, claim.controller), claim.controller)
        return "fails" if n and k == n else "does not fail" if n else "–"
    if claim.kind != "ratio":
        return "–"
    ratios = paired_ratio(nominal, claim.scenario, claim.num, claim.den, claim.joint)
    r = float(ratios[0]) if len(ratios) else np.nan
    if not np.isfinite(r):
        return "diverged"
    agrees = abs(r - claim.paper) <= PAPER_ROUNDING / 2 + 1e-12
    return f"{r:.3g} ({'=' if agrees else '≠'} {claim.paper:g} at ±{PAPER_ROUNDING / 2:g})"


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
    """Markdown table of the paper's claims that this sweep tests, under the equivalence ``rule``.

    Columns: the paper's figure and the rule's band, this sweep's median with its order-statistic interval
    and that interval's achieved coverage, the rule's power at these seeds with its interval (or "far from
    the paper"), the seeds that reach the power target (an open row's; "> max_seeds" on any row that cannot),
    the distance of the interval to the band, the verdict, and the claim on the nominal plant
    (``nominal``: a sweep of :func:`nominal_plant_scenarios`, one seed).
    """
    rule = rule or load_rule()
    rows = [v for c in (claims if claims is not None else load_claims()) if (v := evaluate_claim(c, sweep, rule))]
    if not rows:
        return ""
    lines = [
        "| claim of the paper (section) | paper (band) | this benchmark: median (interval) | coverage "
        f"| power (interval) | seeds for {rule.power_target:.0%} power | interval to the band | verdict "
        "| nominal plant | why |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for v in rows:
        c = v.claim
        if c.kind == "ratio":
            a, b = ratio_band(c.paper, rule.margin if c.margin is None else c.margin)
            paper = f"{c.paper:g} ({a:.3g}–{b:.3g})"
        else:
            paper = "fails" if c.kind == "fails" else "every joint < 1"
        why = c.reason if v.verdict == c.expect else f"(differs from the committed results' verdict, {c.expect!r})"
        cells = " | ".join((paper, v.figure, _percent(v.coverage), *_power_cells(v, rule)))
        lines.append(f"| {c.claim} ({c.section}) | {cells} | **{v.verdict}** | {nominal_figure(c, nominal)} | {why} |")
    return "\n".join(lines)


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
    """Markdown table of one ablation: a base scenario, then each scenario derived from it.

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
    lines = [
        f"| scenario | what changes | seeds | {R} diverged | predicted (boundary-layer check) | agrees "
        f"| {R} / {P}, all joints | {P} / {B}, {first} | {P} / {B}, all joints |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name in names:
        sc = sweep.scenarios[name]
        comp = _pair(sweep, name, r)
        k, n = _failed(comp, r)
        predicted, agree = _predicted(sweep, name, r) if n else ("-", True)
        cells = [
            "as the base"
            if sc.base is not None and all(sc.runs_as_base(CONTROLLERS[c].reads) for c in (a, b))
            else _ratio_text(*median_ci(paired_ratio(sweep, name, a, b, j)))
            for a, b, j in ((r, p, "all"), (p, base, first), (p, base, "all"))
        ]
        what = "the base" if sc.base is None or sc.base not in sweep.scenarios else sc.description
        lines.append(
            f"| `{name}` | {what} | {len(sweep.seeds[name])} | {f'{k} of {n}' if n else '-'} | {predicted} "
            f"| {'yes' if agree else '**no**'} | " + " | ".join(cells) + " |"
        )
    return "\n".join(lines)


#: A run fails when it diverges or when its torque limit clips more than this fraction of its periods.
SATURATION_FAILURE = 0.05
#: The tail of the worst cases: CVaR over the worst 10 % of the seeds.
CVAR_LEVEL = 0.10


def wilson_interval(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """95 % Wilson score interval of a proportion k / n (sensible at 0 and n, unlike the normal one)."""
    if n == 0:
        return (np.nan, np.nan)
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def cvar(values: np.ndarray, level: float = CVAR_LEVEL) -> float:
    """Mean of the worst ``level`` fraction of ``values`` (at least one value): the expected tail."""
    v = np.sort(values[np.isfinite(values)])[::-1]
    if not len(v):
        return np.nan
    k = max(1, int(np.ceil(level * len(v))))
    return float(v[:k].mean())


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
        sat = max((v for v in run.metrics.get("saturation", {}).values() if v is not None), default=0.0)
        if run.diverged or sat > SATURATION_FAILURE:
            failed.append(s)
    return failed, n


def failure_count(comp: Comparison, controller: str) -> tuple[int, int]:
    """(failed runs, runs) of a controller (:func:`failed_seeds`)."""
    failed, n = failed_seeds(comp, controller)
    return len(failed), n


def worst_case_table(comp: Comparison) -> str:
    """Per controller: median, max and CVaR (10 %) of the all-joint peak error, and the failure rate."""
    lines = [
        f"| controller | median peak (rad) | max (rad) | CVaR {CVAR_LEVEL:.0%} (rad) | failures (95 % interval) |",
        "|---|---|---|---|---|",
    ]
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
        lines.append(f"| {cls.label} | {med} | {mx} | {tail} | {k} of {n} ({lo:.2f}–{hi:.2f}) |")
    return "\n".join(lines)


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
    """Paired win rate of each controller (row) over each other (column), with 95 % Wilson intervals."""
    names = [c for c in CONTROLLERS if any(k[0] == c for k in comp.runs)]
    lines = [
        "| wins of ↓ over → | " + " | ".join(CONTROLLERS[c].label for c in names) + " |",
        "|---" * (len(names) + 1) + "|",
    ]
    for a in names:
        cells = []
        for b in names:
            if a == b:
                cells.append("–")
                continue
            k, n = win_rates(comp, a, b)
            lo, hi = wilson_interval(k, n)
            cells.append(f"{k}/{n} ({lo:.2f}–{hi:.2f})" if n else "n/a")
        lines.append(f"| {CONTROLLERS[a].label} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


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
    """Per controller, the ``top`` parameters that most order its peak error (Spearman rho, p-value).

    ``ranked`` is :func:`sensitivity_ranking` of ``comp`` if already computed.
    """
    if ranked is None:
        ranked = sensitivity_ranking(comp)
    lines = ["| controller | seeds | strongest parameters: rho (p) |", "|---|---|---|"]
    for c, rows in ranked.items():
        n = int(np.isfinite(_overall_peak(comp, c)).sum())
        cells = ", ".join(f"{name} {rho:+.2f} ({p:.2g})" for name, rho, p in rows[:top])
        lines.append(f"| {CONTROLLERS[c].label} | {n} | {cells} |")
    return "\n".join(lines) if len(lines) > 2 else ""


def summary_table(sweep: Sweep) -> str:
    """One row per scenario: seeds, the paired ratios over all joints with their intervals, diverged runs."""
    pairs = ratio_pairs()
    lines = [
        "| scenario | seeds | "
        + " | ".join(f"{CONTROLLERS[a].label} / {CONTROLLERS[b].label}" for a, b in pairs)
        + " | diverged (of each controller's runs) |",
        "|---" * (len(pairs) + 3) + "|",
    ]
    for name in sweep.scenarios:
        cells = []
        for a, b in pairs:
            ran = all(any(k[0] == c for k in _pair(sweep, name, c).runs) for c in (a, b))  # own or the base's
            cells.append(_ratio_text(*median_ci(paired_ratio(sweep, name, a, b))) if ran else "-")
        comp = from_sweep(sweep, name)
        diverged = ", ".join(
            f"{CONTROLLERS[c].label} {k}/{n}" for c in CONTROLLERS for k, n in [_failed(comp, c)] if n and k
        )
        lines.append(f"| `{name}` | {len(sweep.seeds[name])} | " + " | ".join(cells) + f" | {diverged or 'none'} |")
    return "\n".join(lines)


#: The bench scenarios of the real arms (one per arm, ``benchmarks/scenarios/arm_ROBOT.toml``) start so.
ARM_PREFIX = "arm_"
#: Each arm scenario's alpha over its bound box, by the scenario's content hash.
_ALPHA: dict[str, float] = {}
#: A summary cell's ratio interval: "median (low–high, coverage%)".
# A summary cell's interval: "(low–high)", or "(low–high, 88%)" where fewer seeds cannot reach the level.
_INTERVAL = re.compile(r"\(([0-9.e+-]+)–([0-9.e+-]+)[,)]")


def _weight(sc: Scenario) -> str:
    """The scenario's R as written: ``r I`` for a scalar weight, ``diag(r1, ..., rn)`` otherwise (3 digits)."""
    R = sc.weights.R
    d = np.diag(R)
    if np.array_equal(R, np.diag(d)) and np.all(d == d[0]):
        return f"{d[0]:.3g} I"
    if np.array_equal(R, np.diag(d)):
        return "diag(" + ", ".join(f"{r:.3g}" for r in d) + ")"
    return "full matrix"


def _ordering(cells: list[str]) -> str:
    """Whether the paper's ordering holds on an arm, ratio by ratio (NL PID / NL PD, RNL PID / NL PID, NL PID /
    linear PID, each below 1 in the paper): "holds" where the ratio's interval lies below 1, "reversed" where it
    lies above, "not shown" where it holds 1, "–" where the ratio was not measured (a controller not run)."""
    said = []
    for cell in cells:
        m = _INTERVAL.search(cell)
        if m is None:
            said.append("–")
            continue
        low, high = float(m[1]), float(m[2])
        said.append("holds" if high < 1 else "reversed" if low > 1 else "not shown")
    return ", ".join(said)


def arms_table(sweep: Sweep) -> str:
    """The cross-robot table: per real arm (each ``arm_*`` scenario of the sweep) the summary's paired ratios
    of the peak errors over all joints, whether the RNL PID could be designed (alpha over the scenario's bound
    box, :func:`nlhinf.control.bounds.box_alpha`), the control weight R the design used (per joint where the
    scenario gives a diagonal R), whether the paper's ordering holds ratio by ratio, and the diverged runs;
    empty where the sweep has no arm."""
    from ..control.bounds import box_alpha

    head, _rule, *body = (line[2:-2].split(" | ") for line in summary_table(sweep).splitlines())
    order = "the paper's ordering (NL PID < NL PD, RNL PID < NL PID, NL PID < linear PID)"
    cells = ["robot (joints)", *head[:-1], "RNL PID designable", "control weight R", order, head[-1]]
    lines = ["| " + " | ".join(cells) + " |", "|---" * len(cells) + "|"]
    for row in body:
        name = row[0].strip("`")
        if not name.startswith(ARM_PREFIX):
            continue
        sc = sweep.scenarios[name]
        key = sc.content_hash  # every file the scenario reads: alpha is a function of it (docs rebuild often)
        a = _ALPHA[key] if key in _ALPHA else _ALPHA.setdefault(key, box_alpha(sc, sc.nominal_model()))
        box = f"α = {a:.3g} over the box of {len(sc.uncertainty.bound_parameters)} parameters"
        designable = f"yes, {box}" if a < 1 else f"no: {box} (≥ 1)"
        robot = f"`{sc.robot.name}` ({sc.robot.n})"
        lines.append(
            "| " + " | ".join([robot, *row[:-1], designable, _weight(sc), _ordering(row[2:5]), row[-1]]) + " |"
        )
    return "\n".join(lines)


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
    rows = [r for r in sweep.rows if r.diverged and r.metrics.get("diverged_time") == 0.0]
    if not rows:
        return []
    lines = [f"{len(rows)} runs diverged at their first sample (t = 0; no metrics, no error trace):", ""]
    lines += [f"- {r.scenario} {r.controller} seed {r.seed}: {r.metrics.get('diverged_reason')}" for r in rows]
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
