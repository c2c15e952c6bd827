"""nlhinf.app.scenario_files: every field is validated; a bad file is one clear error, never a traceback."""

import copy
import math
import os
import re
import shutil
import tomllib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from nlhinf.app.scenario_files import available_scenarios, load_scenario
from nlhinf.errors import ModelError, ScenarioError
from nlhinf.model.data import MJCF_DIR, SCENARIO_DIR
from nlhinf.model.plant import build_plant
from nlhinf.model.robots import load_robot

from .test_cli import GOOD

RM10 = (SCENARIO_DIR / "rm10.toml").read_text()


def _up(x):
    """The float after ``x``."""
    return float(math.nextafter(x, math.inf))


def _down(x):
    """The float before ``x``."""
    return float(math.nextafter(x, -math.inf))


def load_text(tmp_path, text, name="s.toml"):
    p = tmp_path / name
    p.write_text(text)
    return load_scenario(p)


@pytest.mark.parametrize(
    "edit, fragment",
    [
        # numbers must be finite and in range
        (lambda s: s.replace("duration = 0.2", "duration = inf"), "duration must be a finite number"),
        (lambda s: s.replace("control_rate = 1000.0", "control_rate = inf"), "control_rate must be a finite"),
        (lambda s: s.replace("duration = 0.2", "duration = 1e9"), "too long for one run"),
        (lambda s: s.replace("physics_substeps = 2", "physics_substeps = 100000000"), "must be at most 1000"),
        (lambda s: s.replace("R = 0.008281", "R = 1e-300"), "too close to singular"),
        (lambda s: s.replace("R = 0.008281", "R = 1e300"), "entries of at most"),
        (lambda s: s.replace("goal = [0.5, 0.5]", "goal = [nan, 0.5]"), "reference.goal must be a finite"),
        (lambda s: s.replace("goal = [0.5, 0.5]", "goal = [inf, 0.5]"), "reference.goal must be a finite"),
        (lambda s: s.replace("fraction = 0.2", "fraction = 0.999"), "must be within [0, 0.5]"),
        (lambda s: s.replace("torque = 1.0", "torque = inf"), "torque must be a finite"),
        (lambda s: s.replace("torque = 1.0", "torque = 1e9"), "within [-10000, 10000]"),
        (lambda s: s.replace("epsilon = 0.074", "epsilon = inf"), "epsilon must be a finite"),
        (lambda s: s + "[limits]\nmax_error = inf\n", "max_error must be a finite"),
        (lambda s: s.replace("fraction = 0.2", "fraction = 0.2\nbound_configurations = 10000000"), "at most 10000"),
        # booleans and strings are not numbers
        (lambda s: s.replace("Q1 = 0.25", "Q1 = true"), "weights.Q1 must be a number"),
        (lambda s: s.replace("R = 0.008281", 'R = "0.008281"'), "weights.R must be a number"),
        (lambda s: s.replace("torque = 1.0", 'torque = "1.0"'), "torque must be a number"),
        (lambda s: s.replace("goal = [0.5, 0.5]", 'goal = ["0.5", 0.5]'), "reference.goal must be a finite"),
        # events outside the run
        (lambda s: s.replace("start = 0.1", "start = 5.0"), "is not within the run"),
        # names name folders
        (lambda s: 'name = "../../escape"\n' + s, "must be 1-100 letters"),
        (lambda s: 'name = "/tmp/abs"\n' + s, "must be 1-100 letters"),
        (lambda s: 'name = "a\\u0000b"\n' + s, "must be 1-100 letters"),
    ],
)
def test_bad_fields_are_refused_with_a_message_naming_them(tmp_path, edit, fragment):
    with pytest.raises(ScenarioError, match=None) as info:
        load_text(tmp_path, edit(GOOD))
    assert fragment in str(info.value) and "\n" not in str(info.value), str(info.value)


@pytest.mark.parametrize(
    "edit, fragment",
    [
        (lambda s: s.replace('body = "payload"', 'body = "world"'), "massless payload carrier"),
        (lambda s: s.replace('body = "payload"', 'body = "link3"'), "massless payload carrier"),
        (lambda s: s.replace("mass = 10.0", "mass = inf"), "payload.mass must be a finite"),
        (lambda s: s.replace("size = 0.1", "size = inf"), "payload.size must be a finite"),
        (lambda s: s.replace("offset = [0.0, 0.0, 0.05]", "offset = [nan, 0.0, 0.05]"), "payload.offset"),
        (lambda s: s.replace("time = 5.0", "time = 50.0"), "payload.time = 50 s is not within the run"),
    ],
)
def test_bad_payloads_are_refused(tmp_path, edit, fragment):
    with pytest.raises(ScenarioError) as info:
        load_text(tmp_path, edit(RM10))
    assert fragment in str(info.value), str(info.value)


PRINTED_BOUNDS = "[robust.bounds]\nQ_max = 1.0\nalpha = {}\nM_bar = 1.0\ngamma_v = 1.0\ngamma_g = 1.0\n"


