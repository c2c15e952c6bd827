"""What users read from run, view, check, compare and the bench report, off the shipped path (issue 18).

Every case runs in-process through :func:`nlhinf.app.cli.main` on short scenarios (0.3 s of the 2-link arm, a
small bound box so that the design takes a fraction of a second) and asserts exit codes, files and the
one line a user reads.
"""

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from nlhinf.app.cli import main
from nlhinf.control.controllers import CONTROLLERS

from ..sweep.test_recording import rrd_rows

ROOT = Path(__file__).resolve().parent.parent.parent

#: 0.3 s of two_link with one step torque at 0.1 s; a box of 3 configurations x 4 vertices for the design.
SHORT = """
base = "two_link"
name = "{name}"
duration = 0.3
{robot}
[[disturbances]]
kind = "step_torque"
joint = "shoulder"
torque = {torque}
start = 0.1
[uncertainty]
fraction = 0.2
bound_parameters = ["m1", "m2", "I1", "I2"]
bound_configurations = 3
bound_vertices = 4
{extra}
"""


def scenario(folder: Path, name: str, *, torque: float = 7.0, robot: str = "", extra: str = "", file: str = "") -> str:
    """A short scenario file ``folder/FILE`` (default ``NAME.toml``); its path."""
    path = folder / (file or f"{name}.toml")
    path.write_text(SHORT.format(name=name, torque=torque, robot=robot, extra=extra))
    return str(path)


#: A plugin controller per way of failing: PD gains around the nominal model otherwise.
PLUGIN = """
import numpy as np
from nlhinf import Controller


class P(Controller):
    name = "p_{kind}"

    def __init__(self, model, design):
        if "{kind}" == "init":
            raise RuntimeError("bad init")
        self.n = model.n
        self.robust_norm = 0.0

    def compute(self, q, qd, q_r, qd_r, qdd_r):
        kind = "{kind}"
        if kind == "raise":
            raise RuntimeError("boom in compute")
        if kind == "shape":
            return np.zeros(self.n + 1)
        if kind == "none":
            return None
        if kind == "strings":
            return ["a"] * self.n
        if kind == "nan":
            return np.full(self.n, np.nan)
        return -50.0 * (q - q_r) - 5.0 * (qd - qd_r)
"""


def plugin(folder: Path, kind: str) -> str:
    """A plugin file failing as ``kind`` says; its ``PATH:Class`` spec."""
    path = folder / f"plugin_{kind}.py"
    path.write_text(PLUGIN.format(kind=kind))
    return f"{path}:P"


def one_line_error(capsys, *fragments) -> str:
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("nlhinf: error: "), err
    for f in fragments:
        assert f in lines[0], lines[0]
    return lines[0]


BENCH = ["--seeds", "1", "--no-speed", "--no-robustness"]


@pytest.fixture(scope="module")
def diverged_sweep(tmp_path_factory):
    """A bench of two scenarios: ``div`` (every run diverges at t = 0: max_torque 0.001 N m) and ``ok``, where
    the linear PID and the NL PD run and a plugin returns NaN (diverges at t = 0); with recordings."""
    saved = dict(CONTROLLERS)
    d = tmp_path_factory.mktemp("diverged")
    div = scenario(d, "div", extra="[limits]\nmax_torque = 0.001")
    ok = scenario(d, "ok")
    nan = plugin(d, "nan")
    out = d / "results"
    code = main(["bench", div, ok, *BENCH, "--controllers", f"pid,nlpd,{nan}", "--out", str(out)])
    yield code, out, (div, ok, nan)
    CONTROLLERS.clear()
    CONTROLLERS.update(saved)


def test_runs_that_diverge_at_the_first_sample_leave_the_summary_and_report_written(diverged_sweep):
    code, out, _ = diverged_sweep
    assert code == 0  # a divergence is a result, not a failure
    for name in ("summary.json", "summary.csv", "report.md"):
        assert (out / name).is_file(), name
    runs = json.loads((out / "summary.json").read_text())["runs"]
    assert sorted((r["scenario"], r["controller"], r["status"]) for r in runs) == [
        ("div", "nlpd", "diverged"),
        ("div", "p_nan", "diverged"),
        ("div", "pid", "diverged"),
        ("ok", "nlpd", "ok"),
        ("ok", "p_nan", "diverged"),
        ("ok", "pid", "ok"),
    ]
    report = (out / "report.md").read_text()
    assert "4 runs diverged at their first sample" in report
    assert "- div pid seed 0: commanded torque" in report and "above limits.max_torque = 0.001 N m" in report
    assert "- ok p_nan seed 0: non-finite torque" in report
    # the healthy controllers' error traces are drawn; the scenario where nothing ran has no trace plot
    assert "![tracking error, ok](ok-errors.png)" in report and (out / "ok-errors.png").stat().st_size > 0
    assert not (out / "div-errors.png").exists() and "could not be drawn" not in report


