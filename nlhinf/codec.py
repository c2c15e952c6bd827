"""Typed records to JSON and back, checked against their type hints on every read: the one codec of the package.

Two encodings of the same records:

* **plain** (:func:`to_plain`, :func:`from_plain`): the files a person reads and
  other tools parse (the journal ``runs.jsonl``, ``summary.json``, the verdict
  and results data, ``robustness.json``). Dataclasses are objects of their
  fields, tuples are lists, a non-finite float is null (JSON has no NaN); a
  record with a layout of its own (a class with ``to_json``/``from_json``,
  such as :class:`nlhinf.loop.metrics.RunMetrics`) is written and read by it.
  A read builds only the types the hint names and refuses data of another
  type, naming where (``runs[3].seed: expected int, got str``).
* **tagged** (:func:`to_data`, :func:`from_data`): the design cache, which must
  give back arrays and floats bit for bit (dtype, shape and bytes; ``inf``).

Nothing in the data chooses code: the caller's type hint does.
"""

from __future__ import annotations

import base64
import dataclasses
import functools
import math
import types
import typing
from typing import Any

import numpy as np

__all__ = ["fields_from_plain", "fields_to_plain", "from_data", "from_plain", "strict_json", "to_data", "to_plain"]


def strict_json(value: Any) -> Any:
    """``value`` with every non-finite float replaced by None (JSON has no NaN) and tuples as lists."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: strict_json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [strict_json(v) for v in value]
    if hasattr(value, "tolist"):  # numpy scalars and arrays
        return strict_json(value.tolist())
    return value


# -- plain --------------------------------------------------------------------------------------------------------


def to_plain(value: Any) -> Any:
    """``value`` as plain JSON data: a record with ``to_json`` by it, another dataclass as the object of its
    ``init`` fields (in their order), the rest as :func:`strict_json` gives it."""
    if hasattr(value, "to_json") and not isinstance(value, type):
        return strict_json(value.to_json())
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return fields_to_plain(value)
    if isinstance(value, dict):
        return {k: to_plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_plain(v) for v in value]
    return strict_json(value)


def fields_to_plain(value: Any) -> dict[str, Any]:
    """The dataclass instance ``value`` as the object of its ``init`` fields, each :func:`to_plain` (for a
    record's own ``to_json`` as much as for :func:`to_plain`)."""
    return {f.name: to_plain(getattr(value, f.name)) for f in dataclasses.fields(value) if f.init}


def from_plain(data: Any, hint: Any, where: str = "value") -> Any:
    """Plain JSON data (what ``json.loads`` gives) as a value of the type hint ``hint``, checked.

    ``hint`` is a class with ``from_json`` (its own layout), a dataclass (:func:`fields_from_plain`), a union,
    ``list[X]``, ``tuple[X, ...]``, ``tuple[X, Y]``, ``dict[str, X]``, ``float`` (an int is taken as a float,
    and null as NaN: the NaN strict JSON wrote as null), ``int``, ``bool``, ``str``, None, or ``dict`` / ``Any``
    (free-form data, returned as it is).

    Raises
    ------
    TypeError
        If ``data`` is not of that type; the message names ``where`` in it.
    """
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        if data is None and type(None) in args:
            return None
        for arg in args:
            if arg is not type(None):
                try:
                    return from_plain(data, arg, where)
                except TypeError:
                    continue
        raise TypeError(f"{where}: expected {_name(hint)}, got {_kind(data)}")
    if origin in (list, tuple, dict):
        return _container(data, origin, args, where)
    if hint is Any:
        return data
    if hint is dict:
        if isinstance(data, dict):
            return data  # free-form (a run's trace)
        raise TypeError(f"{where}: expected an object, got {_kind(data)}")
    if isinstance(hint, type) and hasattr(hint, "from_json"):
        if not isinstance(data, dict):
            raise TypeError(f"{where}: expected an object ({hint.__name__}), got {_kind(data)}")
        return hint.from_json(data)
    if dataclasses.is_dataclass(hint):
        return fields_from_plain(data, hint, where)
    return _scalar(data, hint, where)


def fields_from_plain(data: Any, cls: type, where: str = "value") -> Any:
    """The dataclass ``cls`` from the object ``data`` of its fields, each checked against its hint (a field
    ``data`` lacks takes its default; a key that names no field is left out: a file of newer code may add
    fields). For a record's own ``from_json`` as much as for :func:`from_plain`.

    Raises
    ------
    TypeError
        If ``data`` is not an object, lacks a field without a default, or holds a field of another type.
    """
    if not isinstance(data, dict):
        raise TypeError(f"{where}: expected an object ({cls.__name__}), got {_kind(data)}")
    hints = _hints(cls)
    values = {}
    for f in dataclasses.fields(cls):
        if not f.init:
            continue
        if f.name in data:
            values[f.name] = from_plain(data[f.name], hints[f.name], f"{where}.{f.name}")
        elif f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
            raise TypeError(f"{where}: no {f.name!r} ({cls.__name__})")
    return cls(**values)


@functools.cache
def _hints(cls: type) -> dict[str, Any]:
    return typing.get_type_hints(cls)  # resolved once a class: a journal reads thousands of rows


def _container(data: Any, origin: type, args: tuple, where: str) -> Any:
    if origin is dict:
        if not isinstance(data, dict):
            raise TypeError(f"{where}: expected an object, got {_kind(data)}")
        key, value = args or (str, Any)
        if key is not str:
            raise TypeError(f"{where}: JSON keys are strings, not {_name(key)}")
        return {k: from_plain(v, value, f"{where}[{k!r}]") for k, v in data.items()}
    if not isinstance(data, list):
        raise TypeError(f"{where}: expected a list, got {_kind(data)}")
    if origin is list:
        item = args[0] if args else Any
        return [from_plain(v, item, f"{where}[{i}]") for i, v in enumerate(data)]
    if len(args) == 2 and args[1] is Ellipsis:
        return tuple(from_plain(v, args[0], f"{where}[{i}]") for i, v in enumerate(data))
    if args and len(args) != len(data):
        raise TypeError(f"{where}: expected {len(args)} entries, got {len(data)}")
    return tuple(from_plain(v, a, f"{where}[{i}]") for i, (v, a) in enumerate(zip(data, args or (Any,) * len(data))))


def _scalar(data: Any, hint: Any, where: str) -> Any:
    if hint is float:
        if data is None:
            return math.nan  # strict JSON's NaN
        if isinstance(data, (int, float)) and not isinstance(data, bool):
            return float(data)
    elif hint is int:
        if isinstance(data, int) and not isinstance(data, bool):
            return data
    elif hint is None or hint is type(None):
        if data is None:
            return None
    elif hint in (bool, str):
        if isinstance(data, hint):
            return data
    else:
        raise TypeError(f"{where}: {_name(hint)} is not a type the plain codec reads")
    raise TypeError(f"{where}: expected {_name(hint)}, got {_kind(data)}")


def _name(hint: Any) -> str:
    return hint.__name__ if isinstance(hint, type) else str(hint)


def _kind(data: Any) -> str:
    return "null" if data is None else type(data).__name__


# -- tagged (the design cache) ------------------------------------------------------------------------------------


def to_data(value: Any) -> Any:
    """``value`` as JSON data that :func:`from_data` turns back into an equal value, arrays and floats bit for bit.

    Dataclasses (their ``init`` fields), arrays of numbers (dtype, shape and
    bytes in base64), tuples, dicts of any keys and non-finite floats are
    tagged objects; lists, finite floats, ints, strings, booleans and None are
    themselves.
    """
    if isinstance(value, np.ndarray):
        if value.dtype.kind not in "biuf":
            raise TypeError(f"cannot cache an array of dtype {value.dtype}")
        data = base64.b64encode(np.ascontiguousarray(value).tobytes()).decode()
        return {"ndarray": value.dtype.str, "shape": list(value.shape), "data": data}
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        fields = {f.name: to_data(getattr(value, f.name)) for f in dataclasses.fields(value) if f.init}
        return {"type": type(value).__name__, "fields": fields}
    if isinstance(value, tuple):
        return {"tuple": [to_data(v) for v in value]}
    if isinstance(value, list):
        return [to_data(v) for v in value]
    if isinstance(value, dict):
        return {"dict": [[to_data(k), to_data(v)] for k, v in value.items()]}
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else {"float": repr(float(value))}
    if isinstance(value, (int, np.integer)):
        return int(value)
    if value is None or isinstance(value, str):
        return value
    raise TypeError(f"cannot cache a {type(value).__name__}")


def from_data(data: Any, expect: Any) -> Any:
    """The value :func:`to_data` gave ``data`` for, checked against the type hint ``expect``.

    Only the dataclasses that ``expect`` names (through their fields' hints)
    are built, each from exactly its fields; nothing in ``data`` chooses code.

    Raises
    ------
    ValueError
        If ``data`` is not such a value, or not of that type.
    """
    classes = _dataclasses_in(expect, {})
    value = _decode(data, classes)
    if not _conforms(value, expect):
        raise ValueError(f"a cache entry that is not a {expect}")
    return value


def _dataclasses_in(hint: Any, found: dict[str, type]) -> dict[str, type]:
    """The dataclasses a type hint names, with those their fields' hints name (by class name)."""
    if dataclasses.is_dataclass(hint) and isinstance(hint, type):
        if hint.__name__ not in found:
            found[hint.__name__] = hint
            for sub in typing.get_type_hints(hint).values():
                _dataclasses_in(sub, found)
    for arg in typing.get_args(hint):
        _dataclasses_in(arg, found)
    return found


def _decode(data: Any, classes: dict[str, type]) -> Any:
    if isinstance(data, list):
        return [_decode(v, classes) for v in data]
    if not isinstance(data, dict):
        if data is not None and not isinstance(data, (bool, int, float, str)):
            raise ValueError(f"not cache data: {type(data).__name__}")
        return data
    if set(data) == {"ndarray", "shape", "data"}:
        dtype = np.dtype(data["ndarray"])
        if dtype.kind not in "biuf" or not all(isinstance(d, int) and d >= 0 for d in data["shape"]):
            raise ValueError("a cached array of a dtype or shape not written here")
        return np.frombuffer(base64.b64decode(data["data"], validate=True), dtype=dtype).reshape(data["shape"]).copy()
    if set(data) == {"type", "fields"} and data["type"] in classes:
        cls = classes[data["type"]]
        if set(data["fields"]) != {f.name for f in dataclasses.fields(cls) if f.init}:
            raise ValueError(f"a cached {cls.__name__} with other fields")
        return cls(**{k: _decode(v, classes) for k, v in data["fields"].items()})
    if set(data) == {"tuple"} and isinstance(data["tuple"], list):
        return tuple(_decode(v, classes) for v in data["tuple"])
    if set(data) == {"dict"} and isinstance(data["dict"], list):
        return {_decode(k, classes): _decode(v, classes) for k, v in data["dict"]}
    if set(data) == {"float"} and data["float"] in ("inf", "-inf", "nan"):
        return float(data["float"])
    raise ValueError("not cache data: an unknown object")


def _conforms(value: Any, hint: Any) -> bool:
    """Whether ``value`` is of the type hint ``hint`` (classes, unions, and dict, list and tuple of them)."""
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        return any(_conforms(value, a) for a in args)
    if origin is dict:
        items = value.items() if isinstance(value, dict) else None
        return items is not None and all(_conforms(k, args[0]) and _conforms(v, args[1]) for k, v in items)
    if origin is list:
        return isinstance(value, list) and all(_conforms(v, args[0]) for v in value)
    if origin is tuple:
        if len(args) == 2 and args[1] is Ellipsis:
            return isinstance(value, tuple) and all(_conforms(v, args[0]) for v in value)
        return isinstance(value, tuple) and len(value) == len(args) and all(map(_conforms, value, args))
    if hint is None or hint is type(None):
        return value is None
    if hint is float:
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    if hint is Any or not isinstance(hint, type):
        return True
    if not isinstance(value, hint):
        return False
    if dataclasses.is_dataclass(hint):
        hints = typing.get_type_hints(hint)
        return all(_conforms(getattr(value, f.name), hints[f.name]) for f in dataclasses.fields(hint) if f.init)
    return True