@pytest.mark.parametrize(
    "base, old, new, fragment",
    [
        # an event at the run's end is outside it (it could never act); the float before it is inside
        ("GOOD", "start = 0.1", "start = 0.2", "disturbances[0].start = 0.2 s is not within the run"),
        ("GOOD", "start = 0.1", f"start = {_down(0.2)!r}", None),
        ("GOOD", "start = 0.1", "start = 0.0", None),
        # the step torque within the robot's runaway torque (the 2-link's 1e4 N m), inclusive
        ("GOOD", "torque = 1.0", "torque = -10000.0", None),
        ("GOOD", "torque = 1.0", f"torque = {_up(10000.0)!r}", "within [-10000, 10000]"),
        ("GOOD", "torque = 1.0", "torque = 10000.0", None),  # the upper end itself (a range's hi is inclusive)
        ("GOOD", "torque = 1.0", f"torque = {_down(10000.0)!r}", None),
        ("RM10", "time = 5.0", "time = 12.0", "payload.time = 12 s is not within the run"),
        ("RM10", "time = 5.0", f"time = {_down(12.0)!r}", None),
        # each offset component within 10 m, inclusive
        ("RM10", "offset = [0.0, 0.0, 0.05]", "offset = [0.0, -10.0, 10.0]", None),
        ("RM10", "offset = [0.0, 0.0, 0.05]", f"offset = [0.0, 0.0, {_up(10.0)!r}]", "payload.offset"),
        # printed bounds: hypothesis 2 is alpha < 1
        ("GOOD", "[uncertainty]", PRINTED_BOUNDS.format(1.0) + "[uncertainty]", "alpha must be below 1"),
        ("GOOD", "[uncertainty]", PRINTED_BOUNDS.format(repr(_down(1.0))) + "[uncertainty]", None),
    ],
)
def test_a_files_event_times_torques_offsets_and_printed_alpha_at_their_edges(tmp_path, base, old, new, fragment):
    text = {"GOOD": GOOD, "RM10": RM10}[base]
    assert text.count(old) == 1
    if fragment is None:
        load_text(tmp_path, text.replace(old, new))
    else:
        with pytest.raises(ScenarioError, match=re.escape(fragment)):
            load_text(tmp_path, text.replace(old, new))


TRAPEZOID = (
    '[reference]\nkind = "smoothed_trapezoid"\nstart = [0.0, 0.0]\namplitude = 0.5\nmove_time = 1.0\n'
    "hold_time = 0.5\nblend = {}\n[weights]"
)


@pytest.mark.parametrize(
    "old, new, fragment",
    [
        # a positive duration so small that 1 / T^2 overflows: the reference's acceleration is NaN everywhere
        ("duration = 2.0", "duration = 1e-300", "reference (quintic) is not finite at t = 0 s"),
        ("duration = 2.0", "duration = 1e-150", None),  # T^2 = 1e-300: huge, but a number
        # the least positive blend: its ramps' a0 = 2 / (f (1 - f)) is inf
        ('[reference]\nkind = "quintic"', None, "reference (smoothed_trapezoid) is not finite at t = 0 s"),
        ('[reference]\nkind = "quintic"', "1e-300", None),
    ],
)
def test_a_reference_that_is_not_finite_on_the_run_is_refused_in_one_line(tmp_path, old, new, fragment):
    """Each of a reference's times is checked positive, and the least positive ones pass that check; what they
    give must still be numbers at the run's samples, or the run would start from a NaN command (found at the
    edges of the positive ranges: a quintic of 1e-300 s ran and diverged at t = 0, exit 0)."""
    text = GOOD
    if old.startswith("[reference]"):
        head, tail = text.split("[reference]", 1)
        text = head + TRAPEZOID.format(new or "5e-324") + tail.split("[weights]", 1)[1]
    else:
        text = text.replace(old, new)
    if fragment is None:
        sc = load_text(tmp_path, text)
        t = np.arange(sc.timing.steps + 1) * sc.timing.period
        with np.errstate(over="ignore"):  # a blend of 1e-300: (cos(w u) - 1) / w^2 with w^2 = inf is 0, as wanted
            assert all(np.isfinite(x).all() for x in sc.reference.sample(t))
    else:
        with pytest.raises(ScenarioError, match=re.escape(fragment)):
            load_text(tmp_path, text)


def test_a_file_that_is_not_utf8_is_refused(tmp_path):
    p = tmp_path / "latin1.toml"
    p.write_bytes(GOOD.replace("robot", "# caf\xe9\nrobot").encode("latin-1"))
    with pytest.raises(ScenarioError, match="not UTF-8 text"):
        load_scenario(p)


def test_a_base_file_holds_only_what_changes_and_loops_are_refused(tmp_path):
    (tmp_path / "a.toml").write_text(GOOD)
    derived = load_text(tmp_path, 'base = "a.toml"\n[robust]\nepsilon = 0.5\n', "b.toml")
    assert derived.robust.epsilon == 0.5 and derived.base_changes == ("robust",)
    assert derived.name == "b" and derived.timing.duration == 0.2
    assert derived.runs_as_base(frozenset()) and not derived.runs_as_base(frozenset({"robust"}))
    (tmp_path / "c.toml").write_text('base = "d.toml"\n')
    (tmp_path / "d.toml").write_text('base = "c.toml"\n')
    with pytest.raises(ScenarioError, match="loops back"):
        load_scenario(tmp_path / "c.toml")


