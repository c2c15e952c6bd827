"""The docs' sentences that quote a run: templates over the committed bench data, rendered by ``docs``.

A page writes such a sentence (or the part of one that holds the figures) between
``<!-- generated: fig NAME -->`` and ``<!-- end of generated: fig NAME -->`` on one line;
:data:`FRAGMENTS` maps ``NAME`` to a function of the bench's results (:class:`nlhinf.io.docs.Bench`)
that returns the text, the claim's words included where the data decide them ("all 32", "lowers" or
"raises"). Constants (the paper's figures, a scenario's parameters, units) stay typed in the page.
``tests/test_docs.py`` renders every fragment from the committed data and compares it with the page.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from typing import Any

import numpy as np

from ..analysis.compare import from_sweep
from ..analysis.robustness import PLAIN_LEVELS
from ..analysis.statistics import finite_median, median_ci
from ..control.controllers import NLPD, NLPID, RNLPID, LinearPID
from ..control.registry import CONTROLLERS

__all__ = ["FRAGMENTS", "fragment_text"]

# The controllers' names from their classes (the registry is the one place that spells them).
_PID, _NLPD, _NLPID, _RNLPID = (c.name for c in (LinearPID, NLPD, NLPID, RNLPID))


def _medians(bench: Any, name: str, controller: str, metric: str = "peak_error") -> np.ndarray:
    """Per-joint medians of ``metric`` over the finished, bounded runs of ``controller`` on ``name``."""
    values = from_sweep(bench.sweep, name).metric(controller, metric)
    return np.array([finite_median(col) for col in values.T])


def _ratio(bench: Any, name: str, num: str, den: str, metric: str = "peak_error") -> np.ndarray:
    """Per-joint medians of the paired per-seed ratio ``num / den``."""
    return np.array([finite_median(col) for col in from_sweep(bench.sweep, name).ratio(num, den, metric).T])


def _joint(bench: Any, name: str, index: int) -> str:
    return from_sweep(bench.sweep, name).scenario.robot.joints[index].replace("_", " ")


def _span(lo: float, hi: float, spec: str) -> str:
    """``lo–hi`` in ``spec``, or one figure where both print the same."""
    a, b = f"{lo:{spec}}", f"{hi:{spec}}"
    return a if a == b else f"{a}–{b}"


def _diverged(bench: Any, name: str, controller: str) -> str:
    """``all N`` or ``K of N`` runs of ``controller`` on ``name`` that ran away."""
    comp = from_sweep(bench.sweep, name)
    k, n = comp.diverged(controller), sum((controller, s) in comp.runs for s in comp.seeds)
    return f"all {n}" if k == n else f"{k} of {n}"


def _sci(x: float) -> str:
    """``x`` in two significant figures of scientific notation, the exponent without its padding (1.9e-4)."""
    mantissa, exponent = f"{x:.1e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def _change(r: float, what: str) -> str:
    """``lowers WHAT by X %`` or ``raises WHAT by X %`` for a ratio ``r``."""
    return f"{'lowers' if r < 1 else 'raises'} {what} by {100 * abs(1 - r):.0f} %"


# ----------------------------------------------------------------------------------------------------------
# docs/results-rm10.md


def _rm10_paper_weights(bench: Any) -> str:
    """How much larger the paper's weights make the errors than the rule's, for the controllers that finish."""
    finish = [c for c in (_PID, _NLPID) if np.isfinite(_medians(bench, "rm10", c)).all()]
    paper = np.array([_medians(bench, "rm10", c) for c in finish])
    times = paper / np.array([_medians(bench, "rm10_rule", c) for c in finish])
    at = int(np.unravel_index(np.argmax(times), times.shape)[1])
    return (
        f"up to {times.max():.0f} times at the {_joint(bench, 'rm10', at)} "
        f"({_span(paper.min(), paper.max(), '.2f')} rad, the {' and '.join(CONTROLLERS[c].label for c in finish)})"
    )


def _rm10_nlpd(bench: Any) -> str:
    return (
        f"NL PD ran away (|e| > 1 rad) in {_diverged(bench, 'rm10', _NLPD)} runs on the geared arm and in"
        f" {_diverged(bench, 'rm10_gearless', _NLPD)} without gears"
    )


def _rm10_nlpd_steady(bench: Any) -> str:
    times = _medians(bench, "rm10_rule", _NLPD, "steady_state_error") / _medians(
        bench, "rm10_rule", _NLPID, "steady_state_error"
    )
    return f"its median steady-state errors are {_span(times.min(), times.max(), '.1f')} times those of the NL PID"


def _rm10_rnlpid(bench: Any) -> str:
    reach = max(np.nanmax(_medians(bench, "rm10", c)) for c in (_PID, _NLPID))
    return (
        f"median peak errors reach {reach:.2f} rad, and the boundary-layer check predicts, as happens, that the"
        f" RNL PID's layer fails at those errors and its relay runs away: {_diverged(bench, 'rm10', _RNLPID)}"
        " runs diverge"
    )


def _rm10_rnlpid_helps(bench: Any) -> str:
    """Where the RNL PID lowers (or raises) the NL PID's peak: the heavy joints one by one, the wrist as a span;
    the verb of each part is the data's (a wrist cut below zero reads "raises")."""
    r = _ratio(bench, "rm10_rule", _RNLPID, _NLPID)
    if np.all(r[:3] < 1):
        heavy = [f"{_pct(1 - c)} ({_joint(bench, 'rm10_rule', i)})" for i, c in enumerate(r[:3])]
        first = f"lowers NL PID's peak error by {heavy[0]}, {heavy[1]} and {heavy[2]}"
    else:
        first = "; ".join(f"{_change(c, 'the ' + _joint(bench, 'rm10_rule', i))}" for i, c in enumerate(r[:3]))
    wrist = r[3:]
    if np.all(wrist < 1) or np.all(wrist > 1):
        verb = "by" if np.all(wrist < 1) else "but raises it by"
        cut = 100 * np.abs(1 - wrist)
        return f"{first}, and {verb} {_span(cut.min(), cut.max(), '.1f')} % at the wrist"
    return (
        f"{first}, and at the wrist changes it by {_span(100 * (wrist.min() - 1), 100 * (wrist.max() - 1), '+.1f')} %"
    )


