"""The docs' sentences that quote a run: templates over the committed bench data, rendered by ``docs``.

A page writes such a sentence (or the part of one that holds the figures) between
``<!-- generated: fig NAME -->`` and ``<!-- end of generated: fig NAME -->`` on one line;
:data:`FRAGMENTS` maps ``NAME`` to a function of the bench's results (:class:`nlhinf.app.docs.Bench`)
that returns the text, the claim's words included where the data decide them ("all 32", "lowers" or
"raises"), and of the studies beside it (``Bench.study_data``: the profiles and the exponent study that
:mod:`nlhinf.app.studies` commits). Constants (the paper's figures, a scenario's parameters, units) stay typed.
``tests/app/test_docs.py`` renders every fragment from the committed data and compares it with the page.
"""

from __future__ import annotations

import functools
import math
import re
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
    """``lowers WHAT by X %`` or ``raises WHAT by X %`` for a ratio ``r`` (exactly 1: ``leaves WHAT unchanged``)."""
    verb = "lowers" if r < 1 else "raises" if r > 1 else None
    return f"{verb} {what} by {100 * abs(1 - r):.0f} %" if verb else f"leaves {what} unchanged"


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
        verb = "and by" if np.all(wrist < 1) else "but raises it by"
        cut = 100 * np.abs(1 - wrist)
        return f"{first}, {verb} {_span(cut.min(), cut.max(), '.1f')} % at the wrist"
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
            " (`benchmarks/data/results.json` carries them from the next `make bench` on)"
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
    verb = "lower" if rule < 1 else "raise" if rule > 1 else None
    change = (
        f"{verb} the linear PID's peak error by {_pct(abs(1 - rule))}"
        if verb
        else "leave the linear PID's peak error unchanged"
    )
    return f"{change} at joint 1 ({rates})"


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
    said = f"seeds {_seeds(lost)} diverge" if len(lost) > 1 else f"seed {lost[0]} diverges" if lost else "none diverges"
    return f"finishes {len(comp.seeds) - len(lost)} of {len(comp.seeds)} seeds at 50 kHz ({said}"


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
# docs/robustness.md: the studies beside the bench (nlhinf.app.studies), the rate/delay and torque-limit profiles


def _study(bench: Any, name: str) -> tuple[dict, dict[str, dict]]:
    """A committed profile study and its tables keyed (axis, level, controller)."""
    s = bench.study_data[name]
    keys = ("median_peak_error", "failures", "predicted_unstable", "median_saturation", "median_peak_integral_error")
    tables = {k: {(r["axis"], r["level"], r["controller"]): r["value"] for r in s[k]} for k in keys}
    for k in ("failed_seeds", "predicted_failing_seeds"):
        tables[k] = {(r["axis"], r["level"], r["controller"]): set(r["value"]) for r in s[k]}
    return s, tables


def _level(axis: str, level: float) -> str:
    """A level of the rate or delay axis as the docs say it (300 Hz, a delay of 2 periods)."""
    if axis == "rate":
        return f"{level:g} Hz"
    return f"a delay of {level:g} period{'' if level == 1 else 's'}"


def _count(n: int) -> str:
    return "one" if n == 1 else str(n)


def _seed_check(bench: Any) -> str:
    """The seed-by-seed check against the runs of the rate/delay profile: how many it calls unstable, of those
    how many fail and how many finish (with their frozen radii)."""
    s, t = _study(bench, "two_link-rate-delay")
    runs = sum(f[1] for f in t["failures"].values())
    called = sum(len(v) for v in t["predicted_failing_seeds"].values())
    caught = sum(len(v & t["failed_seeds"][k]) for k, v in t["predicted_failing_seeds"].items())
    radii, times = [r[4] for r in s["finished"]], [r[5] for r in s["finished"]]
    where = (
        "worst at the start configuration, which the arm leaves within a fraction of a second"
        if max(times, default=0.0) == 0.0
        else f"worst at t = {_span(min(times), max(times), '.2f')} s of the reference"
    )
    finish = (
        f"{_count(len(radii))} finish (frozen radius {_span(min(radii), max(radii), '.3f')}, {where})"
        if radii
        else "none finishes"
    )
    return f"Of its {runs} runs the seed-by-seed check calls {called} unstable: {caught} of them fail, {finish}"


