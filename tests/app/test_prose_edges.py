"""The rules of nlhinf/app/prose.py at their edges: each comparison that picks a sentence's words.

Each test calls the template that holds one rule with an input exactly at the rule's edge (a ratio of 1, a
count equal to the most, two equal values) and one step to each side (``math.nextafter`` or ±1), and asserts
the words and figures the sentence then says; a flipped comparison (``<`` for ``<=``) fails it. The data are
hand-made: the templates' helpers that read the sweep (``_ratio``, ``_medians``, ``from_sweep``, ...) are
replaced by ones that return the values under test, and the studies are small dicts of the committed layout.
Branches that no committed data reach (one seed lost, none missed, a single joint) get an input here too.
"""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from nlhinf.app import prose
from nlhinf.control.registry import CONTROLLERS

PID, NLPD, NLPID, RNL = prose._PID, prose._NLPD, prose._NLPID, prose._RNLPID
LABEL = {c: CONTROLLERS[c].label for c in CONTROLLERS}
BELOW, ABOVE = math.nextafter(1.0, 0.0), math.nextafter(1.0, 2.0)


def _patch(monkeypatch, **helpers):
    for name, value in helpers.items():
        monkeypatch.setattr(prose, name, value)


def _by_name(values: dict):
    """A stand-in for ``_ratio``/``_medians``: the array given for the scenario (and controller) asked."""
    return lambda bench, name, *args: np.asarray(values.get((name, *args[:1]), values.get(name)), float)


def _joints(monkeypatch):
    monkeypatch.setattr(prose, "_joint", lambda bench, name, i: f"j{i}")


# ----------------------------------------------------------------------------------------------------------
# small helpers: _span's a == b, _level's level == 1, _count's n == 1, _get's None


@pytest.mark.parametrize(("lo", "hi", "said"), [(1.0, 1.0, "1.0"), (1.0, 1.04, "1.0"), (1.0, 1.1, "1.0–1.1")])
def test_a_span_whose_ends_print_alike_is_one_figure(lo, hi, said):
    assert prose._span(lo, hi, ".1f") == said


@pytest.mark.parametrize(
    ("axis", "level", "said"),
    [("delay", 0, "a delay of 0 periods"), ("delay", 1, "a delay of 1 period"), ("delay", 2, "a delay of 2 periods")]
    + [("rate", 1, "1 Hz")],
)
def test_one_period_of_delay_is_singular(axis, level, said):
    assert prose._level(axis, level) == said


@pytest.mark.parametrize(("n", "said"), [(0, "0"), (1, "one"), (2, "2")])
def test_a_count_of_one_is_a_word(n, said):
    assert prose._count(n) == said


def test_a_missing_table_value_reads_as_nan():
    t = {"x": {("torque_limit", 0.5, PID): [None, 0.25]}}
    got = prose._get(t, "x", 0.5, PID)
    assert np.isnan(got[0]) and got[1] == 0.25


# ----------------------------------------------------------------------------------------------------------
# _change's r < 1 / r > 1 and _two_link_nlpid_linear's rule < 1: a ratio of exactly 1 changes nothing


@pytest.mark.parametrize(
    ("r", "said"),
    [(BELOW, "lowers the error by 0 %"), (1.0, "leaves the error unchanged"), (ABOVE, "raises the error by 0 %")]
    + [(0.8, "lowers the error by 20 %"), (1.5, "raises the error by 50 %")],
)
def test_a_ratio_of_exactly_one_leaves_the_figure_unchanged(r, said):
    assert prose._change(r, "the error") == said


