"""nlhinf.app.scenario_files: every range the parser holds a field to, exactly at its edge and one step beyond.

Each rule the file's reader applies (a number's positive, non-negative and [lo, hi] checks, an integer's
minimum and maximum, a name's length, the velocity filter's need of the difference) that no other test
pins at its edge: the edge itself is taken and read as written, one float or one integer past it is
refused with its exact one-line message (a refused number written out where ``:g`` would round it onto
the bound). The edges validate holds a built scenario to are tests/app/test_scenarios.py's.
"""

import math

import pytest

from nlhinf.app.scenario_files import load_scenario
from nlhinf.errors import ScenarioError
from nlhinf.model.data import SCENARIO_DIR

from .test_cli import GOOD

RM10 = (SCENARIO_DIR / "rm10.toml").read_text()
TINY = math.nextafter(0.0, 1.0)
UP = lambda x: math.nextafter(x, math.inf)  # noqa: E731
U = "[uncertainty]"  # a table is put before it
F = "fraction = 0.2"
BOUNDS = "[robust.bounds]\nQ_max = 1.0\nalpha = 0.5\nM_bar = 1.0\ngamma_v = 1.0\ngamma_g = 1.0\n"


def _ints(where, key, lo, hi, attr):
    """An integer field's four edges, (the line, the outcome) each: lo and hi taken, one below lo and one above
    hi refused."""
    return [
        (f"{key} = {lo}", (attr, lo)), (f"{key} = {hi}", (attr, hi)),
        (f"{key} = {lo - 1}", f"{where}.{key} must be an integer >= {lo}, not {lo - 1}"),
        (f"{key} = {hi + 1}", f"{where}.{key} must be at most {hi}, not {hi + 1}"),
    ]  # fmt: skip


