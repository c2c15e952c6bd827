"""CI regression on the peak-error ratios (nlhinf.app.regression) and that it catches broken controllers.

The fast suite regresses the two_link part of the committed baseline (every seed of its subset, whole runs:
the same numbers ``make baseline`` wrote) and injects the faults there; the full subset, the 6-DOF rm10_rule's
12 s runs included (most of the cost), is checked against the whole baseline by a slow test (make test-all,
and ``python -m nlhinf baseline --check``).
"""

import dataclasses
import json

import numpy as np
import pytest

import nlhinf.sweep.bench
from nlhinf.app.regression import BASELINE, SUBSET, compare_to_baseline, load_baseline, run_subset, summarise
from nlhinf.app.scenario_files import load_scenario
from nlhinf.control.controllers import RNLPID
from nlhinf.errors import BaselineError
from nlhinf.sweep.bench import run_sweep

#: the scenario of the subset the fast tests regress on
FAST = "two_link"


def _fast_subset(workers, controllers=None):
    """run_subset restricted to FAST: the same scenario and seeds, so its summary is the baseline's FAST entry."""
    return run_sweep([load_scenario(FAST)], lambda sc: SUBSET[FAST], workers=workers, controllers=controllers)


def _only_fast(baseline):
    return {**baseline, "scenarios": {FAST: baseline["scenarios"][FAST]}}


@pytest.fixture(scope="module")
def clean_sweep():
    return _fast_subset(workers=2)


@pytest.fixture(scope="module")
def baseline():
    return load_baseline(BASELINE)


def with_faulty(clean, faulty):
    """The clean sweep with one controller's rows replaced by a faulty sweep's."""
    names = {r.controller for r in faulty.rows}
    merged = dataclasses.replace(clean, rows=[r for r in clean.rows if r.controller not in names] + faulty.rows)
    return summarise(merged)


def test_current_code_matches_the_committed_baseline_on_two_link(clean_sweep, baseline):
    problems = compare_to_baseline(summarise(clean_sweep), _only_fast(baseline))
    assert not problems, "peak-error ratios regressed:\n" + "\n".join(problems)


@pytest.mark.slow
def test_current_code_matches_the_committed_baseline(baseline):
    problems = compare_to_baseline(summarise(run_subset(workers=2)), baseline)
    assert not problems, "peak-error ratios regressed:\n" + "\n".join(problems)


def test_dropping_the_integral_term_of_the_nl_pid_is_caught(clean_sweep, baseline, monkeypatch):
    real_prepare = nlhinf.sweep.bench.prepare  # the design every sweep uses

    def no_integral(scenario, controllers=None):
        design, prediction = real_prepare(scenario, controllers)
        return dataclasses.replace(design, nlpid=design.nlpd), prediction

    monkeypatch.setattr(nlhinf.sweep.bench, "prepare", no_integral)
    faulty = _fast_subset(workers=1, controllers=("nlpid",))
    problems = compare_to_baseline(with_faulty(clean_sweep, faulty), _only_fast(baseline))
    assert any("nlpid/nlpd" in p for p in problems), problems


def test_flipping_the_sign_of_delta_v_is_caught(clean_sweep, baseline, monkeypatch):
    real_xi = RNLPID._xi
    # the one RNL PID law, which a single run (a batch of one) and the sweeps' batches share
    monkeypatch.setattr(RNLPID, "_xi", lambda self, qd, K: -real_xi(self, qd, K))
    faulty = _fast_subset(workers=1, controllers=("rnlpid",))
    problems = compare_to_baseline(with_faulty(clean_sweep, faulty), _only_fast(baseline))
    assert any("rnlpid/nlpid" in p or "rnlpid: diverged" in p for p in problems), problems


