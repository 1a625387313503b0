"""Attribute values of DSR nodes and edges: checking, comparing, serialising.

Allowed values are ``str``, ``int``, ``float``, ``bool``, ``None``, lists of
allowed values, and numpy arrays. Values are copied when they enter the graph
(arrays are also frozen), so what a caller keeps cannot change the DSR behind
its back.

On disk (JSON Lines journals, JSON snapshots) an array is written as
``{"__array__": {"dtype": "float64", "data": [...]}}``; in YAML as the tag
``!array {dtype: float64, data: [...]}`` (or ``!array [...]`` for float64).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

ARRAY_KEY = "__array__"


def normalise(value: Any) -> Any:
    """Return a private, checked copy of ``value``.

    Raises:
        TypeError: the value is not of an allowed type.
    """
    if value is None or isinstance(value, (str, bool)):
        return value
    if isinstance(value, int):
        return int(value)
    if isinstance(value, float):
        return float(value)
    if isinstance(value, np.generic):
        return normalise(value.item())
    if isinstance(value, np.ndarray):
        if value.dtype.kind not in "biuf":
            raise TypeError(f"numpy arrays of {value.dtype} are not allowed "
                            "(bool, integer and float arrays are)")
        arr = np.array(value, copy=True)
        arr.setflags(write=False)
        return arr
    if isinstance(value, (list, tuple)):
        return [normalise(v) for v in value]
    raise TypeError(f"values of type {type(value).__name__} are not allowed "
                    "(use str, int, float, bool, null, lists or numpy arrays)")


def equal(a: Any, b: Any) -> bool:
    """Value equality that understands arrays and NaN (NaN equals NaN here)."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return (isinstance(a, np.ndarray) and isinstance(b, np.ndarray)
                and a.dtype == b.dtype and a.shape == b.shape
                and bool(np.array_equal(a, b, equal_nan=a.dtype.kind in "fc")))
    if isinstance(a, list) or isinstance(b, list):
        return (isinstance(a, list) and isinstance(b, list) and len(a) == len(b)
                and all(equal(x, y) for x, y in zip(a, b)))
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    if type(a) is bool or type(b) is bool:  # True == 1 in Python, not here
        return type(a) is type(b) and a == b
    return bool(a == b)


def attrs_equal(a: dict[str, Any], b: dict[str, Any]) -> bool:
    return a.keys() == b.keys() and all(equal(a[k], b[k]) for k in a)


def to_plain(value: Any) -> Any:
    """A JSON-compatible form of a value (arrays become tagged mappings)."""
    if isinstance(value, np.ndarray):
        spec: dict[str, Any] = {"dtype": str(value.dtype), "data": to_plain(value.tolist())}
        if value.size == 0:  # the data alone cannot tell the shape of an empty array
            spec["shape"] = list(value.shape)
        return {ARRAY_KEY: spec}
    if isinstance(value, list):
        return [to_plain(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return {"__float__": repr(value)}  # JSON has no NaN/inf
    return value


def from_plain(value: Any) -> Any:
    """Inverse of :func:`to_plain`."""
    if isinstance(value, dict):
        if set(value) == {ARRAY_KEY}:
            spec = dict(value[ARRAY_KEY])
            spec["data"] = from_plain(spec.get("data", []))
            return array_from_spec(spec)
        if set(value) == {"__float__"}:
            return float(value["__float__"])
        raise TypeError("mappings are not allowed as attribute values")
    if isinstance(value, list):
        return [from_plain(v) for v in value]
    return value


def array_from_spec(spec: Any) -> np.ndarray:
    """Build an array from ``[...]`` or ``{dtype: ..., data: [...]}``.

    Raises:
        TypeError: the spec is malformed.
    """
    if isinstance(spec, dict):
        if set(spec) - {"dtype", "data", "shape"} or "data" not in spec:
            raise TypeError("an array is written {dtype: NAME, data: [...]}")
        dtype = spec.get("dtype", "float64")
        data = spec["data"]
    else:
        dtype, data = "float64", spec
    try:
        arr = np.array(data, dtype=np.dtype(dtype))
    except (TypeError, ValueError) as e:
        raise TypeError(f"bad array: {e}") from e
    if isinstance(spec, dict) and "shape" in spec:
        arr = arr.reshape(spec["shape"])
    arr.setflags(write=False)
    return arr


TYPE_NAMES = ("str", "int", "float", "number", "bool", "list", "array", "any")


def conforms(value: Any, type_name: str) -> bool:
    """Whether ``value`` is of ontology attribute type ``type_name``.

    ``float`` accepts ints (a battery level of 1 is a float), ``number`` is
    int or float, ``any`` accepts everything. Booleans are not numbers.
    ``None`` (null: "not known yet") conforms to every type.
    """
    if value is None or type_name == "any":
        return True
    if type_name == "str":
        return isinstance(value, str)
    if type_name == "bool":
        return isinstance(value, bool)
    if type_name == "int":
        return isinstance(value, int) and not isinstance(value, bool)
    if type_name in ("float", "number"):
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    if type_name == "list":
        return isinstance(value, list)
    if type_name == "array":
        return isinstance(value, (np.ndarray, list))
    raise ValueError(f"unknown attribute type {type_name!r}")


def describe(value: Any) -> str:
    """A short name of a value's type for error messages."""
    if isinstance(value, np.ndarray):
        return f"array{list(value.shape)}"
    return {bool: "bool", int: "int", float: "float", str: "str", list: "list",
            type(None): "null"}.get(type(value), type(value).__name__)
