"""The wire format: round trips, and every bad payload is one WireError with a clear message."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from clarc.dist import wire
from clarc.dist.state import State
from clarc.dist.wire import (ChangeSetMsg, HistoryReply, HistoryRequest, SnapshotMsg, WireError,
                             decode_changeset, decode_history_reply, decode_history_request,
                             decode_snapshot, encode_changeset, encode_history_reply,
                             encode_history_request, encode_snapshot)
from clarc.dsr.changes import (DeleteEdge, DeleteNode, InsertNode, SetEdge, UpdateEdge,
                               UpdateNode)
from clarc.errors import ClarcError

OPS = (InsertNode("robot", "robot", {"battery": 0.8, "name": "CLARC"}),
       UpdateNode("robot", {"battery": float("nan")}, ("name",)),
       SetEdge("world", "robot", "RT", {"translation": [1.0, 0.0, 0.0]}),
       UpdateEdge("world", "robot", "RT", {"rotation": [0.0, 0.0, 1.5]}),
       SetEdge("robot", "cam", "has", {"frame": np.arange(6, dtype=np.int16).reshape(2, 3)}),
       DeleteEdge("robot", "cam", "has"), DeleteNode("cam"))


def msg(**kw) -> ChangeSetMsg:
    fields = dict(session="s1", agent="speech", seq=3, lamport=17, time=2.5, ops=OPS,
                  seen={"hmc": 4, "pelea": 1})
    fields.update(kw)
    return ChangeSetMsg(**fields)


def raw(**kw) -> bytes:
    d = json.loads(encode_changeset(msg()))
    for k, v in kw.items():
        if v is None:
            d.pop(k)
        else:
            d[k] = v
    return json.dumps(d).encode()


def bad(payload: bytes, decode=decode_changeset) -> str:
    with pytest.raises(WireError) as e:
        decode(payload)
    text = str(e.value)
    assert "\n" not in text
    return text


def test_change_set_round_trip():
    m = msg(author="clinician")
    back = decode_changeset(encode_changeset(m))
    assert (back.session, back.agent, back.seq, back.lamport, back.time, dict(back.seen), back.by) == \
        ("s1", "speech", 3, 17, 2.5, {"hmc": 4, "pelea": 1}, "clinician")
    assert [o.to_dict() for o in back.ops] == [o.to_dict() for o in OPS]
    assert back.ops[4].attrs["frame"].dtype == np.int16
    assert msg().by == "speech" and b"author" not in encode_changeset(msg())


def test_encoding_is_compact_ascii_json():
    b = encode_changeset(msg(ops=(InsertNode("p", "person", {"name": "Jos\u00e9 \ud800"}),)))
    assert b" " not in b.split(b'"ops"')[0] and b.isascii()
    assert decode_changeset(b).ops[0].attrs["name"] == "Jos\u00e9 \ud800"


def test_snapshot_round_trip():
    s = State()
    for i, op in enumerate(OPS):
        s.apply(op, (i + 1, "speech"))
    s.apply(UpdateNode("ghost", {"x": 1}), (9, "hmc"))
    m = SnapshotMsg("s1", "hmc", 9, {"speech": 7, "hmc": 1}, s)
    back = decode_snapshot(encode_snapshot(m))
    assert (back.session, back.agent, back.lamport, back.streams) == ("s1", "hmc", 9, m.streams)
    assert back.state.same_as(s)
    assert back.state.rt_in == {"robot": {"world": None}}


def test_history_round_trip():
    req = HistoryRequest("s1", "speech", 5)
    assert decode_history_request(encode_history_request(req)) == req
    rep = HistoryReply("s1", "speech", (msg(seq=5), msg(seq=6, ops=())))
    back = decode_history_reply(encode_history_reply(rep))
    assert [c.seq for c in back.changesets] == [5, 6] and back.changesets[1].ops == ()


def test_other_wire_version_is_refused_with_a_clear_message():
    assert bad(raw(wire=2)) == ("change set from agent 'speech' uses wire version 2; this replica "
                                "speaks version 1: run the same clarc version on every machine")
    d = json.loads(encode_snapshot(SnapshotMsg("s1", "hmc", 0, {}, State())))
    d["wire"] = 7
    assert bad(json.dumps(d).encode(), decode_snapshot).startswith(
        "snapshot reply from agent 'hmc' uses wire version 7")
    assert "from an unnamed peer uses wire version True" in bad(raw(wire=True, agent=5))


@pytest.mark.parametrize("payload, message", [
    (b"", "not JSON"),
    (b"\xff\xfe", "not UTF-8"),
    (b"[1, 2]", "not a clarc message"),
    (b'{"kind": "cs"}', "not a clarc message"),
    (b"[" * 70 + b"]" * 70, "deeper than 64 levels"),
    (b'{"wire": 1, "x": ' + b"9" * 101 + b"}", "more than 100 digits"),
    (b'{"wire": 1, "x": NaN}', "with NaN"),
    (b'{"wire": 1, "kind": "snapshot", "agent": "a"}', "expected a change set from agent 'a'"),
])
def test_malformed_payloads(payload, message):
    assert message in bad(payload)


def test_truncated_payloads_are_refused_at_every_length():
    b = encode_changeset(msg())
    for n in range(len(b)):
        assert "change set" in bad(b[:n])


@pytest.mark.parametrize("field, value, message", [
    ("seq", 0, "field 'seq' must be an integer of at least 1"),
    ("seq", "3", "field 'seq' must be an integer"),
    ("lamport", None, "missing field 'lamport'"),
    ("time", float("inf"), "a change set with Infinity, which JSON has not"),
    ("time", True, "field 'time' must be a finite number"),
    ("agent", "a/b", "field 'agent' is not a session key or agent name"),
    ("session", "", "field 'session' is not a session key"),
    ("seen", {"hmc": -1}, "field 'seen'"),
    ("seen", [1], "field 'seen' must map agents"),
    ("author", 5, "field 'author' must be a string"),
    ("ops", {}, "field 'ops' must be a list of ops"),
    ("ops", [5], "op 0 must be an object"),
    ("ops", [{"op": "explode"}], "op 0: unknown op 'explode'"),
    ("ops", [{"op": "insert_node", "name": "a"}], "field 'type' must be a string"),
    ("ops", [{"op": "insert_node", "name": "a", "type": "t", "attrs": []}], "'attrs' must be an object"),
    ("ops", [{"op": "update_node", "name": "a", "removed": "x"}], "'removed' must be a list"),
    ("ops", [{"op": "update_node", "name": "a", "attrs": {"x": {"k": 1}}}], "mappings are not allowed"),
    ("ops", [{"op": "update_node", "name": "a", "attrs": {"x": {"__array__": {"dtype": "S9", "data": []}}}}],
     "dtype 'S9' is not allowed"),
    ("ops", [{"op": "update_node", "name": "a", "attrs": {"x": {"__array__": {"data": [1, 2], "shape": [5]}}}}],
     "op 0 (update_node)"),
])
def test_bad_fields(field, value, message):
    payload = raw(**{field: value}) if value is not None else raw(**{field: None})
    text = bad(payload)
    assert message in text, text
    assert text.startswith(("change set from ", "a change set")), text


def test_size_limit(monkeypatch):
    monkeypatch.setattr(wire, "MAX_CHANGESET_BYTES", 100)
    assert "over the limit of 100" in bad(encode_changeset(msg()))
    assert "must be bytes" in bad("text")  # type: ignore[arg-type]


def test_bad_snapshot_rows():
    good = json.loads(encode_snapshot(SnapshotMsg("s1", "hmc", 0, {"a": 1}, State())))
    for key, rows, message in [("nodes", [["a", 1]], "is not a row of 5 fields"),
                               ("nodes", [["a", -1, "x", "t", {}]], "a version is (lamport >= 0"),
                               ("nodes", [["a", 1, "x", 3, {}]], "name and type must be strings"),
                               ("nodes", [["a", 1, "x", "t", {"k": [1]}]], "must be [lamport, agent"),
                               ("edges", [["a", "b", "l", 1, "x", 1, 1, "x", {}]], "'alive' must be"),
                               ("edges", [[1, "b", "l", 1, "x", True, 1, "x", {}]], "must be strings"),
                               ("streams", {"a": "x"}, "not an agent and a sequence number")]:
        d = dict(good, **{key: rows})
        assert message in bad(json.dumps(d).encode(), decode_snapshot)


def test_wire_error_is_a_clarc_error():
    assert issubclass(WireError, ClarcError) and issubclass(WireError, ValueError)


DECODERS = [decode_changeset, decode_snapshot, decode_history_request, decode_history_reply]


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=300), st.sampled_from(DECODERS))
def test_random_bytes_raise_only_wire_errors(payload, decode):
    try:
        decode(payload)
    except WireError:
        pass


_json = st.recursive(st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=5),
                     lambda kids: st.lists(kids, max_size=3)
                     | st.dictionaries(st.sampled_from(["op", "name", "type", "attrs", "src", "dst",
                                                        "label", "removed", "__array__", "dtype",
                                                        "data", "shape", "x"]), kids, max_size=4),
                     max_leaves=12)


@settings(max_examples=300, deadline=None)
@given(st.sampled_from(["seq", "lamport", "time", "seen", "ops", "author", "agent", "session"]), _json)
def test_random_fields_raise_only_wire_errors(field, value):
    d = json.loads(encode_changeset(msg()))
    d[field] = value
    try:
        payload = json.dumps(d).encode()
    except ValueError:
        return
    try:
        decode_changeset(payload)
    except WireError:
        pass


@settings(max_examples=200, deadline=None)
@given(st.lists(_json, max_size=3))
def test_random_ops_raise_only_wire_errors(ops):
    d = json.loads(encode_changeset(msg()))
    d["ops"] = ops
    try:
        decode_changeset(json.dumps(d).encode())
    except (WireError, ValueError) as e:
        assert isinstance(e, WireError) or "Out of range float" in str(e)