@pytest.mark.parametrize(
    ("rule", "paper", "said"),
    [
        (BELOW, 0.9, "lower the linear PID's peak error by 0 % at joint 1 (10 % at 50 kHz)"),
        (1.0, 0.9, "leave the linear PID's peak error unchanged at joint 1 (10 % at 50 kHz)"),
        (ABOVE, 0.9, "raise the linear PID's peak error by 0 % at joint 1 (10 % at 50 kHz)"),
        (0.92, 0.924, "lower the linear PID's peak error by 8 % at joint 1 (both rates)"),
        (0.92, 0.926, "lower the linear PID's peak error by 8 % at joint 1 (7 % at 50 kHz)"),
    ],
)
def test_the_two_link_nl_pid_sentence_at_a_ratio_of_one(monkeypatch, rule, paper, said):
    """The verb from rule < 1 / rule > 1 (exactly 1: unchanged); "both rates" where the two print alike."""
    _patch(monkeypatch, _ratio=_by_name({"two_link": [rule, 1.0], "two_link_paper": [paper, 1.0]}))
    assert prose._two_link_nlpid_linear(None) == said


# ----------------------------------------------------------------------------------------------------------
# docs/results-rm10.md: the heavy joints' r < 1, the wrist's all < 1 / all > 1, the gearless r > 1


@pytest.mark.parametrize(
    ("waist", "first"),
    [
        (BELOW, "lowers NL PID's peak error by 0 % (j0), 50 % (j1) and 50 % (j2)"),
        (1.0, "leaves the j0 unchanged; lowers the j1 by 50 %; lowers the j2 by 50 %"),
        (ABOVE, "raises the j0 by 0 %; lowers the j1 by 50 %; lowers the j2 by 50 %"),
    ],
)
def test_the_heavy_joints_are_lowered_one_by_one_only_while_every_ratio_is_below_one(monkeypatch, waist, first):
    _joints(monkeypatch)
    _patch(monkeypatch, _ratio=_by_name({"rm10_rule": [waist, 0.5, 0.5, 0.9, 0.9, 0.9]}))
    assert prose._rm10_rnlpid_helps(None) == f"{first}, and by 10.0 % at the wrist"


@pytest.mark.parametrize(
    ("wrist", "said"),
    [
        ([BELOW, 0.5, 0.5], "and by 0.0–50.0 % at the wrist"),
        ([1.0, 0.5, 0.5], "and at the wrist changes it by −50.0–+0.0 %"),
        ([1.0, 1.0, 1.0], "and at the wrist changes it by +0.0 %"),
        ([1.0, 1.5, 1.5], "and at the wrist changes it by +0.0–+50.0 %"),
        ([ABOVE, 1.5, 1.5], "but raises it by 0.0–50.0 % at the wrist"),
    ],
)
def test_the_wrist_is_one_verb_only_while_every_wrist_ratio_is_on_one_side_of_one(monkeypatch, wrist, said):
    _joints(monkeypatch)
    _patch(monkeypatch, _ratio=_by_name({"rm10_rule": [0.5, 0.5, 0.5, *wrist]}))
    text = prose._rm10_rnlpid_helps(None)
    assert text == f"lowers NL PID's peak error by 50 % (j0), 50 % (j1) and 50 % (j2), {said}".replace("−", "-")


@pytest.mark.parametrize(("first", "worse"), [(BELOW, 1), (1.0, 1), (ABOVE, 2)])
def test_a_gearless_joint_is_worse_only_above_a_ratio_of_one(monkeypatch, first, worse):
    _patch(monkeypatch, _ratio=_by_name({"rm10_gearless": [first, 0.5, 1.5]}), _diverged=lambda b, n, c: f"<{c}>")
    assert prose._rm10_gearless(None) == (
        f"here NL PID is worse at {worse} of 3 joints (ratios 0.5–1.5), NL PD diverges in <{NLPD}> runs and NL PID"
        f" in <{NLPID}>"
    )


def _comp(seeds, lost=(), diverged=0):
    """A stand-in for ``from_sweep``'s comparison: the RNL PID's runs on ``seeds``, those in ``lost`` diverged."""
    runs = {(c, s): SimpleNamespace(diverged=c == RNL and s in lost) for c in CONTROLLERS for s in seeds}
    return SimpleNamespace(seeds=list(seeds), runs=runs, diverged=lambda controller: diverged)