# (file, text replaced, its replacement, the refusal or (where the value is read, the value))
CASES = [
    ("GOOD", "control_rate = 1000.0", "control_rate = 0.0", "scenario.control_rate must be positive, not 0"),
    ("GOOD", "control_rate = 1000.0", "control_rate = 1e7", ("timing.control_rate", 1e7)),  # 2e6 periods: a run
    ("GOOD", "control_rate = 1000.0", f"control_rate = {UP(1e7)!r}",
     "scenario.control_rate must be at most 1e+07, not 10000000.000000002"),
    ("GOOD", "duration = 0.2", "duration = 0.0", "scenario.duration must be positive, not 0"),
    *[("GOOD", "physics_substeps = 2", new, out) for new, out in
      _ints("scenario", "physics_substeps", 1, 1000, "timing.physics_substeps")],
    ("GOOD", "start = 0.1", f"start = {-TINY!r}", "disturbances[0].start must not be negative, not -4.94066e-324"),
    ("RM10", "mass = 10.0", "mass = 0.0", ("payload.mass", 0.0)),
    ("RM10", "mass = 10.0", f"mass = {-TINY!r}", "payload.mass must not be negative, not -4.94066e-324"),
    ("RM10", "mass = 10.0", "mass = 1e4", ("payload.mass", 1e4)),
    ("RM10", "mass = 10.0", f"mass = {UP(1e4)!r}", "payload.mass must be at most 10000, not 10000.000000000002"),
    ("RM10", "time = 5.0", "time = 0.0", ("payload.time", 0.0)),
    ("RM10", "time = 5.0", f"time = {-TINY!r}", "payload.time must not be negative, not -4.94066e-324"),
    ("RM10", "size = 0.1 ", "size = 0.0 ", "payload.size must be positive, not 0"),
    ("RM10", "size = 0.1 ", f"size = {TINY!r} ", ("payload.size", TINY)),
    ("RM10", "size = 0.1 ", "size = 10.0 ", ("payload.size", 10.0)),
    ("RM10", "size = 0.1 ", f"size = {UP(10.0)!r} ", "payload.size must be at most 10, not 10.000000000000002"),
    ("GOOD", "R = 0.008281", "R = 0.008281\ngamma = 0.0", "weights.gamma must be positive, not 0"),
    ("GOOD", "R = 0.008281", "R = 0.008281\ngamma = 1e12", ("weights.gamma", 1e12)),
    ("GOOD", "R = 0.008281", f"R = 0.008281\ngamma = {UP(1e12)!r}",
     "weights.gamma must be at most 1e+12, not 1000000000000.0001"),
    ("GOOD", U, BOUNDS + "gamma_d = 0.0\n" + U, ("robust.bounds.gamma_d", 0.0)),
    ("GOOD", U, BOUNDS + f"gamma_d = {-TINY!r}\n" + U, "robust.bounds.gamma_d must not be negative, not -4.94066e-324"),
    ("GOOD", F, "fraction = 0.0", ("uncertainty.fraction", 0.0)),
    ("GOOD", F, f"fraction = {-TINY!r}", "uncertainty.fraction must be within [0, 0.5], not -4.94066e-324"),
    ("GOOD", F, "fraction = 0.5", ("uncertainty.fraction", 0.5)),
    ("GOOD", F, f"fraction = {UP(0.5)!r}", "uncertainty.fraction must be within [0, 0.5], not 0.5000000000000001"),
    *[("GOOD", F, f"{F}\n{new}", out) for key, lo, hi in
      (("bound_configurations", 2, 10_000), ("bound_vertices", 1, 65_536), ("bound_directions", 2, 10_000))
      for new, out in _ints("uncertainty", key, lo, hi, f"uncertainty.{key}")],
    *[("GOOD", U, f"[limits]\n{key} = 0.0\n{U}", f"limits.{key} must be positive, not 0") for key in
      ("max_error", "max_torque")],
    *[("GOOD", U, f"[limits]\n{key} = {TINY!r}\n{U}", (f"limits.{key}", TINY)) for key in ("max_error", "max_torque")],
    *[("GOOD", U, f"[{table}]\n{new}\n{U}", out) for table, hi in (("bench", 100_000), ("robustness", 10_000))
      for new, out in _ints(table, "seeds", 1, hi, f"{table}.seeds")],
    ("GOOD", U, f"[bench]\ncontrollers = []\n{U}", "bench.controllers must be a non-empty list of controller names"),
    ("GOOD", U, f'[bench]\ncontrollers = ["pid"]\n{U}', ("bench.controllers", ("pid",))),
    ("GOOD", U, f"[realism]\nvelocity_cutoff = 0.0\n{U}", ("realism.velocity_cutoff", 0.0)),
    ("GOOD", U, f"[realism]\nvelocity_cutoff = {TINY!r}\n{U}",
     'realism.velocity_cutoff filters the difference: set realism.velocity = "difference"'),
    ("GOOD", "robot =", f'name = "{"a" * 100}"\nrobot =', ("name", "a" * 100)),
    ("GOOD", "robot =", f'name = "{"a" * 101}"\nrobot =',
     f"scenario name '{'a' * 101}' must be 1-100 letters, digits, '_' or '-' (it names folders)"),
    ("GOOD", "robot =", 'name = ""\nrobot =',
     "scenario name '' must be 1-100 letters, digits, '_' or '-' (it names folders)"),
]  # fmt: skip


def _get(scenario, where):
    value = scenario
    for part in where.split("."):
        value = value[part] if isinstance(value, dict) else getattr(value, part)
    return value


@pytest.mark.parametrize(
    ("base", "old", "new", "outcome"), CASES, ids=[c[2].replace(U, "").replace("\n", " ")[-40:] for c in CASES]
)
def test_a_parser_rule_at_its_edge_and_one_step_beyond(tmp_path, base, old, new, outcome):
    text = {"GOOD": GOOD, "RM10": RM10}[base]
    assert text.count(old) == 1, old
    path = tmp_path / "s.toml"
    path.write_text(text.replace(old, new))
    if isinstance(outcome, str):
        with pytest.raises(ScenarioError) as info:
            load_scenario(path)
        assert str(info.value) == outcome
        return
    where, value = outcome
    got = _get(load_scenario(path), where)
    assert type(got) is type(value) and got == value  # read as written, to the last bit
