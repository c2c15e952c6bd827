"""Where the shipped data lives: the robot models, the scenarios and the paper's claims.

The project keeps them in top-level folders (``mjcf/``, ``benchmarks/scenarios/``,
``benchmarks/claims/``); the wheel maps those folders into the package
(``nlhinf/_mjcf``, ``nlhinf/_scenarios``, ``nlhinf/_claims``, see
``pyproject.toml``), so an installed package finds its data beside its code
and a source checkout (or an editable install) finds it in the folders.
"""

from __future__ import annotations

import hashlib
from functools import cache
from pathlib import Path

__all__ = ["CLAIMS_DIR", "MJCF_DIR", "SCENARIO_DIR", "code_version"]

_HERE = Path(__file__).resolve().parent


def _folder(installed: str, *source: str) -> Path:
    inside = _HERE / installed
    return inside if inside.is_dir() else _HERE.parent.joinpath(*source)


#: Robot models (``NAME.xml``) and their cards (``NAME.toml``).
MJCF_DIR = _folder("_mjcf", "mjcf")
#: Shipped scenarios, addressed by file stem.
SCENARIO_DIR = _folder("_scenarios", "benchmarks", "scenarios")
#: The paper's claims that the report's verdict table tests.
CLAIMS_DIR = _folder("_claims", "benchmarks", "claims")


@cache
def code_version() -> str:
    """Content hash of the package's source (and MuJoCo's version): runs made by other code are not reused."""
    import mujoco

    h = hashlib.sha256(mujoco.__version__.encode())
    for path in sorted(_HERE.glob("*.py")):
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]
