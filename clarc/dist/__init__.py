"""The distributed DSR: replicas of one graph kept in step across processes and machines.

- :mod:`clarc.dist.transport`: what replication needs of a network (publish,
  subscribe, queryables, liveliness) and the key layout of a session;
- :mod:`clarc.dist.wire`: the versioned wire format of change sets, snapshots
  and history replies;
- :mod:`clarc.dist.replica`: one replica: versioned elements, tombstones, the
  deterministic merge that makes every replica converge to the same graph,
  which satisfies every invariant;
- :mod:`clarc.dist.netsim`: an in-process network with faults, for tests;
- :mod:`clarc.dist.zenoh_transport`: the transport over Zenoh.
"""
