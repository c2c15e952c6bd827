"""The codec (:mod:`nlhinf.codec`): plain records round-trip, every read is checked against its type hint and a
refusal names where, strict JSON's null reads back as NaN, and the journal's rows go through it."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

import numpy as np
import pytest

from nlhinf.codec import fields_from_plain, from_data, from_plain, strict_json, to_data, to_plain
from nlhinf.loop.metrics import RunMetrics
from nlhinf.sweep.journal import RunResult, _parse, row_checksum


@dataclass(frozen=True)
class _Inner:
    x: float
    tags: tuple[str, ...] = ()


@dataclass(frozen=True)
class _Outer:
    name: str
    inner: _Inner
    pair: tuple[int, float]
    by_joint: dict[str, float | None]
    items: list[_Inner] = field(default_factory=list)
    note: str | None = None


def _through_json(value):
    return json.loads(json.dumps(to_plain(value), allow_nan=False))


def test_a_nested_record_round_trips_through_json():
    value = _Outer("a", _Inner(1.5, ("p", "q")), (3, 0.25), {"j1": 2.0, "j2": None}, [_Inner(-0.0)], "n")
    back = from_plain(_through_json(value), _Outer)
    assert back == value
    assert math.copysign(1.0, back.items[0].x) == -1.0  # -0.0 kept, not turned into 0


def test_a_non_finite_float_is_written_null_and_read_back_as_nan():
    assert to_plain(_Inner(math.inf)) == {"x": None, "tags": []}
    back = from_plain(_through_json(_Inner(math.nan)), _Inner)
    assert math.isnan(back.x)
    assert from_plain([None, 1, 2.5], list[float]) == pytest.approx([math.nan, 1.0, 2.5], nan_ok=True)
    assert type(from_plain(1, float)) is float  # JSON's 1 for 1.0


def test_a_union_takes_null_as_none_and_otherwise_its_first_type_that_fits():
    assert from_plain(None, float | None) is None
    assert from_plain(2, int | float) == 2 and type(from_plain(2, int | float)) is int
    assert type(from_plain(2, float | int)) is float
    with pytest.raises(TypeError, match=r"^v: expected int \| str, got list$"):
        from_plain([], int | str, "v")


@pytest.mark.parametrize(
    ("data", "hint", "message"),
    [
        ("0", int, "row: expected int, got str"),
        (True, int, "row: expected int, got bool"),  # a bool is an int to Python, not to the file
        (1.0, int, "row: expected int, got float"),
        (False, float, "row: expected float, got bool"),
        (None, str, "row: expected str, got null"),
        ({"a": 1}, list[int], "row: expected a list, got dict"),
        ([1, 2, 3], tuple[int, int], "row: expected 2 entries, got 3"),
        ([1], tuple[int, int], "row: expected 2 entries, got 1"),
        ([1, "x"], tuple[int, ...], "row[1]: expected int, got str"),
        ({"j": "x"}, dict[str, float], "row['j']: expected float, got str"),
        ([], dict, "row: expected an object, got list"),
        (1, complex, "row: complex is not a type the plain codec reads"),
    ],
)
def test_data_of_another_type_is_refused_with_its_path(data, hint, message):
    with pytest.raises(TypeError) as raised:
        from_plain(data, hint, "row")
    assert str(raised.value) == message


def test_a_refusal_deep_in_a_record_names_the_whole_path():
    data = _through_json(_Outer("a", _Inner(1.0), (1, 2.0), {}, [_Inner(1.0), _Inner(2.0)]))
    data["items"][1]["tags"] = ["ok", 7]
    with pytest.raises(TypeError, match=r"^out\.items\[1\]\.tags\[1\]: expected str, got int$"):
        from_plain(data, _Outer, "out")


def test_a_missing_field_without_default_is_refused_and_one_with_a_default_takes_it():
    with pytest.raises(TypeError, match=r"^r: no 'x' \(_Inner\)$"):
        fields_from_plain({"tags": []}, _Inner, "r")
    assert fields_from_plain({"x": 1.0}, _Inner) == _Inner(1.0, ())


def test_a_key_no_field_names_is_left_out():
    # a file of newer code may hold fields this code does not know
    assert fields_from_plain({"x": 1.0, "added_later": [1, 2]}, _Inner) == _Inner(1.0)


def test_a_class_with_its_own_layout_is_read_and_written_by_it():
    metrics = RunMetrics({"peak_error": {"q1": 0.5, "q2": math.nan}}, True, 0.25, "nan", "q2")
    plain = to_plain(metrics)
    assert plain == {
        "peak_error": {"q1": 0.5, "q2": None},
        "diverged": True, "diverged_time": 0.25, "diverged_reason": "nan", "diverged_joint": "q2",
    }  # fmt: skip
    back = from_plain(plain, RunMetrics, "m")
    assert back.values == {"peak_error": {"q1": 0.5, "q2": None}}  # the metrics' own reading of null
    assert (back.diverged, back.diverged_time, back.diverged_reason, back.diverged_joint) == (True, 0.25, "nan", "q2")
    with pytest.raises(TypeError, match=r"^m: expected an object \(RunMetrics\), got list$"):
        from_plain([], RunMetrics, "m")


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"peak_error": {"q1": "big"}}, "metrics['peak_error']['q1']: expected float | None, got str"),
        ({"peak_error": [0.5]}, "metrics['peak_error']: expected an object, got list"),
        ({"diverged": "yes"}, "diverged: expected bool | None, got str"),
        ({"diverged_time": "1"}, "diverged_time: expected float | None, got str"),
    ],
)
def test_a_metrics_record_of_another_layout_is_refused_naming_the_field(change, message):
    data = {"peak_error": {"q1": 0.5}, "diverged": False, "diverged_time": None}
    with pytest.raises(TypeError) as raised:
        RunMetrics.from_json({**data, **change})
    assert str(raised.value) == message


def _run() -> RunResult:
    metrics = RunMetrics({"peak_error": {"q1": 0.01, "q2": math.nan}})
    return RunResult("two_link", "nl_pid", 3, "ok", metrics, wall_s=1.25, code="abc", messages=12)


def test_a_run_result_round_trips_and_no_metrics_are_an_empty_object():
    run = _run()
    back = RunResult.from_json(_through_json(run))
    assert back.to_json() == to_plain(run)  # NaN and None both written null
    assert (back.scenario, back.seed, back.wall_s, back.messages) == ("two_link", 3, 1.25, 12)
    failed = RunResult("two_link", "nl_pid", 3, "error", error="boom")
    assert failed.to_json()["metrics"] == {}
    assert RunResult.from_json(failed.to_json()).metrics is None


def _line(row: dict) -> bytes:
    return json.dumps({**row, "checksum": row_checksum(row)}).encode()


@pytest.mark.parametrize(
    ("field_", "value"),
    [("seed", "3"), ("seed", True), ("seed", 3.0), ("scenario", 1), ("code", None), ("metrics", [1])],
)
def test_a_journal_row_with_a_field_of_another_type_is_torn_even_with_a_valid_checksum(field_, value):
    row = strict_json(_run().to_json())
    assert _parse(_line(row)) is not None  # the row as written is read
    assert _parse(_line({**row, field_: value})) is None


def test_the_tagged_encoding_gives_arrays_and_floats_back_bit_for_bit():
    value = (np.arange(6, dtype=np.float32).reshape(2, 3), (math.inf, -0.0), _Inner(math.nan, ("t",)))
    hint = tuple[np.ndarray, tuple[float, float], _Inner]
    a, pair, inner = from_data(json.loads(json.dumps(to_data(value), allow_nan=False)), hint)
    assert a.dtype == np.float32 and a.shape == (2, 3) and a.tobytes() == value[0].tobytes()
    assert pair == (math.inf, -0.0) and math.copysign(1.0, pair[1]) == -1.0
    assert math.isnan(inner.x) and inner.tags == ("t",)
    with pytest.raises(ValueError, match="an unknown object"):  # a class the hint does not name is not built
        from_data(to_data(value), tuple[np.ndarray, tuple[float, float], float])
    with pytest.raises(ValueError, match=r"^a cache entry that is not a tuple\[str\]$"):
        from_data(to_data((1.0,)), tuple[str])