def test_content_hash_follows_content_not_name():
    a = load_scenario("two_link_paper")
    assert a.content_hash == load_scenario("two_link_paper").content_hash
    assert a.content_hash != load_scenario("two_link_paper_gradient").content_hash
    # an ablation that changes only the robust term hashes apart from its base (its RNL PID runs differ)
    assert load_scenario("two_link_paper_bounds").content_hash != a.content_hash


def test_replace_changes_fields_of_a_group_and_keeps_the_rest():
    sc = load_scenario("two_link")
    short = sc.replace(timing=dict(duration=0.5), name="short", limits=dict(max_error=1.0))
    assert short.timing.duration == 0.5 and short.timing.steps == 500 and short.name == "short"
    assert short.timing.control_rate == sc.timing.control_rate and short.timing.integrator == sc.timing.integrator
    assert short.limits.max_error == 1.0 and short.limits.max_torque == sc.limits.max_torque
    assert sc.timing.duration == 5.0  # the original is untouched (frozen)
    # what a run depends on moves the hash; what only names it does not
    assert short.content_hash != sc.content_hash
    assert sc.replace(name="other", bench=dict(seeds=3)).content_hash == sc.content_hash
    with pytest.raises(TypeError, match="payload is not a group"):
        sc.replace(payload={"mass": 1.0})  # two_link has no payload to merge into


BIG = "1" * 400  # tomllib reads an integer of any length; a float cannot hold it


@pytest.mark.parametrize(
    "text, fragment",
    [
        (f"duration = {BIG}", "scenario.duration must be a finite number"),
        (f"[weights]\nQ1 = {BIG}", "weights.Q1 must be a number"),
        (f"[reference]\nduration = {BIG}", "reference.duration must be a finite number"),
        (f"[reference]\ngoal = [{BIG}, 0.0]", "reference.goal must be a finite number"),
        ("[reference]\nstart = [[0.0], [0.0, 1.0]]", "reference.start must be a finite number"),
        ("[reference]\nstart = [[0.0, 1.0], [0.0, 1.0]]", "reference.start must be a finite number"),
        (f"[realism]\nencoder_counts = {BIG}", "realism.encoder_counts must be at most"),
        (f"[robustness]\nnoise = [{BIG}]", "robustness.noise must be a list of 1 to 50 numbers"),
        ("[robustness]\nnoise = [[0.0]]", "robustness.noise must be a list of 1 to 50 numbers"),
        ("base_changes = 5", "unknown field 'base_changes'"),
        ('base_changes = ["robust"]', "unknown field 'base_changes'"),
        ("x = " + "[" * 5000 + "]" * 5000, "nested too deeply to read"),
        ("x = " + "{ a = " * 3000 + "1" + " }" * 3000, "nested too deeply to read"),
    ],
)
def test_huge_integers_ragged_lists_internal_keys_and_deep_nesting_are_one_line_errors(tmp_path, text, fragment):
    """C6: each was a traceback (OverflowError, ValueError, TypeError, RecursionError) or silently taken."""
    with pytest.raises(ScenarioError) as info:
        load_text(tmp_path, 'base = "two_link"\n' + text + "\n")
    msg = str(info.value)
    assert fragment in msg and "\n" not in msg and len(msg) < 300, msg


@pytest.mark.parametrize(
    "offset", [f"[{BIG}, 0.0, 0.0]", "[[0.0], 0.0, 0.0]", "[[0.0, 0.0, 0.0]]", '[0.0, 0.0, "0.05"]', "[true, 0, 0]"]
)
def test_a_huge_or_nested_payload_offset_is_a_one_line_error(tmp_path, offset):
    with pytest.raises(ScenarioError, match="payload.offset must be a list of three finite numbers"):
        load_text(tmp_path, f'base = "rm10"\n[payload]\noffset = {offset}\n')