@pytest.mark.parametrize(("k", "said"), [(3, "3 of 4"), (4, "all 4"), (0, "0 of 4")])
def test_every_run_diverged_reads_all(monkeypatch, k, said):
    _patch(monkeypatch, from_sweep=lambda sweep, name: _comp(range(4), diverged=k))
    assert prose._diverged(SimpleNamespace(sweep=None), "rm10", NLPD) == said


@pytest.mark.parametrize(
    ("lost", "said"),
    [((), "none diverges"), ((2,), "seed 2 diverges"), ((1, 3), "seeds 1 and 3 diverge")]
    + [((0, 1, 3), "seeds 0, 1 and 3 diverge")],
)
def test_the_printed_design_names_one_lost_seed_in_the_singular_and_none_as_none(monkeypatch, lost, said):
    """_design_paper_holds' len(lost) > 1: a bench that lost one seed (or none) is no plural list."""
    _patch(monkeypatch, from_sweep=lambda sweep, name: _comp(range(4), lost))
    text = prose._design_paper_holds(SimpleNamespace(sweep=None))
    assert text == f"finishes {4 - len(lost)} of 4 seeds at 50 kHz ({said}"


@pytest.mark.parametrize("held", [3, 4])
def test_a_controller_that_held_every_seed_names_no_seed_count(monkeypatch, held):
    _patch(monkeypatch, _medians=lambda b, n, c: np.array([1e-4, 2e-3]), _held=lambda b, n, c: held)
    bench = SimpleNamespace(data={"seeds": {"two_link_paper": [0, 1, 2, 3]}})
    seeds = "" if held == 4 else f", {held} seeds"
    parts = [f"1.0e-4 / 2.0e-3 ({LABEL[c]}{seeds})" for c in (PID, NLPD, NLPID)]
    assert prose._two_link_paper_peaks(bench) == (
        f"the median peaks are {', '.join(parts)} and 1.0e-4 / 2.0e-3 rad ({LABEL[RNL]}{seeds})"
    )


def test_the_paper_weights_name_only_the_controllers_that_finish(monkeypatch):
    """_rm10_paper_weights' isfinite filter: a controller with an unbounded median is left out of the ratio."""
    _joints(monkeypatch)
    paper = {("rm10", PID): [0.2, 0.4], ("rm10", NLPID): [np.inf, 0.3], ("rm10_rule", PID): [0.1, 0.1]}
    _patch(monkeypatch, _medians=_by_name({**paper, ("rm10_rule", NLPID): [0.1, 0.1]}))
    assert prose._rm10_paper_weights(None) == f"up to 4 times at the j1 (0.20–0.40 rad, the {LABEL[PID]})"


# ----------------------------------------------------------------------------------------------------------
# docs/robustness.md, the two_link profile: the delay's "harmless", the RNL PID's rnl < min, the growth's >


def _profile_of(levels: dict, median: dict, failures: dict | None = None):
    """A stand-in for ``_profile``: the levels and the tables keyed (axis, level, controller)."""
    return lambda bench, name: (levels, median, failures or {k: (0, 8) for k in median})


def _two_link_bench(monkeypatch, levels, median, failures=None):
    _patch(monkeypatch, _profile=_profile_of(levels, median, failures))
    monkeypatch.setattr(prose, "_scenario_of", lambda b, n: SimpleNamespace(uncertainty=SimpleNamespace(fraction=0.5)))
    return SimpleNamespace(data={"robustness": {"two_link": {"joints": ["shoulder", "elbow"]}}})


