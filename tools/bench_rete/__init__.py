"""Benchmark of the CLARC matcher (``clarc.rete``) against CLIPS, experta and re-matching.

Run from the project root::

    .venv/bin/python -m tools.bench_rete                 # the default run (< ~10 min, 2 cores)
    .venv/bin/python -m tools.bench_rete --quick         # smoke run, ~30 s
    .venv/bin/python -m tools.bench_rete --sizes 1000,5000 --json out/bench_rete.json

The package has a module per workload (:mod:`~tools.bench_rete.join`,
:mod:`~tools.bench_rete.manners`, :mod:`~tools.bench_rete.stream`), the
set-up they share (:mod:`~tools.bench_rete.common`: configuration, the
comparison engines found), the tables and targets
(:mod:`~tools.bench_rete.report`) and the command line (``__main__``).

This is a benchmark, not a test: it prints figures, and a check column
that says whether the engines agreed. Every engine runs in this process, on
the same data, made from one fixed seed (``--seed``). Garbage collection
stays on (it is part of the real cost); a full collection runs before each
timed section. "CLARC" always means the whole path a robot agent pays: a
DSR edit (``clarc.dsr.DSRGraph``: checks, commit, change set) with a
``clarc.rete.Matcher`` attached as the graph's subscriber; the "DSR alone"
column is the same edits with no matcher, so CLARC minus DSR is the
matcher's own cost. CLIPS runs through clipspy (Python -> C calls per fact
included); experta is a pure-Python RETE.

(a) Two-edge join, N edges (``--sizes``, default 1k, 5k, 20k, 100k)
    N/2 nodes of type ``item``; N distinct random edges, half labelled
    ``p`` and half ``q``, each with an int attribute ``w``. One rule::

        match: {nodes: {x: item, y: item, z: item},
                edges: ["x -p-> y {w: $w}", "y -q-> z"]}

    x, y, z are distinct nodes (CLARC matches are injective; CLIPS and
    experta test it explicitly), so there are ~N/2 matches. CLIPS gets
    ``(node (name) (type))`` and ``(edge (src) (dst) (label) (w))``
    templates and one defrule with the patterns in CLARC's compiled order
    (edge p, node x, node y, edge q, node z); experta the same patterns.
    Phase 1 asserts the N edges one change at a time (one DSR change set,
    one ``assert_fact``, one ``declare`` each); phase 2 retracts a random
    10%; phase 3 modifies ``w`` on a random 10% of the rest (an attribute
    of an edge the pattern binds: CLIPS ``modify``, experta ``modify``,
    DSR ``update_edge``). The nodes are loaded first and not timed. After
    each phase every engine's match count is taken (CLIPS and experta:
    activations on the agenda, nothing is fired) and the check column says
    whether they agree; at the end CLARC's match *set* is also compared with
    a from-scratch hash join. experta runs only up to ``--experta-max``
    edges (its joins are not indexed: its cost per change grows with N).

    Two re-matching baselines rerun a whole match after a change, against a
    mirror of the graph: "naive VF2" is networkx's ``MultiDiGraphMatcher``
    (subgraph monomorphisms of the 3-node pattern with label and type
    checks), "recompute join" a from-scratch Python hash join of the two
    edge sets (the cheapest possible re-match, shown for scale). Re-running
    after every change would take hours, so the per-change figure is
    extrapolated from a few re-matches (mirror edit + mean re-match time;
    cells marked ``~``): the recompute join re-matches after 10 evenly
    spaced changes per phase; VF2 after ``--naive-samples`` (default 1: the
    last change of the phase). For VF2 that is a lower bound: networkx scans
    every node whenever a partial match has no extension, so a sparser
    graph (earlier in phase 1) costs it more, not less. Re-matches stop when
    a size's ``--naive-budget`` is spent; a phase left without one reuses
    the previous phase's cost (``~*``). VF2 runs up to ``--naive-max`` edges.
    ``clarc.rete.naive.naive_matches`` is not used here: it assigns every
    node variable before testing an edge, i.e. (N/2)^3 candidates.

    Memory: the CLARC part is replayed under tracemalloc, and the memory
    allocated by ``clarc/rete`` code that is still live at the end of
    phase 3 is shown against the number of matches and of tokens (partial
    matches in all beta memories); constant bytes/match across sizes means
    the matcher grows linearly with its match set. "fresh" is a new matcher
    attached to the same final graph: much less than the incremental one
    would mean memory left behind by retractions.

(b) Miss Manners, recast as graph rules (``--guests``, default 16, 32, 64)
    Guests are ``guest`` nodes with a ``sex`` attribute (alternating m/f)
    and ``has`` edges to 2-3 of 3 ``hobby`` nodes (so any two guests share
    a hobby, and the greedy search never needs to backtrack: Manners'
    ``chosen`` facts and backtracking are left out). Seats are ``seat``
    nodes numbered 1..n in a ``next`` chain; a ``party`` node counts the
    seats filled (Manners' context/count). Two rules, the same in each
    engine::

        assign_first_seat: party {count: 0}, any guest g, seat 1
            -> g -sits-> seat 1, party {count: 1}
        find_seating: s -next-> t, a -sits-> s, a -has-> h, b -has-> h,
            a.sex != b.sex, s {number: $n}, t {number: $m}, party {count: $n},
            no seat y (other than s, t) with b -sits-> y
            -> b -sits-> t, party {count: $m}

    Changing the party count invalidates every other candidate, as Manners'
    context does. CLARC: ``Engine(graph, [grammar]).run()`` (each firing is
    one DSR transaction); CLIPS: ``env.run()`` with RHS ``assert`` and
    ``modify``; experta: ``engine.run()`` with ``declare``/``modify``. The
    CLIPS and experta patterns follow CLARC's compiled join order. experta
    cannot put a TEST inside ``NOT(AND(...))``, so its negation lacks
    "y other than s, t" (it never matters here: b is unseated and t empty
    whenever the rule is considered). Each engine must fire n times and
    leave a valid seating (all seated once, sexes alternate, neighbours
    share a hobby): the check column. Load = putting the facts in with the
    rules defined (CLARC: one transaction); run = the firing loop. Figures
    are the median of up to 3 runs (1 when a run takes over 2 s).

(c) The project's grammars on a stream of DSR changes (``--changes``, default 100k)
    All ``grammars/*.yaml`` compiled into one ``Matcher`` (a file that does
    not load or compile is left out, and named below the table). The graph
    (``--graph-nodes``, default 5k) has 3 nodes of every type the grammars
    name (plus any node a pattern names), their pattern edges with random
    attribute values, and filler: ``filler`` nodes in an RT tree under
    ``world`` with one ``bench_near`` edge each. The graph is generic (no
    ontology). Each change is its own change set: half are grammar edits
    (insert/delete a pattern edge, change one of its attributes, or a node
    attribute a pattern or guard reads, with values from the constants in
    the grammars and ``'', 'hello', 'again', 0, 1, 2.5``), half filler edits
    (node attribute, RT pose, ``bench_near`` insert/delete). Latency per
    change, with ``time.perf_counter_ns``: "edit -> publication" from just
    before the graph call to the moment the matcher's subscriber hears the
    match changes; "commit -> publication" from a probe subscriber called
    first by the graph (right after commit) to that moment, i.e. the
    matcher alone; "whole edit" until the graph call returns. The check
    compares every rule's match set with ``naive_matches`` at 5 points (a
    rule with over 2e6 candidate node assignments is skipped, and said so).

How to read the tables: µs per change is the phase's wall time divided by
its changes; "X/CLARC" is X's time over CLARC's, so above 1 means CLARC is
faster. The targets block at the end evaluates the project's goals from the
figures. On a quiet 2-core machine figures vary by 10-20% between runs; when
other processes compete for the CPUs (the load average at start is printed)
single cells can double, and latency maxima are mostly the scheduler's:
read p50/p99 and ratios, and compare runs on one machine only.
``--profile a|b|c`` runs only CLARC on that workload (a: the first of
``--sizes``, b: the last of ``--guests``, c: at most 20k changes) under
cProfile and prints where the time goes in ``clarc/``.
"""
