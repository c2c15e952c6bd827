"""nlhinf.analysis.robustness: level 0 is the plain scenario; the check's delay boundary is where runs start failing."""

import math
import re

import numpy as np
import pytest

from nlhinf.analysis.robustness import parse_axis, profile, variant
from nlhinf.design.boundary_layer import predicted_layer
from nlhinf.design.checked import prepare
from nlhinf.design.stability import predict_seeds
from nlhinf.errors import ScenarioError
from nlhinf.loop.sim import simulate


def test_level_zero_of_every_axis_reproduces_the_plain_scenario_bit_for_bit(two_link, two_link_design):
    sc = two_link.replace(timing=dict(duration=1.3))
    axes = [
        ("delay", (0.0,)),
        ("noise", (0.0,)),
        ("encoder", (0.0,)),
        ("velocity_cutoff", (0.0,)),
        ("lag", (0.0,)),
        ("torque_noise", (0.0,)),
        ("torque_limit", (1.0,)),
        ("deviation", (1.0,)),
        ("rate", (1000.0,)),
    ]
    result = profile(sc, axes, seeds=(0,), workers=1, controllers=("nlpid",))
    plain = np.abs(simulate(scenario=sc, controller="nlpid", seed=0, design=two_link_design).e).max(axis=0)
    for axis, (level,) in axes:
        assert result.median[(axis, level, "nlpid")] == plain.tolist(), axis


def test_the_predicted_delay_boundary_is_where_runs_start_to_fail(two_link):
    """The sampled-data map with the delay line (stability.predict) is a worst case over the box: where it
    predicts a stable loop no seed fails, where it predicts an unstable one some do, and well past it all.
    Seed by seed (the map of each seed's own plant) every run that fails was predicted to; on these seeds and
    2 s the check's false alarms are marginal loops (frozen radius within 2 % of one) that grow but stay
    within the limits (over 8 seeds and the whole 5 s the README counts 13 false alarms, radius <= 1.087)."""
    sc = two_link.replace(timing=dict(duration=2.0))
    levels = (0.0, 1.0, 2.0, 4.0)
    controllers = ("pid", "nlpd", "nlpid")
    result = profile(sc, [("delay", levels)], seeds=range(4), controllers=controllers)
    for c in controllers:
        for level in levels:
            key = ("delay", level, c)
            failed, runs = result.failures[key][:2]
            if result.predicted[key]:
                assert failed > 0, (c, level)
            else:
                assert failed == 0, (c, level)
            assert set(result.failed_seeds[key]) <= set(result.predicted_seeds[key]), key
            false_alarms = set(result.predicted_seeds[key]) - set(result.failed_seeds[key])
            if false_alarms:
                v = variant(sc, "delay", level, 0).replace(stability=dict(action="warn"))
                radii = predict_seeds(v, prepare(v)[0], false_alarms, controllers=(c,))
                assert max(p.radius[c] for p in radii.values()) < 1.02, (key, radii)
        assert result.failures[("delay", 4.0, c)][0] == 4


def _rate_boundary(two_link, controllers):
    """Along the control rate the check on each seed's own plant (and, for the RNL PID, the boundary layer
    at the states the run visits) predicts exactly which runs of the reference's first second fail on seeds
    0-3: none at 1 kHz and 400 Hz (where the box-wide check already warns: its worst vertex is no drawn
    plant), some at 300 Hz, most at 250 Hz."""
    sc = two_link.replace(timing=dict(duration=1.0))
    levels = (1000.0, 400.0, 300.0, 250.0)
    result = profile(sc, [("rate", levels)], seeds=range(4), controllers=controllers)
    for c in controllers:
        for level in levels:
            key = ("rate", level, c)
            if key == ("rate", 300.0, "rnlpid"):
                continue  # the reduced model's known miss: test_the_rnlpid_layer_misses_seed_0_at_300_hz
            assert result.failed_seeds[key] == result.predicted_seeds[key], key
        assert result.failed_seeds[("rate", 1000.0, c)] == () and result.failed_seeds[("rate", 250.0, c)]
    return result