def test_resuming_a_sweep_with_runs_diverged_at_the_first_sample_writes_the_same_report(diverged_sweep, capsys):
    _, out, (div, ok, nan) = diverged_sweep
    before = (out / "report.md").read_text()
    (out / "report.md").unlink()
    assert main(["bench", div, ok, *BENCH, "--controllers", f"pid,nlpd,{nan}", "--out", str(out), "--resume"]) == 0
    assert "(6 reused from the journal)" in capsys.readouterr().out
    after = (out / "report.md").read_text()
    strip = [line for line in before.splitlines() if not line.startswith("Command:")]
    assert [line for line in after.splitlines() if not line.startswith("Command:")] == strip


def test_view_of_a_folder_with_a_run_diverged_at_t0_shows_the_others_and_names_it(diverged_sweep, tmp_path, capsys):
    _, out, _ = diverged_sweep
    rrd = tmp_path / "ok.rrd"
    assert main(["view", str(out), "--scenario", "ok", "--seed", "0", "--save", str(rrd)]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [
        "nlhinf: note: skipped p_nan-seed0000.mcap, which holds no samples: its run diverged at t = 0.0 s: "
        "non-finite torque"
    ]
    rows = rrd_rows(rrd)
    assert rows["/error/shoulder/pid"] == rows["/error/shoulder/nlpd"] == 300
    assert not any("p_nan" in entity for entity in rows)


def test_view_of_a_folder_whose_every_run_diverged_at_t0_is_one_line(diverged_sweep, tmp_path, capsys):
    _, out, _ = diverged_sweep
    rrd = tmp_path / "div.rrd"
    assert main(["view", str(out), "--scenario", "div", "--seed", "0", "--save", str(rrd)]) == 2
    one_line_error(capsys, "holds no joint states (its run diverged at t = 0.0 s: commanded torque")
    assert not rrd.exists()


@pytest.mark.parametrize("name", ["../..", "..", "ok/../ok", "", "a" * 101, "ok\n", "/etc"])
def test_view_scenario_names_cannot_lead_out_of_the_results_folder(diverged_sweep, tmp_path, capsys, name):
    _, out, _ = diverged_sweep
    assert main(["view", str(out), "--scenario", name, "--seed", "0", "--save", str(tmp_path / "x.rrd")]) == 2
    one_line_error(capsys, "is not a scenario name (1-100 letters, digits, _ or -)")


def test_view_refuses_a_scenario_folder_linked_to_outside_the_results_folder(diverged_sweep, tmp_path, capsys):
    _, out, _ = diverged_sweep
    results = tmp_path / "results"
    shutil.copytree(out, results)
    (results / "runs" / "elsewhere").symlink_to(out / "runs" / "ok")
    assert (
        main(["view", str(results), "--scenario", "elsewhere", "--seed", "0", "--save", str(tmp_path / "x.rrd")]) == 2
    )
    one_line_error(capsys, "runs/elsewhere leads outside its runs/ folder")


@pytest.fixture(scope="module")
def arm(tmp_path_factory):
    """A robot card whose MJCF includes its materials from a second file, and two results folders of it: the
    linear PID and the NL PD with a 7.0 N m step, the NL PID with a 7.5 N m step."""
    d = tmp_path_factory.mktemp("arm")
    xml = (ROOT / "mjcf" / "two_link.xml").read_text()
    a, b = xml.index("  <asset>"), xml.index("</asset>") + len("</asset>")
    (d / "assets.xml").write_text("<mujoco>\n" + xml[a:b] + "\n</mujoco>\n")
    (d / "arm.xml").write_text(xml[:a] + '  <include file="assets.xml"/>' + xml[b:])
    card = (ROOT / "mjcf" / "two_link.toml").read_text().replace('mjcf = "two_link.xml"', 'mjcf = "arm.xml"')
    (d / "arm.toml").write_text(card)
    s70 = scenario(d, "s", robot='robot = "arm.toml"')
    s75 = scenario(d, "s", robot='robot = "arm.toml"', torque=7.5, file="s75.toml")
    assert main(["bench", s70, *BENCH, "--controllers", "pid,nlpd", "--out", str(d / "r70")]) == 0
    assert main(["bench", s75, *BENCH, "--controllers", "nlpid", "--out", str(d / "r75")]) == 0
    return d


def test_view_refuses_to_overlay_recordings_of_different_scenario_contents(arm, tmp_path, capsys):
    results = tmp_path / "results"
    shutil.copytree(arm / "r70", results)
    shutil.copy(arm / "r75" / "runs" / "s" / "nlpid-seed0000.mcap", results / "runs" / "s")
    hashes = {
        json.loads(line)["controller"]: json.loads(line)["scenario_hash"]
        for folder in ("r70", "r75")
        for line in (arm / folder / "runs.jsonl").read_text().splitlines()
    }
    assert hashes["pid"] == hashes["nlpd"] != hashes["nlpid"]
    rrd = tmp_path / "x.rrd"
    assert main(["view", str(results), "--scenario", "s", "--seed", "0", "--save", str(rrd)]) == 2
    one_line_error(capsys, "different scenario contents", hashes["nlpd"], hashes["nlpid"])
    assert not rrd.exists()
    # the same-content recordings alone are viewed
    (results / "runs" / "s" / "nlpid-seed0000.mcap").unlink()
    assert main(["view", str(results), "--scenario", "s", "--seed", "0", "--save", str(rrd)]) == 0
    assert rrd_rows(rrd)["/error/elbow/nlpd"] == 300


def test_view_of_a_recording_whose_included_mjcf_is_gone_is_one_line(arm, tmp_path, capsys):
    include = arm / "assets.xml"
    kept = include.read_text()
    include.unlink()
    try:
        rrd = tmp_path / "x.rrd"
        assert main(["view", str(arm / "r70"), "--scenario", "s", "--seed", "0", "--save", str(rrd)]) == 2
        # the card fails to load (a fresh process) or its model to compile (a card already loaded here)
        line = one_line_error(capsys, "the recording's robot", "Error opening file 'assets.xml'")
        assert str(arm / "arm.toml") in line or str(arm / "arm.xml") in line
        assert not rrd.exists() and not list(tmp_path.iterdir())
    finally:
        include.write_text(kept)


@pytest.mark.parametrize(
    "kind, fragment",
    [
        ("raise", "raised in compute: RuntimeError: boom in compute"),
        ("init", "raised in __init__: RuntimeError: bad init"),
        ("shape", "compute did not return 2 finite torques (ValueError: could not broadcast"),
        ("none", "compute did not return 2 finite torques (TypeError:"),
        ("strings", "compute did not return 2 finite torques ("),
    ],
)
def test_run_with_a_failing_plugin_is_one_line_naming_it_and_the_problem(tmp_path, capsys, kind, fragment):
    spec = plugin(tmp_path, kind)
    assert main(["run", scenario(tmp_path, "s"), "--controller", spec]) == 2
    one_line_error(capsys, f"controller p_{kind} ({spec})", fragment)


def test_a_plugin_whose_constructor_raises_fails_its_runs_and_the_others_still_run(tmp_path, capsys):
    """The bench designs and runs the other controllers and files the plugin's runs as failures (exit 1)."""
    out = tmp_path / "results"
    spec = plugin(tmp_path, "init")
    code = main(["bench", scenario(tmp_path, "s"), *BENCH, "--seeds", "2", "--no-record", "--controllers",
                 f"pid,{spec}", "--out", str(out)])  # fmt: skip
    assert code == 1
    runs = json.loads((out / "summary.json").read_text())["runs"]
    assert sorted((r["controller"], r["seed"], r["status"]) for r in runs) == [
        ("p_init", 0, "error"),
        ("p_init", 1, "error"),
        ("pid", 0, "ok"),
        ("pid", 1, "ok"),
    ]
    assert {r["error"] for r in runs if r["status"] == "error"} == {"RuntimeError: bad init"}
    report = (out / "report.md").read_text()
    assert "p_init failed in 2 of 2 runs: RuntimeError: bad init" in report
    assert "| p_init | - | - | failed in 2 of 2 |" in report
    (not_run,) = [line for line in report.splitlines() if line.startswith("Not run in this sweep:")]
    assert "NL PD" in not_run and "p_init" not in not_run


def test_compare_of_a_plugin_whose_runs_all_raise_says_so_and_exits_1(tmp_path, capsys):
    spec = plugin(tmp_path, "raise")
    assert main(["compare", scenario(tmp_path, "s"), "--seeds", "2", "--controllers", f"pid,{spec}"]) == 1
    out = capsys.readouterr().out
    assert "p_raise failed in 2 of 2 runs: RuntimeError: boom in compute" in out
    assert "| p_raise | - | - | failed in 2 of 2 |" in out
    (not_run,) = [line for line in out.splitlines() if line.startswith("Not run in this sweep:")]
    assert "NL PD" in not_run and "p_raise" not in not_run


def test_compare_exits_0_when_every_run_finished(tmp_path, capsys):
    spec = plugin(tmp_path, "pd")
    assert main(["compare", scenario(tmp_path, "s"), "--seeds", "2", "--controllers", f"pid,{spec}"]) == 0
    assert "failed in" not in capsys.readouterr().out


def test_check_rule_says_no_epsilon_meets_the_target_when_r_is_below_the_rule(tmp_path, capsys):
    weights = "[weights]\nQ1 = 0.25\nQ2 = 1.0\nQ3 = 4.0\nR = 1e-6"
    path = scenario(tmp_path, "low_r", extra=weights)
    code = main(["check", path, "--rule", "--seeds", "0"])
    captured = capsys.readouterr()
    assert code == 1 and "Traceback" not in captured.err  # its linear loops are predicted unstable
    (line,) = [s for s in captured.out.splitlines() if "no epsilon" in s]
    assert line.startswith(
        "rule at 1000 Hz with this scenario's weights: no epsilon in [1e-08, 1e+08] meets the target; best found "
        "epsilon = "
    )
    assert "< 0); the scenario's R is below the rule's" in line
    # the w_u rule itself still has an answer
    assert any(s.startswith("rule at 1000 Hz: smallest w_u = ") for s in captured.out.splitlines())


@pytest.mark.parametrize("R, below", [(1.21, False), (float(np.nextafter(1.21, 0.0)), True), (1.0, True)])
def test_check_rule_calls_r_below_the_rule_only_below_the_r_the_rule_writes(two_link, capsys, monkeypatch, R, below):
    """w_u = 1.1: the rule's R is 1.21 I as written (six digits; 1.1**2 is 1.2100000000000002). A scenario at that
    R is not below the rule; one ulp under it is (rule values stood in: what is tested is the clause)."""
    import dataclasses
    from types import SimpleNamespace

    import nlhinf.design.checked as checked
    from nlhinf.analysis.stability_check import design_rules
    from nlhinf.app import cli

    found, none = checked.RuleValue(1.1, *[float("nan")] * 4), checked.RuleValue(None, 1e-8, 1e8, 0.5, -0.1)
    rules = checked.Rules(found, found, np.ones(2), none)
    monkeypatch.setattr(checked, "rule_values", lambda *args, **kwargs: rules)
    sc = two_link.replace(weights=dataclasses.replace(two_link.weights, R=R * np.eye(2)))
    cli._print_rule(sc, design_rules(sc, None, SimpleNamespace(undesignable={})))
    (line,) = [s for s in capsys.readouterr().out.splitlines() if "no epsilon" in s]
    assert line.endswith("; the scenario's R is below the rule's 1.21 I") == below, line


def test_a_rule_search_that_no_value_meets_reports_the_best_value_found():
    from nlhinf.design.checked import _bisect_log
    from nlhinf.errors import RuleError

    with pytest.raises(RuleError) as info:
        _bisect_log(lambda v: -1.0 - abs(np.log10(v) - 2.0), 1e-8, 1e8)  # peaks at 100, at -1
    assert (info.value.best, info.value.margin, info.value.lo, info.value.hi) == (pytest.approx(100.0), -1.0, 1e-8, 1e8)
    assert "no value in [1e-08, 1e+08] meets the target; the best found is 100" in str(info.value)
    # a margin that reaches zero at 0.5 is bisected to within 2**-30 of a decade
    found = _bisect_log(lambda v: np.log10(v / 0.5), 1e-4, 10.0)
    assert found == pytest.approx(0.5, rel=1e-6) and found >= 0.5


def test_the_error_plot_is_titled_with_the_seed_whose_traces_it_shows(tmp_path, monkeypatch):
    """A resumed sweep can hold traces of another seed than its first (issue 18, F5)."""
    import nlhinf.analysis.plots
    from nlhinf.analysis.report import bench_report
    from nlhinf.app.scenario_files import load_scenario
    from nlhinf.sweep.bench import run_sweep

    drawn = []
    monkeypatch.setattr(nlhinf.analysis.plots, "error_traces", lambda traces, joints, title, path: drawn.append(
        (title, traces)) or Path(path))  # fmt: skip
    sc = load_scenario(scenario(tmp_path, "s"))
    sweep = run_sweep([sc], lambda _: (0, 1), workers=1, controllers=("pid", "nlpd"))
    traced = {(r.controller, r.seed) for r in sweep.rows if r.trace is not None}
    assert traced == {("pid", 0), ("nlpd", 0)}
    # as a resume would leave it: the first seed's traces gone, seed 1's kept from an earlier sweep
    other = {(r.controller, r.seed): r for r in sweep.rows}
    for c in ("pid", "nlpd"):
        other[(c, 0)].trace = None
        other[(c, 1)].trace = {"t": [0.0, 0.01, 0.02], "e": [[0.1, 0.2], [0.3, 0.4], [0.5, 0.6]]}
    bench_report(sweep, header="", out=tmp_path)
    (title, traces), = drawn  # fmt: skip
    assert title == "s: tracking error, seed 1"
    np.testing.assert_array_equal(traces["pid"]["e"], [[0.1, 0.2], [0.3, 0.4], [0.5, 0.6]])
    # traces of two seeds: the seed traced for the most controllers is drawn (the smallest of a tie), and named
    other[("pid", 0)].trace = {"t": [0.0, 0.01], "e": [[1.0, 2.0], [3.0, 4.0]]}
    drawn.clear()
    bench_report(sweep, header="", out=tmp_path)
    (title, traces), = drawn  # fmt: skip
    assert title == "s: tracking error, seed 1" and list(traces) == ["pid", "nlpd"]
    np.testing.assert_array_equal(traces["pid"]["e"], [[0.1, 0.2], [0.3, 0.4], [0.5, 0.6]])
    other[("nlpd", 0)].trace = {"t": [0.0], "e": [[5.0, 6.0]]}
    drawn.clear()
    bench_report(sweep, header="", out=tmp_path)
    (title, traces), = drawn  # fmt: skip
    assert title == "s: tracking error, seed 0" and list(traces) == ["pid", "nlpd"]
    np.testing.assert_array_equal(traces["pid"]["e"], [[1.0, 2.0], [3.0, 4.0]])
    np.testing.assert_array_equal(traces["nlpd"]["e"], [[5.0, 6.0]])


def test_an_error_plot_draws_one_sample_traces_and_lists_empty_ones(tmp_path, monkeypatch):
    """A run diverged at t = 0 keeps an empty trace (read back from JSON as [], one-dimensional)."""
    import nlhinf.analysis.plots

    figures = []
    monkeypatch.setattr(nlhinf.analysis.plots, "save_figure", lambda fig, path: figures.append(fig) or Path(path))
    nlhinf.analysis.plots.error_traces(
        {
            "pid": {"t": [], "e": []},
            "nlpd": {"t": [0.0], "e": [[0.1, 0.2]]},
            "nlpid": {"t": np.linspace(0, 1, 5), "e": np.full((5, 2), np.nan)},
        },
        ("shoulder", "elbow"),
        "t",
        tmp_path / "e.png",
    )
    (fig,) = figures
    shoulder, elbow = fig.axes
    legend = [t.get_text() for t in shoulder.get_legend().get_texts()]
    assert legend == ["linear PID (no samples)", "NL PD", "NL PID"]
    lines = {line.get_label(): line for line in elbow.get_lines()}
    assert len(lines["linear PID (no samples)"].get_xdata()) == 0
    assert lines["NL PD"].get_marker() == "o" and list(lines["NL PD"].get_ydata()) == [0.2]
    assert len(lines["NL PID"].get_xdata()) == 5


def test_run_of_a_plugin_that_returns_nan_is_one_line_and_exit_2(tmp_path, capsys):
    """N18 (issue 31): the loop ends the run on its first non-finite command from a finite state; ``run`` says
    so in one line naming the plugin and exits 2, as the docs promise (bench files it as a diverged run)."""
    path = tmp_path / "plugin_nan_run.py"  # a name of its own: the module's bench fixture registers p_nan
    path.write_text(PLUGIN.format(kind="nan").replace('name = "p_nan"', 'name = "p_nan_run"'))
    spec = f"{path}:P"
    assert main(["run", scenario(tmp_path, "s"), "--controller", spec]) == 2
    one_line_error(capsys, f"controller p_nan_run ({spec})", "compute did not return 2 finite torques", "t = 0 s")
    assert main(["run", scenario(tmp_path, "s"), "--controller", spec, "--json"]) == 2
    assert capsys.readouterr().out == ""
