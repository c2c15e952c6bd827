"""nlhinf.app.robustness_profile: a robustness profile as a library call, without argv (issue 32).

``python -m nlhinf robustness`` is the command line's face of :func:`run_profile`; test_robustness.py pins its
messages and files. These call it from Python on a short scenario and check what it returns against what it wrote.
"""

import dataclasses
import json

import pytest

from nlhinf.app.robustness_profile import ProfileOptions, ProfileOutputs, run_profile
from nlhinf.errors import ScenarioError


@pytest.fixture
def short(two_link):
    """two_link cut to 0.2 s with a small sample of its bound box."""
    return two_link.replace(
        name="short", timing=dict(duration=0.2), uncertainty=dict(bound_configurations=3, bound_vertices=4)
    )


def test_run_profile_writes_the_profile_and_returns_what_it_wrote(short, tmp_path, capsys):
    out = tmp_path / "profile"
    options = ProfileOptions(out=out, axes=("delay=0,1",), seeds=2, workers=1, controllers=("pid",))
    outputs = run_profile(short, options)
    assert isinstance(outputs, ProfileOutputs)
    assert (outputs.status, outputs.interrupted, outputs.out, outputs.seeds) == (0, False, out, range(2))
    assert outputs.axes == (("delay", (0.0, 1.0)),)
    assert {p.name for p in outputs.files} >= {"robustness.json", "summary.md"}
    assert all(p.is_file() for p in outputs.files)
    # one cell per (axis, level, controller), each of two runs, as robustness.json holds them
    failures = outputs.result.failures
    assert set(failures) == {("delay", 0.0, "pid"), ("delay", 1.0, "pid")}
    assert all(failures[k][1] == 2 for k in failures)
    written = json.loads((out / "robustness.json").read_text())
    assert written["seeds"] == [0, 1] and written["levels"] == {"delay": [0.0, 1.0]}
    assert outputs.summary().splitlines()[0].startswith("| controller | ")
    assert outputs.summary() in (out / "summary.md").read_text()
    assert capsys.readouterr().out == ""  # the results are returned, not printed
    # resumed: every run is taken from the journal, the same cells come back
    again = run_profile(short, dataclasses.replace(options, resume=True, axes=(("delay", (0.0, 1.0)),)))
    assert again.status == 0 and again.result.failures == failures


def test_run_profile_refuses_bad_axes_before_the_folder_is_made(short, tmp_path):
    with pytest.raises(ScenarioError, match="--resume and --overwrite exclude each other"):
        ProfileOptions(resume=True, overwrite=True)
    out = tmp_path / "never"
    with pytest.raises(ScenarioError, match="--axis delay is given twice"):
        run_profile(short, ProfileOptions(out=out, axes=("delay=0", ("delay", (1.0,)))))
    with pytest.raises(ScenarioError, match="give at least one --axis"):
        run_profile(short.replace(robustness=dict(axes=())), ProfileOptions(out=out))
    with pytest.raises(ScenarioError, match="unknown controller 'nope'"):
        run_profile(short, ProfileOptions(out=out, axes=("delay=0",), controllers=("nope",)))
    assert not out.exists()
