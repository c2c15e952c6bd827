"""The claims file is validated at load as a scenario file is: each refusal one line, at each boundary.

Every case edits the shipped ``benchmarks/claims/paper.toml`` in one place and loads the copy; a refused
file raises :class:`nlhinf.errors.ClaimsError` (a :class:`~nlhinf.errors.ScenarioError`), which the
command line prints as one line with exit status 2.
"""

import math

import numpy as np
import pytest

from nlhinf.analysis import claims as claims_module
from nlhinf.analysis.report import CLAIMS, read_claims
from nlhinf.errors import ClaimsError, ScenarioError

SHIPPED = CLAIMS.read_text()
RULE = "margin = 0.30\nlevel = 0.95\nmin_seeds = 6\npower_target = 0.8\nmax_seeds = 256\n"
FIRST = 'scenario = "two_link_paper"\nnum = "nlpid"\nden = "nlpd"\njoint = "all"\npaper = 0.35\n'


def _file(tmp_path, old: str = "", new: str = "", text: str | None = None):
    """The shipped claims file with its first ``old`` replaced by ``new``, written to ``tmp_path``."""
    if text is None:
        assert old in SHIPPED, old
        text = SHIPPED.replace(old, new, 1)
    path = tmp_path / "paper.toml"
    path.write_text(text)
    return path


def _rule(**values) -> str:
    lines = dict(line.split(" = ") for line in RULE.splitlines())
    lines.update({k: str(v) for k, v in values.items()})
    return "".join(f"{k} = {v}\n" for k, v in lines.items())


def test_the_shipped_file_loads_and_its_rule_section_is_the_one_these_cases_edit():
    rule, claims = read_claims()
    assert RULE in SHIPPED and FIRST in SHIPPED
    assert len(claims) == 9 and rule.margin == 0.30


@pytest.mark.parametrize(
    "values, accepted",
    [
        (dict(margin=0), False),  # the boundary: a band of width zero
        (dict(margin=-0.01), False),  # a negative margin would flip verdicts
        (dict(margin=0.01), True),
        (dict(margin="inf"), False),
        (dict(margin='"0.3"'), False),
        (dict(level=0), False),
        (dict(level=-0.01), False),
        (dict(level=0.01, min_seeds=6), True),
        (dict(level=1), False),
        (dict(level=1.01), False),
        (dict(level=0.99, min_seeds=8), True),  # 1 - 2^-7 = 99.2 %: eight seeds reach 99 %
        (dict(level=0.99, min_seeds=7), False),  # 1 - 2^-6 = 98.4 %
        (dict(min_seeds=6), True),  # at 95 %: the range of 6 covers the median 96.9 % of the time
        (dict(min_seeds=5), False),  # of 5, 93.75 %: min_seeds = 5 would let a verdict stand on less
        (dict(min_seeds=7), True),
        (dict(min_seeds=2), False),  # the case: 50 % coverage
        (dict(level=0.9375, min_seeds=5), True),  # exactly at 93.75 %
        (dict(level=0.9376, min_seeds=5), False),
        (dict(min_seeds="true"), False),
        (dict(min_seeds=6.0), False),
        (dict(power_target=0), False),
        (dict(power_target=1), False),
        (dict(power_target=0.99), True),
        (dict(max_seeds=6), True),  # = min_seeds
        (dict(max_seeds=5), False),
        (dict(max_seeds=4096), True),
        (dict(max_seeds=4097), False),
        (dict(margim=0.3), False),  # an unknown key
    ],
)
def test_the_rule_is_refused_outside_what_it_can_mean(tmp_path, values, accepted):
    path = _file(tmp_path, RULE, _rule(**values))
    if accepted:
        rule, _ = read_claims(path)
        for key, value in values.items():
            assert getattr(rule, key) == value
        return
    with pytest.raises(ClaimsError) as info:
        read_claims(path)
    message = str(info.value)
    assert "\n" not in message and message.startswith("claims file paper.toml, [rule]")
    assert next(iter(values)) in message