def test_a_huge_integer_is_exit_2_and_one_line_from_the_command_line(tmp_path, capsys):
    from nlhinf.app.cli import main

    (tmp_path / "s.toml").write_text(f'base = "two_link"\nduration = {BIG}\n')
    assert main(["check", str(tmp_path / "s.toml")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("nlhinf: error: scenario.duration must be a finite number") and err.count("\n") == 1


@pytest.mark.parametrize("name", ["short\\n", "short\\r\\n", "a\\tb", "\\n"])
def test_a_name_with_a_trailing_newline_is_refused(tmp_path, name):
    """K4: the name pattern is matched in full (re.match with "$" let "short\\n" through to runs/short\\n/)."""
    with pytest.raises(ScenarioError, match="must be 1-100 letters"):
        load_text(tmp_path, f'base = "two_link"\nname = "{name}"\n')


def test_a_plugin_name_with_a_trailing_newline_is_refused():
    from nlhinf.control.controllers import Controller, register
    from nlhinf.errors import PluginError

    class Trailing(Controller):
        name = "short\n"

    with pytest.raises(PluginError, match="needs a name of letters"):
        register(Trailing)


def test_a_base_path_is_relative_to_the_file_that_names_it(tmp_path, monkeypatch):
    """K9: ``base = "../a.toml"`` (or ``"../a"``-style paths) is found from the file's folder, not the cwd."""
    (tmp_path / "sub").mkdir()
    (tmp_path / "elsewhere").mkdir()
    (tmp_path / "a.toml").write_text(GOOD)
    (tmp_path / "sub" / "b.toml").write_text('base = "../a.toml"\nduration = 0.3\n')
    (tmp_path / "sub" / "c.toml").write_text('base = "../sub/b.toml"\n')
    monkeypatch.chdir(tmp_path / "elsewhere")
    b = load_scenario(tmp_path / "sub" / "b.toml")
    assert b.timing.duration == 0.3 and b.robust.epsilon == 0.074
    assert Path(b.base).resolve() == (tmp_path / "a.toml").resolve()
    assert load_scenario(tmp_path / "sub" / "c.toml").timing.duration == 0.3
    (tmp_path / "elsewhere" / "a.toml").write_text(GOOD.replace("epsilon = 0.074", "epsilon = 0.5"))
    (tmp_path / "sub" / "d.toml").write_text('base = "./../a.toml"\n')
    assert load_scenario(tmp_path / "sub" / "d.toml").robust.epsilon == 0.074  # not the cwd's a.toml
    (tmp_path / "sub" / "e.toml").write_text('base = "../nowhere/a"\n')
    with pytest.raises(ScenarioError, match="not found"):
        load_scenario(tmp_path / "sub" / "e.toml")


# --- property: mutate shipped files field by field -------------------------------------------------------------


def _leaves(data, prefix=()):
    """Paths to every value of a TOML document (tables descended, arrays of tables by index)."""
    for k, v in data.items():
        path = (*prefix, k)
        if isinstance(v, dict):
            yield from _leaves(v, path)
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            for i, x in enumerate(v):
                yield from _leaves(x, (*path, i))
        else:
            yield path


def _set(data, path, value):
    d = data
    for k in path[:-1]:
        d = d[k]
    if value is DELETE:
        del d[path[-1]]
    else:
        d[path[-1]] = value


class Deep:
    """A list nested ``depth`` deep (written directly: a recursive writer would overflow first)."""

    def __init__(self, depth):
        self.depth = depth

    def __repr__(self):
        return f"Deep({self.depth})"


#: A mutation that removes the field.
DELETE = object()


def _toml_key(k):
    return k if re.fullmatch(r"[A-Za-z0-9_-]+", k) else _toml_value(k)


def _toml_value(v):
    if isinstance(v, Deep):
        return "[" * v.depth + "]" * v.depth
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"').replace("\x00", "\\u0000") + '"'
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(v)


def _dump(data, prefix=""):
    lines, tables = [], []
    for k, v in data.items():
        if isinstance(v, dict):
            tables.append((k, v))
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            for x in v:
                lines.append(f"\n[[{prefix}{_toml_key(k)}]]")
                lines += [f"{_toml_key(kk)} = {_toml_value(vv)}" for kk, vv in x.items()]
        else:
            lines.insert(0, f"{_toml_key(k)} = {_toml_value(v)}")
    for k, v in tables:
        lines.append(f"\n[{prefix}{_toml_key(k)}]")
        lines.append(_dump(v, f"{prefix}{_toml_key(k)}."))
    return "\n".join(lines)


SHIPPED = {name: tomllib.loads((SCENARIO_DIR / f"{name}.toml").read_text()) for name in available_scenarios()}
FIELDS = [(name, path) for name, data in SHIPPED.items() for path in _leaves(data) if path != ("base",)]

#: Examples per property: modest by default so the fast suite takes seconds; NLHINF_FUZZ_EXAMPLES=3000 for a soak.
FUZZ_EXAMPLES = int(os.environ.get("NLHINF_FUZZ_EXAMPLES", "0")) or None
_numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(2**63), max_value=2**63 - 1),
    # beyond int64 and beyond any float: tomllib reads integers of any length
    st.integers(min_value=2**63, max_value=10**400) | st.integers(min_value=-(10**400), max_value=-(2**63)),
)
values = st.one_of(
    _numbers,
    st.sampled_from([0, -1, 1, 2**62, 2**63, 10**400, 1e-300, 1e300, -0.0, DELETE]),
    st.booleans(),
    st.text(max_size=12),
    st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=7),
    st.lists(st.lists(st.floats(min_value=-10, max_value=10), min_size=2, max_size=2), min_size=2, max_size=2),
    # ragged and nested lists, mixed types
    st.recursive(_numbers | st.booleans() | st.text(max_size=3), lambda c: st.lists(c, max_size=4), max_leaves=10),
    # deep nesting (tomllib recurses once per level)
    st.integers(min_value=1, max_value=6000).map(Deep),
)


