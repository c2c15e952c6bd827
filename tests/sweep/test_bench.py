"""nlhinf.sweep.bench: sweeps keep going past failures, outputs are complete, bad input is refused."""

import csv
import json
import os

import pytest

import nlhinf.loop.batch
import nlhinf.loop.sim
from nlhinf.sweep.bench import run_sweep, write_outputs

from ..app.test_cli import assert_one_line_error, in_process


@pytest.mark.parametrize("batch", [1, 64])
def test_a_forced_failure_is_recorded_and_the_other_runs_written(two_link, tmp_path, monkeypatch, batch):
    """One run raises: in the single-run loop; or in the batched loop, whose batch then reruns run by run."""
    sc = two_link.replace(timing=dict(duration=0.3))
    real, real_batch = nlhinf.loop.sim.simulate, nlhinf.loop.batch.simulate_batch

    def flaky(**kwargs):
        if kwargs["seed"] == 1 and kwargs["controller"] == "nlpid":
            raise RuntimeError("injected failure")
        return real(**kwargs)

    def flaky_batch(**kwargs):
        if ("nlpid", 1) in kwargs["runs"]:
            raise RuntimeError("injected failure in the batch")
        return real_batch(**kwargs)

    monkeypatch.setattr(nlhinf.loop.sim, "simulate", flaky)
    monkeypatch.setattr(nlhinf.loop.batch, "simulate_batch", flaky_batch)
    # without the RNL PID (its boundary-layer check of the seeds is seconds; a failing run is no law's)
    three = ("pid", "nlpd", "nlpid")
    sweep = run_sweep([sc], lambda s: (0, 1), workers=1, out=tmp_path, batch=batch, controllers=three)
    status = {(r.controller, r.seed): r.status for r in sweep.rows}
    assert status.pop(("nlpid", 1)) == "error"
    assert set(status.values()) == {"ok"} and len(status) == 5
    failed = next(r for r in sweep.rows if r.status == "error")
    assert "injected failure" in failed.error
    write_outputs(sweep, tmp_path, "report")
    files = sorted(p.name for p in (tmp_path / "runs" / "two_link").iterdir())
    assert len(files) == 5 and "nlpid-seed0001.mcap" not in files
    doc = json.loads((tmp_path / "summary.json").read_text())
    assert len(doc["runs"]) == 6
    with open(tmp_path / "summary.csv") as f:
        rows = list(csv.DictReader(f))
    ok = next(r for r in rows if r["controller"] == "nlpd" and r["seed"] == "0")
    run = next(r for r in doc["runs"] if r["controller"] == "nlpd" and r["seed"] == 0)
    assert float(ok["peak_error.shoulder"]) == run["metrics"]["peak_error"]["shoulder"]


def test_bench_cli_writes_report_summary_plots_and_recordings(tmp_path, capsys):
    """A shipped scenario with claims (its nominal-plant runs too); without the RNL PID, whose boundary-layer checks
    of the seed and of the nominal plant would double the time."""
    args = ("bench", "two_link", "--seeds", "1", "--out", str(tmp_path), "--workers", "2", "--no-robustness")
    proc = in_process(capsys, *args, "--controllers", "pid,nlpd,nlpid")
    assert proc.returncode == 0, proc.stderr
    for name in ("report.md", "summary.json", "summary.csv", "two_link-errors.png", "two_link-ratios.png"):
        assert (tmp_path / name).stat().st_size > 0, name
    assert len(list((tmp_path / "runs" / "two_link").glob("*.mcap"))) == 3
    report = (tmp_path / "report.md").read_text()
    assert "NL PID / NL PD" in report and "order statistics" in report and "1 seeds" in report
    assert "runs done" not in proc.stdout  # the progress line goes to stderr


