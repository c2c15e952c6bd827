"""nlhinf.app.pipeline: the bench as a library call, without argv (issue 32, "commands only parse and print").

``python -m nlhinf bench`` is the command line's face of :func:`run_bench`; the tests of the command
(test_bench.py, test_results_folder.py, test_resume.py, ...) pin its messages and files. These call it from
Python on a short scenario and check what it returns against what it wrote.
"""

import dataclasses
import json

import numpy as np
import pytest

from nlhinf.app.pipeline import BenchOptions, BenchOutputs, run_bench
from nlhinf.errors import ScenarioError


@pytest.fixture
def short(two_link):
    """two_link cut to 0.3 s with a small sample of its bound box, profiled on one axis of two levels."""
    return two_link.replace(
        name="short",
        timing=dict(duration=0.3),
        uncertainty=dict(bound_configurations=3, bound_vertices=4),
        robustness=dict(axes=(("delay", (0.0, 1.0)),)),
    )


def test_run_bench_writes_the_bench_and_returns_what_it_wrote(short, tmp_path, capsys):
    out = tmp_path / "results"
    options = BenchOptions(out=out, seeds=2, workers=1, controllers=("pid", "nlpid"), record_every=2, speed=False)
    lines, notes = [], []
    outputs = run_bench([short], options, echo=lines.append, note=notes.append)
    assert isinstance(outputs, BenchOutputs)
    assert (outputs.status, outputs.interrupted, outputs.report_error, outputs.error) == (0, False, "", None)
    assert outputs.out == out and outputs.report == out / "report.md"
    assert [p.name for p in outputs.files] == ["report.md", "summary.json", "summary.csv", "verdicts.json"]
    assert all(p.parent == out and p.stat().st_size > 0 for p in outputs.files)
    # the runs it returns are the runs it wrote: two controllers x seeds 0, 1, none failed
    runs = json.loads((out / "summary.json").read_text())["runs"]
    wrote = sorted((r["controller"], r["seed"], r["status"]) for r in runs)
    assert wrote == sorted((r.controller, r.seed, r.status) for r in outputs.sweep.rows)
    assert wrote == [("nlpid", 0, "ok"), ("nlpid", 1, "ok"), ("pid", 0, "ok"), ("pid", 1, "ok")]
    assert not outputs.sweep.failed and outputs.sweep.reused == 0
    # record_every=2: the recordings of seed 0 only
    recorded = sorted(p.name for p in (out / "runs" / "short").glob("*.mcap"))
    assert recorded == ["nlpid-seed0000.mcap", "pid-seed0000.mcap"]
    # the profile on the bench's seeds, its summary in the report; the header names the equivalent command
    assert outputs.profiles == (out / "robustness" / "short",)
    profile = json.loads((outputs.profiles[0] / "robustness.json").read_text())
    assert profile["seeds"] == [0, 1] and profile["levels"] == {"delay": [0.0, 1.0]}
    report = outputs.report.read_text()
    assert "Command: `python -m nlhinf bench short --seeds 2`;" in report and "## Robustness summary: `short`" in report
    # nothing printed but the sweep's progress line (shown with a note): the tables went to echo, the lines to note
    printed = capsys.readouterr()
    assert printed.out == "" and "robustness profile" not in printed.err and "run/s" in printed.err
    assert any(line.startswith("| peak_error (rad)") for line in "\n".join(lines).splitlines())
    assert "robustness profile of short: delay" in notes


def test_run_bench_refuses_bad_input_before_the_folder_is_made(short, tmp_path):
    with pytest.raises(ScenarioError, match="--resume and --overwrite exclude each other"):
        BenchOptions(out=tmp_path / "x", resume=True, overwrite=True)
    with pytest.raises(ScenarioError, match="--scheduler needs --executor dask"):
        BenchOptions(scheduler="tcp://127.0.0.1:1")
    out = tmp_path / "never"
    with pytest.raises(ScenarioError, match="unknown controller 'nope'"):
        run_bench([short], BenchOptions(out=out, seeds=1, workers=1, controllers=("nope",), speed=False))
    with pytest.raises(ScenarioError, match="named 'short': names must differ"):
        run_bench([short, short], BenchOptions(out=out, seeds=1, workers=1, speed=False))
    assert not out.exists()


def test_run_bench_resumes_in_silence_without_echo_or_note(short, tmp_path, capsys):
    out = tmp_path / "results"
    options = BenchOptions(out=out, seeds=1, workers=1, controllers=("pid",), record=False, speed=False)
    first = run_bench([short], options)
    again = run_bench([short], dataclasses.replace(options, resume=True))
    assert (first.status, again.status) == (0, 0)
    assert (first.sweep.reused, again.sweep.reused) == (0, 1)
    assert capsys.readouterr() == ("", "")
    assert not (out / "runs" / "short").exists() or not list((out / "runs" / "short").glob("*.mcap"))
    assert json.loads((out / "summary.json").read_text())["interrupted"] is False


def test_the_bench_validates_its_scenarios_over_the_workers_and_refuses_the_first_refused_one(short, tmp_path):
    """Two scenarios predicted unstable (R too small for the 2-link), validated over two workers: the error is
    the first's in the command's order, as one process gives it, and no folder is made."""
    bad = [short.replace(name=n, weights=dict(R=r * np.eye(2))) for n, r in (("first", 1e-4), ("second", 2e-4))]
    messages = []
    for workers in (1, 2):
        options = BenchOptions(out=tmp_path / f"never{workers}", seeds=1, workers=workers, speed=False)
        with pytest.raises(ScenarioError) as caught:
            run_bench([short, *bad], options)
        messages.append(str(caught.value))
        assert not options.out.exists()
    assert messages[0] == messages[1] and "first" in messages[0] and "unstable" in messages[0], messages


def test_every_seed_the_layer_check_does_not_call_stable_is_warned_about(two_link):
    """bench and compare warn of each seed whose boundary-layer verdict is not "stable": one that diverges,
    one that chatters and one within the margin of the edge alike, each with its verdict; a stable seed is not
    named, and with every seed stable there is no warning."""
    from types import SimpleNamespace

    from nlhinf.app.pipeline import stability_warnings
    from nlhinf.design.boundary_layer import LayerVerdict

    base = LayerVerdict(**{f.name: 0.0 for f in dataclasses.fields(LayerVerdict)})
    verdicts = {
        s: dataclasses.replace(base, verdict=v) for s, v in enumerate(["stable", "chatters", "marginal", "diverges"])
    }
    quiet = SimpleNamespace(warnings=lambda controllers: [], unstable=lambda: (), chattering=lambda: ())
    lines = [line for line in stability_warnings(two_link, quiet, ("rnlpid",), verdicts) if "boundary-layer" in line]
    assert len(lines) == 1 and "seed 1 (chatters), 2 (marginal), 3 (diverges)" in lines[0], lines
    assert not [
        line for line in stability_warnings(two_link, quiet, ("rnlpid",), {0: verdicts[0]}) if "boundary" in line
    ]
