"""nlhinf.app.scenario_files: every field a scenario file may leave out reads as its documented default.

One row per field of every group a file fills (:class:`nlhinf.model.scenario.Scenario` and its tables, the
payload and the weights): the default a file that leaves the field out gets, or, for a required field, the
exact one-line refusal. The values are those the docs state (docs/scenarios.md: ``limits.max_torque`` is the
card's runaway torque, 10^4 N m on the 2-link; docs/robustness.md: every realism knob off, an encoder on the
motor side rounding to the nearest count, a ``[robustness]`` table of 8 seeds; docs/runner.md: a sweep of
32 seeds where ``[bench]`` names none), written here as literals, not read back from the dataclasses. A
field added to a group without a row fails the coverage test; a file writing every default explicitly is
the file that leaves them out (same content hash, same tables).
"""

import dataclasses
import math
import operator

import numpy as np
import pytest

from nlhinf.app.pipeline import DEFAULT_SEEDS
from nlhinf.app.scenario_files import load_scenario
from nlhinf.errors import ScenarioError
from nlhinf.model import scenario as sc_module
from nlhinf.model.plant import Payload, draw_factors
from nlhinf.model.weights import Weights

from .test_cli import GOOD

#: A 2-link file with its required fields only (one disturbance, to read its fields' rows): test_cli's GOOD less
#: the two fields it writes that have defaults.
MINIMAL = (
    GOOD.lstrip("\n").replace("physics_substeps = 2\n", "").replace('bound_parameters = ["m1", "m2", "I1", "I2"]\n', "")
)
#: An RM-10 file whose payload names only its mass and time (the 2-link card has no payload carrier).
PAYLOAD = (
    MINIMAL.replace('"two_link"', '"rm10"')
    .replace("[0.0, 0.0]", "[0.0, -0.7853981633974483, -0.7853981633974483, 0.0, 0.0, 0.0]")
    .replace("[0.5, 0.5]", "[0.1, -0.7, -0.7, 0.1, 0.1, 0.1]")
    + "[payload]\nmass = 10.0\ntime = 0.1\n"
)
DISTURBANCE = '[[disturbances]]\nkind = "step_torque"\njoint = "elbow"\ntorque = 1.0\nstart = 0.1\n'
WEIGHTS = "[weights]\nQ1 = 0.25\nQ2 = 1.0\nQ3 = 4.0\nR = 0.008281\n"
REFERENCE = '[reference]\nkind = "quintic"\nstart = [0.0, 0.0]\ngoal = [0.5, 0.5]\nduration = 2.0\n'

