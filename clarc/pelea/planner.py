"""Decision Support: plans for the CGA test with clingo's multi-shot solving.

The lifted state (:mod:`clarc.pelea.lift` + ``asp/lift.lp``) and the domain
(``asp/cga.lp``) are grounded once (``base``); then step ``t`` and its check
are added for t = 1, 2, ... with the external ``query(t)`` switched on only
for the horizon being tried (as clingo's ``examples/clingo/multishot/inc.py``
does), starting at a lower bound computed from the state. Each (re)plan uses
a fresh ``Control``. Solving runs asynchronously with a time limit.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import clingo

from clarc.errors import ClarcError
from clarc.pelea.lift import facts, vocabulary
from clarc.resources import package_dir

ASP = package_dir("asp")
"""The package's planning programs (a project may give its own folder: ``asp_dir``)."""


class PlanningError(ClarcError, RuntimeError):
    """No plan: the domain is unsatisfiable from this state, malformed, or out of time."""


@dataclass(frozen=True)
class Step:
    t: int
    name: str
    args: tuple[str, ...] = ()

    def __str__(self) -> str:
        return f"{self.name}({', '.join(self.args)})" if self.args else self.name

    def to_json(self) -> dict[str, Any]:
        return {"t": self.t, "action": self.name, "args": list(self.args)}


@dataclass(frozen=True)
class Plan:
    """The steps, and the state the plan expects before step 1 and after each step.

    ``states[0]`` is the lifted state planned from; ``states[k]`` the fluents
    expected once step ``k`` (1-based) has had its effects. Monitoring
    compares what it observes with these.
    """

    steps: tuple[Step, ...]
    horizon: int
    seconds: float
    stats: dict[str, Any] = field(default_factory=dict)
    states: tuple[frozenset[str], ...] = ()

    def __len__(self) -> int:
        return len(self.steps)

    def names(self) -> list[str]:
        return [str(s) for s in self.steps]


def _lower_bound(ctl: clingo.Control) -> int:
    """The fewest steps any plan needs from the lifted state (``lb/1`` of the domain)."""
    for a in ctl.symbolic_atoms.by_signature("lb", 1):
        return max(1, a.symbol.arguments[0].number)
    return 1


def plan(g: Any, *, old: Plan | None = None, max_horizon: int = 2000, timeout: float = 10.0,
         asp_dir: Path = ASP, domain: str | None = None) -> Plan:
    """Plan from the DSR ``g`` until the goals hold.

    Args:
        old: the previous plan; the new one keeps as much of it as it can.
        domain: the planning domain in ``asp_dir``; by default the test's
            (:func:`domain_of`: ``cga.lp``, or ``gug.lp`` for a timed test).

    Raises:
        PlanningError: unsatisfiable up to ``max_horizon``, malformed, or timed out;
            the message names the goals that could not be reached.
    """
    t0 = time.perf_counter()
    domain = domain or domain_of(g)
    lifted = facts(g, vocabulary(asp_dir / "lift.lp"))
    program = "\n".join(lifted)
    if old is not None:
        program += "\n" + "\n".join(f"old({_term(s)},{s.t})." for s in old.steps)
    deadline = t0 + timeout
    slack, start = SLACK, 1
    while True:
        found = _solve(program, asp_dir, domain, slack, max_horizon, deadline, timeout)
        if isinstance(found, Plan):
            return Plan(found.steps, found.horizon, time.perf_counter() - t0,
                        {**found.stats, "slack": slack}, found.states)
        start = found
        if start + slack >= max_horizon:
            raise PlanningError(f"no plan within {max_horizon} steps: {_unreachable(lifted, asp_dir)}")
        slack *= 4  # the windows were too narrow for this state: widen them


SLACK = 3  # steps a plan may take beyond the lower bound before the windows are widened


def _solve(program: str, asp_dir: Path, domain: str, slack: int, max_horizon: int, deadline: float,
           timeout: float) -> "Plan | int":
    """A plan with horizons lb .. lb + slack, or the lower bound when none fits."""
    ctl, messages = _control(asp_dir, slack, domain)
    ctl.add("base", [], program)
    _ground(ctl, messages, [("base", [])], asp_dir / domain)
    start = min(_lower_bound(ctl), max_horizon)
    # Steps 1..lb in one ground call (much cheaper than one call per step).
    steps = [part for k in range(1, start + 1)
             for part in (("step", [clingo.Number(k)]), ("check", [clingo.Number(k)]))]
    _ground(ctl, messages, steps, asp_dir / domain)
    for t in range(start, min(start + slack, max_horizon) + 1):
        if t > start:
            _ground(ctl, messages, [("step", [clingo.Number(t)]), ("check", [clingo.Number(t)])],
                    asp_dir / domain)
        ctl.assign_external(clingo.Function("query", [clingo.Number(t)]), True)
        found: list[list[clingo.Symbol]] = []
        with ctl.solve(on_model=lambda m: found.append(m.symbols(shown=True)), async_=True) as h:
            if not h.wait(max(0.0, deadline - time.perf_counter())):
                h.cancel()
                raise PlanningError(f"no plan within {timeout:g} s (horizon {t} reached)")
            result = h.get()
        if result.satisfiable and found:
            best = found[-1]  # the last model is the optimal one
            return Plan(_steps(best), t, 0.0, {"horizon_start": start, "models": len(found)},
                        _states(best, t))
        ctl.release_external(clingo.Function("query", [clingo.Number(t)]))
    return start