def _rm10_nlpid_linear(bench: Any) -> str:
    r, what = _ratio(bench, "rm10_rule", _NLPID, _PID), "the linear PID's peak error"
    return (
        f"At the shoulder the NL PID {_change(r[1], what)} with the rule's"
        f" weights (paper: ≈ 15 % at joint 1), but at the waist it {_change(r[0], 'it')}"
    )


def _rm10_gearless(bench: Any) -> str:
    r = _ratio(bench, "rm10_gearless", _NLPID, _PID)
    worse = int((r > 1).sum())
    return (
        f"here NL PID is worse at {worse} of {len(r)} joints (ratios {_span(r.min(), r.max(), '.2g')}), NL PD"
        f" diverges in {_diverged(bench, 'rm10_gearless', _NLPD)} runs and NL PID in"
        f" {_diverged(bench, 'rm10_gearless', _NLPID)}"
    )


# ----------------------------------------------------------------------------------------------------------
# docs/results-two-link.md


def _held(bench: Any, name: str, controller: str) -> int:
    comp = from_sweep(bench.sweep, name)
    return sum(not comp.runs[(controller, s)].diverged for s in comp.seeds if (controller, s) in comp.runs)


def _two_link_paper_peaks(bench: Any) -> str:
    """The median peaks (per joint) of two_link_paper per controller."""
    parts = []
    for c in (_PID, _NLPD, _NLPID, _RNLPID):
        m, held = _medians(bench, "two_link_paper", c), _held(bench, "two_link_paper", c)
        seeds = "" if held == len(bench.data["seeds"]["two_link_paper"]) else f", {held} seeds"
        parts.append((" / ".join(_sci(x) for x in m), f"{CONTROLLERS[c].label}{seeds}"))
    head = ", ".join(f"{v} ({who})" for v, who in parts[:3])
    return f"the median peaks are {head} and {parts[3][0]} rad ({parts[3][1]})"