def _seed_misses(bench: Any) -> str:
    """The runs that fail where the seed-by-seed check calls the loop stable, and when each diverged."""
    s, t = _study(bench, "two_link-rate-delay")
    runs = sum(f[1] for f in t["failures"].values())
    stable = runs - sum(len(v) for v in t["predicted_failing_seeds"].values())
    if not s["missed"]:
        return f"{stable} it calls stable none fails"
    which = [
        f"the {CONTROLLERS[c].label} at {_level(axis, lv)} on seed {seed}"
        + ("" if time is None else f", which diverges at {time:.3f} s")
        for axis, lv, c, seed, time in s["missed"]
    ]
    return f"{stable} it calls stable {_count(len(which))} fail{'s' if len(which) == 1 else ''}: {'; '.join(which)}"


def _box_warns(bench: Any) -> str:
    """The levels at which the box-wide check warns and no drawn plant fails, with the controllers it warns for."""
    s, t = _study(bench, "two_link-rate-delay")
    laws = [c for c in CONTROLLERS if any(k[2] == c for k in t["failures"])]
    quiet: dict[tuple, list[str]] = {}
    for (axis, lv, c), warned in t["predicted_unstable"].items():
        if warned and t["failures"][(axis, lv, c)][0] == 0:
            quiet.setdefault((axis, lv), []).append(c)
    order = [(axis, lv) for axis, levels in s["levels"].items() for lv in levels if (axis, lv) in quiet]
    if not order:
        return "it warns only where some drawn plant fails"
    parts = [
        f"{_level(axis, lv)} ("
        + ("every controller" if len(quiet[(axis, lv)]) == len(laws) else _and(quiet[(axis, lv)]))
        + ")"
        for axis, lv in order
    ]
    head = ", ".join(parts[:-1]) + f" and {parts[-1]}" if len(parts) > 1 else parts[0]
    return f"it already warns at {head}, where none of the drawn plants fails"


def _and(controllers: list[str]) -> str:
    """``the A, the B and the C``, in the registry's order."""
    names = [f"the {CONTROLLERS[c].label}" for c in CONTROLLERS if c in controllers]
    return ", ".join(names[:-1]) + f" and {names[-1]}" if len(names) > 1 else names[0]


_TORQUE = "rm10_rule-torque_limit"
#: The controllers with an integral to wind up.
_INTEGRAL = (_PID, _NLPID, _RNLPID)


def _torque(bench: Any) -> tuple[dict, dict, list[float]]:
    """The torque-limit profile, its tables and its levels from the model's limits down."""
    s, t = _study(bench, _TORQUE)
    return s, t, sorted(s["levels"]["torque_limit"], reverse=True)


def _get(t: dict, table: str, lv: float, c: str) -> np.ndarray:
    return np.array([np.nan if v is None else v for v in t[table][("torque_limit", lv, c)]], dtype=float)


def _all_fail(t: dict, lv: float) -> bool:
    counts = [t["failures"][("torque_limit", lv, c)][:2] for c in _INTEGRAL]
    return all(k == n for k, n in counts)


def _first_all_fail(t: dict, levels, default: float | None) -> float | None:
    """The first torque-limit level at which every run of the integral controllers fails, else ``default``."""
    return next((lv for lv in levels if _all_fail(t, lv)), default)


def _saturating(s: dict, t: dict, lv: float) -> tuple[list[int], list[tuple[str, int]]]:
    """The joints every controller saturates at ``lv``, and the other (controller, joint) pairs that saturate."""
    laws = [c for c in CONTROLLERS if ("torque_limit", lv, c) in t["median_saturation"]]
    sat = {c: _get(t, "median_saturation", lv, c) for c in laws}
    common = [j for j in range(len(s["joints"])) if all(sat[c][j] > 0 for c in laws)]
    extra = [(c, j) for c in laws for j in range(len(s["joints"])) if sat[c][j] > 0 and j not in common]
    return common, extra


def _torque_saturation(bench: Any) -> str:
    """What the first levels below the model's limits clip and move, and which joints saturate at the next."""
    s, t, levels = _torque(bench)
    plain, first, second = levels[:3]
    laws = [c for c in CONTROLLERS if ("torque_limit", plain, c) in t["median_saturation"]]
    top = max(np.nanmax(_get(t, "median_saturation", plain, c)) for c in laws)
    head = (
        "at the model's limits no controller saturates"
        if top == 0
        else f"at the model's limits the command is clipped in at most {_pct(top, 1)} of the periods"
    )
    clip = max(np.nanmax(_get(t, "median_saturation", first, c)) for c in laws)
    moves = max(
        np.nanmax(np.abs(_get(t, "median_peak_error", first, c) / _get(t, "median_peak_error", plain, c) - 1))
        for c in laws
    )
    common, extra = _saturating(s, t, second)
    values = [_get(t, "median_saturation", second, c)[j] for c in laws for j in common]
    joints = [s["joints"][j].replace("_", " ") for j in common]
    named = ", ".join(joints[:-1]) + f" and {joints[-1]}" if len(joints) > 1 else "".join(joints)
    more = "; ".join(
        f"the {CONTROLLERS[c].label}'s {s['joints'][j].replace('_', ' ')} in"
        f" {_pct(_get(t, 'median_saturation', second, c)[j])}"
        for c, j in extra
    )
    at_second = (
        f"the {named} saturate in {_span(100 * min(values), 100 * max(values), '.0f')} % of the periods"
        + (f", {more}" if more else "")
        if common
        else "no joint saturates under every controller"
    )
    return (
        f"{head}; at {first:g} of them the command is clipped in at most {_pct(clip, 1)} of the periods and no"
        f" peak error moves by more than {_pct(moves)}; at {second:g} {at_second}"
    )


