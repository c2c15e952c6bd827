"""Where the CPU time of a default sweep goes, per scenario (issue 22, "measure first").

    python benchmarks/sweep_profile.py [SCENARIO ...] [--seeds N] [--json PATH] [--warm-design]
        [--no-speed] [--no-robustness]

Runs ``python -m nlhinf bench SCENARIO --workers 1`` in this process, one
scenario at a time (with every default: recordings, the nominal-plant runs,
the speed section, the robustness profiles, the report and its plots), with
timers wrapped around the public functions that do each part, and prints the
CPU seconds (``time.process_time`` plus waited-for children: the machine may be shared, so wall time
would measure the other processes too) and shares of each part:

* start-up: a fresh interpreter's ``import nlhinf.app.cli`` (what every
  ``python -m nlhinf`` pays once; forked workers inherit it), best of 3;
* design: ``prepare`` and the boundary-layer prediction of every seed;
* plants: compiling each run's perturbed plant (``build_plant``);
* physics: every MuJoCo step of the plants (``mj_step``, ``mj_step1``/``2``,
  ``mujoco.rollout``), however the caller bound it (:func:`patch_physics`);
* controllers: the stacked controllers' ``compute``;
* metrics, recording (``write_mcap`` and the digest the journal keeps),
  journal (``Journal.append``), report (the report and summaries, less its
  plots), plots (the figures, matplotlib's import included);
* speed, robustness: the report's speed section and the robustness profiles,
  whole (their own physics included);
* other: the rest of the loop (state checks, torque clipping, tapes) and the sweep's bookkeeping.

A part nested in another (the physics of the nominal-plant runs, the design of
the robustness profiles' variants is inside "robustness") counts once, in the
innermost part that is not inside an opaque one (speed, robustness). The
timers add about a microsecond per call. With one worker a sweep's CPU time
is its work; with W workers the wall time is at best this over W.
``--no-speed`` and ``--no-robustness`` pass on to the bench (the
efficiency's command of ``benchmarks/performance.py``). ``--json`` also
writes the run-periods the controllers computed (runs times control
periods, the nominal-plant runs included), for their CPU per period, and
the plants' MuJoCo steps counted as physics.
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import importlib
import io
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from collections import defaultdict

import mujoco
import mujoco.rollout
import numpy as np

PARTS = (
    "start-up",
    "design",
    "plants",
    "physics",
    "controllers",
    "metrics",
    "recording",
    "journal",
    "speed",
    "robustness",
    "report",
    "plots",
    "other",
)


def cpu_time() -> float:
    """This process's CPU seconds and those of its waited-for children (the report's forked figure shares)."""
    child = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.process_time() + child.ru_utime + child.ru_stime


class Timers:
    """CPU seconds per part; a part's time excludes the parts called inside it (module docstring)."""

    def __init__(self) -> None:
        self.cpu: dict[str, float] = defaultdict(float)
        self.run_periods = 0  # the rows of every controllers' compute: runs times periods
        self.steps = 0  # the plants' MuJoCo steps, each plant's counted (a rollout of b plants x s steps: b s)
        self.stack: list[list] = []
        self.opaque = 0
        self.undo: list = []

    def wrap(self, part: str, fn, opaque: bool = False, steps=None):
        @functools.wraps(fn)
        def timed(*args, **kwargs):
            if self.opaque:
                return fn(*args, **kwargs)
            if steps is not None:
                self.steps += steps(*args, **kwargs)
            frame = [cpu_time(), 0.0]
            self.stack.append(frame)
            self.opaque += opaque
            try:
                return fn(*args, **kwargs)
            finally:
                self.opaque -= opaque
                self.stack.pop()
                elapsed = cpu_time() - frame[0]
                self.cpu[part] += elapsed - frame[1]
                if self.stack:
                    self.stack[-1][1] += elapsed

        return timed

    def patch(self, owner, name: str, part: str, opaque: bool = False, steps=None) -> None:
        original = getattr(owner, name)
        self.undo.append((owner, name, original))
        setattr(owner, name, self.wrap(part, original, opaque, steps))

    def restore(self) -> None:
        for owner, name, original in reversed(self.undo):
            setattr(owner, name, original)
        self.undo.clear()


