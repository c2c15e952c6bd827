"""The paper's claims and their verdicts: the claims file read and validated, each claim judged on a sweep.

* :func:`read_claims`: the equivalence :class:`Rule` and the :class:`Claim` rows of
  ``benchmarks/claims/paper.toml``, the whole file validated as a scenario is (one line on the first problem);
* :func:`evaluate_claim`: a claim's :class:`Verdict` on a sweep: a ratio claim under the rule, with the
  interval's coverage and the rule's power (:mod:`nlhinf.analysis.statistics`), a ``fails`` claim by the share
  of diverged runs, an ``all_joints_below_one`` claim by the interval at each joint;
* :func:`nominal_figure`: the claim on the nominal plant (:func:`nominal_plant_scenarios`).

The verdict table is :func:`nlhinf.analysis.tables.verdict_table`; the report, :mod:`nlhinf.analysis.report`.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..control.controllers import CONTROLLERS
from ..errors import ClaimsError
from ..model.data import CLAIMS_DIR, SCENARIO_DIR, toml_file
from ..model.robots import number_text
from ..model.scenario import Scenario
from ..sweep.bench import Sweep
from .compare import Comparison, from_sweep
from .statistics import (
    band_distance,
    bootstrap_power,
    equivalence_verdict,
    interval_note,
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
    "claimed_scenarios",
    "comparison_for",
    "diverged_count",
    "evaluate_claim",
    "load_claims",
    "load_rule",
    "read_claims",
    "nominal_figure",
    "nominal_plant_scenarios",
    "ratio_text",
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
        raise ClaimsError(f"{where}: margin must be positive, not {number_text(margin)}")
    level, target = _number(table, "level", where, d.level), _number(table, "power_target", where, d.power_target)
    for key, value in (("level", level), ("power_target", target)):
        if not 0.0 < value < 1.0:
            raise ClaimsError(f"{where}: {key} must lie strictly between 0 and 1, not {number_text(value)}")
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
        raise ClaimsError(f"{where}: paper must be a positive ratio (its band lies about it), not {number_text(paper)}")
    if kind == "fails" and not 0.0 <= paper <= 1.0:
        raise ClaimsError(f"{where}: paper must be a fraction of runs in [0, 1], not {number_text(paper)}")
    if kind == "all_joints_below_one" and paper != 1.0:
        raise ClaimsError(
            f"{where}: paper must be 1 (the ratio every joint's interval lies below), not {number_text(paper)}"
        )
    margin = _number(row, "margin", where) if "margin" in row else None
    if margin is not None and not margin > 0:
        raise ClaimsError(f"{where}: margin must be positive, not {number_text(margin)}")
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


def comparison_for(sweep: Sweep, scenario: str, controller: str) -> Comparison:
    """The comparison holding ``controller``'s runs of ``scenario``: its own, or, if it did not run them and
    changes nothing the controller reads (:meth:`~nlhinf.app.scenario_files.Scenario.runs_as_base`), its base's."""
    comp = from_sweep(sweep, scenario)
    sc = comp.scenario
    if not any(c == controller for c, _ in comp.runs) and sc.runs_as_base(CONTROLLERS[controller].reads):
        if sc.base in sweep.scenarios:
            return comparison_for(sweep, sc.base, controller)
    return comp


def paired_ratio(sweep: Sweep, scenario: str, num: str, den: str, joint: str = "all") -> np.ndarray:
    """Per-seed peak-error ratio ``num / den`` on ``scenario``'s plants, shape (seeds,); NaN where either diverged.

    ``joint = "all"`` compares the largest peak over the joints.
    """
    a, b = comparison_for(sweep, scenario, num), comparison_for(sweep, scenario, den)
    pa, pb = a.metric(num, "peak_error"), b.metric(den, "peak_error")
    if joint == "all":
        return pa.max(axis=1) / pb.max(axis=1)
    j = a.scenario.robot.joints.index(joint)
    return pa[:, j] / pb[:, j]


def ratio_text(m: float, lo: float, hi: float, k: int) -> str:
    """``median (low–high)``, with the interval's achieved coverage where ``k`` seeds cannot reach 95 %."""
    if k == 0:
        return "n/a"
    if not np.isfinite(lo):
        return f"{m:.3g} (one seed)"
    return f"{m:.3g} ({lo:.3g}–{hi:.3g}{interval_note(k)})"


def diverged_count(comp: Comparison, controller: str) -> tuple[int, int]:
    """(diverged runs, runs) of ``controller`` over ``comp``'s seeds (a run that raised is neither)."""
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
        k, n = diverged_count(comp, claim.controller)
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
    k_div, n_runs = diverged_count(comparison_for(sweep, claim.scenario, claim.num), claim.num)
    if n_runs and k_div > n_runs / 2:
        return Verdict(
            claim, f"{CONTROLLERS[claim.num].label} diverged in {k_div} of {n_runs} ({where})", n_runs, "not reproduced"
        )
    ratios = paired_ratio(sweep, claim.scenario, claim.num, claim.den, claim.joint)
    mi = median_interval(ratios, rule.level)
    margin = rule.margin if claim.margin is None else claim.margin
    verdict = equivalence_verdict(mi.low, mi.high, claim.paper, margin, n=mi.n, min_seeds=rule.min_seeds)
    joint = "all joints" if claim.joint == "all" else claim.joint
    figure = f"{ratio_text(mi.median, mi.low, mi.high, mi.n)}, {joint}, {mi.n} seeds ({where})"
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
    the bases it borrows runs from (:func:`comparison_for`), in the claims' order."""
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
        k, n = diverged_count(comparison_for(nominal, claim.scenario, claim.controller), claim.controller)
        return "fails" if n and k == n else "does not fail" if n else "–"
    if claim.kind != "ratio":
        return "–"
    ratios = paired_ratio(nominal, claim.scenario, claim.num, claim.den, claim.joint)
    r = float(ratios[0]) if len(ratios) else np.nan
    if not np.isfinite(r):
        return "diverged"
    agrees = abs(r - claim.paper) <= PAPER_ROUNDING / 2 + 1e-12
    return f"{r:.3g} ({'=' if agrees else '≠'} {claim.paper:g} at ±{PAPER_ROUNDING / 2:g})"