def _two_link_smaller(bench: Any) -> str:
    """How many times smaller two_link_paper's median peaks are than two_link's."""
    times = np.concatenate(
        [_medians(bench, "two_link", c) / _medians(bench, "two_link_paper", c) for c in (_PID, _NLPD, _NLPID, _RNLPID)]
    )
    return f"every median peak error is {_span(times.min(), times.max(), '.0f')} times smaller"


def _two_link_torque(bench: Any) -> str:
    """Peak |τ| and the torque total variation across the controllers, where the committed data hold them."""
    if not any(r[0] == "two_link_paper" and "peak_torque" in r[4] for r in bench.data["runs"]):
        return (
            "How far the controllers' peak |τ| and torque total variation differ is not in the committed data"
            " (`benchmarks/results.json` carries them from the next `make bench` on)"
        )
    laws = (_PID, _NLPD, _NLPID, _RNLPID)
    m = np.array([_medians(bench, "two_link_paper", c, "peak_torque") for c in laws])
    tv = np.array([_medians(bench, "two_link", c, "torque_variation") for c in laws])
    return (
        f"The median peak |τ| of the four controllers differ by at most {_pct((m.max(0) / m.min(0) - 1).max(), 1)}"
        f" at each joint, and at 1 kHz the RNL PID's median torque total variation is within"
        f" {_pct(np.abs(tv[3] / tv[:3] - 1).max())} of the others' (no chatter with the rule's ε)"
    )


def _signed(x: float, digits: int = 0) -> str:
    """A change as a signed percentage with a true minus sign (−55 %)."""
    return f"{100 * x:+.{digits}f} %".replace("-", "−")


def _pct(x: float, digits: int = 0) -> str:
    """A fraction as a percentage, the docs' way (88 %)."""
    return f"{100 * x:.{digits}f} %"


def _all_joints(bench: Any, name: str, num: str, den: str) -> tuple[float, float, float, int]:
    """Median and interval of the paired ratio of the largest peak over the joints (the tables' 'all joints')."""
    comp = from_sweep(bench.sweep, name)
    return median_ci(comp.metric(num, "peak_error").max(axis=1) / comp.metric(den, "peak_error").max(axis=1))


def _two_link_nlpid_nlpd(bench: Any) -> str:
    paper, rule = (_all_joints(bench, n, _NLPID, _NLPD) for n in ("two_link_paper", "two_link"))
    return (
        f"a median {_signed(paper[0] - 1)} at the paper's weights (50 kHz) and {_signed(rule[0] - 1)} at 1 kHz,"
        f" against the paper's −65 %; the interval ({paper[1]:.2f}–{paper[2]:.2f})"
    )


def _two_link_rnlpid(bench: Any) -> str:
    ratio = _ratio(bench, "two_link_paper", _RNLPID, _NLPID)
    whole, n = _all_joints(bench, "two_link_paper", _RNLPID, _NLPID), len(bench.data["seeds"]["two_link_paper"])
    return (
        f"a median {_signed(whole[0] - 1)} over both joints ({_signed(ratio[0] - 1)} at joint 1,"
        f" {_signed(ratio[1] - 1)} at joint 2) on the {_held(bench, 'two_link_paper', _RNLPID)} of {n} plants on"
        f" which it did not diverge"
    )


def _nominal(bench: Any, name: str, num: str, den: str) -> float:
    """The ratio of the largest peak over the joints on ``name``'s nominal plant (the verdict data's)."""
    runs = bench.verdict_data["nominal"][name]["runs"]
    peak = {c: max(v for v in peaks.values()) for c, _seed, _status, peaks in runs}
    return peak[num] / peak[den]


def _two_link_nominal_nlpid_nlpd(bench: Any) -> str:
    r = _nominal(bench, "two_link_paper", _NLPID, _NLPD)
    return f"the ratio is {r:.3f} ({_signed(r - 1)})"


