"""Controllers from outside the package: a file, a module, an installed entry point, through the CLI and the API."""

import ast
import json
import re
import subprocess
import sys
import textwrap
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

import nlhinf
from nlhinf.control.controllers import BUILTIN, CONTROLLERS, resolve_controller
from nlhinf.errors import PluginError

from ..app.test_cli import assert_one_line_error, in_process
from ..app.test_cli import nlhinf as cli
from ..sweep.test_bench import SHORT

ROOT = Path(__file__).resolve().parent.parent.parent
SLOTINE_LI = f"{ROOT}/benchmarks/controllers/slotine_li.py:SlotineLi"


def test_a_controller_file_runs_through_the_python_api_and_holds_its_predicted_offset(two_link, two_link_design):
    """Slotine-Li has no integral: on the nominal plant a step d leaves e = d / (K_D lambda) on its joint."""
    name = resolve_controller(SLOTINE_LI)
    assert name == "slotine_li" and CONTROLLERS[name].__name__ == "SlotineLi"
    cls = CONTROLLERS[name]
    sc = two_link.replace(uncertainty=dict(parameters=()))  # the plant is the nominal model
    tape = nlhinf.simulate(scenario=sc, controller=name, seed=0, design=two_link_design)
    assert not tape.diverged
    model = nlhinf.NominalModel.from_robot(sc.robot)
    model.update(np.zeros(2), np.zeros(2))
    K_D = cls.KD_RATE * np.diag(model.M)
    # joint 2's 2 N m acts from 0.75 s, joint 1's 7 N m from 1.25 s; both settle long before 5 s
    np.testing.assert_allclose(tape.e[-1], np.array([7.0, 2.0]) / (K_D * cls.LAMBDA), rtol=0.02)


def test_a_controller_file_is_benchmarked_against_the_four_through_the_cli(tmp_path, capsys):
    """Through main(argv) in this process (the command line's parsing and output; a subprocess adds only the
    interpreter's start, which the exit-code tests of test_cli.py cover). On the 1.3 s cut of two_link of the
    sweep tests (both disturbance steps, a small sample of the bound box): what is checked is the plugin's
    way through the sweep, its report and the single run, not two_link's numbers (test_sim, test_batch)."""
    out = tmp_path / "results"
    short = tmp_path / "short.toml"
    short.write_text(SHORT)
    proc = in_process(
        capsys,
        "bench",
        str(short),
        "--seeds",
        "1",
        "--no-speed",
        "--no-record",
        "--no-robustness",
        "--out",
        str(out),
        "--controllers",
        f"pid,nlpd,nlpid,rnlpid,{SLOTINE_LI}",
    )
    assert proc.returncode == 0, proc.stderr
    runs = json.loads((out / "summary.json").read_text())["runs"]
    assert {r["controller"] for r in runs} == {"pid", "nlpd", "nlpid", "rnlpid", "slotine_li"}
    assert all(r["status"] == "ok" for r in runs)
    assert "| Slotine–Li |" in (out / "report.md").read_text()
    one = in_process(capsys, "run", str(short), "--controller", SLOTINE_LI, "--seed", "0", "--json")
    assert one.returncode == 0, one.stderr
    # the sweep's run and the single run are the same run
    row = next(r for r in runs if r["controller"] == "slotine_li")
    assert json.loads(one.stdout)["metrics"]["peak_error"] == row["metrics"]["peak_error"]


