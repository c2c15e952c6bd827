"""nlhinf.bench: sweeps keep going past failures, outputs are complete, bad input is refused."""

import csv
import dataclasses
import json

import pytest

import nlhinf.sim
from nlhinf.bench import run_sweep, write_outputs

from .test_cli import assert_one_line_error
from .test_cli import nlhinf as cli


def test_a_forced_failure_is_recorded_and_the_other_runs_written(two_link, tmp_path, monkeypatch):
    sc = dataclasses.replace(two_link, duration=0.3)
    real = nlhinf.sim.simulate

    def flaky(**kwargs):
        if kwargs["seed"] == 1 and kwargs["controller"] == "nlpid":
            raise RuntimeError("injected failure")
        return real(**kwargs)

    monkeypatch.setattr(nlhinf.sim, "simulate", flaky)
    sweep = run_sweep([sc], lambda s: (0, 1), workers=1, out=tmp_path)
    status = {(r["controller"], r["seed"]): r["status"] for r in sweep.rows}
    assert status.pop(("nlpid", 1)) == "error"
    assert set(status.values()) == {"ok"} and len(status) == 7
    failed = next(r for r in sweep.rows if r["status"] == "error")
    assert "injected failure" in failed["error"]
    write_outputs(sweep, tmp_path, "report")
    files = sorted(p.name for p in (tmp_path / "runs" / "two_link").iterdir())
    assert len(files) == 7 and "nlpid-seed0001.mcap" not in files
    doc = json.loads((tmp_path / "summary.json").read_text())
    assert len(doc["runs"]) == 8
    with open(tmp_path / "summary.csv") as f:
        rows = list(csv.DictReader(f))
    ok = next(r for r in rows if r["controller"] == "rnlpid" and r["seed"] == "0")
    run = next(r for r in doc["runs"] if r["controller"] == "rnlpid" and r["seed"] == 0)
    assert float(ok["peak_error.shoulder"]) == run["metrics"]["peak_error"]["shoulder"]


def test_bench_cli_writes_report_summary_plots_and_recordings(tmp_path):
    proc = cli("bench", "two_link", "--seeds", "1", "--out", str(tmp_path), "--workers", "2")
    assert proc.returncode == 0, proc.stderr
    for name in ("report.md", "summary.json", "summary.csv", "two_link-errors.png", "two_link-ratios.png"):
        assert (tmp_path / name).stat().st_size > 0, name
    assert len(list((tmp_path / "runs" / "two_link").glob("*.mcap"))) == 4
    report = (tmp_path / "report.md").read_text()
    assert "NL PID / NL PD" in report and "bootstrap 95 %" in report and "1 seeds" in report
    assert "runs done" not in proc.stdout  # the progress line goes to stderr


@pytest.mark.parametrize(
    "args, fragments",
    [
        (("bench", "nowhere_scenario"), ("unknown scenario",)),
        (("bench", "two_link", "--seeds", "0"), ("--seeds must be at least 1",)),
        (("bench", "two_link", "--out", "/proc/nlhinf-results"), ("cannot write to output directory",)),
        (("baseline", "--check", "/nonexistent/baseline.json"), ("baseline", "not found")),
    ],
)
def test_bench_bad_input(args, fragments):
    assert_one_line_error(cli(*args), *fragments)


def test_corrupted_baseline_file_is_a_one_line_error(tmp_path):
    p = tmp_path / "baseline.json"
    p.write_text("{ corrupted")
    assert_one_line_error(cli("baseline", "--check", str(p)), "not valid JSON")


def test_a_killed_worker_loses_only_its_own_run(two_link, monkeypatch):
    import os

    sc = dataclasses.replace(two_link, duration=0.2)
    real = nlhinf.sim.simulate

    def killer(**kwargs):
        if kwargs["controller"] == "nlpd" and kwargs["seed"] == 1:
            os._exit(3)  # the worker process dies without a word
        return real(**kwargs)

    # the pool forks after the patch, so its workers inherit it
    monkeypatch.setattr(nlhinf.sim, "simulate", killer)
    sweep = run_sweep([sc], lambda s: (0, 1, 2), workers=2)
    status = {(r["controller"], r["seed"]): r["status"] for r in sweep.rows}
    assert len(status) == 12
    assert status.pop(("nlpd", 1)) == "error"
    assert set(status.values()) == {"ok"}


def test_ctrl_c_stops_cleanly_and_keeps_what_finished(tmp_path):
    import os
    import signal
    import subprocess
    import sys
    import time

    proc = subprocess.Popen(
        [sys.executable, "-m", "nlhinf", "bench", "two_link", "--seeds", "64", "--no-record", "--out", str(tmp_path)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    # design and the first few runs take a few seconds; 64 runs take far longer than 10 s
    time.sleep(10)
    assert proc.poll() is None, proc.communicate()[1][-3000:]
    os.killpg(proc.pid, signal.SIGINT)  # what a terminal's Ctrl-C does: the whole process group
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err[-2000:]
    assert "Traceback" not in err
    doc = json.loads((tmp_path / "summary.json").read_text())
    assert doc["interrupted"] is True
    assert 0 < len(doc["runs"]) < 256
    assert all(r["status"] in ("ok", "diverged") for r in doc["runs"])
    assert "Interrupted: partial results" in (tmp_path / "report.md").read_text()