def _two_link_nominal_rnlpid(bench: Any) -> str:
    return f"{_signed(_nominal(bench, 'two_link_paper', _RNLPID, _NLPID) - 1)} on the nominal plant"


def _two_link_rule_rnlpid(bench: Any) -> str:
    return _signed(_all_joints(bench, "two_link", _RNLPID, _NLPID)[0] - 1)


def _two_link_slow_mode(bench: Any) -> str:
    times = _ratio(bench, "two_link", _RNLPID, _NLPID, "steady_state_error")
    return f"its steady-state error is still {_span(times.min(), times.max(), '.0f')} times the NL PID's"


def _two_link_nlpid_linear(bench: Any) -> str:
    rule, paper = (_ratio(bench, n, _NLPID, _PID)[0] for n in ("two_link", "two_link_paper"))
    rates = "both rates" if f"{rule:.2f}" == f"{paper:.2f}" else f"{_pct(abs(1 - paper))} at 50 kHz"
    verb = "lower" if rule < 1 else "raise"
    return f"{verb} the linear PID's peak error by {_pct(abs(1 - rule))} at joint 1 ({rates})"


def _two_link_first_seeds(bench: Any) -> str:
    """The all-joints NL PID / NL PD ratio on the first four seeds (what the earlier bench had) and on all."""
    comp = from_sweep(bench.sweep, "two_link_paper")
    r = comp.metric(_NLPID, "peak_error").max(axis=1) / comp.metric(_NLPD, "peak_error").max(axis=1)
    m, lo, hi, n = median_ci(r[:4])
    return (
        f"({n} seeds: {m:.3f}, interval {lo:.3f}–{hi:.3f}) was the overlap rule's; {len(r)} seeds move the median"
        f" to {median_ci(r)[0]:.3f}"
    )


def _two_link_paper_held(bench: Any) -> str:
    return f"{_held(bench, 'two_link_paper', _RNLPID)} seeds"


def _design_paper_holds(bench: Any) -> str:
    comp = from_sweep(bench.sweep, "two_link_paper")
    lost = [s for s in comp.seeds if comp.runs[(_RNLPID, s)].diverged]
    said = ", ".join(map(str, lost[:-1])) + f" and {lost[-1]}" if len(lost) > 1 else "".join(map(str, lost))
    return f"finishes {len(comp.seeds) - len(lost)} of {len(comp.seeds)} seeds at 50 kHz (seeds {said} diverge"


def _design_paper_cut(bench: Any) -> str:
    cut = 1 - _all_joints(bench, "two_link_paper", _RNLPID, _NLPID)[0]
    return f"by a median {_pct(cut)} on those {_held(bench, 'two_link_paper', _RNLPID)}"


# ----------------------------------------------------------------------------------------------------------
# docs/robustness.md: the two_link profile (robustness.json's medians and failures)


def _profile(bench: Any, name: str) -> tuple[dict, dict, dict]:
    """A committed profile's levels, median peak errors and failure counts, keyed (axis, level, controller)."""
    p = bench.data["robustness"][name]
    median = {(r["axis"], r["level"], r["controller"]): np.asarray(r["value"], float) for r in p["median_peak_error"]}
    failures = {(r["axis"], r["level"], r["controller"]): tuple(r["value"][:2]) for r in p["failures"]}
    return p["levels"], median, failures


def _laws(median: dict) -> list[str]:
    return [c for c in CONTROLLERS if any(k[2] == c for k in median)]


def _moves(bench: Any, name: str, axis: str, levels: list[float]) -> str:
    """The range of the changes of the median peak errors at ``levels`` of ``axis`` from the plain level's."""
    _, median, _ = _profile(bench, name)
    plain, joints = PLAIN_LEVELS[axis], bench.data["robustness"][name]["joints"]
    moves = [
        (median[(axis, lv, c)][j] / median[(axis, plain, c)][j] - 1, c, j)
        for lv in levels
        for c in _laws(median)
        for j in range(len(joints))
    ]
    big = max(moves, key=lambda m: abs(m[0]))
    return (
        f"moves the median peak errors by {_signed(min(moves)[0], 1)} to {_signed(max(moves)[0], 1)} (the largest"
        f" change the {CONTROLLERS[big[1]].label}'s at the {joints[big[2]]})"
    )