@pytest.mark.parametrize(
    "old, new, accepted, named",
    [
        ("paper = 0.35\n", "paper = 0\n", False, "paper"),  # no band of ratios holds zero
        ("paper = 0.35\n", "paper = -0.35\n", False, "paper"),
        ("paper = 0.35\n", "paper = 1e-9\n", True, ""),
        ("paper = 0.35\n", "paper = 0.35\nmargin = 0\n", False, "margin"),
        ("paper = 0.35\n", "paper = 0.35\nmargin = -0.1\n", False, "margin"),
        ("paper = 0.35\n", "paper = 0.35\nmargin = 0.01\n", True, ""),
        ('kind = "ratio"\nscenario', 'kind = "ratios"\nscenario', False, "kind"),
        ('num = "nlpid"', 'num = "nlpidd"', False, "num"),
        ('den = "nlpd"', 'den = 3', False, "den"),
        ('scenario = "two_link_paper"', 'scenario = "two_link_papers"', False, "scenario"),
        ('expect = "inconclusive"', 'expect = "reproducd"', False, "expect"),
        ('expect = "inconclusive"', 'expect = "inconclusive"\nexpected = "x"', False, "expected"),
        ('joint = "all"', 'joint = "all"\ncontroller = "pid"', False, "controller"),  # a fails claim's field
        ('num = "nlpid"\n', "", False, "num"),  # a ratio needs both controllers
        ('controller = "nlpd"', 'controller = "nlpdd"', False, "controller"),
        ("paper = 1.0\nexpect = \"reproduced\"", "paper = 1.5\nexpect = \"reproduced\"", False, "paper"),  # a fraction
        ('expect = "reproduced"\nreason = "with the paper', 'expect = "larger improvement"\nreason = "with the paper',
         False, "expect"),  # not a verdict a fails claim can have
        ("[[figure]]\nrobot", "[[figure]]\nrobots", False, "robots"),
        ("[rule]", "[rules]\n[rule]", False, "rules"),
    ],
)  # fmt: skip
def test_a_claim_is_refused_unless_its_kind_controllers_scenario_and_figure_are_known(
    tmp_path, old, new, accepted, named
):
    path = _file(tmp_path, old, new)
    if accepted:
        read_claims(path)
        return
    with pytest.raises(ClaimsError) as info:
        read_claims(path)
    assert "\n" not in str(info.value) and named in str(info.value)


FAILS = 'controller = "nlpd"\npaper = 1.0\nexpect = "reproduced"'


@pytest.mark.parametrize(
    "paper, accepted",
    [
        (0.0, True),  # no run fails: the fraction's lower end
        (-math.nextafter(0.0, 1.0), False),  # the least negative float
        (1.0, True),  # every run fails: the shipped RM-10 PD claim
        (math.nextafter(1.0, 2.0), False),
    ],
)
def test_a_fails_claims_figure_is_a_fraction_with_both_ends_included(tmp_path, paper, accepted):
    """A fails claim's figure is the fraction of runs that fail, so [0, 1] is read closed at both ends.

    0 (the paper says no run fails) and 1 (every run fails, the shipped RM-10 PD claim) are figures a claims
    file states; one float past either end is refused in one line naming ``paper``.
    """
    path = _file(tmp_path, FAILS, FAILS.replace("paper = 1.0", f"paper = {paper!r}"))
    if accepted:
        _, claims = read_claims(path)
        assert [c.paper for c in claims if c.kind == "fails"] == [paper]
        return
    with pytest.raises(ClaimsError, match="paper must be a fraction of runs in") as info:
        read_claims(path)
    assert "\n" not in str(info.value)


def test_a_file_that_is_not_toml_is_one_line(tmp_path):
    with pytest.raises(ClaimsError, match="is not valid TOML") as info:
        read_claims(_file(tmp_path, text="[rule\nmargin = 0.3\n"))
    assert "\n" not in str(info.value)
    with pytest.raises(ClaimsError, match="cannot read"):
        read_claims(tmp_path / "absent.toml")
    assert issubclass(ClaimsError, ScenarioError)  # refused wherever a scenario is