def _fuzz(default):
    """Hypothesis settings of one property: ``default`` examples unless NLHINF_FUZZ_EXAMPLES says otherwise."""
    return settings(
        max_examples=FUZZ_EXAMPLES or default,
        deadline=None,
        derandomize=True,
        suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
    )


@_fuzz(150)
@given(field=st.sampled_from(FIELDS), value=values)
def test_any_single_field_mutation_loads_or_is_one_clear_error(tmp_path, field, value):
    name, path = field
    data = copy.deepcopy(SHIPPED[name])
    _set(data, path, value)
    p = tmp_path / f"mutated_{name}.toml"
    p.write_text(_dump(data))
    try:
        sc = load_scenario(p)
    except ScenarioError as exc:
        msg = str(exc)
        assert msg and "\n" not in msg and "Traceback" not in msg
        return
    # accepted: then every number it carries is finite, and its run fits the stated limits
    assert math.isfinite(sc.timing.duration) and math.isfinite(sc.timing.control_rate) and sc.timing.steps >= 1
    assert (
        math.isfinite(sc.limits.max_error) and math.isfinite(sc.limits.max_torque) and math.isfinite(sc.robust.epsilon)
    )
    assert 0 <= sc.uncertainty.fraction <= 0.5
    assert all(math.isfinite(d.torque) and 0 <= d.start < sc.timing.duration for d in sc.disturbances)


@pytest.mark.parametrize(
    "args",
    [
        ["compare", "two_link", "--first-seed", str(2**63 - 1), "--seeds", "2", "--controllers", "pid"],
        ["bench", "two_link", "--first-seed", str(2**63 - 3), "--seeds", "4", "--controllers", "pid"],
    ],
)
def test_seeds_past_the_largest_int64_are_refused_before_any_work(tmp_path, capsys, args):
    """K10: --first-seed + --seeds - 1 must stay a seed (<= 2**63 - 1); nothing is created when it does not."""
    from nlhinf.app.cli import main

    out = tmp_path / "out"
    assert main([*args, "--out", str(out)] if args[0] == "bench" else args) == 2
    err = capsys.readouterr().err
    assert (
        err == f"nlhinf: error: --first-seed {args[3]} with {args[5]} seeds goes past the largest seed, {2**63 - 1}\n"
    )
    assert not out.exists()
    with pytest.raises(SystemExit) as info:
        main(["compare", "two_link", "--first-seed", str(2**63)])
    assert info.value.code == 2 and "is not within [0, 9223372036854775807]" in capsys.readouterr().err


# --- property: mutate shipped robot cards field by field ------------------------------------------------------

CARDS = {p.stem: tomllib.loads(p.read_text()) for p in sorted(MJCF_DIR.glob("*.toml"))}


def _card_leaves(data, prefix=()):
    """Every value of a card, the entries of its lists (a target, a joint name) included."""
    for path in _leaves(data, prefix):
        yield path
        d = data
        for k in path:
            d = d[k]
        if isinstance(d, list):
            yield from ((*path, i) for i in range(len(d)))


CARD_FIELDS = [(name, path) for name, data in CARDS.items() for path in _card_leaves(data)]
card_values = values | st.sampled_from(
    [
        "body:link1.fullinertia",
        "body:link1.inertia[7]",
        "body:link1.ipos[999999]",
        "body:link1.mass[0]",
        "joint:*.damping",
        "geom:link1.size[1]",
        "site:tip.pos[1]",
        "body:nowhere.mass",
        "rm10.xml",
        "two_link.toml",
        "../two_link.xml",
        "",
    ]
)


@_fuzz(100)
@given(field=st.sampled_from(CARD_FIELDS), value=card_values, key=st.sampled_from((None,) * 7 + ("flang", "m1", "set")))
def test_any_single_card_mutation_loads_or_is_one_model_error(tmp_path, field, value, key):
    """C6 / item 6: a card with one field changed (or removed, or a key added) is a card whose every
    perturbation compiles, or one line of ModelError; never another exception."""
    name, path = field
    data = copy.deepcopy(CARDS[name])
    if key is not None and value is not DELETE:
        data[key] = value  # a top-level key: unknown, or a known one given the wrong shape
    else:
        _set(data, path, value)
    for xml in MJCF_DIR.glob("*.xml"):
        shutil.copy(xml, tmp_path)
    p = tmp_path / f"mutated_{name}.toml"
    p.write_text(_dump(data))
    try:
        robot = load_robot.__wrapped__(str(p))  # uncached: the same path holds another card each example
    except ModelError as exc:
        msg = str(exc)
        assert msg and "\n" not in msg and len(msg) < 400, msg
        return
    assert robot.n >= 1 and robot.runaway_torque > 0 and math.isfinite(robot.runaway_torque)
    build_plant(robot, {pname: 1.1 for pname in robot.parameters})  # every perturbation compiles


# --- property: --axis levels as typed --------------------------------------------------------------------------

