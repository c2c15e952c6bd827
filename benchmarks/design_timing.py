"""CPU seconds of a design: `check` and `check --rule` from a cold design cache.

    .venv/bin/python benchmarks/design_timing.py [--repeat N] [--json PATH]

For each case (the UR5 starter `mjcf/scenarios/ur5.toml`, with its 4 seeds'
boundary-layer check and without it (`--seeds 0`), the RM-10 without it, `two_link_paper`) and each of `check` and
`check --rule`, a fresh Python process runs the command line in-process with
``NLHINF_CACHE`` pointed at an empty temporary folder, so nothing of an earlier
design is reused (neither the on-disk cache nor a process's memos). Two
numbers per run, both CPU time so that the other processes of a shared
machine do not count:

* ``command_cpu_s``: ``time.process_time`` around the command alone
  (scenario loading, synthesis, bounds, the sampled-data check, the rules);
* ``process_cpu_s``: the child's whole user + system time, the imports
  (numpy, scipy, MuJoCo, the package) included.

The best of ``--repeat`` runs is kept. The issue's targets: the design of a
6-joint scenario (`check` of the UR5 starter) within 1-5 s, `check --rule`
within 30 s.
"""

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

#: (label, the command's arguments after ``check``): the cases the issue names.
CASES = (
    ("ur5 starter (6 joints)", ["mjcf/scenarios/ur5.toml"]),
    # the design alone, as the rm10 case: synthesis, bounds and the whole box's sampled-data check, without the
    # boundary-layer prediction of each seed's visited states that plain `check` adds
    ("ur5 starter, --seeds 0", ["mjcf/scenarios/ur5.toml", "--seeds", "0"]),
    ("rm10, --seeds 0", ["rm10", "--seeds", "0"]),
    ("two_link_paper", ["two_link_paper"]),
)
#: The issue's targets, CPU seconds: a 6-joint design, and any `check --rule`.
TARGETS = {"check 6-joint": (1.0, 5.0), "check --rule": 30.0}

#: What the child runs: the command line in-process, its CPU time printed last on stderr.
CHILD = """
import contextlib, io, sys, time
from nlhinf.app.cli import main
t0 = time.process_time()
with contextlib.redirect_stdout(io.StringIO()):
    rc = main(sys.argv[1:])
print(f"CPU {time.process_time() - t0!r} RC {rc}", file=sys.stderr)
"""


def run_once(args: list[str]) -> dict:
    """One cold run of ``python -m nlhinf check ARGS`` in a fresh process: its CPU seconds and exit status."""
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NLHINF_CACHE": cache, "PYTHONPATH": str(ROOT)}
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        done = subprocess.run(
            [sys.executable, "-c", CHILD, "check", *args], cwd=ROOT, env=env, capture_output=True, text=True
        )
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    last = done.stderr.strip().splitlines()[-1] if done.stderr.strip() else ""
    if not last.startswith("CPU "):
        raise SystemExit(f"check {' '.join(args)} failed: {done.stderr.strip()[-500:]}")
    _, cpu, _, rc = last.split()
    child = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"command_cpu_s": float(cpu), "process_cpu_s": child, "exit_status": int(rc)}


def measure(repeat: int) -> list[dict]:
    """Every case, without and with ``--rule``: the best of ``repeat`` cold runs (by the command's CPU)."""
    rows = []
    for label, args in CASES:
        for rule in (False, True):
            full = args + (["--rule"] if rule else [])
            runs = [run_once(full) for _ in range(repeat)]
            best = min(runs, key=lambda r: r["command_cpu_s"])
            rows.append({"case": label, "command": "check " + " ".join(full), **best})
            print(f"{label:24s} {'check --rule' if rule else 'check':13s} {best['command_cpu_s']:8.2f} s "
                  f"{best['process_cpu_s']:8.2f} s  (exit {best['exit_status']})", flush=True)  # fmt: skip
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=1, help="cold runs per command; the best is kept")
    parser.add_argument("--json", type=Path, help="also write the rows and the targets as JSON")
    args = parser.parse_args()
    print(f"{'case':24s} {'command':13s} {'command':>8s} CPU {'process':>8s} CPU")
    rows = measure(max(1, args.repeat))
    if args.json:
        text = json.dumps({"unit": "CPU seconds", "targets": TARGETS, "rows": rows}, indent=2)
        args.json.write_text(text + "\n")


if __name__ == "__main__":
    main()
