"""The command line and a sweep's workers import neither the plotting nor the viewer stack (issue 22, item 4).

matplotlib, Rerun, mcap-ros2-support and pyarrow cost about a second of imports per process; ``run``, ``--help``
and every worker of a sweep would pay it for nothing (the plots are drawn once, by the parent, after the runs).
Each case runs the command in a fresh interpreter (this process has imported whatever other tests needed) and
reads ``sys.modules`` after it: in the process itself, and for a sweep in each worker after its batch, the
recordings written.
"""

import json
import subprocess
import sys
import textwrap

import pytest

from .app.test_cli import GOOD, write

#: Top-level packages a run or a worker must not import.
HEAVY = ("matplotlib", "rerun", "mcap_ros2", "pyarrow")


def _heavy_after(args, tmp_path) -> list[str]:
    """``python -m nlhinf ARGS`` as __main__ in a fresh interpreter; the heavy packages it holds afterwards."""
    script = textwrap.dedent(
        f"""
        import json, runpy, sys
        HEAVY = {HEAVY!r}
        sys.argv = ["nlhinf", *{list(args)!r}]
        try:
            runpy.run_module("nlhinf", run_name="__main__", alter_sys=True)
        except SystemExit as exc:
            assert exc.code in (0, None), exc.code
        print("HEAVY=" + json.dumps(sorted({{m.split(".")[0] for m in sys.modules}} & set(HEAVY))))
        """
    )
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert proc.returncode == 0, proc.stderr
    (line,) = [x for x in proc.stdout.splitlines() if x.startswith("HEAVY=")]
    return json.loads(line[len("HEAVY=") :])


@pytest.mark.parametrize(
    "args",
    [("--help",), ("run", "two_link", "--controller", "pid", "--seed", "0")],
    ids=["help", "run"],
)
def test_a_command_imports_no_plotting_or_viewer_package(args, tmp_path):
    assert _heavy_after(args, tmp_path) == []


def test_a_sweep_worker_imports_no_plotting_or_viewer_package(tmp_path):
    """Two workers, recordings on: each worker reports its modules after its batch (and its recordings) is done."""
    # 20 ms, and a small sample of the bound box (the design is not what is probed): seconds less of design
    short = GOOD.replace("duration = 0.2", "duration = 0.02").replace("start = 0.1", "start = 0.01")
    path = write(tmp_path, short + "bound_configurations = 3\nbound_vertices = 4\n")
    out = tmp_path / "probe"
    script = textwrap.dedent(
        f"""
        import json, os, sys
        import nlhinf.sweep.bench as bench
        from nlhinf.app.cli import main

        HEAVY, OUT, PARENT = {HEAVY!r}, {str(out)!r}, os.getpid()
        original = bench.run_batch

        def probed(tasks):  # runs in a worker (forked after the parent's imports)
            results = original(tasks)
            heavy = sorted({{m.split(".")[0] for m in sys.modules}} & set(HEAVY))
            with open(f"{{OUT}}.{{os.getpid()}}", "w") as f:
                json.dump({{"worker": os.getpid() != PARENT, "heavy": heavy}}, f)
            return results

        bench.run_batch = probed
        sys.exit(main(["bench", {path!r}, "--seeds", "2", "--workers", "2", "--no-speed", "--no-robustness",
                       "--out", {str(tmp_path / "results")!r}]))
        """
    )
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert proc.returncode == 0, proc.stderr
    reports = [json.loads(p.read_text()) for p in tmp_path.glob("probe.*")]
    assert reports and all(r["worker"] for r in reports), reports  # the batches ran in workers
    assert all(r["heavy"] == [] for r in reports), reports
    assert list((tmp_path / "results").rglob("*.mcap")), "the workers wrote recordings"