_R = "required"  # the expected value's place in a row of a required field holds its refusal
# (field, file, text removed from it, where the scenario holds the field, the default or the refusal)
ROWS = [
    ("Scenario.name", MINIMAL, "", "name", "s"),  # the file's stem
    ("Scenario.description", MINIMAL, "", "description", ""),
    ("Scenario.path", MINIMAL, "", "path.name", "s.toml"),
    ("Scenario.robot", MINIMAL, 'robot = "two_link"\n', _R, "scenario lacks the field 'robot'"),
    ("Scenario.timing", MINIMAL, "", "timing", sc_module.Timing(0.2, 1000.0, 1, "rk4")),
    ("Scenario.reference", MINIMAL, REFERENCE, _R, "scenario lacks the field 'reference'"),
    ("Scenario.disturbances", MINIMAL, DISTURBANCE, "disturbances", ()),
    ("Scenario.payload", MINIMAL, "", "payload", None),
    ("Scenario.weights", MINIMAL, WEIGHTS, _R, "scenario lacks the field 'weights'"),
    ("Scenario.robust", MINIMAL, "[robust]\nepsilon = 0.074\n", _R, "scenario lacks the field 'robust'"),
    ("Scenario.uncertainty", MINIMAL, "[uncertainty]\nfraction = 0.2\n", _R, "scenario lacks the field 'uncertainty'"),
    ("Scenario.limits", MINIMAL, "", "limits", sc_module.Limits(3.0, 1e4)),
    ("Scenario.stability", MINIMAL, "", "stability", sc_module.Stability("refuse")),
    ("Scenario.nominal", MINIMAL, "", "nominal", sc_module.Nominal(True)),
    ("Scenario.controller", MINIMAL, "", "controller", sc_module.ControllerOptions(True)),
    ("Scenario.realism", MINIMAL, "", "realism.active", False),
    ("Scenario.bench", MINIMAL, "", "bench", sc_module.Bench(None, None)),
    ("Scenario.robustness", MINIMAL, "", "robustness", sc_module.RobustnessPlan((), 8)),
    ("Scenario.base", MINIMAL, "", "base", None),
    ("Scenario.base_changes", MINIMAL, "", "base_changes", ()),
    ("Timing.duration", MINIMAL, "duration = 0.2\n", _R, "scenario lacks the field 'duration'"),
    ("Timing.control_rate", MINIMAL, "control_rate = 1000.0\n", _R, "scenario lacks the field 'control_rate'"),
    ("Timing.physics_substeps", MINIMAL, "", "timing.physics_substeps", 1),
    ("Timing.integrator", MINIMAL, "", "timing.integrator", "rk4"),
    ("Disturbance.joint", MINIMAL, 'joint = "elbow"\n', _R, "disturbances[0] lacks the field 'joint'"),
    ("Disturbance.torque", MINIMAL, "torque = 1.0\n", _R, "disturbances[0] lacks the field 'torque'"),
    ("Disturbance.start", MINIMAL, "start = 0.1\n", _R, "disturbances[0] lacks the field 'start'"),
    ("Payload.body", PAYLOAD, "", "payload.body", "payload"),
    ("Payload.mass", PAYLOAD, "mass = 10.0\n", _R, "payload lacks the field 'mass'"),
    ("Payload.time", PAYLOAD, "time = 0.1\n", _R, "payload lacks the field 'time'"),
    ("Payload.offset", PAYLOAD, "", "payload.offset", (0.0, 0.0, 0.0)),
    ("Payload.size", PAYLOAD, "", "payload.size", 0.1),
    *[
        (f"Weights.{k}", MINIMAL, f"{k} = {v}\n", _R, f"weights lacks the field '{k}'")
        for k, v in (("Q1", 0.25), ("Q2", 1.0), ("Q3", 4.0), ("R", 0.008281))
    ],  # fmt: skip
    # a cross term left out is none: a zero block (Weights holds it as zeros)
    *[(f"Weights.{k}", MINIMAL, "", f"weights.{k}", np.zeros((2, 2))) for k in ("Q12", "Q13", "Q23", "S1", "S2", "S3")],
    ("Weights.gamma", MINIMAL, "", "weights.gamma", math.inf),  # no attenuation level asked
    ("Weights.n", MINIMAL, "", "weights.n", 2),  # the robot's joints
    ("Robust.epsilon", MINIMAL, "epsilon = 0.074\n", _R, "robust lacks the field 'epsilon'"),
    ("Robust.Phi", MINIMAL, "", "robust.Phi", np.eye(6)),  # 1 x I of size 3n
    ("Robust.bounds", MINIMAL, "", "robust.bounds", None),  # "computed"
    ("Robust.phi", MINIMAL, "", "robust.phi", "qd"),
    ("Robust.layer", MINIMAL, "", "robust.layer", "BtdPsi"),
    ("Uncertainty.fraction", MINIMAL, "fraction = 0.2\n", _R, "uncertainty lacks the field 'fraction'"),
    (
        "Uncertainty.parameters",
        MINIMAL,
        "",
        "uncertainty.parameters",
        ("m1", "m2", "l1", "l2", "lc1", "lc2", "I1", "I2"),
    ),  # fmt: skip
    (
        "Uncertainty.bound_parameters",
        MINIMAL,
        "",
        "uncertainty.bound_parameters",
        ("m1", "m2", "l1", "l2", "lc1", "lc2", "I1", "I2"),
    ),  # fmt: skip
    ("Uncertainty.bound_configurations", MINIMAL, "", "uncertainty.bound_configurations", 41),
    ("Uncertainty.bound_vertices", MINIMAL, "", "uncertainty.bound_vertices", 256),
    ("Uncertainty.bound_directions", MINIMAL, "", "uncertainty.bound_directions", 64),
    ("Uncertainty.fixed_factors", MINIMAL, "", "uncertainty.fixed_factors", ()),  # a robustness axis's, not a file's
    ("Uncertainty.deviation_scale", MINIMAL, "", "uncertainty.deviation_scale", 1.0),  # likewise
    ("Limits.max_error", MINIMAL, "", "limits.max_error", 3.0),
    ("Limits.max_torque", MINIMAL, "", "limits.max_torque", 1e4),  # the 2-link card's runaway_torque
    ("Stability.action", MINIMAL, "", "stability.action", "refuse"),
    ("Nominal.viscous_friction", MINIMAL, "", "nominal.viscous_friction", True),
    ("ControllerOptions.coriolis_in_integral", MINIMAL, "", "controller.coriolis_in_integral", True),
    ("Bench.seeds", MINIMAL, "", "bench.seeds", None),  # the sweep's DEFAULT_SEEDS (32)
    ("Bench.controllers", MINIMAL, "", "bench.controllers", None),  # every controller
    ("RobustnessPlan.axes", MINIMAL, "", "robustness.axes", ()),
    ("RobustnessPlan.seeds", MINIMAL, "", "robustness.seeds", 8),
    *[
        (f"Realism.{k}", MINIMAL, "", f"realism.{k}", v)
        for k, v in (
            ("position_noise", 0.0),
            ("encoder_counts", 0),
            ("encoder_side", "motor"),
            ("encoder_rounding", "nearest"),
            ("velocity", "true"),
            ("velocity_cutoff", 0.0),
            ("delay", 0),
            ("torque_noise", 0.0),
            ("actuator_lag", 0.0),
            ("torque_limit_scale", 1.0),
        )
    ],  # fmt: skip
]
#: The groups a scenario file fills, each of whose fields has its row.
GROUPS = (
    sc_module.Scenario, sc_module.Timing, sc_module.Disturbance, Payload, Weights, sc_module.Robust,
    sc_module.Uncertainty, sc_module.Limits, sc_module.Stability, sc_module.Nominal, sc_module.ControllerOptions,
    sc_module.Bench, sc_module.RobustnessPlan, sc_module.Realism,
)  # fmt: skip