def test_bench_runs_the_robustness_profile_of_the_scenario_and_opens_the_report_with_its_summary(tmp_path, capsys):
    """The short file's [robustness] (two_link's, two levels per axis); with --seeds the profile runs the bench's
    seeds."""
    scenario = tmp_path / "short.toml"
    scenario.write_text(SHORT + SHORT_PROFILE)
    out = tmp_path / "r"
    # the linear and NL PIDs: the RNL PID's boundary-layer check of every level's design costs seconds each
    args = ("bench", str(scenario), "--seeds", "1", "--controllers", "pid,nlpid", "--no-speed", "--no-record")
    proc = in_process(capsys, *args, "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    report = (out / "report.md").read_text()
    # the scenario's [robustness] table: the profile on the bench's seeds, its summary above the sweep's
    rob = out / "robustness" / "short"
    profile = json.loads((rob / "robustness.json").read_text())
    assert profile["seeds"] == [0] and set(profile["levels"]) == {"noise", "velocity_cutoff", "delay", "deviation"}
    assert (rob / "robustness-short-delay.png").stat().st_size > 0
    summary = (rob / "summary.md").read_text()
    assert report.index("## Robustness summary: `short`") < report.index("## Summary")
    assert summary.strip() in report
    # its plain levels are the sweep's runs: the same peak errors
    sweep = json.loads((out / "summary.json").read_text())
    run = next(r for r in sweep["runs"] if r["controller"] == "nlpid" and r["seed"] == 0)
    nlpid = next(
        r for r in profile["median_peak_error"] if (r["axis"], r["level"], r["controller"]) == ("delay", 0, "nlpid")
    )
    assert nlpid["value"] == [run["metrics"]["peak_error"][j] for j in ("shoulder", "elbow")]


@pytest.mark.parametrize(
    "args, fragments",
    [
        (("bench", "nowhere_scenario"), ("unknown scenario",)),
        (("bench", "two_link", "--seeds", "0"), ("--seeds", "not within [1, 100000]")),
        (("bench", "two_link", "--out", "/proc/nlhinf-results"), ("cannot write to output directory",)),
        (("baseline", "--check", "/nonexistent/baseline.json"), ("baseline", "not found")),
    ],
)
def test_bench_bad_input(args, fragments, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)  # not beside a results/ folder of the checkout
    assert_one_line_error(in_process(capsys, *args), *fragments)


def test_corrupted_baseline_file_is_a_one_line_error(tmp_path, capsys):
    p = tmp_path / "baseline.json"
    p.write_text("{ corrupted")
    assert_one_line_error(in_process(capsys, "baseline", "--check", str(p)), "not valid JSON")


@pytest.mark.parametrize("batch", [1, 64])
def test_a_killed_worker_loses_only_what_it_was_running(two_link, monkeypatch, batch):
    """Its own run; or, in the batched loop, its batch (here the NL PD's three seeds: batches are by controller)."""

    sc = two_link.replace(timing=dict(duration=0.2))
    real, real_batch = nlhinf.loop.sim.simulate, nlhinf.loop.batch.simulate_batch

    def killer(**kwargs):
        if kwargs["controller"] == "nlpd" and kwargs["seed"] == 1:
            os._exit(3)  # the worker process dies without a word
        return real(**kwargs)

    def batch_killer(**kwargs):
        if ("nlpd", 1) in kwargs["runs"]:
            os._exit(3)
        return real_batch(**kwargs)

    # the pool forks after the patch, so its workers inherit it
    monkeypatch.setattr(nlhinf.loop.sim, "simulate", killer)
    monkeypatch.setattr(nlhinf.loop.batch, "simulate_batch", batch_killer)
    # without the RNL PID: its boundary-layer check of the seeds is seconds, and a dying worker is no law's
    sweep = run_sweep([sc], lambda s: (0, 1, 2), workers=2, batch=batch, controllers=("pid", "nlpd", "nlpid"))
    status = {(r.controller, r.seed): r.status for r in sweep.rows}
    assert len(status) == 9
    lost = [("nlpd", 1)] if batch == 1 else [("nlpd", s) for s in (0, 1, 2)]
    assert [status.pop(job) for job in lost] == ["error"] * len(lost)
    assert set(status.values()) == {"ok"}


#: A 1.3 s cut of two_link (both disturbance steps included): runs of ~0.3 s keep the sweep tests short; a small
#: sample of the bound box (3 configurations x 4 vertices) designs it in a fraction of a second.
SMALL_BOX = "[uncertainty]\nbound_configurations = 3\nbound_vertices = 4\n"
SHORT = 'base = "two_link"\nname = "short"\nduration = 1.3\n' + SMALL_BOX
SHORT_SAMPLES = 1300
#: two_link's [robustness] axes at two levels each (a third of its runs): the profile's tests are about its
#: outputs, journal and interruption, not about the levels (tests/analysis/test_robustness.py).
SHORT_PROFILE = "[robustness]\nnoise = [0, 1e-3]\nvelocity_cutoff = [0, 200]\ndelay = [0, 1]\ndeviation = [1, 2]\n"


def _scenario_file(out, text=SHORT):
    """The short scenario of the sweep into ``out``, written beside it once: its path."""
    scenario = out.parent / f"{out.name}-short.toml"
    if not scenario.exists():
        scenario.write_text(text)
    return scenario


def _bench_args(out, *extra, seeds="64", robustness=False):
    """``bench`` of the short scenario into ``out`` (``python -m nlhinf``'s arguments)."""
    scenario = _scenario_file(out, SHORT + SHORT_PROFILE if robustness else SHORT)
    return [
        "bench",
        str(scenario),
        "--seeds",
        seeds,
        "--out",
        str(out),
        "--no-speed",
        *(() if robustness else ("--no-robustness",)),
        *extra,
    ]


def test_rerunning_into_a_finished_folder_refuses_without_resume_or_overwrite(tmp_path, capsys):
    two = ("--controllers", "pid,nlpid")  # what a finished folder refuses is no law's (no RNL PID layer check)
    assert in_process(capsys, *_bench_args(tmp_path, *two, seeds="1")).returncode == 0
    before = (tmp_path / "summary.json").read_bytes()
    again = in_process(capsys, *_bench_args(tmp_path, *two, seeds="1"))
    assert again.returncode == 2 and "already holds a sweep" in again.stderr
    assert (tmp_path / "summary.json").read_bytes() == before
    # --overwrite clears the folder's outputs first: no stale recording beside the new summary
    proc = in_process(capsys, *_bench_args(tmp_path, "--overwrite", "--no-record", *two, seeds="1"))
    assert proc.returncode == 0 and not (tmp_path / "runs").exists()


def test_exit_status_says_whether_every_run_finished(tmp_path, monkeypatch):
    from nlhinf.app.cli import main

    def broken(**kwargs):
        raise RuntimeError("injected failure")

    # one short scenario for both benches: its design is made once (the cache)
    short = tmp_path / "short.toml"
    short.write_text('base = "two_link"\nduration = 0.05\ndisturbances = []\n' + SMALL_BOX)
    args = ["bench", str(short), "--seeds", "1", "--no-speed", "--no-record", "--no-robustness", "--workers", "1"]
    args += ["--controllers", "pid,nlpid"]  # an exit status is no law's (no RNL PID layer check)
    args.append("--out")
    monkeypatch.setattr(nlhinf.loop.sim, "simulate", broken)
    monkeypatch.setattr(nlhinf.loop.batch, "simulate_batch", broken)
    assert main([*args, str(tmp_path / "failed")]) == 1  # runs that raise are not results
    monkeypatch.undo()
    assert main([*args, str(tmp_path / "ok")]) == 0
    doc = json.loads((tmp_path / "failed" / "summary.json").read_text())
    assert {r["status"] for r in doc["runs"]} == {"error"} and len(doc["runs"]) == 2


def test_two_scenarios_of_one_name_in_a_sweep_are_refused(two_link):
    from nlhinf.errors import ScenarioError

    variant = two_link.replace(timing=dict(duration=1.3))  # same name, other content
    with pytest.raises(ScenarioError, match="named 'two_link': names must differ"):
        run_sweep([two_link, variant], lambda s: (0,), workers=1)


def test_a_sweep_of_distinct_names_is_not_refused_for_its_names():
    """run_sweep's len(names) < len(scenarios): as many names as scenarios is no clash (the edge: none of
    either, an empty sweep, which runs nothing and has no rows)."""
    assert run_sweep([], lambda s: (0,), workers=1).rows == []


def test_no_more_workers_start_than_there_are_runs(two_link, monkeypatch):
    import nlhinf.sweep.executor

    started = []
    real = nlhinf.sweep.executor.LocalPool.__init__

    def spy(self, fn, workers, *args, **kwargs):
        started.append(workers)
        real(self, fn, workers, *args, **kwargs)

    monkeypatch.setattr(nlhinf.sweep.executor.LocalPool, "__init__", spy)
    sc = two_link.replace(disturbances=(), timing=dict(duration=0.05))
    run_sweep([sc], lambda s: (0,), workers=64, controllers=("pid", "nlpid"))
    assert started == [2]


def test_the_recorded_revision_says_dirty_when_tracked_files_differ(tmp_path, monkeypatch):
    import subprocess

    from nlhinf.sweep import recording

    calls = {"status": " M nlhinf/loop/sim.py\n"}

    def fake(args, **kwargs):
        out = "abc123\n" if "rev-parse" in args else calls["status"]
        return subprocess.CompletedProcess(args, 0, stdout=out, stderr="")

    monkeypatch.setattr(recording.subprocess, "run", fake)
    assert recording.git_revision() == "abc123-dirty"
    calls["status"] = ""
    assert recording.git_revision() == "abc123"


def test_record_every_k_keeps_the_recordings_of_every_kth_seed_only(two_link, tmp_path):
    sc = two_link.replace(disturbances=(), timing=dict(duration=0.05))
    sweep = run_sweep([sc], lambda s: (0, 1, 2, 3, 4), workers=1, out=tmp_path, record=2, controllers=("pid",))
    files = sorted(p.name for p in (tmp_path / "runs" / "two_link").iterdir())
    assert files == ["pid-seed0000.mcap", "pid-seed0002.mcap", "pid-seed0004.mcap"]
    assert [r.mcap is not None for r in sweep.rows] == [True, False, True, False, True]
    # a resume reuses the unrecorded runs too
    again = run_sweep(
        [sc], lambda s: (0, 1, 2, 3, 4), workers=1, out=_reopen(tmp_path), record=2, resume=True, controllers=("pid",)
    )
    assert again.reused == 5


def _reopen(path):
    from nlhinf.sweep.journal import ResultsFolder

    return ResultsFolder(path, "resume")


def test_a_local_dask_cluster_is_closed_when_its_client_cannot_connect(monkeypatch):
    """The cluster DaskPool starts for a sweep does not outlive a failed connect (no worker processes left)."""
    pytest.importorskip("distributed")
    from nlhinf.sweep.executor import DaskPool

    class Cluster:
        closed = False

        def close(self):
            Cluster.closed = True

    def refuse(*args, **kwargs):
        raise OSError("cannot connect")

    pool = DaskPool(abs, 2)
    monkeypatch.setattr(pool, "_local_cluster", lambda jobs: Cluster())
    monkeypatch.setattr(pool._distributed, "Client", refuse)
    with pytest.raises(OSError, match="cannot connect"):
        list(pool.run([1, 2]))
    assert Cluster.closed


def test_a_sweep_says_what_it_prepares_before_its_first_run(two_link, capsys):
    """A sweep of many seeds spends seconds on the layer check before the bar moves: it says so (issue 18, K-list)."""
    short = two_link.replace(name="short", timing=dict(duration=0.05), disturbances=())
    sweep = run_sweep([short], lambda sc: range(3), workers=1, controllers=("pid",), progress=True)
    err = capsys.readouterr().err
    assert err.splitlines()[0] == "short: designing and checking (3 seeds to run)"
    assert len(sweep.rows) == 3


def test_batches_cover_every_run_once_by_controller_and_go_out_costliest_first(two_link, rm10_rule):
    """The sweep's batches (longest processing time first): every task in exactly one batch, each batch one
    scenario and one controller, at most the batch size, handed out by falling cost (runs x periods x joints x
    the controller's period_cost)."""
    from nlhinf.control.controllers import BUILTIN, CONTROLLERS
    from nlhinf.sweep.bench import _batches, _Task
    from nlhinf.sweep.journal import Job

    scenarios = {"two_link": two_link, "rm10_rule": rm10_rule}
    tasks = [_Task(Job(n, c, s), None) for n in scenarios for s in range(16) for c in BUILTIN]
    tasks += [_Task(Job(n, c, 0), None, True) for n in scenarios for c in BUILTIN]
    batches = _batches(list(tasks), 12, 2, scenarios)
    key = lambda t: (t.job.scenario, t.job.controller, t.job.seed, t.nominal)  # noqa: E731
    assert sorted(map(key, (t for b in batches for t in b))) == sorted(map(key, tasks))
    assert all(len({(t.job.scenario, t.job.controller) for t in b}) == 1 for b in batches)
    # 68 tasks per scenario over 2 batches per worker x 2 workers: 17 a batch, capped at 12. A controller's 17
    # runs (16 seeds, then the nominal plant's): 12 + 5
    sizes = {}
    for b in batches:
        sizes.setdefault((b[0].job.scenario, b[0].job.controller), []).append(len(b))
    assert sizes == {(n, c): [12, 5] for n in scenarios for c in BUILTIN}
    assert all(b[-1].nominal for b in batches if len(b) == 5)

    def cost(b):
        sc, c = scenarios[b[0].job.scenario], CONTROLLERS[b[0].job.controller]
        return len(b) * sc.timing.duration / sc.timing.period * sc.robot.n * c.period_cost

    costs = [cost(b) for b in batches]
    assert costs == sorted(costs, reverse=True)
    assert CONTROLLERS["rnlpid"].period_cost == 2.5
    # the costliest: the 6-joint arm's RNL PID, both its batches (its 5 runs cost more than 12 of a cost-1 law)
    assert [(b[0].job.scenario, b[0].job.controller) for b in batches[:2]] == [("rm10_rule", "rnlpid")] * 2


def test_a_run_is_refused_at_more_than_half_the_memory_available_and_taken_at_half(monkeypatch):
    """refuse_large_run: a run needing exactly half the available memory is taken, one byte more than half is
    refused in one line naming the estimate; with no reading of the memory nothing is refused."""
    from nlhinf.app.scenario_files import load_scenario
    from nlhinf.errors import ScenarioError
    from nlhinf.sweep import bench

    sc = load_scenario("two_link")
    need = bench.run_bytes(sc)
    monkeypatch.setattr(bench, "available_memory", lambda: 2 * need)
    bench.refuse_large_run(sc)  # exactly half: taken
    monkeypatch.setattr(bench, "available_memory", lambda: 2 * need - 1)
    with pytest.raises(ScenarioError, match="more than half the"):
        bench.refuse_large_run(sc)
    monkeypatch.setattr(bench, "available_memory", lambda: None)
    bench.refuse_large_run(sc)


def _designed(sweep) -> str:
    """A sweep's designs, predictions and layer verdicts, every float by its bits (the design cache's codec)."""
    from nlhinf.codec import to_data

    return json.dumps(to_data((sweep.designs, sweep.predictions, sweep.layer)), sort_keys=True)


def test_the_design_phase_over_two_workers_equals_one_process_line_for_line_and_bit_for_bit(
    tmp_path, capsys, monkeypatch
):
    """Issue 33 item 2: the scenarios are designed and checked over the workers (in processes other than this
    one); the designs, predictions and the RNL PID's layer verdicts equal one process's to the bit, and the
    progress lines come in the scenarios' order."""
    import nlhinf.sweep.bench
    from nlhinf.app.scenario_files import load_scenario

    where = tmp_path / "pids"
    real = nlhinf.sweep.bench.prepare

    def noted(sc, *args, **kwargs):
        with where.open("a") as f:
            f.write(f"{os.getpid()}\n")
        return real(sc, *args, **kwargs)

    monkeypatch.setattr(nlhinf.sweep.bench, "prepare", noted)

    scenarios = []
    for name, extra in (("a", ""), ("b", "[weights]\nR = 0.01\n"), ("c", "")):
        path = tmp_path / f"{name}.toml"
        path.write_text(SHORT.replace('name = "short"', f'name = "{name}"') + extra)
        scenarios.append(load_scenario(str(path)))
    kw = dict(controllers=("pid", "rnlpid"), record=False, progress=True)
    alone = run_sweep(scenarios, lambda sc: (0, 1), workers=1, **kw)
    one = capsys.readouterr().err
    assert set(where.read_text().split()) == {str(os.getpid())}
    where.unlink()
    pooled = run_sweep(scenarios, lambda sc: (0, 1), workers=2, **kw)
    two = capsys.readouterr().err
    pids = where.read_text().split()
    assert len(pids) == 3 and str(os.getpid()) not in pids
    assert _designed(pooled) == _designed(alone) and set(pooled.layer) == {"a", "b", "c"}
    lines = [f"{n}: designing and checking (2 seeds to run)" for n in "abc"]
    assert (
        [ln for ln in two.splitlines() if "designing" in ln]
        == lines
        == [ln for ln in one.splitlines() if "designing" in ln]
    )
    assert [json.dumps(r.metrics.to_json(), sort_keys=True) for r in pooled.rows] == [
        json.dumps(r.metrics.to_json(), sort_keys=True) for r in alone.rows
    ]


def test_the_design_phase_over_two_workers_refuses_as_one_process_the_first_refused_scenario(tmp_path):
    """Two refused scenarios designed over two workers: the error is the first one's in the scenarios' order,
    the message one process gives, whichever worker ends first."""
    from nlhinf.app.scenario_files import load_scenario
    from nlhinf.errors import ScenarioError

    scenarios = []
    for name, extra in (("a", ""), ("b", "[weights]\nR = 1e-4\n"), ("c", "[weights]\nR = 2e-4\n")):
        path = tmp_path / f"{name}.toml"
        path.write_text(SHORT.replace('name = "short"', f'name = "{name}"') + extra)
        scenarios.append(load_scenario(str(path)))
    messages = []
    for workers in (1, 2):
        with pytest.raises(ScenarioError) as caught:
            run_sweep(scenarios, lambda sc: (0,), workers=workers, controllers=("pid",), record=False)
        messages.append(str(caught.value))
    assert messages[0] == messages[1] and "scenario b" in messages[0], messages