@pytest.mark.parametrize(
    ("counts", "said"),
    [
        ({}, "two is harmless, 5 periods is harmless"),
        ({(2.0, NLPD): 1}, f"two lose 0 of 8 plants (1 of 8 for the {LABEL[NLPD]}), 5 periods is harmless"),
        ({(2.0, c): 1 for c in CONTROLLERS}, "two lose 1 of 8 plants, 5 periods is harmless"),
    ],
)
def test_a_delay_is_harmless_only_where_no_controller_loses_a_plant(monkeypatch, counts, said):
    """_two_link_delay: common[0] == 0 and no odd count; a count ±1 from the common one is named; a level
    with no word is said in periods; the plain level is left out."""
    levels = {"delay": [0.0, 2.0, 5.0]}
    median = {("delay", lv, c): np.ones(2) for lv in levels["delay"] for c in CONTROLLERS}
    failures = {k: (counts.get(k[1:], 0), 8) for k in median}
    assert prose._two_link_delay(_two_link_bench(monkeypatch, levels, median, failures)) == said


@pytest.mark.parametrize(
    ("rnl", "said"),
    [
        (math.nextafter(0.5, 0.0), "the elbow at a delay of 2 periods"),
        (0.5, "the elbow at a delay of 2 periods; the shoulder and elbow at deviations of ±60 %"),
        (math.nextafter(0.5, 1.0), "the elbow at a delay of 2 periods; the shoulder and elbow at deviations of ±60 %"),
    ],
)
def test_the_rnl_pid_is_the_smallest_only_strictly_below_every_other(monkeypatch, rnl, said):
    """_two_link_smallest's not rnl < min(...): a tie is a miss (the delay's elbow, tied on every input; the
    deviation's joints at rnl); misses at the same levels of an axis are said together (the shoulder and
    elbow), each axis's levels its own way (a delay in periods, a deviation as ± of nominal)."""
    levels = {"delay": [2.0], "deviation": [1.2]}
    median = {(a, lv, c): np.array([1.0, 0.5]) for a, lvs in levels.items() for lv in lvs for c in CONTROLLERS}
    median[("deviation", 1.2, RNL)] = np.array([rnl - 0.5, rnl])
    median.update({("deviation", 1.2, c): np.array([0.0, 0.5]) for c in (PID, NLPD)})
    median[("delay", 2.0, RNL)] = np.array([0.5, 0.5])
    text = prose._two_link_smallest(_two_link_bench(monkeypatch, levels, median))
    head = f"The {LABEL[RNL]} has the smallest median peak error at every level and joint"
    assert text == f"{head} but {said}"
    median[("delay", 2.0, RNL)] = np.array([0.5, math.nextafter(0.5, 0.0)])
    median[("deviation", 1.2, RNL)] = np.array([-1.0, 0.0])
    assert prose._two_link_smallest(_two_link_bench(monkeypatch, levels, median)) == head
    assert prose._levels("noise", [0.01, 0.02], 0.5) == "noise 0.01, 0.02"


@pytest.mark.parametrize(
    ("rnl", "fastest", "lost"),
    [(math.nextafter(2.0, 0.0), "grows", 0), (2.0, "grows", 0), (math.nextafter(2.0, 3.0), "grows fastest", 0)]
    + [(2.0, "grows", 1)],
)
def test_the_rnl_pid_grows_fastest_only_strictly_above_the_others(monkeypatch, rnl, fastest, lost):
    """_two_link_deviation's growth > others, at the largest deviation whose failures are all == 0 (one lost
    plant at ±70 % moves it to ±60 %)."""
    levels = {"deviation": [1.0, 1.2, 1.4]}
    median = {("deviation", lv, c): np.array([1.0, 1.0]) for lv in levels["deviation"] for c in CONTROLLERS}
    for lv in (1.2, 1.4):
        median[("deviation", lv, PID)] = np.array([2.0, 1.0])
        median[("deviation", lv, RNL)] = np.array([rnl, 1.0])
    failures = {k: (lost if k[1:] == (1.4, NLPD) else 0, 8) for k in median}
    text = prose._two_link_deviation(_two_link_bench(monkeypatch, levels, median, failures))
    at = "60" if lost else "70"
    assert text == (
        f"its error {fastest} with the parameter deviation (×{rnl:.2f} at ±{at} %, the largest deviation at which"
        " no plant fails, where the others grow by at most ×2.00)"
    )


