"""Controllers from outside the package: a file, a module, an installed entry point, through the CLI and the API."""

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import nlhinf
from nlhinf.control.controllers import CONTROLLERS, resolve_controller
from nlhinf.errors import PluginError

from .test_cli import assert_one_line_error
from .test_cli import nlhinf as cli

ROOT = Path(__file__).resolve().parent.parent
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


def test_a_controller_file_is_benchmarked_against_the_four_through_the_cli(tmp_path):
    out = tmp_path / "results"
    proc = cli(
        "bench",
        "two_link",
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
    one = cli("run", "two_link", "--controller", SLOTINE_LI, "--seed", "0", "--json")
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

    from nlhinf.io.scenario_files import load_scenario

    shutil.copy(ROOT / "mjcf" / "two_link.xml", tmp_path / "arm.xml")
    card = (ROOT / "mjcf" / "two_link.toml").read_text().replace('mjcf = "two_link.xml"', 'mjcf = "arm.xml"')
    (tmp_path / "arm.toml").write_text(card)
    (tmp_path / "mine.toml").write_text('base = "two_link"\nrobot = "arm.toml"\nduration = 1.3\n')
    sc = load_scenario(tmp_path / "mine.toml")
    assert sc.robot.name == "arm" and sc.robot.mjcf_path == tmp_path / "arm.xml"
    shipped = load_scenario("two_link")
    design = nlhinf.make_design(sc)
    tape = nlhinf.simulate(scenario=sc, controller="nlpid", seed=3, design=design)
    same = nlhinf.simulate(
        scenario=shipped.replace(timing=dict(duration=1.3)), controller="nlpid", seed=3, design=design
    )
    np.testing.assert_array_equal(tape.q, same.q)  # the same model under another name: the same run