def _mj_steps(m, d, nstep: int = 1) -> int:
    """The steps of one ``mj_step(m, d[, nstep])`` call."""
    return nstep


def _rollout_steps(self, model, data, initial_state, control=None, *, nstep=None, **kwargs) -> int:
    """The plant steps of one ``Rollout.rollout`` call: its batch (the initial states' rows) times its steps
    (``nstep``, else the controls' second axis, as MuJoCo infers it)."""
    state = np.asarray(initial_state)
    batch = 1 if state.ndim < 2 else state.shape[0]
    if nstep is None:
        nstep = 1 if control is None or np.ndim(control) < 3 else np.shape(control)[1]
    return batch * nstep


#: MuJoCo's stepping functions and the steps of a call (``mj_step1`` and ``mj_step2`` make one step between them).
PHYSICS = {
    "mj_step": _mj_steps,
    "mj_step1": lambda m, d: 0,
    "mj_step2": lambda m, d: 1,
}


def patch_physics(t: Timers) -> None:
    """Time every MuJoCo step as physics and count it in ``t.steps``, however its caller reaches it.

    ``mujoco.mj_step`` itself is not enough: the loop binds it once at import
    (``nlhinf.loop.batch._mj_step``, to spare a lookup per period), so a patch of
    the attribute alone missed every plant stepped on its own (a batch of one,
    the RM-10's and the arms' plants). Every loaded ``nlhinf`` module's global
    that *is* one of MuJoCo's stepping functions is patched too; the rollout is
    a method, looked up on its class at each call.
    """
    originals = {id(getattr(mujoco, name)): name for name in PHYSICS}
    for modname, module in list(sys.modules.items()):
        if module is None or not (modname == "nlhinf" or modname.startswith("nlhinf.")):
            continue
        for attr, value in list(vars(module).items()):
            name = originals.get(id(value))
            if name is not None:
                t.patch(module, attr, "physics", steps=PHYSICS[name])
    for name, steps in PHYSICS.items():
        t.patch(mujoco, name, "physics", steps=steps)
    t.patch(mujoco.rollout.Rollout, "rollout", "physics", steps=_rollout_steps)


def _install(t: Timers) -> None:
    from nlhinf.analysis import plots, report, robustness
    from nlhinf.app import cli, docs
    from nlhinf.loop import batch
    from nlhinf.model import scenario
    from nlhinf.sweep import bench, journal, recording, speed

    for name in ("prepare", "predicted_layer"):
        t.patch(bench, name, "design")
    t.patch(scenario, "build_plant", "plants")
    patch_physics(t)  # after the loop's import: it binds mj_step once
    t.patch(bench, "compute_metrics", "metrics")
    t.patch(recording, "write_mcap", "recording")
    t.patch(bench, "_recording_digest", "recording")  # the sha256 and message count the journal keeps
    t.patch(journal.Journal, "append", "journal")
    t.patch(speed, "speed_section", "speed", opaque=True)
    t.patch(robustness, "profile", "robustness", opaque=True)
    for name in ("bench_report",):
        t.patch(report, name, "report")
    t.patch(bench, "write_outputs", "report")
    t.patch(docs, "write_verdicts", "report")
    for name in ("error_traces", "ratio_boxplots", "sensitivity_bars"):
        t.patch(plots, name, "plots")
    stack = batch.stack

    def timed_stack(*args, **kwargs):
        ctrl = stack(*args, **kwargs)
        compute = t.wrap("controllers", ctrl.compute)

        def counted(q, *rest):
            if not t.opaque:  # as the timer: the speed section's and the profiles' runs are not the sweep's
                t.run_periods += len(q)
            return compute(q, *rest)

        ctrl.compute = counted
        return ctrl

    t.undo.append((batch, "stack", stack))
    batch.stack = timed_stack
    del cli  # imported so that the timers are in place before the command line's own lazy imports