# ----------------------------------------------------------------------------------------------------------
# docs/robustness.md, the torque-limit profile: saturation > 0, windup a > b, least <, k > most, mine > theirs

TABLES = ("median_peak_error", "failures", "predicted_unstable", "median_saturation", "median_peak_integral_error")
LEVELS = (1.0, 0.9, 0.8, 0.7)


def _torque_study(edits: dict) -> SimpleNamespace:
    """A torque-limit study on two joints: every run held, no saturation, every peak and integral 0.1, but
    ``edits`` {(table, level, controller): value}; a bench that holds it."""
    value = {"failures": [0, 4], "predicted_unstable": False, "median_saturation": [0.0, 0.0]}
    study = {"levels": {"torque_limit": list(LEVELS)}, "joints": ["waist", "shoulder"], "finished": [], "missed": []}
    for table in (*TABLES, "failed_seeds", "predicted_failing_seeds"):
        study[table] = [
            {
                "axis": "torque_limit",
                "level": lv,
                "controller": c,
                "value": edits.get((table, lv, c), value.get(table, [])),
            }
            for lv in LEVELS
            for c in CONTROLLERS
        ]
        if table in ("median_peak_error", "median_peak_integral_error"):
            for r in study[table]:
                r["value"] = edits.get((table, r["level"], r["controller"]), [0.1, 0.1])
    return SimpleNamespace(study_data={prose._TORQUE: study})


@pytest.mark.parametrize(("x", "common"), [(0.0, []), (math.nextafter(0.0, 1.0), [1])])
def test_a_joint_saturates_only_above_zero(x, common):
    """_saturating's sat > 0 (both rules): a joint at exactly 0 is no saturating joint, one float above is."""
    edits = {("median_saturation", 0.8, c): [0.0, x] for c in CONTROLLERS}
    edits[("median_saturation", 0.8, RNL)] = [x, x]
    s, t = prose._study(_torque_study(edits), prose._TORQUE)
    extra = [(RNL, 0)] if x else []
    assert prose._saturating(s, t, 0.8) == (common, extra)


@pytest.mark.parametrize(
    ("top", "head"), [(0.0, "no controller saturates"), (1e-4, "the command is clipped in at most 0.0 %")]
)
def test_the_model_limits_saturate_nothing_only_at_exactly_zero(top, head):
    """_torque_saturation's top == 0, its one common joint (no "and") and its extra pairs, and none common."""
    edits = {("median_saturation", 1.0, NLPD): [0.0, top]}
    edits |= {("median_saturation", 0.8, c): [0.0, 0.05] for c in CONTROLLERS}
    edits[("median_saturation", 0.8, RNL)] = [0.02, 0.05]
    text = prose._torque_saturation(_torque_study(edits))
    assert text == (
        f"at the model's limits {head}{' of the periods' if top else ''}; at 0.9 of them the command is clipped in at"
        f" most 0.0 % of the periods and no peak error moves by more than 0 %; at 0.8 the shoulder saturate in 5 % of"
        f" the periods, the {LABEL[RNL]}'s waist in 2 %"
    )
    none = prose._torque_saturation(_torque_study({("median_saturation", 0.8, PID): [0.1, 0.1]}))
    assert none.endswith("at 0.8 no joint saturates under every controller")


