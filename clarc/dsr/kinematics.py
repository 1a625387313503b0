"""Kinematic chains: transforms between the frames of a graph's RT tree.

``transform(dst, src)`` is the pose of ``src`` in the frame of ``dst`` (it
maps coordinates in ``src``'s frame to ``dst``'s), composed along the chain
of RT edges through the closest common ancestor, inverted on the way up
(:mod:`clarc.dsr.geometry` holds the matrices of single edges).

:class:`Kinematics` reads the tree through a :class:`~clarc.dsr.view.GraphView`
and caches what it computes: each node's pose in its root's frame, and the
transforms of recently asked pairs. Its owner calls :meth:`Kinematics.invalidate`
whenever an RT edge into a node is inserted, updated or deleted (rollbacks
included); ``DSRGraph`` does, and keeps its ``transform`` and
``transform_point`` as delegations.
"""

from __future__ import annotations

from typing import Iterable

import numpy as np

from clarc.dsr import geometry
from clarc.dsr.errors import GeometryError, NotFoundError
from clarc.dsr.geometry import RT
from clarc.dsr.view import GraphView

PAIR_CACHE_SIZE = 4096  # transforms kept between RT changes


class Kinematics:
    """The transforms between the frames of one graph, with their caches.

    Args:
        view: the graph whose RT edges make the kinematic chains. Its
            ``nodes`` and ``edges`` are read once, here: they must be live
            views (``DSRGraph``'s are), not copies.
    """

    def __init__(self, view: GraphView) -> None:
        # Held rather than asked for on each call: transforms are asked at frame rate.
        self._nodes = view.nodes
        self._edges = view.edges
        self._rt_parent = view.rt_parent
        self._rt_children = view.rt_children
        self._pairs: dict[tuple[str, str], tuple[int, np.ndarray]] = {}
        self._poses: dict[str, tuple[str, np.ndarray]] = {}
        self._generation = 0  # bumped on every RT change: older pair-cache entries are stale

    def transform(self, dst: str, src: str, *, agent: str, cached: bool = True) -> np.ndarray:
        """The 4x4 transform mapping coordinates in ``src``'s frame to ``dst``'s.

        ``cached=False`` computes it along the chains, ignoring (and not
        filling) the caches. ``agent`` is named in the errors.

        Raises:
            NotFoundError: a node does not exist.
            GeometryError: the two nodes are not in the same RT tree.
        """
        for name in (dst, src):
            if name not in self._nodes:
                raise NotFoundError(f"no node {name!r}", element=f"node {name!r}",
                                    rule="exists", agent=agent)
        if not cached:
            return self._compute(dst, src, agent)
        key = (dst, src)
        hit = self._pairs.get(key)
        if hit is not None and hit[0] == self._generation:
            return hit[1].copy()
        # Through the cached poses of both nodes in their tree's root frame: the
        # part of the two chains above the closest common ancestor cancels out.
        root_d, pose_d = self._pose(dst)
        root_s, pose_s = self._pose(src)
        if root_d != root_s:
            raise GeometryError(
                f"no kinematic chain between {dst!r} and {src!r}: they have no common RT "
                "ancestor", element=f"transform({dst!r}, {src!r})", rule="rt-connected",
                agent=agent)
        m = geometry.invert(pose_d) @ pose_s
        if len(self._pairs) >= PAIR_CACHE_SIZE:
            self._pairs.clear()
        m.setflags(write=False)
        self._pairs[key] = (self._generation, m)
        return m.copy()

    def transform_point(self, dst: str, src: str, xyz: Iterable[float], *, agent: str,
                        cached: bool = True) -> np.ndarray:
        """A point given in ``src``'s frame, expressed in ``dst``'s frame."""
        p = np.ones(4)
        p[:3] = np.asarray(list(xyz), dtype=float)
        return (self.transform(dst, src, agent=agent, cached=cached) @ p)[:3]

    def invalidate(self, child: str) -> None:
        """An RT edge into ``child`` changed: forget the poses below it."""
        self._generation += 1
        stack = [child]
        while stack:
            n = stack.pop()
            if self._poses.pop(n, None) is not None:
                stack.extend(self._rt_children(n))

    def _pose(self, name: str) -> tuple[str, np.ndarray]:
        """(root, pose of ``name`` in the root's frame), cached per node.

        Invariant: when a node's pose is cached, so are its ancestors' poses,
        which lets an RT change invalidate only the cached part of a subtree.
        """
        hit = self._poses.get(name)
        if hit is not None:
            return hit
        rt_parent = self._rt_parent
        chain = [name]
        parent = rt_parent(name)
        while parent is not None and parent not in self._poses:
            chain.append(parent)
            parent = rt_parent(parent)
        if parent is None:
            top = chain.pop()
            root_entry = (top, np.eye(4))
            self._poses[top] = root_entry
            root, pose = root_entry
            above = top
        else:
            root, pose = self._poses[parent]
            above = parent
        edges = self._edges
        for node in reversed(chain):
            pose = pose @ edges[(above, node, RT)].transform  # type: ignore[operator]  # RT edges hold a matrix
            self._poses[node] = (root, pose)
            above = node
        return self._poses[name]

    def _chain(self, name: str) -> list[str]:
        chain = [name]
        parent = self._rt_parent(name)
        while parent is not None:
            chain.append(parent)
            parent = self._rt_parent(parent)
        return chain

    def _down(self, chain: list[str], upto: int) -> np.ndarray:
        """Transform from ``chain[upto]`` (an ancestor) down to ``chain[0]``."""
        edges = self._edges
        m = np.eye(4)
        for i in range(upto, 0, -1):
            m = m @ edges[(chain[i], chain[i - 1], RT)].transform  # type: ignore[operator]  # RT edges hold a matrix
        return m

    def _compute(self, dst: str, src: str, agent: str) -> np.ndarray:
        if dst == src:
            return np.eye(4)
        dst_chain = self._chain(dst)
        depth = {n: i for i, n in enumerate(dst_chain)}
        src_chain = self._chain(src)
        for i, n in enumerate(src_chain):
            if n in depth:
                to_src = self._down(src_chain, i)
                to_dst = self._down(dst_chain, depth[n])
                return geometry.invert(to_dst) @ to_src
        raise GeometryError(
            f"no kinematic chain between {dst!r} and {src!r}: they have no common RT ancestor",
            element=f"transform({dst!r}, {src!r})", rule="rt-connected", agent=agent)