def _two_link_noise(bench: Any) -> str:
    levels = [lv for lv in _profile(bench, "two_link")[0]["noise"] if lv != PLAIN_LEVELS["noise"]]
    moves = _moves(bench, "two_link", "noise", levels)
    return f"position noise up to {max(levels) * 1e3:g} mrad (with the true velocity) {moves}"


def _two_link_filter(bench: Any) -> str:
    levels = [lv for lv in _profile(bench, "two_link")[0]["velocity_cutoff"] if lv != PLAIN_LEVELS["velocity_cutoff"]]
    return (
        f"a velocity from the difference of positions filtered down to {min(levels):g} Hz"
        f" {_moves(bench, 'two_link', 'velocity_cutoff', levels)}"
    )


def _two_link_delay(bench: Any) -> str:
    """What each delay level costs: the failures per controller, the most common count first."""
    levels, median, failures = _profile(bench, "two_link")
    words = {1: "one period", 2: "two", 3: "three", 4: "four"}
    parts = []
    for lv in (lv for lv in levels["delay"] if lv != PLAIN_LEVELS["delay"]):
        counts = {c: failures[("delay", lv, c)] for c in _laws(median)}
        common = max(set(counts.values()), key=list(counts.values()).count)
        odd = [f"{f} of {n} for the {CONTROLLERS[c].label}" for c, (f, n) in counts.items() if (f, n) != common]
        lost = "is harmless" if common[0] == 0 and not odd else f"lose {common[0]} of {common[1]} plants"
        parts.append(f"{words.get(int(lv), f'{lv:g} periods')} {lost}" + (f" ({', '.join(odd)})" if odd else ""))
    return ", ".join(parts)


def _scenario_of(bench: Any, name: str) -> Any:
    return bench.sweep.scenarios[name]


def _levels(axis: str, levels: list[float], fraction: float) -> str:
    """Levels of a profile's axis as the docs say them: a delay in periods, a deviation as ± of nominal."""
    if axis == "delay":
        return f"a delay of {', '.join(f'{lv:g}' for lv in levels)} periods"
    if axis == "deviation":
        return f"deviations of {', '.join(f'±{100 * lv * fraction:.0f}' for lv in levels)} %"
    return f"{axis} {', '.join(f'{lv:g}' for lv in levels)}"


def _two_link_smallest(bench: Any) -> str:
    """Where the RNL PID's median peak error is not the smallest of the controllers, level by level."""
    levels, median, _ = _profile(bench, "two_link")
    joints, others = bench.data["robustness"]["two_link"]["joints"], [c for c in _laws(median) if c != _RNLPID]
    misses = {}
    for axis, lvs in levels.items():
        for lv in lvs:
            for j, joint in enumerate(joints):
                rnl = median[(axis, lv, _RNLPID)][j]
                if not rnl < min(median[(axis, lv, c)][j] for c in others):
                    misses.setdefault((axis, joint), []).append(lv)
    if not misses:
        return "The RNL PID has the smallest median peak error at every level and joint"
    fraction = _scenario_of(bench, "two_link").uncertainty.fraction
    places: dict[tuple, list[str]] = {}  # the joints that miss at the same levels of an axis, together
    for (axis, joint), lvs in misses.items():
        places.setdefault((axis, tuple(lvs)), []).append(joint)
    where = "; ".join(
        f"the {' and '.join(js)} at {_levels(axis, list(lvs), fraction)}" for (axis, lvs), js in places.items()
    )
    return f"The RNL PID has the smallest median peak error at every level and joint but {where}"