@pytest.mark.parametrize(
    ("after", "verb"), [(math.nextafter(0.3, 0.0), "goes"), (0.3, "goes"), (math.nextafter(0.3, 1.0), "grows")]
)
def test_the_integral_grows_only_where_both_end_strictly_above_where_they_began(after, verb):
    """_torque_windup's all(a > b): the NL PID's integral at the last level equal to (or below) its start goes."""
    edits = {("median_peak_integral_error", 1.0, c): [0.1, 0.3] for c in (PID, NLPID)}
    edits[("median_peak_integral_error", 0.7, PID)] = [0.1, 0.5]
    edits[("median_peak_integral_error", 0.7, NLPID)] = [0.1, after]
    edits |= {("median_saturation", 0.7, c): [0.0, 0.25] for c in (PID, NLPID)}
    assert prose._torque_windup(_torque_study(edits)) == (
        f"the shoulder's peak |∫e dt| of the linear PID and NL PID {verb} from 0.30 / 0.30 rad s to 0.50 / 0.30 rad s"
        " at 0.7 (the shoulder saturated in 25 % of the periods) and their shoulder peak errors from 0.10 to 0.10 rad"
    )


@pytest.mark.parametrize(("k", "failing"), [(3, 0.7), (4, 0.8)])
def test_every_integral_controller_fails_only_where_each_loses_every_seed(k, failing):
    """_all_fail's k == n at 0.8 (3 of 4 is not all); 0.7 always fails all; no such level reads so."""
    edits = {("failures", 0.7, c): [4, 4] for c in prose._INTEGRAL}
    edits |= {("failures", 0.8, c): [4, 4] for c in prose._INTEGRAL} | {("failures", 0.8, RNL): [k, 4]}
    assert prose._torque_fails(_torque_study(edits)) == f"at {failing:g} every integral controller fails on every seed"
    assert prose._torque_fails(_torque_study({})) == "at no level does every integral controller fail on every seed"


@pytest.mark.parametrize(("count", "lowest"), [(0, 0.7), (1, 0.8)])
def test_the_nl_pd_holds_down_to_the_lowest_level_with_no_failure(count, lowest):
    """_torque_nlpd's == 0: one failure at 0.7 stops it at 0.8; the move is from the model's limits."""
    edits = {("failures", 0.7, NLPD): [count, 4], ("median_peak_error", 0.8, NLPD): [0.1, 0.15]}
    text = prose._torque_nlpd(_torque_study(edits))
    assert text == f"its (large) peak errors move by at most {50 if lowest == 0.8 else 0} % down to {lowest:g}"


def _rnlpid_text(integral=0.2, k=2, mine=0.05) -> str:
    """_torque_rnlpid on a study where the shoulder winds up: the others' integrals at 0.9 are 0.2 and 0.3,
    their most failures at 0.8 two of 4 and their shoulder saturation 0.04–0.06; the RNL PID's are the args."""
    edits = {("median_saturation", 0.7, c): [0.0, 0.3] for c in (PID, NLPID)}
    edits |= {
        ("median_peak_integral_error", 0.9, PID): [0.1, 0.2],
        ("median_peak_integral_error", 0.9, NLPID): [0.1, 0.3],
    }
    edits |= {("median_peak_integral_error", 0.9, RNL): [0.1, integral]}
    edits |= {("failures", 0.8, PID): [1, 4], ("failures", 0.8, NLPD): [2, 4], ("failures", 0.8, RNL): [k, 4]}
    edits |= {("median_saturation", 0.8, c): [0.0, 0.04 + 0.01 * i] for i, c in enumerate((PID, NLPD, NLPID))}
    edits[("median_saturation", 0.8, RNL)] = [0.0, mine]
    return prose._torque_rnlpid(_torque_study(edits))


@pytest.mark.parametrize(
    ("integral", "said"),
    [
        (math.nextafter(0.2, 0.0), "holds the smallest"),
        (0.2, "does not hold the"),
        (math.nextafter(0.2, 1.0), "does not hold the"),
    ],
)
def test_the_rnl_pid_holds_the_smallest_integral_only_strictly_below_the_others(integral, said):
    assert _rnlpid_text(integral=integral).startswith(f"{said} shoulder integral at 0.9 but fails at 0.8 (2 of 4")


