"""The compiled kernels built once per install: ``python -m nlhinf.app.warm`` (what ``make venv`` runs last).

:mod:`nlhinf.control.kernels` compiles each kernel on its first call and caches it beside the sources
(``@njit(cache=True)``), which costs about 25 CPU-s in every process that calls one first: each worker of a
sweep, each of the test suite's processes. Warming runs a few periods of every built-in law, as a batch of two
and of one, on the 2-link (no constraint, ``mujoco.rollout``) and on the RM-10 (geared, friction, six joints),
so the cache holds every kernel with the argument types the loop passes; a process that finds it there loads
it in well under a second. Numba itself recompiles a kernel whose source changed.
"""

from __future__ import annotations

import sys
import time

from ..control.controllers import BUILTIN, KERNELS
from ..control.design import Design
from ..design.checked import make_design
from ..loop.batch import simulate_batch
from ..model.scenario import Scenario
from .scenario_files import load_scenario

__all__ = ["WARM_PERIODS", "WARM_SCENARIOS", "short", "warm", "warm_scenario"]

#: The scenarios warmed: every law's kernels at two and at six joints, with and without constraints.
WARM_SCENARIOS = ("two_link", "rm10")

#: Control periods each warming run lasts: enough for every branch of a period (the first, the held, the rest).
WARM_PERIODS = 5


def warm(scenarios: tuple[str, ...] = WARM_SCENARIOS) -> float:
    """Run :data:`WARM_PERIODS` periods of each built-in law on each of ``scenarios``, as a batch of two
    seeds and a batch of one; returns the seconds it took (numba's compile, the first time; nothing when
    ``NLHINF_KERNELS=numpy``)."""
    t0 = time.perf_counter()
    if KERNELS != "numba":
        return 0.0
    for name in scenarios:
        sc = short(load_scenario(name))
        warm_scenario(sc, make_design(sc))
    return time.perf_counter() - t0


def short(sc: Scenario) -> Scenario:
    """``sc`` for :data:`WARM_PERIODS` periods, its bounds over a small box (the kernels' argument types do not
    depend on the bounds' values, and the RM-10's full box takes seconds)."""
    return sc.replace(
        timing=dict(duration=WARM_PERIODS * sc.timing.period),
        uncertainty=dict(bound_configurations=3, bound_vertices=4),
    )


def warm_scenario(sc: Scenario, design: Design) -> None:
    """Every built-in law on ``sc`` as a batch of two seeds and as a batch of one (the two step paths)."""
    for runs in ([(c, s) for c in BUILTIN for s in (0, 1)], [(c, 0) for c in BUILTIN]):
        simulate_batch(scenario=sc, runs=runs, design=design)


def main() -> int:
    seconds = warm()
    print(f"compiled kernels: cached beside nlhinf/control/kernels.py ({seconds:.1f} s)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