def _term(s: Step) -> str:
    return f"{s.name}({','.join(s.args)})" if s.args else s.name


def _steps(symbols: list[clingo.Symbol]) -> tuple[Step, ...]:
    out = []
    for sym in symbols:
        if sym.name == "occurs" and len(sym.arguments) == 2:
            action, t = sym.arguments
            args = tuple(str(a).strip('"') for a in action.arguments)
            out.append(Step(t.number, action.name, args))
    return tuple(sorted(out, key=lambda s: s.t))


def _states(symbols: list[clingo.Symbol], horizon: int) -> tuple[frozenset[str], ...]:
    """The fluents at each step. The domain grounds an item's fluents only in
    the item's window; outside it they keep their value, so an item absent at
    step t has the fluents it had at t - 1."""
    by_t: list[dict[str | None, set[str]]] = [{} for _ in range(horizon + 1)]
    for sym in symbols:
        if sym.name == "holds" and len(sym.arguments) == 2:
            t = sym.arguments[1].number
            if 0 <= t <= horizon:
                f = sym.arguments[0]
                item = f.arguments[0].string if f.arguments and f.arguments[0].type == \
                    clingo.SymbolType.String else None
                by_t[t].setdefault(item, set()).add(str(f))
    for t in range(1, horizon + 1):
        for item, fluents in by_t[t - 1].items():
            if item is not None and item not in by_t[t]:
                by_t[t][item] = fluents
    return tuple(frozenset().union(*d.values()) for d in by_t)


def _ground(ctl: clingo.Control, messages: list[str], parts: list[Any], domain: Path) -> None:
    try:
        ctl.ground(parts)
    except RuntimeError as e:
        raise PlanningError(f"the planning domain {domain} does not ground: "
                            f"{messages[-1] if messages else e}") from e


def _control(asp_dir: Path, slack: int = SLACK,
             domain: str = "cga.lp") -> tuple[clingo.Control, list[str]]:
    """A fresh Control with the programs loaded, and the list clingo's messages
    (with their file:line) are logged to."""
    messages: list[str] = []
    ctl = clingo.Control(["--warn=none", "--opt-strategy=usc", "-c", f"slack={slack}"],
                         logger=lambda code, msg: messages.append(msg.strip()))
    try:
        ctl.load(str(asp_dir / "lift.lp"))
        ctl.load(str(asp_dir / domain))
    except RuntimeError as e:
        where = "; ".join(messages) or str(e)
        raise PlanningError(f"the planning domain in {asp_dir} does not load: {where}") from e
    return ctl, messages


def domain_of(g: Any) -> str:
    """The planning domain of the DSR's test: ``gug.lp`` for a timed test, else ``cga.lp``."""
    for n in g.get_nodes_by_type("test"):
        if n.attrs.get("kind") == "timed":
            return "gug.lp"
    return "cga.lp"


def observe(g: Any, *, asp_dir: Path = ASP, domain: str | None = None) -> frozenset[str]:
    """The fluents that hold in the DSR now (the planning model's state 0):
    ``lift.lp`` and the domain's state file (``cga_state.lp``), not the domain."""
    ctl, messages = _control(asp_dir, domain=(domain or domain_of(g)).replace(".lp", "_state.lp"))
    ctl.add("base", [], "\n".join(facts(g, vocabulary(asp_dir / "lift.lp"))))
    _ground(ctl, messages, [("base", [])], asp_dir / "lift.lp")
    return frozenset(str(a.symbol.arguments[0]) for a in ctl.symbolic_atoms.by_signature("holds", 2)
                     if a.symbol.arguments[1].number == 0)


def _unreachable(lifted: list[str], asp_dir: Path) -> str:
    """Name the goals not reached, and what stands between the state and them."""
    ctl = clingo.Control(["--warn=none"])
    ctl.load(str(asp_dir / "lift.lp"))
    ctl.add("base", [], "\n".join(lifted))
    ctl.ground([("base", [])])
    atoms = ctl.symbolic_atoms
    items = {s.symbol.arguments[0].string for s in atoms.by_signature("item", 2)}
    done = {s.symbol.arguments[0].string for s in atoms.by_signature("done0", 1)}
    flags = {s.symbol.arguments[0].string for s in atoms.by_signature("flag0", 1)}
    goals = []
    if items - done:
        goals.append(f"'every item answered or skipped' ({len(items - done)} of {len(items)} left: "
                     f"{', '.join(sorted(items - done))})")
    if "notified" not in flags:
        goals.append("'the clinician notified' (after goodbye and the results stored)")
    if not goals:
        return "the goals hold already, yet the domain finds no plan: the domain is inconsistent"
    return "cannot reach " + " and ".join(goals) + " from this state"