@pytest.mark.parametrize(("k", "how"), [(1, "fails"), (2, "fails"), (3, "fails most")])
def test_the_rnl_pid_fails_most_only_above_the_others_most(k, how):
    """k > most at the first level where the RNL PID fails (k > 0: at 0.8, not at 0.9 where none fails)."""
    assert f"at 0.9 but {how} at 0.8 ({k} of 4, the others at most 2 of 4)," in _rnlpid_text(k=k)


@pytest.mark.parametrize(
    ("mine", "said"),
    [
        (math.nextafter(0.04, 0.0), "least (4 %"),
        (0.04, "as much (4 %"),
        (0.06, "as much (6 %"),
        (math.nextafter(0.06, 1.0), "most (6 %"),
    ],
)
def test_the_rnl_pid_saturates_most_or_least_only_outside_the_others_span(mine, said):
    """min(mine) > max(theirs) saturates most, max(mine) < min(theirs) least (issue 31: it read "as much" for a
    RNL PID saturating less than every other), ties and overlaps as much."""
    assert _rnlpid_text(mine=mine).endswith(f"saturating {said} of the periods against 4–6 %)")


# ----------------------------------------------------------------------------------------------------------
# docs/design.md: the check's verdicts (len(caught) == len(lost), missed) and the exponent study (then < peak0)


@pytest.mark.parametrize(
    ("called", "said"),
    [
        ((1, 2, 3), "it predicts all 2 divergences and calls 1 more seeds (1) diverging that hold"),
        ((2,), "it predicts 1 of the 2 divergences and calls 0 more seeds () diverging that hold"),
    ],
)
def test_the_layer_check_predicts_all_only_where_it_calls_every_lost_seed(monkeypatch, called, said):
    verdicts = {s: SimpleNamespace(verdict="diverges" if s in called else "holds") for s in range(4)}
    _patch(monkeypatch, _printed_layer=lambda bench: (verdicts, [0, 1]))
    tail = ": it errs on the safe side there" if 3 in called else ", and misses seeds 3"
    assert prose._layer_verdicts(None) == said + tail


def _exponent_bench(then: float | None = None, arms: tuple = ("arm_ur5", "arm_z1")):
    """The committed exponent study (its arms ``arms``), the UR5's first worst joint's last peak ``then``."""
    import json

    from nlhinf.app.docs import Bench
    from nlhinf.app.studies import load_studies

    studies = json.loads(json.dumps(load_studies()))
    study = studies["per_joint_exponent"]
    ur5 = [r for r in study["rows"] if r["arm"] == "arm_ur5"]
    study["rows"] = [r for r in study["rows"] if r["arm"] in arms]
    label = LABEL[NLPID]
    first = ur5[0]["peak_error"][label][:-1]
    if then is not None:
        ur5[-1]["peak_error"][label][first.index(max(first))] = then
    return Bench({}, {}, studies), max(first)


@pytest.mark.parametrize(("step", "verb"), [(-1, "drops to"), (0, "stays at"), (1, "rises to")])
def test_the_first_worst_joints_peak_stays_where_it_ends_equal(step, verb):
    """_exponent_arm's then < peak0 (issue 31: an equal peak read "rises"); the UR5's worst joint moves."""
    _, peak0 = _exponent_bench()
    then = peak0 if step == 0 else math.nextafter(peak0, peak0 + step)
    text = prose._exponent_arm(_exponent_bench(then)[0], "arm_ur5")
    assert text.endswith(f"(wrist 3, whose R grows 10-fold), while the shoulder lift's peak {verb} {then:.2g}")


def test_one_arm_orders_the_exponents_on_every_arm():
    """_exponent_runs' len(arms) == 2: a study of one arm says "every arm"."""
    text = prose._exponent_runs(_exponent_bench(arms=("arm_z1",))[0])
    assert text.startswith("On the Z1 the NL PID's worst joint (joint 6) peaks at about 0.66 rad at p = ½")
    assert text.endswith(f"The {LABEL[PID]} orders the exponents the same on every arm")
