"""Every kind of op survives its journal form: ``op_from_dict(op.to_dict()) == op``.

Replaying a journal (``clarc replay``, ``--resume``, a replica) rebuilds
each op from its dict; one kind read back as another would replay a
different session.
"""

from __future__ import annotations

import pytest

from clarc.dsr import op_from_dict
from clarc.dsr.changes import DeleteEdge, DeleteNode, InsertNode, SetEdge, UpdateEdge, UpdateNode

OPS = [
    InsertNode("a", "thing", {"v": 1}),
    UpdateNode("a", {"v": 2}, ("w",)),
    DeleteNode("a"),
    SetEdge("a", "b", "is", {"x": True}),
    UpdateEdge("a", "b", "is", {"x": False}, ("y",)),
    DeleteEdge("a", "b", "is"),
]


@pytest.mark.parametrize("op", OPS, ids=[type(o).__name__ for o in OPS])
def test_an_op_reads_back_as_itself(op: object) -> None:
    back = op_from_dict(op.to_dict())  # type: ignore[attr-defined]
    assert type(back) is type(op) and back == op
