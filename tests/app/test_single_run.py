"""nlhinf.app.single_run: one run as a library call, without argv (issue 32, "commands only parse and print").

``python -m nlhinf run`` is the command line's face of :func:`run_one`; test_cli.py and test_cli_run_view.py pin
its output and one-line errors. These call it from Python on a short scenario and check what it returns.
"""

import numpy as np
import pytest

from nlhinf.app.single_run import RunOptions, SingleRun, run_one
from nlhinf.errors import PluginError
from nlhinf.loop.sim import simulate

PLUGIN = """
import numpy as np
from nlhinf import Controller


class NaNs(Controller):
    name = "nans_single_run"

    def __init__(self, model, design):
        self.n = model.n

    def compute(self, q, qd, q_r, qd_r, qdd_r):
        return np.full(self.n, np.nan)
"""


@pytest.fixture
def short(two_link):
    """two_link cut to 0.2 s with a small sample of its bound box."""
    return two_link.replace(timing=dict(duration=0.2), uncertainty=dict(bound_configurations=3, bound_vertices=4))


def test_run_one_returns_the_run_its_metrics_and_its_record(short, capsys):
    notes = []
    run = run_one(short, RunOptions("pid", seed=3), note=notes.append)
    assert isinstance(run, SingleRun) and (run.controller, run.seed, run.scenario) == ("pid", 3, short)
    assert not run.tape.diverged and run.tape.q.shape[1] == 2 and notes == [] == list(run.warnings)
    # the tape is the loop's own run of that seed, bit for bit, and the metrics are its metrics
    again = simulate(scenario=short, controller="pid", seed=3, design=run.design)
    assert np.array_equal(run.tape.q, again.q)
    peak = run.metrics.values["peak_error"]
    assert set(peak) == {"shoulder", "elbow"} and all(0 < v < 0.1 for v in peak.values())
    assert run.metrics.diverged is False
    record = run.record()
    assert (record["scenario"], record["controller"], record["seed"]) == (short.name, "pid", 3)
    assert record["control_rate_hz"] == 1000.0 and record["metrics"] == run.metrics.to_json()
    assert record["predicted_spectral_radius"] == run.prediction.radius["pid"] < 1
    assert record["weights"]["R"] == short.weights.R.tolist()
    assert capsys.readouterr() == ("", "")  # it prints nothing


def test_run_one_of_a_plugin_that_returns_nan_is_a_plugin_error(short, tmp_path):
    path = tmp_path / "nans.py"
    path.write_text(PLUGIN)
    with pytest.raises(PluginError, match=r"compute did not return 2 finite torques \(a non-finite torque at t = 0 s"):
        run_one(short, RunOptions(f"{path}:NaNs"))
