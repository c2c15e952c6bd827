"""One run: :func:`simulate`, the lockstep loop of :mod:`nlhinf.loop.batch` with a batch of one.

:func:`simulate` is a pure function of (scenario, controller, seed, design)
returning a :class:`~nlhinf.loop.parts.Tape`, a run's numbers being the
sweeps' to the bit. What the loop is made of for every run (the sensing and
actuation realism, the plant's actuation, the events, the reasons a run ends,
the tape) is in :mod:`nlhinf.loop.parts`; its names are importable from here as
before.
"""

from __future__ import annotations

from ..control.design import Design
from ..model.plant import Plant
from ..model.scenario import Scenario
from . import batch
from .parts import BAD_WARNINGS as BAD_WARNINGS
from .parts import Actuation as Actuation
from .parts import Sensing as Sensing
from .parts import Tape
from .parts import error_reason as error_reason
from .parts import scheduled_events as scheduled_events
from .parts import state_joint as state_joint
from .parts import torque_joint as torque_joint
from .parts import torque_reason as torque_reason
from .parts import warning_joint as warning_joint

# Imported ``X as X``: the loop's parts that this module held before they moved to nlhinf.loop.parts,
# importable from here as they were (re-exported, outside ``__all__``, which names what is defined here).
__all__ = ["simulate"]


def simulate(*, scenario: Scenario, controller: str, seed: int, design: Design, plant: Plant | None = None) -> Tape:
    """Run one controller on the perturbed plant of ``(scenario, seed)``: the lockstep loop with a batch of one
    (:func:`nlhinf.loop.batch.simulate_batch`), so a run's numbers are the sweeps' to the bit.

    Parameters
    ----------
    scenario : Scenario
    controller : str
        A key of :data:`nlhinf.control.registry.CONTROLLERS`.
    seed : int
        Seed of the plant's parameter draw.
    design : Design
        Controller design for this scenario (:func:`nlhinf.design.checked.make_design`).
    plant : Plant, optional
        A plant already built for this scenario and seed (it is reset to home);
        by default it is built here.

    Returns
    -------
    Tape
    """
    plants = None if plant is None else [plant]
    # read off the module at the call, as the lazy import this replaces did (a test may patch it there)
    return batch.simulate_batch(scenario=scenario, runs=[(controller, seed)], design=design, plants=plants)[0]
