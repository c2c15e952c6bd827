"""The RM-10's physics settings beyond (integrator, substeps): solver tolerance, iterations and noslip.

``nlhinf converge`` tries integrators and substeps only, since a scenario
carries nothing else of MuJoCo's options. This script also tries the
constraint solver's settings, which act on the gears' Coulomb friction
(``frictionloss``, a constraint row per joint): ``tolerance``, ``iterations``,
``ls_iterations``, the solver (Newton, CG, PGS) and ``noslip_iterations``. It
sets them on every plant it compiles (by wrapping
``nlhinf.model.plant.PhysicsOptions.apply``), runs the controllers on seeds'
plants with each setting, and compares the per-joint peak errors with
``nlhinf.sweep.converge``'s reference and its criterion (the largest relative
difference from RK4 at 16 times the scenario's substeps, ``TOLERANCE``). A
setting with noslip is a different model of friction (hard instead of soft),
so it is also compared with the reference run with the same noslip setting.
Cost: CPU time (``time.process_time``, not wall time: the machine may be
shared) per control period of a whole run, controller included.

    python benchmarks/physics_options.py rm10_rule --seeds 0 --json out.json
"""

from __future__ import annotations

import argparse
import contextlib
import json
import time

import numpy as np

from nlhinf.app.scenario_files import load_scenario
from nlhinf.design.checked import make_design
from nlhinf.loop.sim import simulate
from nlhinf.model import plant as plant_module
from nlhinf.sweep.converge import TOLERANCE

#: (label, integrator, substeps, solver options set on the plant's spec.option)
SETTINGS = (
    ("euler x 1", "euler", 1, {}),
    ("implicitfast x 1", "implicitfast", 1, {}),
    ("implicit x 1", "implicit", 1, {}),
    ("euler x 2", "euler", 2, {}),
    ("implicitfast x 2", "implicitfast", 2, {}),
    ("euler x 4", "euler", 4, {}),
    ("implicitfast x 4", "implicitfast", 4, {}),
    ("rk4 x 1", "rk4", 1, {}),
    ("rk4 x 2", "rk4", 2, {}),
    ("rk4 x 2, tolerance 1e-12", "rk4", 2, {"tolerance": 1e-12}),
    ("rk4 x 3", "rk4", 3, {}),
    ("rk4 x 4", "rk4", 4, {}),
    ("rk4 x 4, tolerance 1e-6", "rk4", 4, {"tolerance": 1e-6}),
    ("rk4 x 4, iterations 1", "rk4", 4, {"iterations": 1, "ls_iterations": 4}),
    ("rk4 x 4, CG", "rk4", 4, {"solver": "mjSOL_CG"}),
    ("rk4 x 4, PGS", "rk4", 4, {"solver": "mjSOL_PGS"}),
    ("implicitfast x 1, noslip 10", "implicitfast", 1, {"noslip_iterations": 10}),
    ("implicitfast x 4, noslip 10", "implicitfast", 4, {"noslip_iterations": 10}),
    ("rk4 x 1, noslip 10", "rk4", 1, {"noslip_iterations": 10}),
)

_EXTRA: dict = {}
_ORIGINAL_APPLY = plant_module.PhysicsOptions.apply


def _apply(self, spec) -> None:
    _ORIGINAL_APPLY(self, spec)
    for key, value in _EXTRA.items():
        if key == "solver":
            value = getattr(plant_module.mujoco.mjtSolver, value)
        setattr(spec.option, key, value)


@contextlib.contextmanager
def solver_options(options: dict):
    """Every plant compiled inside has ``options`` on its spec.option (nothing else changes)."""
    _EXTRA.clear()
    _EXTRA.update(options)
    plant_module.PhysicsOptions.apply = _apply
    try:
        yield
    finally:
        plant_module.PhysicsOptions.apply = _ORIGINAL_APPLY
        _EXTRA.clear()


def _runs(scenario, design, integrator, substeps, options, controllers, seeds):
    """Per (controller, seed): (peak |e| per joint, diverged time); and the CPU seconds per period."""
    sc = scenario.replace(timing=dict(integrator=integrator, physics_substeps=substeps))
    peaks, cpu, periods = {}, 0.0, 0
    with solver_options(options):
        for c in controllers:
            for s in seeds:
                t0 = time.process_time()
                tape = simulate(scenario=sc, controller=c, seed=s, design=design)
                cpu += time.process_time() - t0
                periods += len(tape.t)
                peaks[(c, s)] = (np.abs(tape.e).max(axis=0), tape.diverged_time)
    return peaks, cpu / max(periods, 1)


