"""The cheapest physics that has converged: integrator and substeps against a 16x finer RK4 reference.

For a scenario, every designable controller runs on a few seeds' plants with
each candidate (integrator, physics substeps) and with RK4 at 16 times the
scenario's substeps (the reference); the figure of merit is the largest
relative difference of the per-joint peak errors from the reference's. The
cheapest candidate within :data:`TOLERANCE` is the one to ship: cost counts
MuJoCo's force evaluations per control period (RK4 takes four per step).
Runs that diverge are compared by their divergence instead: a candidate
agrees only if it diverges where the reference does.

``python -m nlhinf converge SCENARIO [--seeds N]`` prints the table (:func:`run_converge`, its library call).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..control.design import Design
from ..control.registry import CONTROLLERS
from ..loop.sim import simulate
from ..model.scenario import Scenario
from ..table import Table

__all__ = [
    "CANDIDATES",
    "EVALUATIONS",
    "TOLERANCE",
    "ConvergeOptions",
    "Convergence",
    "converge",
    "format_convergence",
    "plan",
    "run_converge",
]

#: Largest relative difference of a peak error from the reference's for a setting to count as converged.
TOLERANCE = 1e-6
#: (integrator, substeps) tried, cheapest first by force evaluations per period.
CANDIDATES = (
    ("euler", 1),
    ("implicitfast", 1),
    ("implicit", 1),
    ("euler", 2),
    ("euler", 4),
    ("rk4", 1),
    ("rk4", 2),
    ("rk4", 3),
    ("rk4", 4),
)
#: MuJoCo force evaluations per physics step of each integrator (RK4 takes four).
EVALUATIONS = {"euler": 1, "implicitfast": 1, "implicit": 1, "rk4": 4}


@dataclass(frozen=True)
class Convergence:
    """Per candidate, the worst relative peak-error difference from the reference over controllers and seeds."""

    scenario: str
    reference: tuple[str, int]
    errors: dict[tuple[str, int], dict[str, float]]  # candidate -> controller -> worst relative difference

    def cost(self, candidate: tuple[str, int]) -> int:
        """Force evaluations per control period."""
        return EVALUATIONS[candidate[0]] * candidate[1]

    def worst(self, candidate: tuple[str, int]) -> float:
        """Largest difference over the controllers (those that diverge alike with the reference count as 0)."""
        return max(0.0 if np.isnan(v) else v for v in self.errors[candidate].values())

    def cheapest(self, tolerance: float = TOLERANCE) -> tuple[str, int] | None:
        """The cheapest candidate within ``tolerance`` for every controller, or None."""
        ok = [c for c in self.errors if self.worst(c) <= tolerance]
        return min(ok, key=lambda c: (self.cost(c), c)) if ok else None


def _peaks(scenario: Scenario, design: Design, controller: str, seed: int) -> tuple[np.ndarray, float | None]:
    tape = simulate(scenario=scenario, controller=controller, seed=seed, design=design)
    return np.abs(tape.e).max(axis=0), tape.diverged_time


def _designable(design: Design, controllers: tuple[str, ...] | None) -> list[str]:
    return [c for c in (controllers or CONTROLLERS) if CONTROLLERS[c].undesignable(design) is None]


def plan(
    scenario: Scenario,
    design: Design,
    *,
    seeds: tuple[int, ...] = (0, 1),
    candidates: tuple[tuple[str, int], ...] = CANDIDATES,
    controllers: tuple[str, ...] | None = None,
) -> tuple[int, int, int]:
    """What :func:`converge` will run: (runs, control periods in all, MuJoCo force evaluations in all).

    Printed before the work starts, so that a scenario whose reference costs
    hours (a 50 kHz one) says so instead of running without a word.
    """
    runs_per_setting = len(_designable(design, controllers)) * len(seeds)
    settings = (("rk4", 16 * scenario.timing.physics_substeps), *candidates)
    evals = sum(EVALUATIONS[i] * k for i, k in settings) * runs_per_setting * scenario.timing.steps
    runs = runs_per_setting * len(settings)
    return runs, runs * scenario.timing.steps, evals


def converge(
    scenario: Scenario,
    design: Design,
    *,
    seeds: tuple[int, ...] = (0, 1),
    candidates: tuple[tuple[str, int], ...] = CANDIDATES,
    controllers: tuple[str, ...] | None = None,
    progress: Callable[[tuple[str, int]], None] | None = None,
) -> Convergence:
    """Compare each candidate's peak errors with the 16x finer RK4 reference (module docstring).

    ``progress``, if given, is called with each setting (the reference first) once its runs are done.
    """
    names = _designable(design, controllers)
    ref_setting = ("rk4", 16 * scenario.timing.physics_substeps)

    def with_physics(integrator: str, substeps: int) -> Scenario:
        return scenario.replace(timing=dict(integrator=integrator, physics_substeps=substeps))

    ref = {(c, s): _peaks(with_physics(*ref_setting), design, c, s) for c in names for s in seeds}
    if progress is not None:
        progress(ref_setting)
    errors: dict[tuple[str, int], dict[str, float]] = {}
    for cand in candidates:
        sc = with_physics(*cand)
        per = {}
        for c in names:
            worst = np.nan  # stays NaN where every run diverged, as the reference's did
            for s in seeds:
                peak, t_div = _peaks(sc, design, c, s)
                ref_peak, ref_div = ref[(c, s)]
                if (t_div is None) != (ref_div is None):
                    worst = np.inf
                elif t_div is None:
                    d = float(np.max(np.abs(peak - ref_peak) / np.abs(ref_peak)))
                    worst = d if np.isnan(worst) else max(worst, d)
            per[c] = worst
        errors[cand] = per
        if progress is not None:
            progress(cand)
    return Convergence(scenario.name, ref_setting, errors)


def format_convergence(result: Convergence, current: tuple[str, int]) -> str:
    """Markdown table of the candidates' differences, with the cheapest converged one and the shipped one."""
    names = list(next(iter(result.errors.values())))
    lines = [
        f"{result.scenario}: worst relative difference of the peak |e| from RK4 x {result.reference[1]} "
        f"(the reference), over the seeds",
        "",
    ]
    best, rows = result.cheapest(), []
    for cand, per in result.errors.items():
        mark = []
        if cand == best:
            mark.append(f"cheapest within {TOLERANCE:g}")
        if cand == current:
            mark.append("shipped")
        cells = (
            "diverges alike" if np.isnan(v) else "diverges differently" if np.isinf(v) else f"{v:.2g}"
            for v in per.values()
        )
        rows.append((f"{cand[0]} x {cand[1]}", str(result.cost(cand)), *cells, ", ".join(mark)))
    table = Table(("integrator, substeps", "evaluations per period", *names, ""), tuple(rows))
    return "\n".join([*lines, table.markdown()])