_level_text = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(min_value=-(10**30), max_value=10**30).map(str),
    st.sampled_from(["0", "1", "1e7", "1e-300", "0.001", "99999999999999999999999", "nan", "-0", "1_0", " 2", ""]),
    st.text(max_size=6),
)
axis_texts = st.builds(
    lambda name, levels: f"{name}={','.join(levels)}",
    st.sampled_from(["noise", "encoder", "velocity_cutoff", "delay", "torque_noise", "lag", "torque_limit"])
    | st.sampled_from(["rate", "deviation", "param:m1", "param:l2", "param:zz", "wind", ""])
    | st.text(max_size=8),
    st.lists(_level_text, min_size=0, max_size=5),
) | st.text(max_size=20)


@pytest.fixture(scope="module")
def short_scenario(tmp_path_factory):
    p = tmp_path_factory.mktemp("axis") / "short.toml"
    p.write_text(
        'base = "two_link"\nname = "short"\nduration = 1.0\n[[disturbances]]\nkind = "step_torque"\n'
        'joint = "shoulder"\ntorque = 7.0\nstart = 0.6\n'
    )
    return load_scenario(p)


@_fuzz(300)
@given(text=axis_texts)
def test_any_axis_text_is_a_valid_axis_or_one_scenario_error(short_scenario, text):
    """Item 6: whatever is typed after --axis is a list of levels each of whose variants a scenario file could
    say (validate), every level once, or one line of ScenarioError."""
    from nlhinf.analysis.robustness import parse_axis, variant
    from nlhinf.model.scenario import validate

    try:
        name, levels = parse_axis(text, short_scenario)
    except ScenarioError as exc:
        msg = str(exc)
        assert msg.startswith("--axis ") and "\n" not in msg and len(msg) < 400, msg
        return
    assert 0 < len(levels) <= 50 and len(set(levels)) == len(levels) and all(map(math.isfinite, levels))
    for i, level in enumerate(levels):
        v = variant(short_scenario, name, level, i)
        validate(v)
        assert v.timing.steps >= 1


def _realism_edges():
    """Each realism range's ends (accepted) and the number one step beyond each (refused): the next float, or
    the next integer for the integer fields; a torque limit scale of 0 is refused, the smallest above it not."""
    from nlhinf.model.scenario import REALISM_RANGES

    cases = []
    for name, (lo, hi) in REALISM_RANGES.items():
        step = (lambda x, d: x + d) if isinstance(hi, int) else (lambda x, d: _up(x) if d > 0 else _down(x))
        cases += [(name, hi, True), (name, step(hi, 1), False), (name, step(lo, -1), False)]
        cases.append((name, lo, name != "torque_limit_scale"))
    return cases + [("torque_limit_scale", 5e-324, True)]


@pytest.mark.parametrize("field, value, ok", _realism_edges())
def test_each_realism_range_holds_its_ends_and_refuses_one_step_beyond(two_link, field, value, ok):
    import dataclasses

    from nlhinf.model.scenario import validate

    changes = {field: value} | ({"velocity": "difference"} if field == "velocity_cutoff" else {})
    sc = dataclasses.replace(two_link, realism=dataclasses.replace(two_link.realism, **changes))
    if ok:
        validate(sc)
    else:
        with pytest.raises(ScenarioError, match=f"realism.{field} must be within"):
            validate(sc)


@pytest.mark.parametrize(
    "timing, uncertainty, fragment",
    [
        ({"control_rate": 1e7, "duration": 1e-6}, {}, None),  # MAX_CONTROL_RATE itself
        ({"control_rate": _up(1e7), "duration": 1e-6}, {}, "control_rate must be within"),
        # one control period is the shortest run (duration x rate = 1 exactly in binary: 1e-3 x 1000 = 1.0);
        # half a period rounds to none, two are taken
        ({"control_rate": 1000.0, "duration": 1e-3}, {}, None),
        ({"control_rate": 1000.0, "duration": 0.5e-3}, {}, "duration is shorter than one control period"),
        ({"control_rate": 1000.0, "duration": 2e-3}, {}, None),
        ({"physics_substeps": 1000, "duration": 0.01}, {}, None),  # MAX_SUBSTEPS
        ({"physics_substeps": 1001, "duration": 0.01}, {}, "physics_substeps must be an integer within"),
        ({"physics_substeps": 0}, {}, "physics_substeps must be an integer within"),
        ({"duration": 5000.0}, {}, None),  # 5e6 periods at 1 kHz: MAX_STEPS
        ({"duration": 5000.001}, {}, "too long for one run"),
        ({"duration": 50.0, "physics_substeps": 1000}, {}, None),  # 5e7 physics steps: MAX_PHYSICS_STEPS
        ({"duration": 50.001, "physics_substeps": 1000}, {}, "too long for one run"),
        ({}, {"fraction": 0.5}, None),
        ({}, {"fraction": _up(0.5)}, "leaves no parameter positive"),
        ({}, {"deviation_scale": _down(5.0)}, None),  # 0.2 x just under 5: every factor still above 0
        ({}, {"deviation_scale": 5.0}, "leaves no parameter positive"),  # 0.2 x 5 = 1: a factor reaches 0
        ({}, {"fixed_factors": (("m1", _down(2.0)),)}, None),
        ({}, {"fixed_factors": (("m1", 2.0),)}, "is not within (0, 2)"),
        ({}, {"fixed_factors": (("m1", 5e-324),)}, None),
        ({}, {"fixed_factors": (("m1", 0.0),)}, "is not within (0, 2)"),
    ],
)
def test_the_run_size_and_the_deviation_limits_at_their_edges(two_link, timing, uncertainty, fragment):
    """Each limit validate holds a built scenario to, exactly at its edge (accepted: each is inclusive, but
    the factors' open interval) and one step beyond (one line naming it)."""
    from nlhinf.model.scenario import validate

    sc = two_link.replace(timing=timing, uncertainty=uncertainty)
    if fragment is None:
        validate(sc)
    else:
        with pytest.raises(ScenarioError, match=re.escape(fragment)):
            validate(sc)


