"""Exit latency of an interrupted sweep: seconds from Ctrl-C (or SIGTERM) to the end of the process.

    .venv/bin/python benchmarks/interrupt_latency.py [--repeats 5] [--workers 2] [--executor local|dask]

Each repeat starts ``python -m nlhinf bench`` on a 1.3 s cut of two_link
(64 seeds, recordings on, no speed or robustness) in a fresh folder, waits
until 6 runs are in its journal, sends the signal (Ctrl-C: SIGINT to the whole
process group, as a terminal does; SIGTERM: to the sweep's own process, as a
batch scheduler does) and times how long the process takes to exit, the
report of the partial sweep included (it is written before the exit). Prints
the median and the largest latency per signal and the load average
(``os.getloadavg``) before and after: the latency grows with the load on the
machine, which is why the tests assert what an interruption keeps rather than
how fast it is.
"""

from __future__ import annotations

import argparse
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: The sweep: two_link cut to 1.3 s (both disturbance steps in), runs of ~0.3 s.
SHORT = 'base = "two_link"\nname = "short"\nduration = 1.3\n'


def _wait_for_runs(journal: Path, n: int, proc: subprocess.Popen, timeout: float = 600.0) -> None:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if proc.poll() is not None:
            raise RuntimeError(f"the sweep ended (status {proc.returncode}) before {n} runs: {proc.stderr.read()}")
        if journal.exists() and len(journal.read_text().splitlines()) >= n:
            return
        time.sleep(0.02)
    raise RuntimeError(f"fewer than {n} runs in {timeout:.0f} s")


def latency(how: str, workers: int, executor: str, where: Path) -> float:
    """Seconds from the signal (``"ctrl-c"`` or ``"sigterm"``) to the exit of one sweep (which must be 130)."""
    scenario = where / "short.toml"
    scenario.write_text(SHORT)
    out = where / "out"
    command = [sys.executable, "-m", "nlhinf", "bench", str(scenario), "--seeds", "64", "--out", str(out)]
    command += ["--no-speed", "--no-robustness", "--workers", str(workers), "--executor", executor]
    proc = subprocess.Popen(
        command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, start_new_session=True
    )
    try:
        _wait_for_runs(out / "runs.jsonl", 6, proc)
        t0 = time.monotonic()
        if how == "ctrl-c":
            os.killpg(proc.pid, signal.SIGINT)
        else:
            os.kill(proc.pid, signal.SIGTERM)
        proc.wait()
        elapsed = time.monotonic() - t0
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    if proc.returncode != 130:
        raise RuntimeError(f"{how}: exit status {proc.returncode}, not 130: {proc.stderr.read()[-2000:]}")
    return elapsed


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--executor", choices=("local", "dask"), default="local")
    args = ap.parse_args()
    load_before = os.getloadavg()
    results: dict[str, list[float]] = {"ctrl-c": [], "sigterm": []}
    for i in range(args.repeats):
        for how, times in results.items():
            with tempfile.TemporaryDirectory(prefix="nlhinf-latency-") as where:
                times.append(latency(how, args.workers, args.executor, Path(where)))
            print(f"repeat {i + 1}/{args.repeats} {how}: {times[-1]:.2f} s", file=sys.stderr)
    load_after = os.getloadavg()
    print(f"exit latency after the signal, {args.repeats} repeats, {args.workers} workers, {args.executor} executor")
    print(f"{'signal':10s}{'median (s)':>12s}{'max (s)':>10s}")
    for how, times in results.items():
        print(f"{how:10s}{statistics.median(times):12.2f}{max(times):10.2f}")
    print(
        "load average (1, 5, 15 min): before "
        + ", ".join(f"{x:.2f}" for x in load_before)
        + "; after "
        + ", ".join(f"{x:.2f}" for x in load_after)
        + f"; {os.cpu_count()} cores"
    )


if __name__ == "__main__":
    main()
