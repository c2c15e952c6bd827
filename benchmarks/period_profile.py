"""Where the microseconds of a control period go, per controller and robot (the speed issue's "measure first").

One run per (scenario, controller), seed 0, under cProfile; the cumulative
time of each component divided by the number of control periods:

* physics: MuJoCo's ``mj_step`` on the plant (all substeps of a period);
* nominal model: ``StackedDynamics.evaluate`` (M, the bias force and the C w
  products or C by polarised RNE passes, by MuJoCo; a run is a batch of one);
* gains: ``Synthesis.gains``, K(q, qd) from M and C;
* Lyapunov: the RNL PID's ``solve_error_lyapunov_stack`` (a reduced linear solve, or Schur above 3 joints);
* kernels: the compiled path's ``_compiled`` less its nominal model (gains and Lyapunov solve included: the
  compiled code is one call the profiler does not see into; ``NLHINF_KERNELS=numpy`` profiles the numpy path);
* loop: everything else in ``simulate`` (error state, torque assembly, checks, bookkeeping);
* recording: ``write_mcap`` of the same run, timed apart (a sweep writes it after the run).

The profiler's own overhead inflates the many small calls, so the shares are
indicative and the absolute figures above the unprofiled speed table
(``benchmarks/speed.py``). Usage: ``python benchmarks/period_profile.py [SCENARIO ...]``
(not ``profile.py``: that would shadow the standard library module cProfile builds on).
"""

from __future__ import annotations

import cProfile
import pstats
import sys
import tempfile
import time
from pathlib import Path

from nlhinf import load_scenario, make_design, simulate
from nlhinf.control.controllers import CONTROLLERS
from nlhinf.sweep.recording import write_mcap

PARTS = {
    "physics": [("mj_step",)],
    "nominal model": [("dynamics.py", "evaluate")],
    "gains": [("synthesis.py", "gains")],
    "Lyapunov": [("lyapunov.py", "solve_error_lyapunov_stack")],
    "kernels": [("controllers.py", "_compiled")],
}


def _cum(stats: pstats.Stats, keys) -> float:
    total = 0.0
    for (path, _line, func), (_cc, _nc, _tt, ct, _callers) in stats.stats.items():
        for key in keys:
            if (len(key) == 1 and key[0] in func) or (len(key) == 2 and path.endswith(key[0]) and func == key[1]):
                total += ct
    return total


def profile_run(name: str, controller: str) -> dict[str, float]:
    sc = load_scenario(name)
    design = make_design(sc)
    prof = cProfile.Profile()
    prof.enable()
    tape = simulate(scenario=sc, controller=controller, seed=0, design=design)
    prof.disable()
    stats = pstats.Stats(prof)
    periods = len(tape.t)
    total = _cum(stats, [("sim.py", "simulate")])
    out = {part: 1e6 * _cum(stats, keys) / periods for part, keys in PARTS.items()}
    if out["kernels"]:  # the compiled path's nominal model is inside _compiled: counted once, as the nominal model
        out["kernels"] -= out["nominal model"]
    out["loop"] = 1e6 * total / periods - sum(out.values())
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        write_mcap(Path(tmp) / "run.mcap", tape, sc.robot, {"seed": 0})
        out["recording"] = 1e6 * (time.perf_counter() - t0) / periods
    out["total"] = 1e6 * total / periods
    out["diverged"] = tape.diverged
    return out


def main(names: list[str]) -> None:
    names = names or ["two_link", "rm10_rule"]
    cols = [*PARTS, "loop", "recording"]
    print("| scenario | controller | " + " | ".join(cols) + " | total (profiled, without recording) |")
    print("|---" * (len(cols) + 3) + "|")
    for name in names:
        for c in CONTROLLERS:
            r = profile_run(name, c)
            cells = " | ".join(f"{r[k]:.0f}" for k in cols)
            print(f"| `{name}` | {CONTROLLERS[c].label} | {cells} | {r['total']:.0f} |", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
