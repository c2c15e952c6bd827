"""Where the shipped data lives: the robot models, the scenarios and the paper's claims.

The project keeps them in top-level folders (``mjcf/``, ``benchmarks/scenarios/``,
``benchmarks/claims/``); the wheel maps those folders into the package
(``nlhinf/_mjcf``, ``nlhinf/_scenarios``, ``nlhinf/_claims``, see
``pyproject.toml``), so an installed package finds its data beside its code
and a source checkout (or an editable install) finds it in the folders. The
checkout's committed measurements (``benchmarks/data/``, :data:`BENCH_DATA_DIR`)
are development data and stay out of the wheel.
"""

from __future__ import annotations

import hashlib
import os
from functools import cache
from pathlib import Path

__all__ = [
    "BENCH_DATA_DIR",
    "CLAIMS_DIR",
    "MJCF_DIR",
    "SCENARIO_DIR",
    "code_version",
    "library_versions",
    "machine",
    "toml_file",
]

#: The package folder (this module sits in its ``model/`` layer).
_HERE = Path(__file__).resolve().parent.parent


def _folder(installed: str, *source: str) -> Path:
    inside = _HERE / installed
    return inside if inside.is_dir() else _HERE.parent.joinpath(*source)


def toml_file(name: str | Path, folder: Path) -> tuple[Path, bool]:
    """The file a name stands for, and whether the name was a path.

    A name ending in ``.toml`` or holding a ``/`` is a path; any other name is
    ``folder/NAME.toml`` (a shipped robot card or scenario). The file may not exist.
    """
    text = str(name)
    if text.endswith(".toml") or "/" in text:
        return Path(text), True
    return folder / f"{text}.toml", False


#: Robot models (``NAME.xml``) and their cards (``NAME.toml``).
MJCF_DIR = _folder("_mjcf", "mjcf")
#: Shipped scenarios, addressed by file stem.
SCENARIO_DIR = _folder("_scenarios", "benchmarks", "scenarios")
#: The paper's claims that the report's verdict table tests.
CLAIMS_DIR = _folder("_claims", "benchmarks", "claims")
#: The committed measurements of a source checkout (``benchmarks/data/``: the CI baseline, the last bench's
#: verdict data and results extract, the speed measurements, the studies): development data, not in the wheel.
BENCH_DATA_DIR = SCENARIO_DIR.parent / "data"


#: What a run's numbers and recording depend on, by a rule of folders: the layers a run imports (the model, the
#: laws and their design, the loop, the sweep that batches and files it) and the leaves they import. The
#: layers above (analysis/, app/: the report, the command line, the importer, the docs) cannot change a run:
#: tests/test_layers.py holds that nothing below imports them, and the scenario parser's output is covered by
#: the scenario's own content hash. A module added to a run folder is hashed without an edit here.
RUN_FOLDERS, RUN_LEAVES = ("model", "control", "design", "loop", "sweep"), ("errors.py", "atomic.py", "codec.py")
#: The tools inside the run folders that only read or time runs (converge, the Dask executor, the speed
#: table): their edits keep the journal and the design cache valid.
RUN_FOLDER_TOOLS = frozenset({"sweep/converge.py", "sweep/executor.py", "sweep/speed.py"})


def run_sources() -> list[Path]:
    """The package files :func:`code_version` hashes (the rule above), sorted."""
    files = [_HERE / leaf for leaf in RUN_LEAVES]
    for folder in RUN_FOLDERS:
        files += (p for p in (_HERE / folder).glob("*.py") if p.name != "__init__.py")
    return sorted(p for p in files if p.relative_to(_HERE).as_posix() not in RUN_FOLDER_TOOLS)


def library_versions() -> dict[str, str]:
    """The versions of MuJoCo, NumPy, SciPy and Numba, whose solvers, integrators and compiled laws give a
    run's numbers.

    The same seeds give the same numbers bit for bit under the same four versions; ``summary.json`` and
    ``benchmarks/data/results.json`` carry them, and ``docs`` and ``baseline --check`` say when they differ.
    Numba's entry names the laws' path (``NLHINF_KERNELS``, :data:`nlhinf.control.controllers.KERNELS`): the
    numpy path agrees with the compiled one to 1e-12, not to the bit, so a run of either is kept apart.
    """
    import importlib.metadata

    import mujoco
    import numpy
    import scipy

    versions = {"mujoco": mujoco.__version__, "numpy": numpy.__version__, "scipy": scipy.__version__}
    if os.environ.get("NLHINF_KERNELS", "numba") == "numba":
        versions["numba"] = importlib.metadata.version("numba")
    else:
        versions["numba"] = "not used (NLHINF_KERNELS=numpy)"
    return versions


def machine() -> dict[str, str | int | None]:
    """The interpreter and the machine a bench ran on: Python's version, the CPU's model name
    (``/proc/cpuinfo``, else :func:`platform.processor`) and the cores :func:`os.cpu_count` sees.

    ``summary.json`` and ``benchmarks/data/results.json`` carry them beside :func:`library_versions`, for the
    docs' machine line; unlike the versions they change no run's numbers (:func:`code_version` leaves them out).
    """
    import os
    import platform

    cpu = ""
    try:
        lines = Path("/proc/cpuinfo").read_text().splitlines()
        cpu = next((line.split(":", 1)[1].strip() for line in lines if line.startswith("model name")), "")
    except OSError:
        pass
    cpu = cpu or platform.processor() or platform.machine()
    return {"python": platform.python_version(), "cpu": cpu, "cores": os.cpu_count()}


@cache
def code_version() -> str:
    """Content hash of the source a run depends on and of the versions of MuJoCo, NumPy and SciPy (whose
    solvers and integrators give the numbers): runs of other code are not reused.

    A plugin's source is not here but in its runs' code key (:func:`~nlhinf.control.registry.source_digest`).
    """
    h = hashlib.sha256(" ".join(f"{k} {v}" for k, v in library_versions().items()).encode())
    for path in run_sources():
        h.update(path.relative_to(_HERE).as_posix().encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]