def _knob_cases():
    """Per :class:`Realism` field, what its schema (``knob``) makes the file's parser accept and refuse: the top
    of its range and the next number past it, a negative number, or a string outside its choices."""
    import dataclasses

    from nlhinf.model.scenario import Realism

    cases = []
    for f in dataclasses.fields(Realism):
        m = f.metadata
        if m["choices"]:
            cases += [(f.name, f'"{c}"', None) for c in m["choices"]]
            cases.append((f.name, '"sideways"', f"realism.{f.name} must be one of {', '.join(m['choices'])}"))
            continue
        if type(f.default) is int:
            cases += [(f.name, str(m["hi"]), None), (f.name, str(m["hi"] + 1), f"realism.{f.name} must be at most")]
            cases.append((f.name, "-1", f"realism.{f.name} must be an integer >= 0"))
            continue
        cases += [(f.name, repr(float(m["hi"])), None), (f.name, repr(_up(float(m["hi"]))), f"realism.{f.name}")]
        cases.append((f.name, "0.0" if m["positive"] else "-1e-300", f"realism.{f.name}"))
    return cases


@pytest.mark.parametrize("field, value, fragment", _knob_cases())
def test_the_parser_holds_each_realism_knob_to_its_schema(tmp_path, field, value, fragment):
    """Issue 32, each schema once: the ``[realism]`` table is read field by field from the dataclass's schema,
    so a new knob is parsed, ranged and refused without a parser edit."""
    extra = 'velocity = "difference"\n' if field == "velocity_cutoff" else ""
    text = f'base = "two_link_paper"\n[realism]\n{extra}{field} = {value}\n'  # no [robustness] table
    if fragment is None:
        sc = load_text(tmp_path, text)
        assert str(getattr(sc.realism, field)) == value.strip('"') or getattr(sc.realism, field) == float(value)
        return
    with pytest.raises(ScenarioError, match=re.escape(fragment)):
        load_text(tmp_path, text)


def test_the_realism_schema_gives_the_axes_their_fields_titles_order_and_plain_levels():
    """The robustness axes are the knobs with an axis in their schema; pinned by value (a renamed axis is a
    changed command line)."""
    from nlhinf.analysis.robustness import _AXIS_TITLES, _DESCENDING, PLAIN_LEVELS
    from nlhinf.model.scenario import REALISM_AXES, REALISM_POSITIVE, REALISM_RANGES

    assert REALISM_AXES == {
        "noise": "position_noise", "encoder": "encoder_counts", "velocity_cutoff": "velocity_cutoff",
        "delay": "delay", "torque_noise": "torque_noise", "lag": "actuator_lag", "torque_limit": "torque_limit_scale",
    }  # fmt: skip
    assert PLAIN_LEVELS == {**{a: 0.0 for a in REALISM_AXES}, "torque_limit": 1.0, "deviation": 1.0}
    assert _DESCENDING == {"rate", "torque_limit", "encoder", "velocity_cutoff"}
    assert _AXIS_TITLES["torque_limit"] == "torque limits (× model)" and _AXIS_TITLES["lag"] == "actuator lag (s)"
    assert REALISM_POSITIVE == {"torque_limit_scale"} and REALISM_RANGES["delay"] == (0, 1000)
    assert all(type(lo) is type(hi) and lo == 0 for lo, hi in REALISM_RANGES.values())


TINY = math.nextafter(0.0, 1.0)


