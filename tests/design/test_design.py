"""nlhinf.design.checked: one design per scenario content and code, cached without changing a bit."""

import dataclasses
import json
import pickle

import numpy as np
import pytest

from nlhinf.codec import from_data, to_data
from nlhinf.control.controllers import Design
from nlhinf.design.checked import cached, design_key, prepare
from nlhinf.design.stability import Prediction


def assert_same(a, b, where="value"):
    """``a`` and ``b`` equal field by field: arrays in dtype, shape and bytes, floats in bits, types alike
    (a NumPy float64 is read back as the Python float of the same bits)."""
    assert type(a) is type(b) or (isinstance(a, float) and isinstance(b, float)), where
    if dataclasses.is_dataclass(a):
        for f in dataclasses.fields(a):
            assert_same(getattr(a, f.name), getattr(b, f.name), f"{where}.{f.name}")
    elif isinstance(a, np.ndarray):
        assert (a.dtype, a.shape, a.tobytes()) == (b.dtype, b.shape, b.tobytes()), where
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same(x, y, f"{where}[{i}]")
    elif isinstance(a, dict):
        assert list(a) == list(b), where
        for k in a:
            assert_same(a[k], b[k], f"{where}[{k!r}]")
    elif isinstance(a, float):
        assert a.hex() == b.hex() or (a != a and b != b), where
    else:
        assert a == b, where


def test_a_cached_design_is_the_computed_design_bit_for_bit(two_link, tmp_path, monkeypatch):
    monkeypatch.setenv("NLHINF_CACHE", "off")
    fresh_design, fresh_pred = prepare(two_link)
    monkeypatch.setenv("NLHINF_CACHE", str(tmp_path))
    first = prepare(two_link)  # computes and stores
    assert len(list((tmp_path / "design").glob("*.json"))) == 1
    second = prepare(two_link)  # reads back
    for design, pred in (first, second):
        assert_same(design, fresh_design)
        assert_same(pred, fresh_pred)
    np.testing.assert_array_equal(second[0].nlpid.K0, fresh_design.nlpid.K0)


def test_the_cache_key_follows_the_scenario_content(two_link, tmp_path, monkeypatch):
    monkeypatch.setenv("NLHINF_CACHE", str(tmp_path))
    other = two_link.replace(timing=dict(control_rate=2000.0))
    assert design_key(other) != design_key(two_link)
    a, b = prepare(two_link)[0], prepare(other)[0]
    assert a.period == 1e-3 and b.period == 5e-4
    # a corrupt entry is recomputed, not trusted
    for entry in (tmp_path / "design").glob("*.json"):
        entry.write_bytes(b"not json")
    assert prepare(other)[0].period == 5e-4


def test_robustness_levels_that_leave_the_design_share_its_cache_entry(two_link):
    """Noise, filters, torque limits and the plants' draw change no design or check; the delay changes the
    check (its map carries the delay line), so it keys apart."""
    from nlhinf.analysis.robustness import variant

    plain = design_key(two_link)
    for axis, level in (("noise", 1e-3), ("velocity_cutoff", 50.0), ("lag", 0.01), ("deviation", 3.0)):
        assert design_key(variant(two_link, axis, level, 0)) == plain, axis
    assert design_key(variant(two_link, "delay", 1.0, 0)) != plain
    assert design_key(variant(two_link, "rate", 500.0, 0)) != plain


def test_the_layer_prediction_follows_the_plants_not_only_the_design(two_link, two_link_design, tmp_path, monkeypatch):
    from nlhinf.analysis.robustness import variant
    from nlhinf.design.boundary_layer import predicted_layer

    monkeypatch.setenv("NLHINF_CACHE", str(tmp_path))
    design = two_link_design  # prepare's design, make_design(two_link), without the loop check it adds
    short = two_link.replace(timing=dict(duration=0.5))
    plain = predicted_layer(short, design, (0,))[0]
    far = predicted_layer(variant(short, "deviation", 4.0, 0), design, (0,))[0]
    assert len(list((tmp_path / "layer").glob("*.json"))) == 2
    assert far.peak_error.max() > plain.peak_error.max()


def test_a_design_and_its_prediction_round_trip_through_the_cache_format_bit_for_bit(two_link, two_link_design):
    from nlhinf.design.boundary_layer import LayerVerdict, predicted_layer

    pred = prepare(two_link)[1]
    text = json.dumps(to_data((two_link_design, pred)), allow_nan=False)  # strict JSON, no pickle
    design, back = from_data(json.loads(text), tuple[Design, Prediction])
    assert_same(design, two_link_design)
    assert_same(back, pred)
    verdicts = list(predicted_layer(two_link.replace(timing=dict(duration=0.3)), two_link_design, (0,)).values())
    assert_same(from_data(json.loads(json.dumps(to_data(verdicts))), list[LayerVerdict]), verdicts)
    inf = from_data(to_data({"a": float("inf"), "b": (1, -0.0)}), dict[str, object])
    assert inf["a"] == float("inf") and inf["b"] == (1, -0.0) and str(inf["b"][1]) == "-0.0"


class _Evil:
    """Unpickling this creates a file: what a cache read with pickle would run."""

    def __init__(self, marker):
        self.marker = marker

    def __reduce__(self):
        return (open, (str(self.marker), "w"))