def test_the_predicted_rate_boundary_matches_every_seed(two_link):
    """The sampled-data check's side of :func:`_rate_boundary`: the three loops without a boundary layer."""
    result = _rate_boundary(two_link, ("pid", "nlpd", "nlpid"))
    assert result.predicted[("rate", 400.0, "pid")] and not result.failed_seeds[("rate", 400.0, "pid")]


@pytest.mark.slow
def test_the_predicted_rate_boundary_of_the_rnlpid_layer_matches_every_seed(two_link):
    """The boundary layer's side of :func:`_rate_boundary` (a visited_layer call per rate, seconds each)."""
    _rate_boundary(two_link, ("rnlpid",))


@pytest.mark.xfail(strict=True, reason="the boundary layer's reduced model misses a divergence near its edge")
def test_the_rnlpid_layer_misses_seed_0_at_300_hz(two_link):
    """At 300 Hz (the layer's edge is at about 305 Hz for seed 0) the RNL PID diverges at 0.067 s, its robust
    term flipping sign every period from the first sample and growing; the reduced model gives an excess of
    1.013 at 0.75 s and calls the layer stable. Kept as a strict xfail: a model that learns this case passes."""
    sc = two_link.replace(timing=dict(duration=1.0))
    v = variant(sc, "rate", 300.0, 0).replace(stability=dict(action="warn"))
    design = prepare(v)[0]
    tape = simulate(scenario=v, controller="rnlpid", seed=0, design=design)
    verdict = predicted_layer(v, design, (0,))[0]
    assert tape.diverged == (verdict.verdict == "diverges")


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("delay", "give NAME=V1"),
        ("wind=1,2", "is not an axis"),
        ("param:m9=1.1", "no parameter 'm9'"),
        ("noise=a", "levels must be numbers"),
        ("noise=nan", "must be finite"),
        ("torque_limit=0.5", "has no torque limits"),
    ],
)
def test_bad_axes_are_one_line_errors(two_link, text, fragment):
    with pytest.raises(ScenarioError, match=None) as info:
        parse_axis(text, two_link)
    assert fragment in str(info.value)


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("noise=" + ",".join(repr(i * 1e-4) for i in range(50)), None),  # MAX_AXIS_LEVELS levels
        ("param:m1=1.9999999999999998", None),  # the float below 2
        ("param:m1=2", "factor 2 is not within (0, 2)"),
        ("param:m1=5e-324", None),
        ("param:m1=0", "factor 0 is not within (0, 2)"),
        ("deviation=4.999999999999999", None),  # x 20 %: just under every factor reaching zero
        ("deviation=5", "leaves no parameter positive"),
        ("deviation=0", None),
    ],
)
def test_an_axis_level_at_the_edge_of_its_range_is_taken_and_one_step_beyond_refused(two_link, text, fragment):
    if fragment is None:
        assert len(parse_axis(text, two_link)[1]) == text.count(",") + 1
    else:
        with pytest.raises(ScenarioError, match=re.escape(fragment)):
            parse_axis(text, two_link)


def test_the_deviation_axis_scales_each_seeds_draw_and_keeps_the_design(two_link):
    """Level s moves every drawn factor f to 1 + s (f - 1): the same directions as the plain draw, s times
    as far; the controllers are still designed for the scenario's box."""
    plain = two_link.factors(3)
    for s in (0.0, 2.0, 4.5):
        v = variant(two_link, "deviation", s, 0)
        assert v.uncertainty.fraction == two_link.uncertainty.fraction
        for name, f in v.factors(3).items():
            assert f == pytest.approx(1 + s * (plain[name] - 1), rel=1e-15)
    with pytest.raises(ScenarioError, match="leaves no parameter positive"):
        variant(two_link, "deviation", 5.0, 0)  # 5 x 20 %: a factor could reach zero


def _profile(axis, levels, peaks, failed, runs=8):
    """A profile of one controller (pid) with the given worst-joint median peaks and failure counts."""
    from nlhinf.analysis.robustness import ProfileCell, ProfileResult

    key = [(axis, lv, "pid") for lv in levels]
    return ProfileResult(
        "two_link",
        ("shoulder", "elbow"),
        tuple(range(runs)),
        {axis: tuple(levels)},
        {
            k: ProfileCell([p, p / 2], (f, runs, 0.0, 1.0), [p, p / 2], [p, p / 2])
            for k, p, f in zip(key, peaks, failed)
        },
    )