def _torque_fails(bench: Any) -> str:
    _, t, levels = _torque(bench)
    lv = _first_all_fail(t, levels, None)
    if lv is None:
        return "at no level does every integral controller fail on every seed"
    return f"at {lv:g} every integral controller fails on every seed"


def _windup_joint(s: dict, t: dict, lv: float) -> int:
    """The joint the linear PID and NL PID saturate most at ``lv``."""
    return int(np.nanargmax(sum(_get(t, "median_saturation", lv, c) for c in (_PID, _NLPID))))


def _torque_windup(bench: Any) -> str:
    """How the linear PID's and NL PID's integral and peak error grow at the first level that fails them all."""
    s, t, levels = _torque(bench)
    plain, lv = levels[0], _first_all_fail(t, levels, levels[-1])
    j = _windup_joint(s, t, lv)
    joint, pair = s["joints"][j].replace("_", " "), (_PID, _NLPID)
    before, after = ([_get(t, "median_peak_integral_error", x, c)[j] for c in pair] for x in (plain, lv))
    sat = [_get(t, "median_saturation", lv, c)[j] for c in pair]
    peaks = [[_get(t, "median_peak_error", x, c)[j] for c in pair] for x in (plain, lv)]
    verb = "grows" if all(a > b for a, b in zip(after, before, strict=True)) else "goes"
    return (
        f"the {joint}'s peak |∫e dt| of the linear PID and NL PID {verb} from {before[0]:.2f} / {before[1]:.2f} rad s"
        f" to {after[0]:.2f} / {after[1]:.2f} rad s at {lv:g} (the {joint} saturated in"
        f" {_span(100 * min(sat), 100 * max(sat), '.0f')} % of the periods) and their {joint} peak errors from"
        f" {_span(min(peaks[0]), max(peaks[0]), '.2f')} to {_span(min(peaks[1]), max(peaks[1]), '.2f')} rad"
    )


def _torque_rnlpid(bench: Any) -> str:
    """The RNL PID's integral at the first level below the limits, and where it fails and saturates."""
    s, t, levels = _torque(bench)
    j = _windup_joint(s, t, _first_all_fail(t, levels, levels[-1]))
    first = levels[1]
    integral = {c: _get(t, "median_peak_integral_error", first, c)[j] for c in _INTEGRAL}
    least = integral[_RNLPID] < min(integral[_PID], integral[_NLPID])
    smallest = "holds the smallest" if least else "does not hold the"
    lv = next((lv for lv in levels if t["failures"][("torque_limit", lv, _RNLPID)][0]), levels[-1])
    k, n = t["failures"][("torque_limit", lv, _RNLPID)][:2]
    others = [c for c in CONTROLLERS if c != _RNLPID and ("torque_limit", lv, c) in t["failures"]]
    most = max(t["failures"][("torque_limit", lv, c)][0] for c in others)
    how = "fails most" if k > most else "fails"
    common, _ = _saturating(s, t, lv)
    mine = [_get(t, "median_saturation", lv, _RNLPID)[i] for i in common]
    theirs = [_get(t, "median_saturation", lv, c)[i] for c in others for i in common]
    saturating = "most" if min(mine) > max(theirs) else "least" if max(mine) < min(theirs) else "as much"
    return (
        f"{smallest} {s['joints'][j].replace('_', ' ')} integral at {first:g} but {how} at {lv:g} ({k} of {n}, the"
        f" others at most {most} of {n}), saturating"
        f" {saturating} ({_span(100 * min(mine), 100 * max(mine), '.0f')} %"
        f" of the periods against {_span(100 * min(theirs), 100 * max(theirs), '.0f')} %)"
    )


