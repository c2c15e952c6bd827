"""CI regression on the paired peak-error ratios between controllers.

A fast subset of the benchmark (:data:`SUBSET`: both robots, every
controller, a few seeds) is summarised by the median of each paired
peak-error ratio per scenario and joint, and by each controller's diverged
count. ``make baseline`` writes that summary to ``benchmarks/data/baseline.json``;
``tests/app/test_regression.py`` recomputes it and fails, with one readable line
per difference, when a ratio moves beyond its tolerance or a controller
diverges that did not before.

The runs are deterministic, so on the machine that wrote the baseline the
ratios agree to the last bit; the tolerance (:data:`TOLERANCE`, relative)
only absorbs floating-point differences between machines and libraries. It is
far below what a broken controller changes: the tests drop the NL PID's
integral term and flip the sign of the RNL PID's Delta v, and both are caught.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..analysis.compare import RATIOS, from_sweep
from ..analysis.statistics import finite_median
from ..atomic import atomic_write_text
from ..codec import strict_json
from ..control.registry import CONTROLLERS
from ..errors import BaselineError
from ..model.data import BENCH_DATA_DIR, library_versions
from ..sweep.bench import Sweep, run_sweep
from .scenario_files import load_scenario

__all__ = [
    "BASELINE",
    "SUBSET",
    "TOLERANCE",
    "BaselineCheck",
    "check_baseline",
    "compare_to_baseline",
    "run_subset",
    "summarise",
    "versions_note",
    "write_baseline",
]

# The baseline is development data: it lives in the source tree and is not shipped in the wheel.
BASELINE = BENCH_DATA_DIR / "baseline.json"
#: scenario -> seeds of the CI subset
SUBSET = {"two_link": (0, 1, 2, 3), "rm10_rule": (0, 1)}
#: Allowed relative change of a median ratio.
TOLERANCE = 0.03


def run_subset(*, workers: int = 0, controllers: tuple[str, ...] | None = None) -> Sweep:
    """Run the CI subset (no recordings). Raises KeyboardInterrupt if a Ctrl-C (or SIGTERM) cut it: a baseline
    or a check of part of the subset would read as one of all of it."""
    scenarios = [load_scenario(name) for name in SUBSET]
    return run_sweep(scenarios, lambda sc: SUBSET[sc.name], workers=workers, controllers=controllers).complete()


def summarise(sweep: Sweep) -> dict:
    """Median paired peak-error ratios and diverged counts of a sweep, as JSON-ready data."""
    out: dict = {"tolerance": TOLERANCE, "versions": library_versions(), "scenarios": {}}
    for name in sweep.scenarios:
        comp = from_sweep(sweep, name)
        ratios = {}
        for num, den in RATIOS:
            r = comp.ratio(num, den)
            ratios[f"{num}/{den}"] = {
                joint: (None if np.isnan(m := finite_median(col)) else m)
                for joint, col in zip(comp.scenario.robot.joints, r.T)
            }
        out["scenarios"][name] = {
            "seeds": list(comp.seeds),
            "ratios": ratios,
            "diverged": {c: comp.diverged(c) for c in CONTROLLERS if c not in comp.undesignable},
        }
    return out


def load_baseline(path: str | os.PathLike = BASELINE) -> dict:
    """Read and validate a baseline file."""
    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise BaselineError(f"baseline {path} not found (make baseline writes it)") from None
    except (OSError, json.JSONDecodeError) as exc:
        raise BaselineError(f"baseline {path} is not valid JSON: {exc}") from None
    try:
        float(data["tolerance"])
        for sc in data["scenarios"].values():
            for joints in sc["ratios"].values():
                for v in joints.values():
                    if v is not None:
                        float(v)
            {c: int(n) for c, n in sc["diverged"].items()}
    except (KeyError, TypeError, ValueError, AttributeError):
        raise BaselineError(f"baseline {path} does not have the structure make baseline writes") from None
    return data


def compare_to_baseline(current: dict, baseline: dict) -> list[str]:
    """One line per regression: ratios beyond tolerance, new divergences, missing entries."""
    tol = float(baseline["tolerance"])
    problems = []
    for name, base in baseline["scenarios"].items():
        cur = current["scenarios"].get(name)
        if cur is None:
            problems.append(f"{name}: scenario missing from the current run")
            continue
        for ratio, joints in base["ratios"].items():
            for joint, b in joints.items():
                c = cur["ratios"].get(ratio, {}).get(joint)
                if b is None and c is None:
                    continue
                if b is None or c is None or not math.isfinite(c) or abs(c - b) > tol * abs(b):
                    problems.append(
                        f"{name} {joint} {ratio}: {c if c is None else round(c, 4)} vs baseline "
                        f"{b if b is None else round(b, 4)} (tolerance {tol:.0%})"
                    )
        for controller, n in base["diverged"].items():
            c = cur["diverged"].get(controller)
            if c is None or c > n:
                problems.append(f"{name} {controller}: diverged in {c} runs, baseline {n}")
    return problems


def versions_note(current: dict, baseline: dict) -> str | None:
    """A line saying that the baseline ran under other MuJoCo, NumPy or SciPy versions than ``current`` (or
    does not record them), and the tolerance its ratios are compared within; None under the same versions.

    Under the same three versions the runs give the baseline's ratios to the last bit; another release moves
    a peak by about 1e-11 relative (MuJoCo 4.1.0 to 4.2.0: 1.8e-11), far inside the baseline's tolerance.
    """
    a, b = baseline.get("versions"), current.get("versions")
    if a == b:
        return None

    def said(v: dict | None) -> str:
        return "versions it does not record" if v is None else ", ".join(f"{k} {x}" for k, x in v.items())

    return (
        f"note: the baseline ran under {said(a)}, this run under {said(b)}: the ratios are not equal to the last"
        f" bit across versions and are compared within the baseline's tolerance of {float(baseline['tolerance']):.0%}"
        " relative"
    )


@dataclass(frozen=True)
class BaselineCheck:
    """What ``baseline --check`` found: the libraries' note (None when they are the baseline's) and one line
    per regression."""

    note: str | None
    problems: list[str]


def check_baseline(path: str | os.PathLike, workers: int = 0) -> BaselineCheck:
    """Run the CI subset and hold it against the baseline at ``path`` (``python -m nlhinf baseline --check``).

    Raises
    ------
    BaselineError
        If ``path`` is not a baseline.
    KeyboardInterrupt
        If a Ctrl-C (or SIGTERM) cut the subset.
    """
    baseline = load_baseline(path)
    current = summarise(run_subset(workers=workers))
    return BaselineCheck(versions_note(current, baseline), compare_to_baseline(current, baseline))


def write_baseline(path: str | os.PathLike, workers: int = 0) -> Path:
    """Run the CI subset and write its summary to ``path`` (``python -m nlhinf baseline``), atomically; the
    path is checked before the runs, so that an unwritable one costs nothing.

    Raises
    ------
    BaselineError
        If ``path`` is a folder, or its folder is missing or not writable.
    KeyboardInterrupt
        If a Ctrl-C (or SIGTERM) cut the subset: nothing is written.
    """
    path = Path(path)
    if path.is_dir():
        raise BaselineError(f"baseline path {path} is a directory")
    if not path.parent.is_dir() or not os.access(path.parent, os.W_OK):
        raise BaselineError(f"cannot write the baseline to {path}: its folder is missing or not writable")
    data = summarise(run_subset(workers=workers))
    atomic_write_text(path, json.dumps(strict_json(data), indent=1, allow_nan=False) + "\n")
    return path
