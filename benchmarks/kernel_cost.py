"""The built-in laws' per-period cost on either path: the numpy reference and the compiled kernels (issue 33, item 1).

    python benchmarks/kernel_cost.py [SCENARIO ...] [--batches 1 32] [--periods 2000] [--rounds 5] [--compile]

For each scenario, law and batch size, ``law.compute`` of a batch (its nominal
model's MuJoCo calls included) on the same states, the two paths alternated in
rounds in one process, CPU time (``time.process_time``: a loaded machine
disturbs it less than wall time); the median over the rounds, in µs per
run-period (one run's control period), and the nominal model alone
(``dynamics.evaluate`` with the law's outputs) beside them. ``--compile`` also
times the kernels' first use in fresh interpreters: with an empty numba cache
(the compile, once per process of a clean clone) and with the cache it left.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

from nlhinf.app.scenario_files import load_scenario
from nlhinf.control.controllers import BUILTIN, CONTROLLERS
from nlhinf.design.checked import make_design
from nlhinf.errors import DesignError

FIRST_USE = """
import time
t0 = time.process_time()
import numpy as np
from nlhinf.control.controllers import BUILTIN, CONTROLLERS
from nlhinf.design.checked import make_design
from nlhinf.app.scenario_files import load_scenario
for name in ("two_link", "rm10_rule"):
    sc = load_scenario(name)
    design = make_design(sc)
    for c in BUILTIN:
        law = CONTROLLERS[c](sc.nominal_model(), design, 2)
        h = design.home[None] + np.zeros((2, 1))
        law.compute(h, 0 * h, h[:1], 0 * h[:1], 0 * h[:1])
print(time.process_time() - t0)
"""


def _states(design, n: int, size: int, count: int, seed: int = 0):
    """``count`` batches of measured states near the home configuration and their reference rows."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        q_r = design.home[None] + 0.05 * rng.normal(size=(1, n))
        qd_r, qdd_r = 0.3 * rng.normal(size=(1, n)), rng.normal(size=(1, n))
        out.append(
            (q_r + 1e-3 * rng.normal(size=(size, n)), qd_r + 1e-2 * rng.normal(size=(size, n)), q_r, qd_r, qdd_r)
        )
    return out


def _time(fn, states, periods: int) -> float:
    """CPU µs per call of ``fn`` over ``periods`` calls cycling through ``states``."""
    k = len(states)
    t0 = time.process_time()
    for p in range(periods):
        fn(*states[p % k])
    return 1e6 * (time.process_time() - t0) / periods


def measure(name: str, batches, periods: int, rounds: int) -> list[dict]:
    """One row per (law, batch): µs per run-period on each path and of the nominal model alone."""
    sc = load_scenario(name)
    design = make_design(sc)
    rows = []
    for c in BUILTIN:
        cls = CONTROLLERS[c]
        for size in batches:
            laws = {}
            try:
                for path in ("numpy", "numba"):
                    laws[path] = type(cls.__name__, (cls,), {"kernels": path})(sc.nominal_model(), design, size)
            except DesignError:
                break
            n = laws["numpy"].n
            states = _states(design, n, size, 64)
            law = laws["numba"]
            law.compute(*states[0])  # the first use compiles (or loads the cache): not timed

            # the MuJoCo calls each law makes: M and N; C w for the NL PD and NL PID; C for the RNL PID
            extra = {"rnlpid": {"C": getattr(law, "C", None)}, "pid": {}}.get(c, {"w": law._w, "Cw": law._y})

            def nominal(q, qd, q_r, qd_r, qdd_r, law=law, extra=extra):
                law.dynamics.evaluate(q, qd, law.M, law.N, **extra)

            got = {"numpy": [], "numba": [], "nominal model": []}
            for _ in range(rounds):
                for path, fn in (("numpy", laws["numpy"].compute), ("numba", law.compute), ("nominal model", nominal)):
                    got[path].append(_time(fn, states, periods) / size)
            row = {"scenario": name, "controller": c, "n": n, "batch": size}
            row.update({k: statistics.median(v) for k, v in got.items()})
            rows.append(row)
            print(
                f"| `{name}` | {cls.label} | {n} | {size} | {row['numpy']:.1f} | {row['numba']:.1f} | "
                f"{row['numpy'] / row['numba']:.2f} | {row['nominal model']:.1f} |",
                flush=True,
            )
    return rows


def first_use() -> dict[str, float]:
    """CPU s of a fresh interpreter building and calling every law on two_link and rm10_rule: with an empty
    numba cache (compiles), then with the cache it wrote (loads)."""
    out = {}
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        for label in ("empty cache (compile)", "warm cache"):
            run = subprocess.run([sys.executable, "-c", FIRST_USE], env=env, capture_output=True, text=True, check=True)
            out[label] = float(run.stdout.split()[-1])
        env["NLHINF_KERNELS"] = "numpy"
        run = subprocess.run([sys.executable, "-c", FIRST_USE], env=env, capture_output=True, text=True, check=True)
        out["numpy path"] = float(run.stdout.split()[-1])
    return out


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("scenarios", nargs="*", default=["two_link", "rm10_rule", "arm_xarm7"])
    ap.add_argument("--batches", type=int, nargs="+", default=[1, 32])
    ap.add_argument("--periods", type=int, default=2000)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--compile", action="store_true")
    args = ap.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f}; CPU µs per run-period, median of {args.rounds} rounds\n")
    print("| scenario | controller | joints | batch | numpy | compiled | ratio | nominal model alone |")
    print("|---|---|---|---|---|---|---|---|")
    for name in args.scenarios:
        measure(name, args.batches, args.periods, args.rounds)
    if args.compile:
        print("\nFirst use, CPU s of a fresh interpreter (imports, designs, every law built and called once):")
        for label, seconds in first_use().items():
            print(f"  {label}: {seconds:.2f}")
    print(f"\nload average {os.getloadavg()[0]:.2f}")