@pytest.fixture(scope="module")
def loaded(tmp_path_factory):
    """Load a file's text once per text (the rows share two files)."""
    cache, folder = {}, tmp_path_factory.mktemp("defaults")

    def load(text):
        if text not in cache:
            (folder / "s.toml").write_text(text)
            cache[text] = load_scenario(folder / "s.toml")
        return cache[text]

    return load


def _same(got, want) -> bool:
    """Equal in value and in type (an integer default is an int, a float one a float); arrays entry by entry."""
    if isinstance(want, np.ndarray):
        return isinstance(got, np.ndarray) and np.array_equal(got, want)
    return type(got) is type(want) and got == want


def test_every_field_of_every_group_a_file_fills_has_its_row():
    fields = {f"{g.__name__}.{f.name}" for g in GROUPS for f in dataclasses.fields(g)}
    rows = [row[0] for row in ROWS]
    assert len(rows) == len(set(rows))  # one row a field
    assert set(rows) == fields, (sorted(fields - set(rows)), sorted(set(rows) - fields))


@pytest.mark.parametrize(("field", "text", "removed", "where", "expected"), ROWS, ids=[r[0] for r in ROWS])
def test_a_file_that_leaves_a_field_out_reads_its_documented_default(loaded, field, text, removed, where, expected):
    if removed:
        assert text.count(removed) == 1, removed  # the one place the field is written
        text = text.replace(removed, "")
    if where == _R:
        with pytest.raises(ScenarioError) as info:
            loaded(text)
        assert str(info.value) == expected
        return
    got = operator.attrgetter(where)(loaded(text))
    assert _same(got, expected), (field, got)


