"""The control messages of a distributed session: every message type round-trips;
anything else -- garbage, another wire version, an unknown type, a missing
field, hostile JSON -- is one WireError, never another exception."""

from __future__ import annotations

import json

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from clarc.dist import control
from clarc.dist.wire import WIRE_VERSION, WireError

EXAMPLES = {
    "config": {"time": 0.0, "virtual": True},
    "hello": {"running": True, "pid": 42},
    "sync": {"n": 3, "heads": {"session": 1, "speech": 7}, "time": 12.5},
    "ready": {"n": 3, "work": False, "next": 14.0},
    "turn": {"n": 4, "time": 12.5, "heads": {"session": 1}},
    "done": {"n": 4, "head": 8, "next": None},
    "rec": {"record": {"kind": "firing", "rule": "listen", "bindings": {"$x": "<script>alert(1)</script>"}}},
    "req": {"id": 1, "service": "store", "head": 8, "args": {"test": "test"}},
    "rep": {"id": 1, "result": 40, "error": None},
    "act": {"role": "panel", "op": "press", "args": {"option": 2}, "time": 30.0},
    "stop": {}, "bye": {},
}


@pytest.mark.parametrize("type_", sorted(control.TYPES))
def test_every_message_type_round_trips(type_: str) -> None:
    msg = control.decode(control.encode(type_, "speech", **EXAMPLES[type_]))
    assert msg["type"] == type_ and msg["agent"] == "speech"
    assert {k: msg[k] for k in EXAMPLES[type_]} == EXAMPLES[type_]


def raw(**fields: object) -> bytes:
    return json.dumps({"wire": WIRE_VERSION, "kind": "ctl", "agent": "speech", **fields}).encode()


@pytest.mark.parametrize("payload,says", [
    (b"", "not JSON"),
    (b'{"wire": 1, "kind": "ctl", "agent": "speech", "type": "turn", "n": 1', "truncated"),
    (raw(type="dance"), "unknown type"),
    (raw(type="turn", n=1, heads={}), "without time"),
    (raw(type="turn", n=-1, time=0, heads={}), "at least 0"),
    (raw(type="sync", n=1, heads={"sp/eech": 1}), "heads"),
    (raw(type="turn", n=1, time="soon", heads={}), "'time' must be a number"),
    (raw(type="rec", record=["not", "an", "object"]), "a record must be an object"),
    (raw(type="hello", running=True, agent="../../etc"), "agent"),
    (json.dumps({"wire": 2, "kind": "ctl", "agent": "speech", "type": "bye"}).encode(), "version"),
    (b"[" * 100_000 + b"]" * 100_000, "nesting"),
])
def test_a_bad_message_is_one_clear_wire_error(payload: bytes, says: str) -> None:
    with pytest.raises(WireError) as e:
        control.decode(payload)
    assert says in str(e.value)


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=300))
def test_random_bytes_never_raise_anything_but_a_wire_error(payload: bytes) -> None:
    try:
        control.decode(payload)
    except WireError:
        pass


JSONS = st.recursive(st.none() | st.booleans() | st.integers() | st.floats(allow_nan=False) | st.text(max_size=8),
                     lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=6), inner,
                                                                                 max_size=4), max_leaves=20)


@settings(max_examples=300, deadline=None)
@given(st.sampled_from(sorted(control.TYPES)), st.dictionaries(st.sampled_from(
    ["n", "id", "head", "heads", "time", "record", "role", "op", "running", "service", "work"]), JSONS))
def test_any_fields_of_any_type_never_raise_anything_but_a_wire_error(type_: str, fields: dict) -> None:
    try:
        control.decode(raw(type=type_, **fields))
    except WireError:
        pass