@dataclass(frozen=True)
class ConvergeOptions:
    """What ``converge``'s options mean (``python -m nlhinf converge --help``).

    Parameters
    ----------
    seeds : int
        The plants of seeds 0..N-1 each setting runs on.
    """

    seeds: int = 2


def run_converge(
    scenario: Scenario, options: ConvergeOptions = ConvergeOptions(), *, note: Callable[[str], object] | None = None
) -> Convergence:
    """Design ``scenario`` (without its refuse/warn policy) and compare every candidate physics setting with the
    16x finer RK4 reference on the plants of ``options.seeds`` seeds (:func:`converge`).

    Parameters
    ----------
    scenario : Scenario
        The scenario whose integrator and substeps are in question.
    options : ConvergeOptions
        The seed count.
    note : callable, optional
        Receives, before any run, what the comparison will cost (:func:`plan`: runs, control periods, MuJoCo
        force evaluations), then a line as each setting's runs are done (the reference first).

    Returns
    -------
    Convergence
        Per candidate, the worst relative peak-error difference from the reference (its
        :meth:`~Convergence.cheapest` converged setting, or None).
    """
    from ..design.checked import prepare

    design, _ = prepare(scenario, policy=False)
    seeds = tuple(range(options.seeds))
    say = note or (lambda line: None)
    runs, periods, evals = plan(scenario, design, seeds=seeds)
    say(
        f"converge {scenario.name}: {runs} runs of {scenario.timing.steps} control periods ({periods:.3g} in all), "
        f"{evals:.3g} MuJoCo force evaluations, the RK4 x {16 * scenario.timing.physics_substeps} reference "
        "first; Ctrl-C stops it"
    )
    done = iter(range(1, len(CANDIDATES) + 2))
    total = len(CANDIDATES) + 1
    return converge(
        scenario, design, seeds=seeds, progress=lambda s: say(f"  {next(done)}/{total}: {s[0]} x {s[1]} done")
    )