def _two_link_deviation(bench: Any) -> str:
    """The growth of the worst joint's median peak error at the largest deviation on which no plant fails."""
    levels, median, failures = _profile(bench, "two_link")
    plain = PLAIN_LEVELS["deviation"]
    safe = [lv for lv in levels["deviation"] if all(failures[("deviation", lv, c)][0] == 0 for c in _laws(median))]
    lv = max(safe)
    growth = {
        c: np.nanmax(median[("deviation", lv, c)]) / np.nanmax(median[("deviation", plain, c)]) for c in _laws(median)
    }
    others = max(g for c, g in growth.items() if c != _RNLPID)
    fastest = "grows fastest" if growth[_RNLPID] > others else "grows"
    fraction = _scenario_of(bench, "two_link").uncertainty.fraction
    return (
        f"its error {fastest} with the parameter deviation (×{growth[_RNLPID]:.2f} at ±{_pct(lv * fraction)}, the"
        f" largest deviation at which no plant fails, where the others grow by at most ×{others:.2f})"
    )


# ----------------------------------------------------------------------------------------------------------
# docs/design.md: the relay growth of the printed design on the plants that hold


def _printed_layer(bench: Any) -> tuple[dict, list[int]]:
    """The boundary-layer check's verdicts on every two_link_paper seed (cached like the design), and the
    seeds whose RNL PID held in the bench."""
    from ..design.boundary_layer import predicted_layer
    from ..design.checked import make_design
    from .scenario_files import load_scenario

    sc = load_scenario("two_link_paper")
    comp = from_sweep(bench.sweep, "two_link_paper")
    held = [s for s in comp.seeds if (_RNLPID, s) in comp.runs and not comp.runs[(_RNLPID, s)].diverged]
    return predicted_layer(sc, make_design(sc), list(comp.seeds)), held


def _relay_growth(bench: Any) -> str:
    """The boundary-layer check's per-sample relay growth over the two_link_paper seeds whose RNL PID held."""
    verdicts, held = _printed_layer(bench)
    growth = [verdicts[s].relay_growth for s in held]
    span = _span(min(growth), max(growth), ".0f")
    return f"{span} on the {len(held)} of the printed design's {len(verdicts)} seeds that hold"


def _seeds(seeds: list[int]) -> str:
    return ", ".join(map(str, seeds[:-1])) + f" and {seeds[-1]}" if len(seeds) > 1 else "".join(map(str, seeds))


def _layer_verdicts(bench: Any) -> str:
    """The check's verdicts on the printed design against the bench's outcomes."""
    verdicts, held = _printed_layer(bench)
    lost = [s for s in verdicts if s not in held]
    called = [s for s in verdicts if verdicts[s].verdict == "diverges"]
    caught, safe = [s for s in lost if s in called], [s for s in called if s in held]
    missed = [s for s in lost if s not in called]
    head = f"all {len(lost)}" if len(caught) == len(lost) else f"{len(caught)} of the {len(lost)}"
    text = f"it predicts {head} divergences and calls {len(safe)} more seeds ({_seeds(safe)}) diverging that hold"
    return text + (f", and misses seeds {_seeds(missed)}" if missed else ": it errs on the safe side there")


def _layer_inside(bench: Any) -> str:
    """The largest layer excursion the check predicts on seeds 0-3 of the printed design, rounded up."""
    verdicts, _ = _printed_layer(bench)
    worst = max(verdicts[s].layer_max for s in list(verdicts)[:4])
    return f"‖BᵀPx‖/ε ≤ {math.ceil(worst * 1000) / 1000:.3f} on seeds 0–3"


# ----------------------------------------------------------------------------------------------------------
# docs/scenarios.md: the RM-10's computed bounds (nlhinf.control.bounds, from the shipped scenario files)


@functools.cache
def _bounds(name: str) -> dict[str, float]:
    """The computed bounds of a shipped scenario, once per process (the scenario files do not change)."""
    from ..control.bounds import compute_bounds
    from .scenario_files import load_scenario

    sc = load_scenario(name)
    return compute_bounds(sc, sc.nominal_model()).as_dict()


