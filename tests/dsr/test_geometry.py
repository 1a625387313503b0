"""RT edges and transforms along kinematic chains."""

from __future__ import annotations

import numpy as np
import pytest

from clarc.dsr import DSRGraph, GeometryError
from clarc.dsr.geometry import euler_xyz, rotation_xyz
from clarc.dsr.journal import content_ops


def chain() -> DSRGraph:
    g = DSRGraph()
    for n, t in [("world", "world"), ("robot", "robot"), ("camera", "device"),
                 ("person", "person"), ("lonely", "thing")]:
        g.insert_node(n, t)
    g.insert_or_assign_edge("world", "robot", "RT", translation=[1, 2, 0], rotation=[0, 0, np.pi / 2])
    g.insert_or_assign_edge("robot", "camera", "RT", translation=[0.1, 0, 1.2])
    g.insert_or_assign_edge("world", "person", "RT", translation=[1.2, 0, 0], rotation=[0, 0, 3.1416])
    return g


def test_design_example_person_in_world():
    g = chain()
    assert np.allclose(g.transform("world", "person") @ [0, 0, 0, 1], [1.2, 0, 0, 1])


def test_chain_through_common_ancestor():
    g = chain()
    # The camera is 0.1 m ahead of the robot, which faces +y in the world at (1, 2).
    assert np.allclose(g.transform_point("world", "camera", [0, 0, 0]), [1, 2.1, 1.2])
    # A point 1 m in front of the camera, seen from the world.
    assert np.allclose(g.transform_point("world", "camera", [1, 0, 0]), [1, 3.1, 1.2])
    # The person's origin seen from the camera: the inverse path.
    p = g.transform_point("camera", "person", [0, 0, 0])
    back = g.transform_point("world", "camera", p)
    assert np.allclose(back, [1.2, 0, 0])
    assert np.allclose(g.transform("camera", "person") @ g.transform("person", "camera"), np.eye(4))
    assert np.allclose(g.transform("robot", "robot"), np.eye(4))


def test_cache_invalidated_when_an_rt_edge_changes():
    g = chain()
    before = g.transform_point("world", "camera", [0, 0, 0])
    g.update_edge("world", "robot", "RT", translation=[5, 5, 0])
    after = g.transform_point("world", "camera", [0, 0, 0])
    assert np.allclose(before, [1, 2.1, 1.2]) and np.allclose(after, [5, 5.1, 1.2])
    g.delete_edge("world", "person", "RT")
    with pytest.raises(GeometryError, match="no kinematic chain"):
        g.transform("world", "person")


def test_returned_transform_cannot_corrupt_the_cache():
    g = chain()
    m = g.transform("world", "robot")
    m[0, 3] = 100.0
    assert g.transform("world", "robot")[0, 3] == pytest.approx(1.0)


def test_cached_and_uncached_agree():
    g = chain()
    h = DSRGraph(cache_transforms=False)
    h.apply(content_ops(g))
    for a in g.nodes:
        for b in ("world", "robot", "camera", "person"):
            if a == "lonely":
                continue
            assert np.allclose(g.transform(a, b), h.transform(a, b))


def test_matrix_form_and_no_chain():
    g = chain()
    m = np.eye(4)
    m[:3, 3] = [0, 0, 2]
    g.insert_or_assign_edge("world", "lonely", "RT", matrix=m)
    assert np.allclose(g.transform_point("world", "lonely", [0, 0, 0]), [0, 0, 2])
    h = DSRGraph()
    h.insert_node("a", "x")
    h.insert_node("b", "x")
    with pytest.raises(GeometryError):
        h.transform("a", "b")


def test_euler_round_trip():
    for angles in [(0.1, -0.2, 0.3), (1.0, 0.5, -2.0), (0, 0, np.pi / 2)]:
        assert np.allclose(euler_xyz(rotation_xyz(*angles)), angles)