@pytest.mark.parametrize(
    "axis, levels, peaks, failed, expected",
    [
        # the walk stops at the first level that fails (1 of 8 > 10 %), even if a later one would pass
        ("delay", (0.0, 1.0, 2.0, 3.0), (1.0, 1.1, 1.2, 1.0), (0, 0, 1, 0), "1 (1 ms) (at 2 (2 ms): 1/8 fail)"),
        # a doubled median peak ends it too; levels are walked outwards whatever their order in the list
        ("noise", (1e-2, 0.0, 1e-3), (2.0, 1.0, 1.5), (0, 0, 0), "0.001 (at 0.01: median peak ×2)"),
        ("deviation", (1.0, 2.0), (1.0, 1.9), (0, 0), "≥ ±40% (every level run)"),
        # a smaller rate is the larger departure; the scenario's own is the plain level
        ("rate", (1000.0, 500.0, 250.0), (1.0, 1.2, 1.3), (0, 0, 8), "500 (at 250: 8/8 fail)"),
        ("delay", (0.0, 1.0), (1.0, 1.0), (1, 0), "fails plain (1/8 fail)"),
        ("delay", (1.0, 2.0), (1.0, 1.0), (0, 0), "n/a (no plain level)"),
    ],
)
def test_the_tolerated_level_walks_outwards_from_the_plain_scenario(two_link, axis, levels, peaks, failed, expected):
    from nlhinf.analysis.robustness import summary_table, tolerance

    result = _profile(axis, levels, peaks, failed)
    assert tolerance(result, two_link, axis, "pid") == expected
    assert f"| linear PID | {expected} |" in summary_table(result, two_link)


@pytest.mark.parametrize(
    "failed, runs, peak, expected",
    [
        (1, 10, 1.0, "≥ 1 (1 ms) (every level run)"),  # exactly 10 % failing is tolerated
        (2, 10, 1.0, "none (at 1 (1 ms): 2/10 fail)"),  # just above
        (0, 10, 1.0, "≥ 1 (1 ms) (every level run)"),
        (1, 9, 1.0, "none (at 1 (1 ms): 1/9 fail)"),  # 11 %: above
        (0, 10, np.nextafter(2.0, 0.0), "≥ 1 (1 ms) (every level run)"),  # the median peak just below twice
        (0, 10, 2.0, "none (at 1 (1 ms): median peak ×2)"),  # at twice: not tolerated
    ],
)
def test_a_level_is_tolerated_up_to_ten_percent_failing_and_below_twice_the_median_peak(
    two_link, failed, runs, peak, expected
):
    """The tolerance rule at both of its edges: failed / runs > 10 % ends the walk, 10 % itself does not; a
    median peak of exactly twice the plain level's ends it, one ulp below does not."""
    from nlhinf.analysis.robustness import tolerance

    result = _profile("delay", (0.0, 1.0), (1.0, peak), (0, failed), runs=runs)
    assert tolerance(result, two_link, "delay", "pid") == expected


def test_the_robustness_command_journals_its_runs_and_refuses_to_mix_two_profiles(tmp_path, capsys):
    import json

    from nlhinf.app.cli import main

    scenario = tmp_path / "s.toml"
    scenario.write_text('base = "two_link"\nname = "s"\nduration = 1.3\n')
    out = tmp_path / "r"
    args = ["robustness", str(scenario), "--axis", "delay=0,1", "--seeds", "2", "--controllers", "pid,nlpid"]
    args += ["--workers", "1", "--out", str(out)]
    assert main(args) == 0
    first = json.loads((out / "robustness.json").read_text())
    assert len((out / "runs.jsonl").read_text().splitlines()) == 2 * 2 * 2
    assert (out / "robustness-s-delay.png").stat().st_size > 0 and (out / "summary.md").exists()
    capsys.readouterr()
    assert main(args) == 2 and "already holds a sweep" in capsys.readouterr().err
    assert main([*args, "--resume"]) == 0  # every run reused from the journal, the same profile
    assert json.loads((out / "robustness.json").read_text()) == first
    assert len((out / "runs.jsonl").read_text().splitlines()) == 8
    assert main([*args, "--overwrite"]) == 0
    assert json.loads((out / "robustness.json").read_text()) == first


