"""The built-in laws' per-period cost on either path: the numpy reference and the compiled kernels (issue 33, item 1).

    python benchmarks/kernel_cost.py [SCENARIO ...] [--batches 1 32] [--periods 2000] [--rounds 5] [--compile]
        [--json PATH]

For each scenario, law and batch size, ``law.compute`` of a batch (its nominal
model's MuJoCo calls included) on the same states, the two paths alternated in
rounds in one process, CPU time (``time.process_time``: a loaded machine
disturbs it less than wall time); the median over the rounds, in µs per
run-period (one run's control period), the nominal model alone beside them
(and the RNL PID's solve of eq. (28) alone, its method, in the same rounds),
and the largest difference of the two paths' torques over those states
(relative to the largest entry, per period). Then the RNL PID's solve of eq.
(28) alone, µs per state, by the reduced system and by the Schur method each.
``--compile`` also times the kernels' first use in fresh interpreters: with an
empty numba cache (the compile), with the cache it left, on the numpy path.
``--json`` writes it all (``benchmarks/performance.py``'s part ``kernels``).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from nlhinf.analysis.performance import kernel_rows, solve_rows
from nlhinf.app.scenario_files import load_scenario
from nlhinf.control.controllers import BUILTIN, CONTROLLERS
from nlhinf.control.lyapunov import REDUCED_MAX, reduced_system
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

#: The batch of states the solve of eq. (28) is timed on.
SOLVE_BATCH = 32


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


def _laws(cls, sc, design, size: int) -> dict:
    """The law ``cls`` for ``size`` runs on each path, ``{"numpy": law, "numba": law}``."""
    return {path: type(cls.__name__, (cls,), {"kernels": path})(sc.nominal_model(), design, size)
            for path in ("numpy", "numba")}  # fmt: skip


def _largest_difference(laws: dict, states) -> float:
    """Both paths fed ``states`` in turn from their first period (the compiled one's first use, which compiles or
    loads the cache, untimed): the largest of max |tau_numba - tau_numpy| / max |tau_numpy| over the periods."""
    worst = 0.0
    for s in states:
        ref = laws["numpy"].compute(*s).copy()
        got = laws["numba"].compute(*s)
        worst = max(worst, float(np.abs(got - ref).max() / max(np.abs(ref).max(), 1e-300)))
    return worst


def _nominal(law, c: str):
    """The MuJoCo calls ``law`` (of controller ``c``) makes, as a function of a state: M and N; C w for the
    NL PD and NL PID; C for the RNL PID."""
    extra = {"rnlpid": {"C": getattr(law, "C", None)}, "pid": {}}.get(c, {"w": law._w, "Cw": law._y})

    def nominal(q, qd, q_r, qd_r, qdd_r):
        law.dynamics.evaluate(q, qd, law.M, law.N, **extra)

    return nominal


def _solve(law):
    """The RNL PID ``law``'s solve of eq. (28) in its kernel, its own method and buffers, on the gains of its last
    period, as a function of a state (which it ignores)."""
    args = (law._K, law._Phi, law._gidx, law._gval, law._rhs, law._scratch, law._iwork, law._chars, law.P,
            law._failed)  # fmt: skip

    def solve(q, qd, q_r, qd_r, qdd_r):
        law.compiled.lyapunov_rows(*args)

    return solve


def measure(name: str, batches, periods: int, rounds: int) -> list[dict]:
    """One row per (law, batch): µs per run-period on each path, of the nominal model alone and (the RNL PID) of
    its solve of eq. (28) alone, and the two paths' largest relative difference over the states timed."""
    sc = load_scenario(name)
    design = make_design(sc)
    rows = []
    for c in BUILTIN:
        cls = CONTROLLERS[c]
        for size in batches:
            try:
                laws = _laws(cls, sc, design, size)
            except DesignError:  # an arm whose uncertainty box leaves alpha >= 1 has no RNL PID
                break
            n = laws["numpy"].n
            states = _states(design, n, size, 64)
            diff = _largest_difference(laws, states)
            paths = [("numpy", laws["numpy"].compute), ("numba", laws["numba"].compute),
                     ("nominal", _nominal(laws["numba"], c))]  # fmt: skip
            if c == "rnlpid":
                paths.append(("solve", _solve(laws["numba"])))
            got = {path: [] for path, _ in paths}
            for _ in range(rounds):
                for path, fn in paths:
                    got[path].append(_time(fn, states, periods) / size)
            us = {path: statistics.median(v) for path, v in got.items()}
            rows.append(dict(scenario=name, controller=c, label=cls.label, n=n, batch=size, numpy_us=us["numpy"],
                             compiled_us=us["numba"], nominal_us=us["nominal"], solve_us=us.get("solve"),
                             rel_diff=diff))  # fmt: skip
            print(kernel_rows(rows[-1:])[-1], flush=True)
    return rows