def _torque_nlpd(bench: Any) -> str:
    """How far the NL PD's peak errors move down to the lowest level at which it does not fail."""
    _, t, levels = _torque(bench)
    held = [lv for lv in levels if t["failures"][("torque_limit", lv, _NLPD)][0] == 0]
    lv = min(held)
    moves = np.abs(_get(t, "median_peak_error", lv, _NLPD) / _get(t, "median_peak_error", levels[0], _NLPD) - 1)
    return f"its (large) peak errors move by at most {_pct(np.nanmax(moves))} down to {lv:g}"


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
# docs/design.md: the per-joint rule's exponent by runs (benchmarks/per_joint_exponent.py --json)

#: The exponents as the docs write them.
_EXPONENTS = {0.5: "½", 0.75: "¾", 0.25: "¼"}


def _joint_name(joint: str) -> str:
    """A URDF joint's name as prose says it: ``wrist_3_joint`` is wrist 3, ``joint6`` joint 6."""
    return re.sub(r"(?<=[^\d\s])(\d+)$", r" \1", joint.removesuffix("_joint").replace("_", " "))


def _worst(study: dict, arm: str, controller: str) -> list[tuple[float, float, int]]:
    """Per exponent of ``arm`` (in the study's order): p, the worst joint's median peak error and its index."""
    label, out = CONTROLLERS[controller].label, []
    for row in (r for r in study["rows"] if r["arm"] == arm):
        peaks = row["peak_error"][label][:-1]  # the last column is the diverged count
        out.append((row["p"], max(peaks), peaks.index(max(peaks))))
    return out


def _exponent_arm(bench: Any, arm: str) -> str:
    """How the NL PID's worst joint moves with p on ``arm``: the joint at the first p and, where another, at the
    last, with how much that joint's R grows between them."""
    from .scenario_files import load_scenario

    study = bench.study_data["per_joint_exponent"]
    sc = load_scenario(arm)
    rows, worst = [r for r in study["rows"] if r["arm"] == arm], _worst(study, arm, _NLPID)
    names = [_joint_name(sc.robot.joints[j]) for _, _, j in worst]
    _, peak0, j0 = worst[0]
    parts = []
    for k, (p, peak, j) in enumerate(worst):
        where = ""
        if names[0] != names[-1] and k in (0, len(worst) - 1):
            grows = rows[k]["R"][j] / rows[0]["R"][j]
            where = f" ({names[k]})" if k == 0 else f" ({names[k]}, whose R grows {grows:.0f}-fold)"
        at = f"{' rad' if k == 0 else ''} at {'p = ' if k == 0 else ''}{_EXPONENTS.get(p, f'{p:g}')}"
        parts.append(f"{peak:.2g}{at}{where}")
    said = ", ".join(parts[:-1]) + f" and {parts[-1]}"
    head = f"on the {sc.robot.name.upper()} the NL PID's worst joint"
    if names[0] == names[-1]:
        return f"{head} ({names[0]}) peaks at about {said}"
    then = rows[-1]["peak_error"][CONTROLLERS[_NLPID].label][j0]
    verb = "drops to" if then < peak0 else "rises to" if then > peak0 else "stays at"
    return f"{head} peaks at about {said}, while the {names[0]}'s peak {verb} {then:.2g}"


def _exponent_runs(bench: Any) -> str:
    """The exponent study: each arm's NL PID worst joint against p, and whether the linear PID orders alike."""
    study = bench.study_data["per_joint_exponent"]
    arms = list(dict.fromkeys(r["arm"] for r in study["rows"]))
    text = "; ".join(_exponent_arm(bench, arm) for arm in arms)
    same = [
        np.argsort([w for _, w, _ in _worst(study, a, _PID)]).tolist()
        == np.argsort([w for _, w, _ in _worst(study, a, _NLPID)]).tolist()
        for a in arms
    ]
    if all(same):
        order = f"orders the exponents the same on {'both arms' if len(arms) == 2 else 'every arm'}"
    else:
        order = "orders the exponents otherwise on " + ", ".join(a for a, s in zip(arms, same, strict=True) if not s)
    return f"{text[0].upper()}{text[1:]}. The linear PID {order}"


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
        else "the committed data predate their record, which `summary.json` and `benchmarks/data/results.json` carry"
        " from the next bench on"
    )
    return (
        f"bit for bit under the same MuJoCo, NumPy, SciPy and Numba versions ({which}); under others `docs` and"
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
    "seed-check": _seed_check,
    "seed-misses": _seed_misses,
    "box-warns": _box_warns,
    "torque-saturation": _torque_saturation,
    "torque-fails": _torque_fails,
    "torque-windup": _torque_windup,
    "torque-rnlpid": _torque_rnlpid,
    "torque-nlpd": _torque_nlpd,
    "exponent-runs": _exponent_runs,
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