SHORT = """base = "two_link"
name = "short"
duration = 1.0
[[disturbances]]
kind = "step_torque"
joint = "shoulder"
torque = 7.0
start = 0.6
[[disturbances]]
kind = "step_torque"
joint = "elbow"
torque = 2.0
start = 0.4
"""


@pytest.mark.parametrize(
    "axis, fragment",
    [
        # F4: a level with no control period ran "ok" with no data, and was reported as tolerated
        ("rate=1000,0.001", "level 0.001: duration is shorter than one control period"),
        # C7: a delay beyond any integer the delay line can hold (a traceback in stability._delayed)
        ("delay=99999999999999999999999", "level 1e+23: realism.delay must be within [0, 1000]"),
        ("rate=0.001", "level 0.001: duration is shorter than one control period"),
        # K6: the levels are held to the file's limits, and each is given once
        ("rate=1e7", "is too long for one run"),
        ("noise=1", "realism.position_noise must be within [0, 0.1], not 1"),
        ("encoder=1e20", "realism.encoder_counts must be within [0, 1e+09]"),
        ("lag=20", "realism.actuator_lag must be within [0, 10]"),
        ("torque_noise=1e5", "realism.torque_noise must be within [0, 10000]"),
        ("velocity_cutoff=1e7", "realism.velocity_cutoff must be within [0, 1e+06]"),
        ("noise=0,0.001,0", "level 0 is given twice"),
        ("deviation=2,2.0", "level 2 is given twice"),
        ("param:m1=0.5,0.5", "level 0.5 is given twice"),
        ("delay=0.5", "is not a valid delay (a whole number)"),
        ("noise=" + ",".join(str(i * 1e-4) for i in range(51)), "give 1 to 50 levels, not 51"),
    ],
)
def test_an_axis_level_the_scenario_file_could_not_hold_is_refused_before_any_run(tmp_path, capsys, axis, fragment):
    from nlhinf.app.cli import main

    (tmp_path / "short.toml").write_text(SHORT)
    out = tmp_path / "out"
    assert main(["robustness", str(tmp_path / "short.toml"), "--axis", axis, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("nlhinf: error: --axis ") and err.count("\n") == 1 and fragment in err, err
    assert not out.exists()


def test_an_axis_given_twice_is_refused_before_any_run(tmp_path, capsys):
    from nlhinf.app.cli import main

    (tmp_path / "short.toml").write_text(SHORT)
    out = tmp_path / "out"
    argv = ["robustness", str(tmp_path / "short.toml"), "--axis", "delay=0,1", "--axis", "delay=2", "--out", str(out)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err == "nlhinf: error: --axis delay is given twice: give all its levels in one --axis delay=V1,V2,...\n"
    assert not out.exists()


@pytest.mark.parametrize(
    "table, fragment",
    [
        ("rate = [1000, 0.001]", "robustness.rate: level 0.001: duration is shorter than one control period"),
        ("noise = [1]", "robustness.noise: level 1: realism.position_noise must be within [0, 0.1]"),
        ("delay = [1, 1]", "robustness.delay: level 1 is given twice"),
    ],
)
def test_the_robustness_table_is_held_to_the_same_checks_as_axis_flags(tmp_path, table, fragment):
    from nlhinf.app.scenario_files import load_scenario

    (tmp_path / "s.toml").write_text(SHORT + f"[robustness]\n{table}\n")
    with pytest.raises(ScenarioError) as info:
        load_scenario(tmp_path / "s.toml")
    assert fragment in str(info.value), str(info.value)


def test_every_variant_is_validated_as_a_scenario_file(two_link):
    """variant() itself refuses what validate() refuses, whoever calls it (profile() included)."""
    with pytest.raises(ScenarioError, match="realism.delay must be within"):
        variant(two_link, "delay", 1001.0, 0)
    with pytest.raises(ScenarioError, match="sampled-data check would solve 10496 eigenvalue problems"):
        variant(two_link, "delay", 1000.0, 0)  # in the range, but not on the whole box (issue 31, N14)
    one_state = two_link.replace(uncertainty=dict(bound_configurations=1, bound_vertices=1))
    assert variant(one_state, "delay", 1000.0, 0).realism.delay == 1000
    assert variant(two_link, "rate", 2.0, 0).timing.steps == 10  # 5 s at 2 Hz
    with pytest.raises(ScenarioError, match="shorter than one control period"):
        variant(two_link, "rate", 0.05, 0)  # 5 s at 0.05 Hz: a quarter of a period


@pytest.mark.parametrize("axis", ["rate", "torque_limit", "delay"])
@pytest.mark.parametrize("value", [np.nan, 0.0])
def test_a_profile_whose_every_run_failed_still_draws_its_figure(tmp_path, axis, value):
    """N14 (issue 31): ``--axis rate=3`` (every run diverges at once) left every median NaN and the log scale
    raised ("Data cannot be log-scaled"); a panel with nothing positive now stays linear, with a note."""
    from nlhinf.analysis.robustness import ProfileCell, ProfileResult, plot_axis

    levels = (3.0, 5.0)
    keys = [(axis, lv, c) for lv in levels for c in ("pid", "nlpid")]
    v = [value, value]
    cell = ProfileCell(v, (1, 1, 0.2, 1.0), v, v, saturation=[np.nan, np.nan], integral=v, predicted=True)
    result = ProfileResult("s", ("shoulder", "elbow"), (0,), {axis: levels}, {k: cell for k in keys})
    path = tmp_path / "f.png"
    plot_axis(result, axis, path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_level_whose_check_cannot_end_is_refused_with_its_estimate_before_any_folder(tmp_path, capsys):
    """N14 (issue 31): ``--axis delay=1000`` built 10496 maps of 2006 x 2006 (315 GiB) for the sampled-data
    check; each level's check is now estimated first (maps x 10 size^3 operations at EIG_RATE) and one above
    MAX_CHECK_SECONDS is refused in one line with the figure; the rate and delay levels count the profile's
    seeds too (their own plants are checked)."""
    from nlhinf.app.cli import main

    out = tmp_path / "never"
    assert main(["robustness", "two_link", "--axis", "delay=0,1000", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert (
        len(err) == 1
        and "level 1000: the sampled-data check would solve 10496 eigenvalue problems of size 2006" in err[0]
    )
    assert "above the 600 s cap" in err[0] and not out.exists()
    assert main(["robustness", "two_link", "--axis", "delay=0,8", "--seeds", "100000", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "level 8 with 100000 seeds: the sampled-data check would solve" in err[0]
    assert not out.exists()


def test_the_check_walks_the_box_in_chunks_with_the_same_numbers(monkeypatch):
    """The maps are built a chunk of vertices at a time (CHECK_CHUNK_BYTES), bit for bit the one-chunk result."""
    import nlhinf.design.stability as stability
    from nlhinf.app.scenario_files import load_scenario
    from nlhinf.design.checked import make_design

    sc = variant(load_scenario("two_link").replace(uncertainty=dict(bound_configurations=5)), "delay", 2, 0)
    design = make_design(sc)
    whole = stability.predict(sc, design)
    monkeypatch.setattr(stability, "CHECK_CHUNK_BYTES", 1)  # one vertex per chunk
    chunked = stability.predict(sc, design)
    assert (whole.radius, whole.min_real, whole.excess) == (chunked.radius, chunked.min_real, chunked.excess)


def test_a_level_whose_runs_cannot_be_held_is_refused_and_batches_are_cut_to_fit(tmp_path, capsys, monkeypatch):
    """N14: a run's memory is estimated (periods x joints x RUN_ARRAYS doubles); a level one run of which needs
    more than half the available memory is refused with the figure, and a batch is cut to BATCH_BYTES."""
    import nlhinf.sweep.bench as bench
    from nlhinf.app.cli import main
    from nlhinf.app.scenario_files import load_scenario

    monkeypatch.setattr(bench, "available_memory", lambda: 3 * 2**20)  # 3 MiB: a 1 kHz run of two_link fits
    out = tmp_path / "never"
    assert main(["robustness", "two_link", "--axis", "rate=1000,5000", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "level 5000: one run of two_link-rate-1 would hold about 0.00596 GiB" in err[0], err
    assert "(25000 control periods x 2 joints x 16 arrays of doubles), more than half the 0.00293 GiB" in err[0]
    assert not out.exists()
    sc = load_scenario("two_link")
    tasks = [bench._Task(bench.Job(sc.name, "pid", s), None) for s in range(64)]
    monkeypatch.setattr(bench, "BATCH_BYTES", 3 * bench.run_bytes(sc))
    assert {len(b) for b in bench._batches(tasks, 64, 1, {sc.name: sc})} == {3, 1}


def test_a_profile_read_back_from_its_file_writes_the_same_tables():
    """ProfileResult.from_json of the committed rate/delay profile (an extract without the intervals): every
    table it holds is written back as it was read (NaN medians, null in the file, included), and the tables it
    lacks are empty rather than invented."""
    import json
    from pathlib import Path

    from nlhinf.analysis.robustness import ProfileResult
    from nlhinf.codec import strict_json

    path = (
        Path(__file__).resolve().parent.parent.parent / "benchmarks" / "data" / "profiles" / "two_link-rate-delay.json"
    )
    data = json.loads(path.read_text())
    back = strict_json(ProfileResult.from_json(data).to_json())
    kept = set(data) - {"command", "missed", "finished"}  # the extract's own rows
    assert kept < set(back) and len(kept) == 11
    for key in sorted(kept):
        assert back[key] == data[key], key
    assert back["ci_low"] == back["ci_high"] == []


@pytest.mark.parametrize("length", [57, 58, 59])
def test_an_unknown_axis_name_is_shown_whole_up_to_sixty_characters_and_cut_past(two_link, length):
    """An error names what the user typed, repr and all, whole up to 60 characters (an axis name of 58 letters
    in quotes) and cut to 57 and "..." past that, so that the line stays readable."""
    name = "n" * length
    with pytest.raises(ScenarioError) as info:
        parse_axis(f"{name}=1", two_link)
    message = str(info.value)
    shown = repr(name) if length <= 58 else repr(name)[:57] + "..."
    assert f": {shown} is not an axis (" in message
    assert len(shown) == min(length + 2, 60)


@pytest.mark.parametrize("levels, ok", [((), False), ((0.0,), True), ((0.0, 0.001), True)])
def test_an_axis_needs_at_least_one_level(two_link, levels, ok):
    """``check_axis`` (public: a library caller's axes) refuses an axis with no level, which would profile
    nothing and still write its table; one level is an axis."""
    from nlhinf.analysis.robustness import check_axis

    if ok:
        assert check_axis("noise", levels, two_link, where="axis") is None
        return
    with pytest.raises(ScenarioError, match=r"^axis: give 1 to \d+ levels, not 0$"):
        check_axis("noise", levels, two_link, where="axis")


@pytest.mark.parametrize(
    "axis, level, message",
    [
        ("torque_limit", -5e-324, "--axis torque_limit: level -4.94066e-324 is not a valid torque_limit_scale"),
        ("torque_limit", 0.0, "--axis torque_limit: level 0 is not a valid torque_limit_scale"),
        ("torque_limit", 5e-324, None),  # the least positive scale: every torque limit about zero, still a run
        ("rate", -5e-324, "--axis rate: -4.94066e-324 Hz is not a control rate"),
        ("rate", 0.0, "--axis rate: 0 Hz is not a control rate"),
        # the least positive rate is a control rate, refused only by the run it makes (no period in the run)
        ("rate", 5e-324, "--axis rate: level 4.94066e-324: duration is shorter than one control period"),
    ],
)
def test_an_axis_level_of_zero_is_refused_as_no_setting_of_a_positive_knob(two_link, axis, level, message):
    """A torque-limit scale and a control rate must be positive: level 0 is refused by the axis itself, in the
    axis's words ("not a valid torque_limit_scale", "not a control rate"), and the least positive float is a
    setting of it (a scale taken, a rate refused only for the run it would make)."""
    if message is None:
        assert variant(two_link, axis, level, 0).realism.torque_limit_scale == level
        return
    with pytest.raises(ScenarioError) as info:
        variant(two_link, axis, level, 0)
    assert str(info.value).startswith(message)


def _drawn_profile(monkeypatch, tmp_path, value: float, fraction: float):
    """The figure plot_axis draws along torque_limit (error, windup and failure panels) where every median
    peak error and peak integral is ``value`` and every saturated fraction ``fraction``."""
    import nlhinf.analysis.plots
    from nlhinf.analysis.robustness import ProfileCell, ProfileResult, plot_axis

    drawn = []
    monkeypatch.setattr(nlhinf.analysis.plots, "save_figure", lambda fig, path: drawn.append(fig))
    levels = (0.5, 1.0)
    keys = [("torque_limit", lv, c) for lv in levels for c in ("pid", "nlpid")]
    v = [value, value]
    cell = ProfileCell(v, (0, 1, 0.0, 0.8), v, v, saturation=[fraction, fraction], integral=v, predicted=False)
    result = ProfileResult("s", ("shoulder", "elbow"), (0,), {"torque_limit": levels}, {k: cell for k in keys})
    plot_axis(result, "torque_limit", tmp_path / "f.png")
    (fig,) = drawn
    return fig.axes


@pytest.mark.parametrize("value, log", [(0.0, False), (5e-324, True)])
def test_a_profile_panel_is_drawn_on_a_log_scale_only_where_a_value_is_positive(monkeypatch, tmp_path, value, log):
    """A log scale shows only positive values: medians of exactly zero (no error, no integral: a PD's
    windup) keep the panel linear with its note, the least positive float already puts it on a log scale."""
    errors, windup, _ = _drawn_profile(monkeypatch, tmp_path, value, 0.0)
    for ax in (errors, windup):
        assert ax.get_yscale() == ("log" if log else "linear")
        notes = [t.get_text() for t in ax.texts]
        assert ("no run finished at any level" in notes) == (not log)


@pytest.mark.parametrize("fraction, labels", [(0.0, []), (5e-324, ["0%"] * 4)])
def test_the_windup_panel_labels_only_the_levels_that_saturated(monkeypatch, tmp_path, fraction, labels):
    """Each windup point is labelled with its fraction of saturated periods where there was any: a fraction of
    zero leaves the point bare, the least positive one is labelled (as 0 %, the rounding of its text)."""
    _, windup, _ = _drawn_profile(monkeypatch, tmp_path, 0.25, fraction)
    assert [t.get_text() for t in windup.texts] == labels


@pytest.mark.parametrize("level", [5.0, math.nextafter(5.0, 10.0)])
def test_a_deviation_that_reaches_zero_is_refused_by_the_axis_in_its_own_words(two_link, level):
    """5 times the ±20 % draw is a deviation of exactly 1 (5 x 0.2 rounds to 1.0): some plant's parameter
    would be zero, so the axis refuses it, naming the level and the draw (one float below is taken, by
    the edge test above)."""
    assert 5.0 * two_link.uncertainty.fraction == 1.0
    with pytest.raises(ScenarioError) as info:
        variant(two_link, "deviation", level, 0)
    assert str(info.value) == f"--axis deviation: {level:g} times the ±20% draw leaves no parameter positive"


def test_a_cells_median_and_interval_are_the_order_statistics_of_its_runs_peaks(two_link):
    """A profile cell's median, ci_low and ci_high, joint by joint, are median_ci of the peak errors of its
    seeds' runs, recomputed here from the runs' tapes: the interval's two ends, not one end twice (the third
    fresh set's bug that wrote ci_low into ci_high passed make test)."""
    from nlhinf.analysis.statistics import median_ci

    sc = two_link.replace(timing=dict(duration=0.3), uncertainty=dict(bound_configurations=3, bound_vertices=4))
    seeds = (0, 1, 2, 3, 4, 5, 6)
    result = profile(sc, [("noise", (0.0,))], seeds=seeds, workers=1, controllers=("pid",))
    cell = result.cells[("noise", 0.0, "pid")]
    design, _ = prepare(sc)
    peaks = np.array(
        [np.abs(simulate(scenario=sc, controller="pid", seed=s, design=design).e).max(axis=0) for s in seeds]
    )
    want = [median_ci(peaks[:, j]) for j in range(sc.robot.n)]
    assert cell.median == [w[0] for w in want] and cell.ci_low == [w[1] for w in want]
    assert cell.ci_high == [w[2] for w in want] and all(w[1] < w[2] for w in want)