def test_a_refused_claims_file_is_one_line_and_exit_2_and_writes_nothing(tmp_path, monkeypatch, capsys):
    from nlhinf.app.cli import main
    from nlhinf.app.docs import BEGIN, END

    readme = tmp_path / "README.md"
    readme.write_text(f"{BEGIN}\nold\n{END}\n")
    monkeypatch.setattr(claims_module, "CLAIMS", _file(tmp_path, RULE, _rule(min_seeds=2)))
    assert main(["docs", "--committed", "--readme", str(readme), "--docs", str(tmp_path / "pages")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "min_seeds must be at least 6" in err
    assert readme.read_text() == f"{BEGIN}\nold\n{END}\n"


def test_bench_refuses_a_bad_claims_file_before_it_runs_or_writes_anything(tmp_path, monkeypatch, capsys):
    from nlhinf.app.cli import main

    monkeypatch.setattr(claims_module, "CLAIMS", _file(tmp_path, RULE, _rule(margin=-0.1)))
    out = tmp_path / "results"
    assert main(["bench", "two_link", "--seeds", "1", "--no-robustness", "--no-record", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "margin must be positive" in err
    assert not out.exists()


def test_the_reasons_figures_are_what_the_committed_data_give():
    """A claim's ``reason`` (printed in the README's verdict table) quotes figures of the runs: each is held to
    the committed data at the rounding it is written with, so that a bench which moves one fails here until
    the reason is rewritten (issue 30: no figure typed by hand goes unchecked). The 50 kHz NL PID / NL PD
    median 0.45 and the nominal plant's 0.405; the RNL PID removing 77 % of the NL PID's peak on 29 of 32
    plants (3 diverge); and the design constant 83 = R(1 kHz rule) / R(paper)."""
    import json

    import numpy as np

    from nlhinf.analysis.compare import from_sweep, median_ci
    from nlhinf.app.docs import RESULTS, VERDICTS, Bench
    from nlhinf.app.scenario_files import load_scenario

    reasons = [c.reason for c in read_claims()[1] if c.reason]

    def reason(fragment: str) -> str:
        (found,) = [r for r in reasons if fragment in r]
        return found

    bench = Bench(json.loads(RESULTS.read_text()), json.loads(VERDICTS.read_text()))
    comp = from_sweep(bench.sweep, "two_link_paper")
    peak = {c: comp.metric(c, "peak_error").max(axis=1) for c in ("nlpid", "nlpd", "rnlpid")}
    nominal = {r[0]: max(r[3].values()) for r in bench.verdicts["nominal"]["two_link_paper"]["runs"]}
    first = reason("at the paper's weights and 50 kHz")
    assert f"put the median at {median_ci(peak['nlpid'] / peak['nlpd'])[0]:.2f} with" in first
    assert f"the nominal plant gives {nominal['nlpid'] / nominal['nlpd']:.3f}" in first
    cut = peak["rnlpid"] / peak["nlpid"]
    held = np.isfinite(cut)
    printed = reason("with the printed constants")
    assert f"removes {100 * (1 - median_ci(cut[held])[0]):.0f} % of the NL PID's peak" in printed
    assert f"on the {held.sum()} of {len(cut)} plants where it holds ({len(cut) - held.sum()} diverge)" in printed
    ratio = float(load_scenario("two_link").weights.R[0, 0] / load_scenario("two_link_paper").weights.R[0, 0])
    assert f"R must be {ratio:.0f} times softer" in reason("at 1 kHz R must be")


@pytest.mark.parametrize("seeds", [1, 2, 3])
def test_a_ratio_claims_power_is_computed_from_two_finite_ratios_on(seeds):
    """The power columns of a ratio row need an interval, which two finite ratios already give (the range).

    The verdict of 2 or 3 seeds is *too few seeds*, and the row still states its power at these seeds (0: below
    min_seeds the rule never says *reproduced*) and the seeds that would reach the target; one seed has no
    interval, so no power and no seeds needed.
    """
    from nlhinf.analysis.claims import evaluate_claim
    from nlhinf.analysis.statistics import seeds_for_power

    from .test_report import _claim, _hand_sweep

    ratios = [0.34, 0.36, 0.35][:seeds]
    rule = read_claims()[0]
    v = evaluate_claim(_claim(scenario="two_link"), _hand_sweep(ratios), rule)
    assert (v.seeds, v.verdict) == (seeds, "too few seeds")
    if seeds == 1:
        assert math.isnan(v.power) and math.isnan(v.power_low) and v.seeds_needed is None
        return
    assert (v.power, v.power_low, v.power_high, v.far) == (0.0, 0.0, 0.0, False)
    needed = seeds_for_power(
        np.array(ratios), 0.35, rule.margin, rule.power_target, rule.level, rule.min_seeds, rule.max_seeds
    )
    assert needed is not None and v.seeds_needed == needed and v.reachable


#: the nominal figure's tolerance as the code computes it: half the paper's rounding and the decimals' slack
TOLERANCE = claims_module.PAPER_ROUNDING / 2 + 1e-12


@pytest.mark.parametrize(
    "ratio, sign",
    [
        (math.nextafter(2 * TOLERANCE, 0.0), "="),
        (2 * TOLERANCE, "="),  # |ratio - paper| is the tolerance exactly (both doubled: the difference is exact)
        (math.nextafter(2 * TOLERANCE, 1.0), "≠"),
    ],
)
def test_the_nominal_figure_agrees_with_the_paper_at_the_tolerance_itself(ratio, sign):
    """The nominal plant's ratio agrees with the paper's figure within half its rounding, the edge included.

    A figure of exactly the tolerance (0.025 + 1e-12) against a ratio of twice it puts the difference on the
    edge with no rounding (the subtraction of two floats within a factor two is exact); one float further
    out is ``≠``.
    """
    from nlhinf.analysis.claims import nominal_figure

    from .test_report import _claim, _hand_sweep

    claim = _claim(scenario="two_link", paper=TOLERANCE)
    assert abs(2 * TOLERANCE - TOLERANCE) == TOLERANCE
    assert nominal_figure(claim, _hand_sweep([ratio])) == f"{ratio:.3g} ({sign} 0.025 at ±0.025)"