@pytest.mark.parametrize(
    "timing, uncertainty, fragment",
    [
        ({"control_rate": -TINY}, {}, "control_rate must be within (0, 1e+07] Hz, not -4.94066e-324"),
        ({"control_rate": 0.0}, {}, "control_rate must be within (0, 1e+07] Hz, not 0"),
        # the least positive rate is a rate: refused only for the run it makes (no period in 5 s)
        ({"control_rate": TINY}, {}, "duration is shorter than one control period"),
        ({"duration": -TINY}, {}, "duration must be a positive number of seconds, not -4.94066e-324"),
        ({"duration": 0.0}, {}, "duration must be a positive number of seconds, not 0"),
        ({"duration": TINY}, {}, "duration is shorter than one control period"),
        ({}, {"fraction": -TINY}, "leaves no parameter positive"),
        ({}, {"fraction": 0.0}, None),  # the nominal plant on every seed
        ({}, {"deviation_scale": -5 * TINY}, "leaves no parameter positive"),  # x 0.2: the least negative product
        ({}, {"deviation_scale": 0.0}, None),
    ],
)
def test_the_rate_duration_and_deviation_limits_at_their_lower_edges(two_link, timing, uncertainty, fragment):
    """The lower ends of validate's limits: a control rate and a duration must be positive (0 is refused in
    words naming the field; the least positive float passes that check and is refused only as a run with no
    period), and the deviation's fraction and scale may be 0 (no deviation) but not one float below."""
    from nlhinf.model.scenario import validate

    sc = two_link.replace(timing=timing, uncertainty=uncertainty)
    if uncertainty.get("deviation_scale", 0.0) < 0:
        assert sc.uncertainty.deviation_scale * sc.uncertainty.fraction < 0  # not rounded to -0.0
    if fragment is None:
        validate(sc)
        return
    with pytest.raises(ScenarioError) as info:
        validate(sc)
    assert fragment in str(info.value) and "\n" not in str(info.value)


LEVELS_50 = ", ".join(repr(i * 1e-4) for i in range(50))


@pytest.mark.parametrize(
    "old, new, fragment",
    [
        # a positive number: 0 refused, the least positive float taken
        ("epsilon = 0.074", "epsilon = 0.0", "robust.epsilon must be positive, not 0"),
        ("epsilon = 0.074", f"epsilon = {TINY!r}", None),
        # a weight's entries at most 1e12, inclusive
        ("R = 0.008281", "R = 1e12", None),
        ("R = 0.008281", f"R = {_up(1e12)!r}", "weights.R must be finite, with entries of at most 1e+12"),
        # positive definite: a zero weight is refused as not positive, before the singularity check
        ("R = 0.008281", "R = 0.0", "weights.R must be positive (definite)"),
        # eigenvalues at least 1e-12, and 1e-12 of the largest, both inclusive
        ("R = 0.008281", "R = 1e-12", None),
        ("R = 0.008281", f"R = {_down(1e-12)!r}", "weights.R is too close to singular"),
        ("Q1 = 0.25", "Q1 = [1.0, 1e-12]", None),
        ("Q1 = 0.25", f"Q1 = [1.0, {_down(1e-12)!r}]", "weights.Q1 is too close to singular"),
        # a robustness axis holds 1 to 50 levels
        ("[uncertainty]", "[robustness]\nnoise = []\n[uncertainty]", "robustness.noise must be a list of 1 to 50"),
        ("[uncertainty]", "[robustness]\nnoise = [0.0]\n[uncertainty]", None),
        ("[uncertainty]", f"[robustness]\nnoise = [{LEVELS_50}]\n[uncertainty]", None),
        ("[uncertainty]", f"[robustness]\nnoise = [{LEVELS_50}, 0.5]\n[uncertainty]", "robustness.noise must be a"),
    ],
)
def test_a_files_numbers_weights_and_axes_at_their_edges(tmp_path, old, new, fragment):
    """The parser's limits exactly at their edges (a positive number's 0; a weight's largest entry, its
    eigenvalues' floor and ratio; an axis's count of levels) and one step beyond, each refusal one line
    naming the field."""
    assert GOOD.count(old) == 1
    text = GOOD.replace(old, new)
    if fragment is None:
        load_text(tmp_path, text)
        return
    with pytest.raises(ScenarioError) as info:
        load_text(tmp_path, text)
    assert str(info.value).startswith(fragment) and "\n" not in str(info.value), str(info.value)


def test_a_derived_file_names_and_describes_itself_not_as_its_base(tmp_path):
    """A derived file without a name or description is its own file's stem with no description, not its base's
    (fresh set 6, P3: keeping the base's name gave the derived scenario its base's name in every table and
    results folder; no tested base named itself)."""
    (tmp_path / "a.toml").write_text('name = "the_base"\ndescription = "the base arm"\n' + GOOD)
    derived = load_text(tmp_path, 'base = "a.toml"\n[robust]\nepsilon = 0.5\n', "b.toml")
    assert (derived.name, derived.description) == ("b", "")
    assert derived.base_changes == ("robust",)
    assert load_scenario(tmp_path / "a.toml").name == "the_base"


def test_the_bound_box_spans_the_randomised_parameters_unless_it_names_its_own(tmp_path):
    """Without ``bound_parameters`` the bounds are computed over the parameters the plant randomises, not all
    of the robot's (fresh set 6, P2: a default of all widened the box, and the RNL PID's bounds, of every
    scenario that randomises a subset; every tested file named both or neither)."""
    body = GOOD.replace('bound_parameters = ["m1", "m2", "I1", "I2"]\n', "")
    assert "bound_parameters" not in body
    some = load_text(tmp_path, body + 'parameters = ["m1", "I2"]\n')
    assert some.uncertainty.parameters == ("m1", "I2") and some.uncertainty.bound_parameters == ("m1", "I2")
    named = load_text(tmp_path, body + 'parameters = ["m1", "I2"]\nbound_parameters = ["m2"]\n', "n.toml")
    assert named.uncertainty.bound_parameters == ("m2",)