def startup_cpu(repeats: int = 3) -> float:
    """CPU seconds (user + system) of a fresh interpreter importing the command line, best of ``repeats``."""
    code = (
        "import resource, nlhinf.app.cli; r = resource.getrusage(resource.RUSAGE_SELF); print(r.ru_utime + r.ru_stime)"
    )
    return min(float(subprocess.check_output([sys.executable, "-c", code], text=True)) for _ in range(repeats))


def profile_bench(name: str, seeds: int | None, extra: tuple[str, ...] = ()) -> dict[str, float]:
    """CPU seconds per part of ``bench NAME --workers 1 [extra ...]`` in this process, and under
    ``"run_periods"`` the controllers' run-periods, under ``"steps"`` the plants' MuJoCo steps.

    The first call also pays the imports that the command line defers (the
    loop, the recorder, the report; matplotlib, timed as "plots"), as the
    bench's one process does once.
    """
    from nlhinf.app.cli import main

    t = Timers()
    t0 = cpu_time()
    t.wrap("plots", importlib.import_module)("nlhinf.analysis.plots")
    _install(t)
    try:
        with tempfile.TemporaryDirectory() as tmp:
            args = ["bench", name, "--workers", "1", "--out", os.path.join(tmp, "results")]
            args += ([] if seeds is None else ["--seeds", str(seeds)]) + list(extra)
            with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
                code = main(args)
            total = cpu_time() - t0
    finally:
        t.restore()
    if code != 0:
        raise SystemExit(f"bench {name} exited with {code}")
    out = dict(t.cpu)
    out["other"] = total - sum(out.values())
    out["total"] = total
    out["run_periods"] = t.run_periods
    out["steps"] = t.steps
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenarios", nargs="*", help="default: every shipped scenario, one bench each")
    ap.add_argument("--seeds", type=int, default=None, help="seeds per scenario (default: each scenario's own)")
    ap.add_argument("--json", default=None, help="also write the CPU seconds per part here")
    ap.add_argument(
        "--warm-design", action="store_true", help="use the design cache as it is (default: a new, empty one)"
    )
    ap.add_argument("--no-speed", action="store_true", help="passed on to the bench")
    ap.add_argument("--no-robustness", action="store_true", help="passed on to the bench")
    args = ap.parse_args()
    extra = tuple(f"--{k.replace('_', '-')}" for k in ("no_speed", "no_robustness") if getattr(args, k))
    from nlhinf.app.scenario_files import available_scenarios

    with tempfile.TemporaryDirectory() as cache:
        if not args.warm_design:
            os.environ["NLHINF_CACHE"] = cache
        startup = startup_cpu()
        rows = {}
        for name in args.scenarios or available_scenarios():
            rows[name] = profile_bench(name, args.seeds, extra)
            print(f"{name}: {rows[name]['total']:.1f} CPU s", file=sys.stderr, flush=True)
    from nlhinf.analysis.performance import profile_rows  # the table the docs render from the --json, printed here

    periods = {name: r.pop("run_periods") for name, r in rows.items()}
    steps = {name: r.pop("steps") for name, r in rows.items()}
    print("\n".join(profile_rows({"parts": list(PARTS), "startup_cpu_s": startup, "run_periods": periods}, rows)))
    if args.json:
        data = {
            "seeds": args.seeds,
            "bench_args": list(extra),
            "parts": list(PARTS),
            "startup_cpu_s": startup,
            "cpu_s": rows,
        }
        data.update(run_periods=periods, physics_steps=steps, clock="process_time + children")
        with open(args.json, "w") as f:
            json.dump(data, f, indent=1)


if __name__ == "__main__":
    main()