def _rm10_bounds(_bench: Any) -> str:
    b = _bounds("rm10")
    return (
        f"α = {b['alpha']:.3g}, M̄ = {b['M_bar']:.3g}, Q_max = {b['Q_max']:.3g}, γ_v = {b['gamma_v']:.3g},"
        f" γ_d = {b['gamma_d']:.1f}, γ_g = {b['gamma_g']:.3g}"
    )


def _rm10_gearless_alpha(_bench: Any) -> str:
    return f"α = {_bounds('rm10_gearless')['alpha']:.3g}"


# ----------------------------------------------------------------------------------------------------------
# README.md: what "bit for bit" holds under


def _versions(bench: Any) -> str:
    """The library versions that "bit for bit" holds under, those of the committed data where recorded."""
    from .bench_check import tolerance_text

    v = bench.data.get("versions")
    which = (
        "the committed data's are " + ", ".join(f"{k} {x}" for k, x in v.items())
        if v
        else "the committed data predate their record, which `summary.json` and `benchmarks/results.json` carry"
        " from the next bench on"
    )
    return (
        f"bit for bit under the same MuJoCo, NumPy and SciPy versions ({which}); under others `docs` and"
        f" `baseline --check` say so, and `docs` compares the figures within {tolerance_text()} relative"
    )


def _machine(bench: Any) -> str:
    """Where the committed data ran: the machine and Python where the data record them, and MuJoCo's version."""
    v, m = bench.data.get("versions") or {}, bench.data.get("machine")
    mujoco = f"MuJoCo {v['mujoco']}" if "mujoco" in v else "a MuJoCo version the committed data do not record"
    if not m:
        return f"ran under {mujoco}"
    return f"ran on {m['cpu']} ({m['cores']} cores) under Python {m['python']} and {mujoco}"


#: Fragment names -> their template.
FRAGMENTS: dict[str, Callable[[Any], str]] = {
    "rm10-paper-weights": _rm10_paper_weights,
    "rm10-nlpd": _rm10_nlpd,
    "rm10-nlpd-steady": _rm10_nlpd_steady,
    "rm10-rnlpid": _rm10_rnlpid,
    "rm10-rnlpid-helps": _rm10_rnlpid_helps,
    "rm10-nlpid-linear": _rm10_nlpid_linear,
    "rm10-gearless": _rm10_gearless,
    "two-link-paper-peaks": _two_link_paper_peaks,
    "two-link-smaller": _two_link_smaller,
    "two-link-torque": _two_link_torque,
    "two-link-nlpid-nlpd": _two_link_nlpid_nlpd,
    "two-link-rnlpid": _two_link_rnlpid,
    "two-link-nominal-nlpid-nlpd": _two_link_nominal_nlpid_nlpd,
    "two-link-nominal-rnlpid": _two_link_nominal_rnlpid,
    "two-link-rule-rnlpid": _two_link_rule_rnlpid,
    "two-link-slow-mode": _two_link_slow_mode,
    "two-link-nlpid-linear": _two_link_nlpid_linear,
    "two-link-first-seeds": _two_link_first_seeds,
    "two-link-paper-held": _two_link_paper_held,
    "design-paper-holds": _design_paper_holds,
    "design-paper-cut": _design_paper_cut,
    "two-link-noise": _two_link_noise,
    "two-link-filter": _two_link_filter,
    "two-link-delay": _two_link_delay,
    "two-link-smallest": _two_link_smallest,
    "two-link-deviation": _two_link_deviation,
    "relay-growth": _relay_growth,
    "layer-verdicts": _layer_verdicts,
    "layer-inside": _layer_inside,
    "rm10-bounds": _rm10_bounds,
    "rm10-gearless-alpha": _rm10_gearless_alpha,
    "versions": _versions,
    "machine": _machine,
}


def fragment_text(name: str, bench: Any) -> str:
    """The text of fragment ``name`` rendered from ``bench``.

    Raises
    ------
    ValueError
        If ``name`` is not one of :data:`FRAGMENTS`.
    """
    if name not in FRAGMENTS:
        raise ValueError(f"unknown generated fragment {name!r} (fragments: {', '.join(FRAGMENTS)})")
    return FRAGMENTS[name](bench)