def test_the_report_names_scenario_joint_ratio_baseline_and_tolerance(baseline):
    current = json.loads(json.dumps(baseline))
    current["scenarios"]["two_link"]["ratios"]["nlpid/nlpd"]["shoulder"] *= 1.5
    current["scenarios"]["rm10_rule"]["diverged"]["nlpid"] = 2
    problems = compare_to_baseline(current, baseline)
    assert len(problems) == 2
    b = baseline["scenarios"]["two_link"]["ratios"]["nlpid/nlpd"]["shoulder"]
    assert problems[0] == f"two_link shoulder nlpid/nlpd: {round(1.5 * b, 4)} vs baseline {round(b, 4)} (tolerance 3%)"
    assert problems[1] == "rm10_rule nlpid: diverged in 2 runs, baseline 0"
    assert compare_to_baseline(baseline, baseline) == []


def test_a_ratio_that_had_no_finished_seed_is_a_regression_only_once_it_has_a_number(baseline):
    """A null ratio (no seed finished) in the baseline and the current run is no regression; a number where the
    baseline had null, or null where it had a number, is one, named with both sides."""
    base = json.loads(json.dumps(baseline))
    joints = base["scenarios"]["two_link"]["ratios"]["nlpid/nlpd"]
    joints["shoulder"] = None
    current = json.loads(json.dumps(base))
    assert compare_to_baseline(current, base) == []
    current["scenarios"]["two_link"]["ratios"]["nlpid/nlpd"]["shoulder"] = 0.5
    assert compare_to_baseline(current, base) == ["two_link shoulder nlpid/nlpd: 0.5 vs baseline None (tolerance 3%)"]
    assert compare_to_baseline(base, current) == ["two_link shoulder nlpid/nlpd: None vs baseline 0.5 (tolerance 3%)"]


def test_tolerance_is_tighter_than_the_injected_faults_move_the_ratios(clean_sweep, baseline):
    """The margin argument of nlhinf.app.regression, checked on the committed numbers."""
    tol = baseline["tolerance"]
    r = baseline["scenarios"]["two_link"]["ratios"]["nlpid/nlpd"]
    # without its integral the NL PID *is* the NL PD: the ratio becomes 1
    assert all(abs(1 - v) > 10 * tol * v for v in r.values())
    assert np.isfinite(list(r.values())).all()


@pytest.mark.parametrize("text", ["{not json", '{"tolerance": "x", "scenarios": {}}', '{"scenarios": {}}', "[]"])
def test_corrupted_baseline_is_refused(tmp_path, text):
    p = tmp_path / "baseline.json"
    p.write_text(text)
    with pytest.raises(BaselineError):
        load_baseline(p)


def test_baseline_check_says_when_the_library_versions_differ_and_the_tolerance_it_compares_within(baseline):
    from nlhinf.app.regression import versions_note
    from nlhinf.model.data import library_versions

    here = {**baseline, "versions": library_versions()}
    assert versions_note(here, here) is None
    other = {**here, "versions": {**library_versions(), "mujoco": "4.1.0"}}
    note = versions_note(here, other)
    assert "the baseline ran under mujoco 4.1.0" in note and f"mujoco {library_versions()['mujoco']}" in note
    assert note.endswith("compared within the baseline's tolerance of 3% relative")
    assert "versions it does not record" in versions_note(here, {k: v for k, v in here.items() if k != "versions"})


def test_the_baseline_command_writes_the_subset_and_its_check_finds_no_regression_against_it(
    tmp_path, capsys, monkeypatch, clean_sweep
):
    """``baseline PATH`` and ``baseline --check PATH`` as library calls behind the command: the written file is
    the subset's summary, and checking the same code against it gives no regression and no library note. The
    subset is its two_link part, the module's sweep of it (run once for every test here)."""
    import nlhinf.app.regression
    from nlhinf.app.cli import main

    monkeypatch.setattr(nlhinf.app.regression, "run_subset", lambda workers=0, controllers=None: clean_sweep)
    path = tmp_path / "baseline.json"
    assert main(["baseline", str(path), "--workers", "1"]) == 0
    assert capsys.readouterr().out == f"wrote {path}\n"
    written = load_baseline(path)
    assert list(written["scenarios"]) == [FAST]
    assert compare_to_baseline(written, _only_fast(load_baseline(BASELINE))) == []  # the committed one's figures
    assert main(["baseline", "--check", str(path), "--workers", "1"]) == 0
    assert capsys.readouterr().out == f"0 regressions against {path}\n"