@pytest.mark.parametrize("tamper", ["wrong key", "wrong type", "garbage", "pickle", "other schema", "wrong fields"])
def test_a_tampered_cache_entry_is_recomputed_never_trusted_or_executed(tmp_path, monkeypatch, tamper):
    monkeypatch.setenv("NLHINF_CACHE", str(tmp_path))
    good = (Design.__name__, 1.5)
    calls = []

    def compute():
        calls.append(1)
        return good

    assert cached("t", "k", compute, tuple[str, float]) == good
    entry = tmp_path / "t" / "k.json"
    stored = json.loads(entry.read_text())
    assert stored["key"] == "k" and stored["schema"] == 1 and stored["kind"] == "t"
    marker = tmp_path / "pwned"
    if tamper == "wrong key":
        entry.write_text(json.dumps({**stored, "key": "other", "value": to_data(("x", 9.0))}))
    elif tamper == "wrong type":
        entry.write_text(json.dumps({**stored, "value": to_data([1, 2])}))
    elif tamper == "garbage":
        entry.write_bytes(b"\x00\xff" * 100)
    elif tamper == "pickle":
        entry.write_bytes(pickle.dumps(_Evil(marker)))
    elif tamper == "other schema":
        entry.write_text(json.dumps({**stored, "schema": 0, "value": to_data(("x", 9.0))}))
    else:  # a dataclass with a field it does not have: never built
        entry.write_text(json.dumps({**stored, "value": {"type": "Design", "fields": {"period": 1.0}}}))
    assert cached("t", "k", compute, tuple[str, float]) == good and len(calls) == 2
    assert not marker.exists()
    assert json.loads(entry.read_text()) == stored  # the bad entry was replaced by a good one


def test_a_cached_entry_of_the_wrong_type_is_recomputed_for_a_plain_run(two_link, tmp_path, monkeypatch):
    """An entry that decodes to something else than (Design, Prediction) does not reach the run."""
    monkeypatch.setenv("NLHINF_CACHE", str(tmp_path))
    design = prepare(two_link)[0]
    (entry,) = (tmp_path / "design").glob("*.json")
    stored = json.loads(entry.read_text())
    entry.write_text(json.dumps({**stored, "value": to_data((design, design))}))
    again, pred = prepare(two_link)
    assert isinstance(pred, Prediction)
    assert_same(again, design)


TINY = np.nextafter(0.0, 1.0)


def test_round_up_leaves_zero_and_below_as_they_are():
    """_round_up's x <= 0 guard: 0 and one float below it come back unchanged (a logarithm of 0 is not taken);
    above it a value is rounded up to two digits."""
    from nlhinf.design.checked import _round_up

    assert _round_up(0.0) == 0.0 and _round_up(-TINY) == -TINY
    assert _round_up(0.0123) == pytest.approx(0.013, rel=1e-15) and _round_up(0.012) == 0.012


@pytest.mark.parametrize("at_hi, want", [(-TINY, None), (0.0, 2.0), (TINY, 2.0)])
def test_bisect_log_takes_a_margin_of_zero_at_the_top_of_its_range(at_hi, want):
    """_bisect_log's top >= 0 rule: a margin of exactly 0 at hi meets the target (the answer is hi, the only
    value that does), one float below it refuses the range (RuleError)."""
    from nlhinf.design.checked import RuleError, _bisect_log

    def margin(v):
        return at_hi if v == 2.0 else -1.0

    if want is None:
        with pytest.raises(RuleError):
            _bisect_log(margin, 1.0, 2.0)
    else:
        assert _bisect_log(margin, 1.0, 2.0) == want


@pytest.mark.parametrize("at_lo, want", [(-TINY, 2.0), (0.0, 1.0), (TINY, 1.0)])
def test_bisect_log_returns_lo_where_its_margin_is_zero(at_lo, want):
    """_bisect_log's ok, margin >= 0: a margin of exactly 0 at lo meets the target, so lo is the answer; one
    float below it does not, and the bisection closes on hi (every value but hi misses)."""
    from nlhinf.design.checked import _bisect_log

    def margin(v):
        return 0.0 if v == 2.0 else at_lo if v == 1.0 else -1.0

    assert _bisect_log(margin, 1.0, 2.0) == want


def test_a_bracket_is_settled_only_with_lo_above_zero_and_below_hi():
    """_settled's 0 < lo < hi: an empty bracket (lo == hi) and one from 0 are not settled (0 has no decade);
    a bracket one float wide is (both ends round up to 0.5), one across two roundings is not."""
    from nlhinf.design.checked import _settled

    assert not _settled(1.0, 1.0) and not _settled(0.0, 1.0)
    assert _settled(0.5, np.nextafter(0.5, 1.0)) and not _settled(0.51, 0.52)


def test_a_cached_array_may_have_a_length_of_zero_but_not_below():
    """_decode's rule for a cached array's shape, every length d >= 0: an empty (0, 2) array comes back as
    written, a length of -1 is refused as not written here, and a length of 1 is an array of one row."""
    for shape in ((0, 2), (1, 2)):
        back = from_data(to_data(np.zeros(shape)), np.ndarray)
        assert back.shape == shape and back.dtype == np.float64
    bad = {**to_data(np.zeros((0, 2))), "shape": [-1, 2]}
    with pytest.raises(ValueError, match="a cached array of a dtype or shape not written here"):
        from_data(bad, np.ndarray)


@pytest.mark.parametrize("alpha, holds", [(float(np.nextafter(1.0, 0.0)), True), (1.0, False), (1.0 + 2**-52, False)])
def test_hypothesis_two_holds_strictly_below_alpha_one(alpha, holds):
    """alpha_holds' alpha < 1 (Section 5.1's hypothesis 2), the one rule the RNL PID's refusal, compute_bounds'
    attribution of alpha, the robot import's choice of bound parameters and the arms table's "designable" read:
    one float below 1 it holds, at 1 and one float above it fails."""
    from nlhinf.control.design import alpha_holds

    assert alpha_holds(alpha) is holds