def test_an_installed_entry_point_is_a_controller_like_the_built_ins(tmp_path):
    pkg = tmp_path / "site" / "fakepd"
    pkg.mkdir(parents=True)
    (pkg / "__init__.py").write_text(
        textwrap.dedent('''
        import numpy as np
        from nlhinf import Controller

        class FakePD(Controller):
            """Gravity compensation and a joint PD: tau = Mhat (qdd_r - 400 e - 40 ed) + Nhat."""
            name = "fakepd"
            label = "fake PD"

            def compute(self, q, qd, q_r, qd_r, qdd_r):
                self.model.update(q, qd)
                return self.model.M @ (qdd_r - 400.0 * (q - q_r) - 40.0 * (qd - qd_r)) + self.model.N
    ''')
    )
    dist = tmp_path / "site" / "fakepd-0.1.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: fakepd\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text("[nlhinf.controllers]\nfakepd = fakepd:FakePD\n")
    env = {"PYTHONPATH": str(tmp_path / "site"), "PATH": "/usr/bin:/bin"}
    proc = subprocess.run(
        [sys.executable, "-m", "nlhinf", "run", "two_link", "--controller", "fakepd", "--json"],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["controller"] == "fakepd" and out["metrics"]["diverged"] is False
    assert 0 < out["metrics"]["peak_error"]["shoulder"] < 0.05


@pytest.mark.parametrize(
    "spec, fragment",
    [
        ("no_such_controller", "unknown controller 'no_such_controller'"),
        ("/nonexistent/c.py:C", "not found"),
        (f"{ROOT}/benchmarks/controllers/slotine_li.py:Missing", "has no 'Missing'"),
        ("json:JSONDecoder", "is not a subclass of nlhinf.Controller"),
    ],
)
def test_a_bad_plugin_is_one_line_and_exit_2(spec, fragment):
    with pytest.raises(PluginError, match=None) as info:
        resolve_controller(spec)
    assert fragment in str(info.value)
    assert_one_line_error(cli("run", "two_link", "--controller", spec), fragment)


def test_a_robot_card_outside_the_package_is_a_robot(tmp_path):
    """A card file (its MJCF beside it) names a robot, as a path from the scenario file."""
    import shutil

    from nlhinf.app.scenario_files import load_scenario

    shutil.copy(ROOT / "mjcf" / "two_link.xml", tmp_path / "arm.xml")
    card = (ROOT / "mjcf" / "two_link.toml").read_text().replace('mjcf = "two_link.xml"', 'mjcf = "arm.xml"')
    (tmp_path / "arm.toml").write_text(card)
    (tmp_path / "mine.toml").write_text('base = "two_link"\nrobot = "arm.toml"\nduration = 1.3\n')
    sc = load_scenario(tmp_path / "mine.toml")
    assert sc.robot.name == "arm" and sc.robot.mjcf_path == tmp_path / "arm.xml"
    shipped = load_scenario("two_link")
    design = nlhinf.make_design(sc)
    tape = nlhinf.simulate(scenario=sc, controller="nlpid", seed=3, design=design)
    short = shipped.replace(timing=dict(duration=1.3))
    same = nlhinf.simulate(scenario=short, controller="nlpid", seed=3, design=nlhinf.make_design(short))
    np.testing.assert_array_equal(tape.q, same.q)  # the same model under another name: the same run
    with pytest.raises(nlhinf.errors.DesignError, match="the design is for robot arm, not two_link"):
        nlhinf.simulate(scenario=short, controller="nlpid", seed=3, design=design)  # a design names its robot


#: Two plugins for the capability tests: a joint PD on computed torque whose robust_norm is 1 + ||e||
#: (never 0, so a zero-filled channel cannot pass for it), once declaring it a robust term with its own
#: colour, and once not (its robust_norm is the same: the declaration, not the value, decides the channel).
CAPABLE_PLUGINS = """
import numpy as np
from nlhinf import Controller

class RobustPD(Controller):
    name = "robust_pd"
    label = "robust PD"
    colour = "#123456"
    robust_term = True
    extends = "nlpid"

    def compute(self, q, qd, q_r, qd_r, qdd_r):
        self.model.update(q, qd)
        e = q - q_r
        self.robust_norm = 1.0 + float(np.sqrt(e @ e))
        return self.model.M @ (qdd_r - 400.0 * e - 40.0 * (qd - qd_r)) + self.model.N

class PlainPD(RobustPD):
    name = "plain_pd"
    robust_term = False
"""


def capable_plugins(folder: Path) -> tuple[str, str]:
    """Register the two plugins of :data:`CAPABLE_PLUGINS` from a file in ``folder``: (robust, plain) names."""
    path = folder / "capable.py"
    path.write_text(CAPABLE_PLUGINS)
    return resolve_controller(f"{path}:RobustPD"), resolve_controller(f"{path}:PlainPD")


def test_the_built_ins_capabilities_are_the_papers_roles():
    from nlhinf.analysis.compare import RATIOS, ratio_pairs
    from nlhinf.analysis.plots import COLOURS
    from nlhinf.control.controllers import capable

    assert {c: cls.colour for c, cls in CONTROLLERS.items()} == {
        "pid": "#7f7f7f",
        "nlpd": "#d62728",
        "nlpid": "#1f77b4",
        "rnlpid": "#2ca02c",
    }
    assert dict(COLOURS) == {c: CONTROLLERS[c].colour for c in BUILTIN}
    assert capable("robust_term") == capable("boundary_layer") == ("rnlpid",) and capable("baseline") == ("pid",)
    # the report's columns, in the order the report has always had them
    assert RATIOS == ratio_pairs() == (("nlpid", "nlpd"), ("rnlpid", "nlpid"), ("nlpid", "pid"), ("rnlpid", "pid"))


def test_a_subclass_of_a_built_in_inherits_its_law_but_not_its_name_colour_or_place_in_the_paper(tmp_path):
    from nlhinf.analysis.compare import ratio_pairs

    robust, plain = capable_plugins(tmp_path)
    (tmp_path / "sub.py").write_text(
        "from nlhinf.control.controllers import RNLPID\n\nclass MyRNL(RNLPID):\n    name = 'my_rnl'\n"
    )
    sub = CONTROLLERS[resolve_controller(f"{tmp_path}/sub.py:MyRNL")]
    assert (sub.label, sub.colour, sub.extends, sub.baseline) == ("my_rnl", None, None, False)
    assert sub.robust_term and sub.boundary_layer  # the robust term's law is inherited
    # PlainPD's parent RobustPD is registered: PlainPD has its own name as label, no colour, no place
    assert (CONTROLLERS[plain].label, CONTROLLERS[plain].colour, CONTROLLERS[plain].extends) == (plain, None, None)
    # a plugin that extends a built-in joins the paired ratios, after the built-ins' own
    assert ratio_pairs() == (
        ("nlpid", "nlpd"),
        ("rnlpid", "nlpid"),
        (robust, "nlpid"),
        ("nlpid", "pid"),
        ("rnlpid", "pid"),
        (robust, "pid"),
    )
    # the linear PID is the paper's baseline (every "X / linear PID" row); a subclass of it is not: no
    # "X / my_pid" row joins the ratios
    (tmp_path / "subpid.py").write_text(
        "from nlhinf.control.controllers import LinearPID\n\nclass MyPID(LinearPID):\n    name = 'my_pid'\n"
    )
    mine = CONTROLLERS[resolve_controller(f"{tmp_path}/subpid.py:MyPID")]
    assert CONTROLLERS["pid"].baseline is True
    assert (mine.label, mine.colour, mine.extends, mine.baseline) == ("my_pid", None, None, False)
    assert not [pair for pair in ratio_pairs() if "my_pid" in pair]


def test_a_plugins_label_and_colour_are_its_rows_and_its_legend_entry(tmp_path, two_link, monkeypatch):
    from nlhinf.analysis import plots
    from nlhinf.analysis.compare import Comparison, format_report

    from ..analysis.test_compare import results

    robust, plain = capable_plugins(tmp_path)
    names = ("peak_error", "steady_state_error", "peak_torque", "torque_variation", "saturation", "peak_integral_error")
    runs = {
        (c, s): {**{m: {"shoulder": p * (s + 1), "elbow": p} for m in names}, "diverged": False}
        for c, p in ((robust, 0.5), ("nlpid", 2.0), (plain, 1.0))
        for s in (0, 1)
    }
    nothing_undesignable = SimpleNamespace(undesignable={})
    report = format_report(Comparison(two_link, (0, 1), results(runs), nothing_undesignable), figures={})
    assert "| robust PD | " in report and f"| {plain} | " in report
    # its ratio over the controller it extends: 0.5 / 2.0 at every joint and seed
    assert "| robust PD / NL PID | 0.250 [0.250, 0.250] | 0.250 [0.250, 0.250] | 0.250 [0.250, 0.250] | - |" in report

    drawn = {}
    monkeypatch.setattr(plots, "save_figure", lambda fig, path: drawn.setdefault("fig", fig))
    t = np.linspace(0.0, 1.0, 5)
    traces = {c: {"t": t, "e": np.zeros((5, 2))} for c in ("nlpid", robust, plain)}
    plots.error_traces(traces, ("shoulder", "elbow"), "title", tmp_path / "e.png")
    ax = drawn["fig"].axes[0]
    handles, labels = ax.get_legend_handles_labels()
    assert labels == ["NL PID", "robust PD", plain]
    assert [h.get_color() for h in handles[:2]] == ["#1f77b4", "#123456"]
    assert handles[2].get_color() not in ("#1f77b4", "#123456")  # no colour declared: matplotlib's cycle


#: The built-ins' registry names, which only their own module and data (TOML, tests) may spell out.
_BUILTIN_WORDS = re.compile(r"(?<![\w-])(nlpd|nlpid|rnlpid)(?![\w-])")


def builtin_names_in(source: str) -> list[tuple[int, str]]:
    """(line, text) of each string constant of ``source`` that is a built-in's name or holds one as a word,
    docstrings aside (they may name the paper's controllers). The word "pid" alone is also a process id (the
    journal's lock messages), so only a constant that is exactly "pid" counts for the linear PID."""
    tree = ast.parse(source)
    docstrings = {
        id(node.body[0].value)
        for node in ast.walk(tree)
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef))
        and node.body
        and isinstance(node.body[0], ast.Expr)
        and isinstance(node.body[0].value, ast.Constant)
    }
    return [
        (node.lineno, node.value)
        for node in ast.walk(tree)
        if isinstance(node, ast.Constant)
        and isinstance(node.value, str)
        and id(node) not in docstrings
        and (node.value in BUILTIN or _BUILTIN_WORDS.search(node.value))
    ]


def test_no_module_but_the_controllers_own_spells_a_built_in_name():
    """The registry is the one source of truth: outside ``nlhinf/control/controllers.py`` the package reads
    what it needs of a controller from its class (:func:`builtin_names_in` says what counts as spelling)."""
    found = [
        f"{path.relative_to(ROOT)}:{line}: {text[:60]!r}"
        for path in sorted((ROOT / "nlhinf").rglob("*.py"))
        if path != ROOT / "nlhinf" / "control" / "controllers.py"
        for line, text in builtin_names_in(path.read_text())
    ]
    assert not found, "\n".join(found)


def test_the_name_test_sees_a_built_in_name_in_code_but_not_in_a_docstring_or_a_process_id():
    source = (
        '"""The rnlpid module."""\n'
        'x = {"pid": 1}\n'
        'def f():\n    """nlpd, in a docstring."""\n    return f"{x} uses nlpid", "sweep (pid 12)", "nlpid_x"\n'
    )
    assert builtin_names_in(source) == [(2, "pid"), (5, " uses nlpid")]