def test_the_defaults_are_what_the_docs_and_the_dataclasses_say(loaded):
    """The shipped numbers the literals above stand for: the card's runaway torque, the sweep's seeds, the
    knobs' schema and each group's own default, so that a changed default shows in one place or the other."""
    sc = loaded(MINIMAL)
    assert sc.robot.runaway_torque == 1e4 and DEFAULT_SEEDS == 32
    assert sc.realism == sc_module.Realism() and sc_module.Realism().active is False
    for group in (sc_module.Stability, sc_module.Nominal, sc_module.ControllerOptions, sc_module.Bench,
                  sc_module.RobustnessPlan):  # fmt: skip
        name = {"ControllerOptions": "controller", "RobustnessPlan": "robustness"}.get(group.__name__)
        assert getattr(sc, name or group.__name__.lower()) == group()
    t = sc_module.Timing(0.2, 1000.0)
    assert (t.physics_substeps, t.integrator) == (sc.timing.physics_substeps, sc.timing.integrator)
    u = sc_module.Uncertainty(0.2, (), ())
    assert (u.bound_configurations, u.bound_vertices, u.bound_directions) == (41, 256, 64)
    assert (sc_module.Robust(1.0, np.eye(6)).phi, sc_module.Robust(1.0, np.eye(6)).layer) == ("qd", "BtdPsi")


def test_the_defaults_feed_the_runs_size_its_limits_and_its_plants(loaded):
    """What the defaults decide: 0.2 s at 1 kHz with one physics step a period is 200 periods of 1 ms each
    integrated in one 1 ms RK4 step; the run ends past the card's runaway torque; every parameter of the card
    is drawn, by the seed's own uniform draw within +-20 % (no fixed factor, a scale of 1), and the bounds
    cover the same eight."""
    sc = loaded(MINIMAL)
    assert sc.timing.steps == 200 and sc.timing.period == 1e-3 and sc.timing.physics_timestep == 1e-3
    assert sc.timing.physics.integrator == "rk4"
    assert sc.limits.max_torque == sc.robot.runaway_torque
    names = tuple(sc.robot.parameters)
    for seed in (0, 7):
        factors = sc.factors(seed)
        assert factors == draw_factors(names, 0.2, seed)  # exactly: a scale of 1 leaves the draw alone
        assert all(abs(f - 1) <= 0.2 for f in factors.values()) and len(factors) == 8
    assert sc.factors(0)["m1"] == pytest.approx(1 + 0.4 * 0.6369616873214543 - 0.2, abs=1e-15)


EXPLICIT = (
    MINIMAL.replace("control_rate = 1000.0\n", 'control_rate = 1000.0\nphysics_substeps = 1\nintegrator = "rk4"\n')
    .replace("epsilon = 0.074\n", 'epsilon = 0.074\nPhi = 1.0\nbounds = "computed"\nphi = "qd"\nlayer = "BtdPsi"\n')
    .replace(
        "fraction = 0.2\n",
        'fraction = 0.2\nparameters = "all"\nbound_configurations = 41\nbound_vertices = 256\nbound_directions = 64\n',
    )
    + '[limits]\nmax_error = 3.0\nmax_torque = 1e4\n[stability]\naction = "refuse"\n[nominal]\nviscous_friction = '
    "true\n[controller]\ncoriolis_in_integral = true\n[robustness]\nseeds = 8\n[payload]\n"
)


def test_a_file_that_writes_every_default_is_the_file_that_leaves_them_out(loaded, tmp_path):
    """Each default written out (realism's every knob too) gives the same scenario: the same content hash (what
    a run depends on) and the same tables that the hash leaves out. (``[payload]`` stays out: the 2-link card
    has no carrier.)"""
    knobs = "".join(f"{f.name} = {f.default!r}\n".replace("'", '"') for f in dataclasses.fields(sc_module.Realism))
    explicit = (tmp_path / "e.toml").write_text(EXPLICIT.replace("[payload]\n", "[realism]\n" + knobs)) and (
        load_scenario(tmp_path / "e.toml")
    )
    plain = loaded(MINIMAL)
    assert explicit.content_hash == plain.content_hash
    assert (explicit.bench, explicit.robustness, explicit.realism) == (plain.bench, plain.robustness, plain.realism)
    assert explicit.limits == plain.limits and explicit.uncertainty == plain.uncertainty
