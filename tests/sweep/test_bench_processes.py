"""Sweeps in processes of their own: what a Ctrl-C, a SIGTERM or a SIGKILL leaves, two sweeps on one folder,
the dask executor. Each starts ``python -m nlhinf bench`` on the short scenario of test_bench.py (a file of its
own so that pytest-xdist's --dist loadfile can run it beside test_bench.py: together they are the suite's
longest file)."""

import json
import os

import pytest

from ..app.test_cli import in_process
from .test_bench import SHORT_SAMPLES, _bench_args


def _sweep_process(out, *extra, seeds="64", robustness=False, env=None, prelude=None):
    """That bench in a new process (its own session: a signal to its group reaches its workers too)."""
    import os
    import subprocess
    import sys

    return subprocess.Popen(
        [
            sys.executable,
            *(("-m", "nlhinf") if prelude is None else ("-c", prelude)),
            *_bench_args(out, *extra, seeds=seeds, robustness=robustness),
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        env=None if env is None else {**os.environ, **env},
    )


def _wait_for_runs(out, n, timeout=300):
    import time

    journal = out / "runs.jsonl"
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if journal.exists() and len(journal.read_text().splitlines()) >= n:
            return
        time.sleep(0.05)
    raise AssertionError(f"fewer than {n} runs finished in {timeout} s")


def _alive(pgid):
    """Whether a live process (not a zombie waiting to be reaped) is left in process group ``pgid``."""
    from pathlib import Path

    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        state, pgrp = fields[0], int(fields[2])
        if pgrp == pgid and state not in ("Z", "X"):
            return True
    return False


def _check_complete_and_listed(out):
    """Every recording under its final name reads to its end and is listed in the summary; no temporary left."""
    from mcap.reader import make_reader

    doc = json.loads((out / "summary.json").read_text())
    listed = {r["mcap"] for r in doc["runs"] if r["mcap"]}
    on_disk = {str(p.relative_to(out)) for p in (out / "runs").rglob("*.mcap")}
    assert on_disk == listed
    for rel in on_disk:
        with open(out / rel, "rb") as f:
            reader = make_reader(f)
            assert reader.get_summary() is not None and "nlhinf" in {m.name for m in reader.iter_metadata()}
            assert sum(1 for _ in reader.iter_messages(topics=["/joint_states"])) == SHORT_SAMPLES  # 1.3 s at 1 kHz
    assert not [p for p in out.rglob("*") if p.name.endswith(".partial")]
    return doc


def test_ctrl_c_in_the_robustness_profile_keeps_the_sweep_and_its_report(tmp_path, capsys):
    """The profile runs after the sweep (the short file's [robustness], SHORT_PROFILE): a Ctrl-C
    there ends the bench with 130, the sweep's journal, recordings and report complete, no profile outputs
    but its journal; --resume finishes the profile without running again what it journalled."""
    import os
    import signal
    import time

    proc = _sweep_process(tmp_path, "--controllers", "pid,nlpid", seeds="2", robustness=True)
    t0 = time.monotonic()
    err = ""
    while "robustness profile of short" not in err:
        assert time.monotonic() - t0 < 120 and proc.poll() is None, err
        err += proc.stderr.readline()
    _wait_for_runs(tmp_path / "robustness" / "short", 4)  # inside the profile's runs
    os.killpg(proc.pid, signal.SIGINT)
    out, rest = proc.communicate(timeout=30)
    assert proc.returncode == 130, err + rest
    doc = _check_complete_and_listed(tmp_path)
    assert len(doc["runs"]) == 4 and "interrupted: the robustness profiles stop" in rest
    assert doc["interrupted"] is True  # the bench did not run to its end: --resume finishes it
    report = (tmp_path / "report.md").read_text()
    assert "## Summary" in report and "Robustness summary" not in report
    rob = tmp_path / "robustness" / "short"
    assert not (rob / "robustness.json").exists()
    assert not _alive(proc.pid)
    # the profile's finished runs are journalled: a resumed bench reuses them and completes the profile
    journalled = len((rob / "runs.jsonl").read_text().splitlines())
    assert journalled > 0
    resume = _bench_args(tmp_path, "--resume", "--controllers", "pid,nlpid", seeds="2", robustness=True)
    proc = in_process(capsys, *resume)
    assert proc.returncode == 0, proc.stderr
    profile = json.loads((rob / "robustness.json").read_text())
    assert profile["seeds"] == [0, 1] and "Robustness summary: `short`" in (tmp_path / "report.md").read_text()
    rows = [json.loads(line) for line in (rob / "runs.jsonl").read_text().splitlines()]
    assert len(rows) == len({(r["scenario"], r["controller"], r["seed"]) for r in rows}) >= journalled


#: Run before the command line (``python -c``): logs the start of every run (monotonic clock, controller, seed)
#: to $NLHINF_TEST_STARTS by wrapping the single-run loop, which the sweep's forked workers inherit
#: (``--batch 1`` runs every job by it).
_START_LOG = """
import os, runpy, time
import nlhinf.loop.sim
_real = nlhinf.loop.sim.simulate
def _logged(**kwargs):
    with open(os.environ["NLHINF_TEST_STARTS"], "a") as f:
        f.write(f"{time.monotonic()} {kwargs['controller']} {kwargs['seed']}\\n")
    return _real(**kwargs)
nlhinf.loop.sim.simulate = _logged
runpy.run_module("nlhinf", run_name="__main__", alter_sys=True)
"""
#: Worker processes of the interruption tests: at most this many runs are running (and abandoned) at a signal.
_WORKERS = 2
#: The signal tests' controllers: what a signal or a kill does is the sweep's, not a law's. Without the RNL PID
#: (the costliest runs, and its boundary-layer check of the 64 seeds before the first run) each run is a
#: fraction of the cost; the RNL PID's runs are interrupted and resumed in the other tests of this file.
_SIGNALLED = ("pid", "nlpid")


def _logged_sweep(tmp_path):
    """A 64-seed sweep of SHORT in ``tmp_path/out`` on two workers, one run per job, logging each run's start."""
    starts = tmp_path / "starts.log"
    out = tmp_path / "out"
    env = {"NLHINF_TEST_STARTS": str(starts)}
    extra = ("--workers", str(_WORKERS), "--batch", "1", "--controllers", ",".join(_SIGNALLED))
    return _sweep_process(out, *extra, env=env, prelude=_START_LOG), out, starts


def _starts(log):
    """(monotonic time, controller, seed) of every run the workers started."""
    rows = [line.split() for line in log.read_text().splitlines()]
    return [(float(t), c, int(s)) for t, c, s in rows]


def _no_process_left(pgid, wait_s=20.0):
    """Whether every process of the sweep's group is gone (the workers die with their parent: a moment)."""
    import time

    t0 = time.monotonic()
    while _alive(pgid):
        if time.monotonic() - t0 > wait_s:
            return False
        time.sleep(0.05)
    return True


def _journalled_recordings_are_complete(out):
    """Every recording under its final name is listed in the journal and reads to its end; the journal rows."""
    from mcap.reader import make_reader

    rows = [json.loads(line) for line in (out / "runs.jsonl").read_text().splitlines()]
    on_disk = {str(p.relative_to(out)) for p in (out / "runs").rglob("*.mcap")}
    assert on_disk == {r["mcap"] for r in rows if r["mcap"]}
    for rel in on_disk:
        with open(out / rel, "rb") as f:
            assert sum(1 for _ in make_reader(f).iter_messages(topics=["/joint_states"])) == SHORT_SAMPLES, rel
    return rows


@pytest.mark.parametrize("how", ["ctrl-c", "sigterm"])
def test_ctrl_c_or_sigterm_starts_nothing_more_and_keeps_every_finished_run_complete(tmp_path, how):
    """Exit 130; no run starts after the signal but those already handed to a worker; every started run is
    journalled or was running (abandoned); every final-name recording is complete and listed; no worker left.
    How fast it exits is measured by benchmarks/interrupt_latency.py, not asserted here (load varies)."""
    import signal
    import time

    proc, out, log = _logged_sweep(tmp_path)
    _wait_for_runs(out, 6)
    signalled = time.monotonic()
    if how == "ctrl-c":
        os.killpg(proc.pid, signal.SIGINT)  # what a terminal's Ctrl-C does: the whole process group
    else:
        os.kill(proc.pid, signal.SIGTERM)  # what a job scheduler does: the sweep's own process
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 130, err[-2000:]
    assert "Traceback" not in err
    assert _no_process_left(proc.pid), "a worker outlived its sweep"
    doc = _check_complete_and_listed(out)
    rows = _journalled_recordings_are_complete(out)
    assert len(rows) == len(doc["runs"]) and 6 <= len(rows) < 64 * len(_SIGNALLED)
    assert doc["interrupted"] is True and all(r["status"] in ("ok", "diverged") for r in doc["runs"])
    starts = _starts(log)
    assert len([s for s in starts if s[0] > signalled]) <= _WORKERS  # at most the runs handed out before it
    assert 0 <= len(starts) - len(rows) <= _WORKERS  # the rest were running, and abandoned
    assert "Interrupted: partial results" in (out / "report.md").read_text()


def test_a_second_ctrl_c_exits_at_once_keeping_every_journalled_run_and_starting_nothing(tmp_path):
    """The second Ctrl-C exits (130) without the report; every journal row is whole and every final-name
    recording is complete and journalled; nothing started after the signals but what workers held; no
    worker left."""
    import signal
    import time

    proc, out, log = _logged_sweep(tmp_path)
    _wait_for_runs(out, 4)
    signalled = time.monotonic()
    os.killpg(proc.pid, signal.SIGINT)
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 130 and "Traceback" not in err, err[-2000:]
    assert _no_process_left(proc.pid), "a worker outlived its sweep"
    rows = _journalled_recordings_are_complete(out)
    assert len(rows) >= 4 and all(r["status"] in ("ok", "diverged") for r in rows)
    starts = _starts(log)
    assert len([s for s in starts if s[0] > signalled]) <= _WORKERS
    assert 0 <= len(starts) - len(rows) <= _WORKERS


def test_a_killed_sweep_leaves_no_worker_and_loses_only_its_running_runs(tmp_path, capsys):
    import os
    import signal
    import time

    # one run per job, seed-major, so the runs filed before the kill are the resumed sweep's (seeds 0-2: two
    # runs and the few that end while the kill is sent)
    signalled = ("--controllers", ",".join(_SIGNALLED))
    proc = _sweep_process(tmp_path, "--batch", "1", *signalled)
    _wait_for_runs(tmp_path, 2)
    os.kill(proc.pid, signal.SIGKILL)  # the parent only: its workers must die with it
    proc.communicate(timeout=30)
    time.sleep(1.0)
    assert not _alive(proc.pid), "a worker outlived its killed sweep"
    kept = (tmp_path / "runs.jsonl").read_text().splitlines()
    assert len(kept) >= 2
    # a resumed sweep reruns only what is missing and cleans up what the dead one left half-written
    proc = in_process(capsys, *_bench_args(tmp_path, "--resume", *signalled, seeds="3"))
    assert proc.returncode == 0, proc.stderr[-2000:]
    doc = _check_complete_and_listed(tmp_path)
    assert len(doc["runs"]) == 3 * len(_SIGNALLED)


def test_a_resumed_sweep_equals_an_uninterrupted_one(tmp_path, capsys):
    """The whole sweep and the resume run in this process; the one cut by Ctrl-C in its own."""
    import os
    import signal

    whole = tmp_path / "whole"
    assert in_process(capsys, *_bench_args(whole, seeds="3")).returncode == 0
    cut = tmp_path / "cut"
    proc = _sweep_process(cut, seeds="3")
    _wait_for_runs(cut, 3)
    os.killpg(proc.pid, signal.SIGINT)
    proc.communicate(timeout=30)
    assert proc.returncode == 130
    proc = in_process(capsys, *_bench_args(cut, "--resume", seeds="3"))
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "reused from the journal" in proc.stdout
    a, b = (json.loads((d / "summary.json").read_text())["runs"] for d in (whole, cut))
    strip = ("wall_s", "code")
    assert [{k: v for k, v in r.items() if k not in strip} for r in a] == [
        {k: v for k, v in r.items() if k not in strip} for r in b
    ]


def test_two_sweeps_into_one_folder_the_second_fails_at_once(tmp_path):
    """The second does not wait for the lock: had it waited, it would have resumed the finished sweep (exit 0);
    it is refused (exit 2) naming the holder's pid. No wall-clock bound: CI machines are busy."""
    first = _sweep_process(tmp_path, seeds="4")
    _wait_for_runs(tmp_path, 1)
    second = _sweep_process(tmp_path, "--resume", seeds="4")
    _, err = second.communicate(timeout=300)
    assert second.returncode == 2 and f"in use by another sweep (pid {first.pid})" in err
    assert len(err.strip().splitlines()) == 1
    _, err = first.communicate(timeout=300)
    assert first.returncode == 0, err[-2000:]
    _check_complete_and_listed(tmp_path)


@pytest.mark.slow  # the optional executor (the [dask] extra): two sweeps and a LocalCluster's start, make test-all
def test_a_dask_sweep_gives_the_local_pools_journal_summary_and_numbers(tmp_path):
    """bench --executor dask on a 2-worker LocalCluster: the same runs, the same metrics to the bit, the same
    recordings (complete, listed, every message byte for byte) as the local pool."""
    from mcap.reader import make_reader

    def messages(path):
        with open(path, "rb") as f:
            return [(c.topic, m.log_time, m.data) for _, c, m in make_reader(f).iter_messages()]

    pytest.importorskip("distributed")
    runs = {}
    for executor in ("local", "dask"):
        out = tmp_path / executor
        proc = _sweep_process(out, "--executor", executor, "--workers", "2", seeds="1")
        _, err = proc.communicate(timeout=300)
        assert proc.returncode == 0, err
        doc = _check_complete_and_listed(out)
        journal = [json.loads(line) for line in (out / "runs.jsonl").read_text().splitlines()]
        assert len(journal) == len(doc["runs"]) == 4
        runs[executor] = {(r["controller"], r["seed"]): r for r in doc["runs"]}
    assert runs["dask"].keys() == runs["local"].keys()
    for key, local in runs["local"].items():
        dask = runs["dask"][key]
        assert dask["metrics"] == local["metrics"] and dask["status"] == local["status"], key
        assert messages(tmp_path / "dask" / dask["mcap"]) == messages(tmp_path / "local" / local["mcap"]), key