def bare_cpu_per_period(scenario, integrator, substeps, options, periods: int = 2000) -> float:
    """CPU seconds per control period of the seed-0 plant stepped alone (zero torque, from home), best of 3.

    The physics' own cost, without the controller that a whole run's figure includes.
    """
    sc = scenario.replace(timing=dict(integrator=integrator, physics_substeps=substeps))
    best = float("inf")
    with solver_options(options):
        for _ in range(3):
            plant = sc.plant(0)
            m, d = plant.model, plant.data
            t0 = time.process_time()
            for _ in range(periods * substeps):
                plant_module.mujoco.mj_step(m, d)
            best = min(best, time.process_time() - t0)
    return best / periods


def _difference(peaks, ref) -> float:
    """converge's figure: the largest relative peak difference; inf where one diverges and the other not."""
    worst = 0.0
    for key, (peak, t_div) in peaks.items():
        ref_peak, ref_div = ref[key]
        if (t_div is None) != (ref_div is None):
            return float("inf")
        if t_div is None:
            worst = max(worst, float(np.max(np.abs(peak - ref_peak) / np.abs(ref_peak))))
    return worst


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario")
    ap.add_argument("--seeds", default="0", help="comma-separated seeds (default 0)")
    ap.add_argument("--controllers", default=None, help="comma-separated (default: the designable built-ins)")
    ap.add_argument("--only", default=None, help="comma-separated setting labels to run (default: all)")
    ap.add_argument("--json", default=None, help="write the table as JSON here")
    ap.add_argument("--bare", action="store_true", help="only the bare plant's CPU per period of each setting")
    args = ap.parse_args()
    from nlhinf.control.controllers import BUILTIN, CONTROLLERS

    sc = load_scenario(args.scenario)
    chosen = [s for s in SETTINGS if args.only is None or s[0] in args.only.split(",")]
    if args.bare:
        print("| setting | bare plant: CPU us per period |\n|---|---|")
        for label, integrator, k, options in chosen:
            print(f"| {label} | {1e6 * bare_cpu_per_period(sc, integrator, k, options):.1f} |", flush=True)
        return
    design = make_design(sc)
    seeds = tuple(int(s) for s in args.seeds.split(","))
    names = args.controllers.split(",") if args.controllers else list(BUILTIN)
    names = [c for c in names if CONTROLLERS[c].undesignable(design) is None]
    ref_k = 16 * sc.timing.physics_substeps
    ref, ref_cpu = _runs(sc, design, "rk4", ref_k, {}, names, seeds)
    print(
        f"{sc.name}: reference RK4 x {ref_k}, {ref_cpu * 1e6:.0f} us CPU per period; controllers {names}, seeds {seeds}"
    )
    noslip_refs: dict[int, dict] = {}
    rows = []
    print(f"| setting | difference from RK4 x {ref_k} | same-noslip ref. | CPU us per period | within {TOLERANCE:g} |")
    print("|---|---|---|---|---|")
    for label, integrator, k, options in chosen:
        peaks, cpu = _runs(sc, design, integrator, k, options, names, seeds)
        diff, own = _difference(peaks, ref), None
        if options.get("noslip_iterations"):
            n = options["noslip_iterations"]
            if n not in noslip_refs:
                noslip_refs[n] = _runs(sc, design, "rk4", ref_k, {"noslip_iterations": n}, names, seeds)[0]
            own = _difference(peaks, noslip_refs[n])
        ok = (own if own is not None else diff) <= TOLERANCE
        rows.append(
            dict(
                setting=label,
                integrator=integrator,
                substeps=k,
                options=options,
                difference=diff,
                same_noslip_difference=own,
                cpu_us_per_period=cpu * 1e6,
                converged=ok,
            )
        )
        own_txt = "–" if own is None else f"{own:.3g}"
        print(f"| {label} | {diff:.3g} | {own_txt} | {cpu * 1e6:.0f} | {'yes' if ok else 'no'} |", flush=True)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(
                dict(
                    scenario=sc.name,
                    reference=["rk4", ref_k],
                    seeds=seeds,
                    controllers=names,
                    reference_cpu_us_per_period=ref_cpu * 1e6,
                    tolerance=TOLERANCE,
                    rows=rows,
                ),
                f,
                indent=1,
            )


if __name__ == "__main__":
    main()