def solve_cost(name: str, periods: int, rounds: int) -> dict | None:
    """The RNL PID's solve of eq. (28) alone in the kernel (``lyapunov_rows``), CPU µs per state over about
    ``periods`` states (batches of :data:`SOLVE_BATCH`), the reduced system and the Schur method alternated in
    rounds, median; None where the scenario has no RNL PID."""
    sc = load_scenario(name)
    design = make_design(sc)
    try:
        law = _laws(CONTROLLERS["rnlpid"], sc, design, SOLVE_BATCH)["numba"]
    except DesignError:
        return None
    n, k = law.n, law.compiled
    law.compute(*_states(design, n, SOLVE_BATCH, 1)[0])
    K, P = law._K.copy(), np.zeros_like(law.P)
    empty = np.zeros((2, 0), dtype=np.int64), np.zeros(0), np.zeros(0)
    calls, got = {}, {"reduced": [], "schur": []}
    for method in got:
        gidx, gval, rhs = reduced_system(n, law._Phi) if method == "reduced" else empty
        r = rhs.shape[0]
        scratch, iwork = np.zeros(k.scratch_size(n, r)), np.zeros(6 + 3 * n + r, dtype=np.int32)
        failed = np.zeros(SOLVE_BATCH, dtype=np.int32)
        args = (K, law._Phi, gidx, gval, rhs, scratch, iwork, law._chars, P, failed)
        if k.lyapunov_rows(*args):
            raise RuntimeError(f"{name}: the {method} solve failed on a timed state")
        calls[method] = args
    count = max(1, -(-periods // SOLVE_BATCH))
    for _ in range(rounds):
        for method, args in calls.items():
            t0 = time.process_time()
            for _ in range(count):
                k.lyapunov_rows(*args)
            got[method].append(1e6 * (time.process_time() - t0) / (count * SOLVE_BATCH))
    path = "reduced" if n <= REDUCED_MAX else "schur"
    return dict(scenario=name, n=n, path=path, **{f"{m}_us": statistics.median(v) for m, v in got.items()})


def first_use() -> dict[str, float]:
    """CPU s of a fresh interpreter building and calling every law on two_link and rm10_rule: with an empty
    numba cache (``compile_s``), then with the cache it wrote (``cache_s``), and on the numpy path (``numpy_s``)."""
    out = {}
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        for key in ("compile_s", "cache_s"):
            run = subprocess.run([sys.executable, "-c", FIRST_USE], env=env, capture_output=True, text=True, check=True)
            out[key] = float(run.stdout.split()[-1])
        env["NLHINF_KERNELS"] = "numpy"
        run = subprocess.run([sys.executable, "-c", FIRST_USE], env=env, capture_output=True, text=True, check=True)
        out["numpy_s"] = float(run.stdout.split()[-1])
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenarios", nargs="*", default=["two_link", "rm10_rule", "arm_xarm7"])
    ap.add_argument("--batches", type=int, nargs="+", default=[1, 32])
    ap.add_argument("--periods", type=int, default=2000)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--compile", action="store_true", help="also time the kernels' first use (fresh interpreters)")
    ap.add_argument("--json", default=None, help="also write the figures here")
    args = ap.parse_args()
    load = [list(os.getloadavg())]
    print(f"load average {load[0][0]:.2f}; CPU µs per run-period, median of {args.rounds} rounds\n")
    print("\n".join(kernel_rows([])), flush=True)
    rows = [row for name in args.scenarios for row in measure(name, args.batches, args.periods, args.rounds)]
    solves = [s for name in args.scenarios if (s := solve_cost(name, args.periods, args.rounds)) is not None]
    print("\nThe RNL PID's solve of eq. (28) alone, CPU µs per state:\n\n" + "\n".join(solve_rows(solves)))
    first = first_use() if args.compile else None
    if first is not None:
        print("\nFirst use, CPU s of a fresh interpreter (imports, designs, every law built and called once):")
        print(f"  empty cache (compile) {first['compile_s']:.2f}, warm cache {first['cache_s']:.2f},"
              f" numpy path {first['numpy_s']:.2f}")  # fmt: skip
    load.append(list(os.getloadavg()))
    print(f"\nload average {load[1][0]:.2f}")
    if args.json:
        doc = dict(scenarios=args.scenarios, batches=args.batches, periods=args.periods, rounds=args.rounds)
        doc.update(clock="process_time", rows=rows, solve=solves, solve_batch=SOLVE_BATCH, first_use=first)
        doc.update(load=[[round(x, 2) for x in a] for a in load])
        Path(args.json).write_text(json.dumps(doc, indent=1) + "\n")


if __name__ == "__main__":
    main()
