"""The PDDL twin of the CGA domain (``asp/cga.lp``), built with unified-planning.

It states the same actions, preconditions and effects as the ASP domain, on
the same lifted state, so that every plan clingo returns can be checked by
unified-planning's plan validator (and, later, given to PDDL planners as
baselines). The ASP domain is the one PELEA plans with; this twin only
checks it.
"""

from __future__ import annotations

from typing import Any

import clingo
from unified_planning.model import Fluent, InstantaneousAction, Object, Problem
from unified_planning.plans import ActionInstance, SequentialPlan
from unified_planning.shortcuts import And, BoolType, Not, PlanValidator, UserType, get_environment

from clarc.pelea.lift import facts
from clarc.pelea.planner import ASP, Plan

get_environment().credits_stream = None  # no banner on every solve

FLAGS = ("greeted", "introduced", "goodbye", "stored", "notified", "present", "called")


def _lifted(g: Any) -> dict[str, Any]:
    """The lifted state (asp/lift.lp's output), read back from clingo."""
    ctl = clingo.Control(["--warn=none"])
    ctl.load(str(ASP / "lift.lp"))
    ctl.add("base", [], "\n".join(facts(g)))
    ctl.ground([("base", [])])
    state: dict[str, Any] = {"items": {}, "done": set(), "skipped": set(), "silenced": set(),
                             "tries": {}, "flags": set()}
    for a in ctl.symbolic_atoms:
        s = a.symbol
        args = s.arguments
        if s.name == "item":
            state["items"][args[0].string] = args[1].number
        elif s.name in ("done0", "skipped0", "silenced0"):
            state[s.name[:-1]].add(args[0].string)
        elif s.name == "tries0":
            state["tries"][args[0].string] = args[1].number
        elif s.name == "flag0":
            state["flags"].add(args[0].string)
        elif s.name in ("present0", "called0"):
            state["flags"].add(s.name[:-1])
    return state


def problem(g: Any) -> Problem:
    """The planning problem of the DSR ``g``, as the ASP domain sees it."""
    st = _lifted(g)
    Item = UserType("Item")
    items = {name: Object(name, Item) for name in st["items"]}
    flag = {f: Fluent(f"flag_{f}", BoolType()) for f in FLAGS}  # names apart from the actions'
    done = Fluent("done", BoolType(), i=Item)
    skipped = Fluent("skipped", BoolType(), i=Item)
    silenced = Fluent("silenced", BoolType(), i=Item)
    tries = [Fluent(f"tries{n}", BoolType(), i=Item) for n in range(3)]
    p = Problem("cga")
    for f in (*flag.values(), done, skipped, silenced, *tries):
        p.add_fluent(f, default_initial_value=False)
    p.add_objects(items.values())

    def act(name: str, pre: list[Any], eff: list[tuple[Any, bool]], **params: Any) -> InstantaneousAction:
        a = InstantaneousAction(name, **params)
        for c in pre:
            a.add_precondition(c)
        for f, v in eff:
            a.add_effect(f, v)
        p.add_action(a)
        return a

    def skipped_two() -> Any:
        names = list(items)
        pairs = [And(skipped(items[x]), skipped(items[y])) for i, x in enumerate(names)
                 for y in names[i + 1:]]
        from unified_planning.shortcuts import Or
        return Or(*pairs) if pairs else Or()

    clinician_ok = Not(And(skipped_two(), Not(flag["called"])))
    act("greet", [flag["present"], Not(flag["greeted"]), clinician_ok], [(flag["greeted"], True)])
    act("introduce", [flag["present"], flag["greeted"], Not(flag["introduced"]), clinician_ok],
        [(flag["introduced"], True)])
    act("call_back", [Not(flag["present"])], [(flag["present"], True)])
    act("call_clinician", [Not(flag["called"]), skipped_two()], [(flag["called"], True)])
    all_done = And(*[done(o) for o in items.values()])
    act("goodbye", [flag["present"], all_done, Not(flag["goodbye"]), clinician_ok],
        [(flag["goodbye"], True)])
    act("store_results", [flag["goodbye"], Not(flag["stored"])], [(flag["stored"], True)])
    act("notify_clinician", [flag["stored"], Not(flag["notified"])], [(flag["notified"], True)])
    # Item actions are grounded per item: asking needs the earlier items done.
    for name, o in items.items():
        earlier = [done(items[n]) for n, order in st["items"].items() if order < st["items"][name]]
        base = [flag["present"], Not(done(o)), clinician_ok]
        act(f"ask_{name}", base + [flag["introduced"], tries[0](o), *earlier],
            [(tries[0](o), False), (tries[1](o), True)])
        act(f"repeat_options_{name}", base + [tries[1](o)],
            [(tries[1](o), False), (tries[2](o), True), (silenced(o), False)])
        act(f"record_answer_{name}", base + [Not(tries[0](o)), Not(silenced(o))], [(done(o), True)])
        act(f"skip_item_{name}", [Not(done(o)), tries[2](o), silenced(o)],
            [(done(o), True), (skipped(o), True), (silenced(o), False)])
    for f in st["flags"]:
        if f in flag:
            p.set_initial_value(flag[f], True)
    for name, o in items.items():
        if name in st["done"]:
            p.set_initial_value(done(o), True)
        if name in st["skipped"]:
            p.set_initial_value(skipped(o), True)
        if name in st["silenced"]:
            p.set_initial_value(silenced(o), True)
        if name not in st["done"]:
            p.set_initial_value(tries[min(st["tries"].get(name, 0), 2)](o), True)
    p.add_goal(flag["notified"])
    p.add_goal(all_done)
    p.add_goal(clinician_ok)
    return p


def validate(g: Any, plan: Plan) -> tuple[bool, str]:
    """Whether unified-planning's validator accepts ``plan`` for ``g`` (and why not)."""
    prob = problem(g)
    actions = []
    for s in plan.steps:
        name = f"{s.name}_{s.args[0]}" if s.args else s.name
        actions.append(ActionInstance(prob.action(name)))
    with PlanValidator(problem_kind=prob.kind) as v:
        result = v.validate(prob, SequentialPlan(actions))
    return result.status.name == "VALID", str(result.reason or result.log_messages or "")
