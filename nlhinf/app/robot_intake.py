"""``import-robot`` as a library call: the import, its physics findings and, on request, the bench scenario.

:func:`intake` is what the command does between parsing and printing
(:func:`nlhinf.app.robot_import.import_robot` for the three files, ``check``'s
findings on the starter scenario, :func:`nlhinf.app.bench_scenario.write_bench_scenario`
for ``--bench``); the command prints :class:`Intake`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ..design.sanity import sanity_findings
from ..errors import ModelError
from .bench_scenario import write_bench_scenario
from .robot_import import ImportResult, import_robot, parse_lock, parse_torque_limits
from .scenario_files import load_scenario

__all__ = ["Intake", "IntakeOptions", "intake"]


@dataclass(frozen=True)
class IntakeOptions:
    """What ``import-robot``'s options mean (``python -m nlhinf import-robot --help``): the source and name,
    the folder, the chain's tip, locked joints (``JOINT=ANGLE`` texts), the design rule, torque limits (one
    text of numbers), a Menagerie checkout, the base scenario, overwriting, and the bench scenario with its
    payload (kg)."""

    source: str | None
    name: str | None
    out: Path = Path(".")
    tip: str | None = None
    locks: tuple[str, ...] = ()
    rule: bool = True
    torque_limits: str | None = None
    menagerie: str | None = None
    base: str | None = None
    overwrite: bool = False
    bench: bool = False
    payload: float | None = None


@dataclass(frozen=True)
class Intake:
    """What :func:`intake` wrote and found: the import, ``check``'s findings on its scenario, and the bench
    scenario's path (None without ``bench``)."""

    result: ImportResult
    findings: list[str] = field(default_factory=list)
    bench_scenario: Path | None = None

    @property
    def next_scenario(self) -> Path:
        """The scenario to compare next: the bench scenario where one was written, else the starter."""
        return self.bench_scenario or self.result.scenario


def intake(options: IntakeOptions) -> Intake:
    """Import ``options.source`` as ``options.name`` (module docstring).

    Raises
    ------
    ModelError
        For a source, name, lock or limit refused (before anything is written), as
        :func:`~nlhinf.app.robot_import.import_robot` refuses them.
    """
    if options.source is None or options.name is None:
        raise ModelError("import-robot needs a SOURCE and --name NAME (or --list to see the sources)")
    locks = dict(parse_lock(text) for text in options.locks)
    limits = parse_torque_limits(options.torque_limits) if options.torque_limits is not None else None
    result = import_robot(
        options.source, options.name, Path(options.out), tip=options.tip, locks=locks, rule=options.rule,
        torque_limits=limits, menagerie=options.menagerie, base=options.base, overwrite=options.overwrite,
    )  # fmt: skip
    findings = [f.message for f in sanity_findings(load_scenario(result.scenario))]
    bench = None
    if options.bench:
        name = f"arm_{options.name}"
        bench = write_bench_scenario(
            result.scenario, result.scenario.with_name(f"{name}.toml"), name, options.payload, result.velocity_limits
        )
    return Intake(result, findings, bench)
