"""The PDDL twin of the CGA domain (``asp/cga.lp``), built with unified-planning.

It states the same actions, preconditions and effects as the ASP domain, on
the same lifted state (``asp/lift.lp``'s atoms, read back from clingo), so
that every plan clingo returns can be checked by unified-planning's plan
validator, and so that PDDL planners (Fast Downward, pyperplan) can plan the
same problems as baselines. The ASP domain is the one PELEA plans with; the
twin only checks it and measures it.

What PDDL planners need is stated differently, with the same meaning:

- no negative conditions: each fluent a precondition negates has a positive
  complement ``not_<fluent>`` that every effect keeps in step (pyperplan
  refuses negative preconditions);
- no ``#count``: the skipped items are counted by the one-of fluents
  ``skips0``, ``skips1``, ``skips2`` (two or more), moved on by
  ``skip_item``; ``clinician_ok`` holds unless two items are skipped and the
  clinician not called, so talking and the goal test one fluent (a
  disjunction over pairs of items made Fast Downward's translator time out);
- the order of the items: each item's actions are grounded, and ``ask``
  needs the items before it done, as ``prev/2`` says;
- a saturating counter needs conditional effects, which pyperplan lacks, so
  ``skip_item`` has one grounded variant per counter state
  (``skip_item_<item>_skips0`` ...); :meth:`Twin.translate` picks the variant
  a clingo plan means by counting its skips.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Iterable, Mapping, Sequence

import clingo
from unified_planning.model import FNode, Fluent, InstantaneousAction, Object, Problem, State
from unified_planning.plans import ActionInstance, SequentialPlan
from unified_planning.shortcuts import BoolType, PlanValidator, SequentialSimulator, UserType, get_environment

from clarc.pelea.lift import facts
from clarc.pelea.planner import ASP, Plan, Step

get_environment().credits_stream = None  # no banner on every solve

#: The 0-ary fluents of the domain, by their ASP name, and the twin's name for
#: each (the action ``goodbye`` takes that name, so its fluent is renamed).
FLAGS = {"greeted": "greeted", "introduced": "introduced", "goodbye": "said_goodbye",
         "stored": "stored", "notified": "notified", "present": "present", "called": "called"}

#: The counter states ``skip_item`` is grounded on: (skips before, clinician called).
_SKIP_VARIANTS = {(0, False): "skips0", (0, True): "skips0", (1, False): "skips1",
                  (1, True): "skips1_called", (2, False): "skips2", (2, True): "skips2"}


@dataclass(frozen=True)
class LiftedState:
    """The state at time 0, as ``asp/lift.lp`` hands it to the domain.

    Attributes:
        items: every item of the test and its order.
        done: the items answered or skipped (``done0``); ``skipped`` those skipped.
        heard, silenced, helped: what the patient did on the current item.
        tries: the tries of each item still to do (0 when the DSR does not say).
        flags: the 0-ary fluents that hold, by their ASP name (``present``, ``called``...).
    """

    items: Mapping[str, int]
    done: frozenset[str] = frozenset()
    skipped: frozenset[str] = frozenset()
    heard: frozenset[str] = frozenset()
    silenced: frozenset[str] = frozenset()
    helped: frozenset[str] = frozenset()
    tries: Mapping[str, int] = field(default_factory=dict)
    flags: frozenset[str] = frozenset()

    @property
    def todo(self) -> list[str]:
        """The items still to do, in the protocol's order."""
        return sorted((i for i in self.items if i not in self.done), key=lambda i: self.items[i])

    def prev(self) -> dict[str, list[str]]:
        """The items each item is asked after, as ``prev/2`` in ``asp/cga.lp`` says.

        An item's rank is the number of items to do ordered before it (by
        order, then name); an item follows the one a rank below it.
        """
        todo = self.todo
        # Ties in the order are broken by name, as the domain's rank/2 does.
        rank = {i: sum((self.items[j], j) < (self.items[i], i) for j in todo) for i in todo}
        return {i: [j for j in todo if rank[j] + 1 == rank[i]] for i in todo}


def lifted(g: Any) -> LiftedState:
    """The lifted state of the DSR ``g``: ``asp/lift.lp``'s atoms, read back from clingo."""
    ctl = clingo.Control(["--warn=none"])
    ctl.load(str(ASP / "lift.lp"))
    ctl.add("base", [], "\n".join(facts(g)))
    ctl.ground([("base", [])])
    items: dict[str, int] = {}
    sets: dict[str, set[str]] = {k: set() for k in ("done0", "skipped0", "heard0", "silenced0", "helped0")}
    tries: dict[str, int] = {}
    flags: set[str] = set()
    for a in ctl.symbolic_atoms:
        s = a.symbol
        args = s.arguments
        if s.name == "item" and len(args) == 2:
            items[args[0].string] = args[1].number
        elif s.name in sets:
            sets[s.name].add(args[0].string)
        elif s.name == "tries0":
            tries[args[0].string] = args[1].number
        elif s.name == "flag0":
            flags.add(args[0].string)
        elif s.name in ("present0", "called0"):
            flags.add(s.name[:-1])
    todo = [i for i in items if i not in sets["done0"]]
    return LiftedState(items, frozenset(sets["done0"]), frozenset(sets["skipped0"]),
                       frozenset(sets["heard0"]), frozenset(sets["silenced0"]),
                       frozenset(sets["helped0"]), {i: tries.get(i, 0) for i in todo}, frozenset(flags))


@dataclass(frozen=True)
class _Pair:
    """A fluent and its positive complement ``not_<name>``, kept in step by every effect."""

    yes: Fluent
    no: Fluent

    def __call__(self, *args: Any) -> FNode:
        return self.yes(*args)

    def isnt(self, *args: Any) -> FNode:
        return self.no(*args)

    def to(self, value: bool, *args: Any) -> list[tuple[FNode, bool]]:
        return [(self.yes(*args), value), (self.no(*args), not value)]


class Twin:
    """The twin problem of one lifted state, and the way between its plans and clingo's."""

    def __init__(self, state: LiftedState) -> None:
        self.state = state
        self.problem = Problem("cga")
        self._step_of: dict[str, str] = {}  # UP action name -> the clingo step, e.g. "ask(feeding)"
        self._action_of: dict[tuple[str, tuple[str, ...], str], InstantaneousAction] = {}
        self._atoms: list[tuple[FNode, str]] = []  # fluent -> its ASP atom, for states
        self._build()

    # -- the problem ---------------------------------------------------------------------------

    def _fluent(self, name: str, complement: bool = False, **params: Any) -> Any:
        f = Fluent(name, BoolType(), **params)
        self.problem.add_fluent(f, default_initial_value=False)
        if not complement:
            return f
        no = Fluent(f"not_{name}", BoolType(), **params)
        self.problem.add_fluent(no, default_initial_value=True)
        return _Pair(f, no)

    def _act(self, step: str, args: tuple[str, ...], pre: Iterable[FNode],
             eff: Iterable[tuple[FNode, bool]], variant: str = "") -> None:
        name = "_".join((step, *args, *([variant] if variant else [])))
        a = InstantaneousAction(name)
        for c in pre:
            a.add_precondition(c)
        for f, v in eff:
            a.add_effect(f, v)
        self.problem.add_action(a)
        self._step_of[name] = f"{step}({', '.join(args)})" if args else step
        self._action_of[(step, args, variant)] = a

    def _build(self) -> None:
        st, p = self.state, self.problem
        Item = UserType("Item")
        obj = {name: Object(name, Item) for name in st.items}
        p.add_objects(obj.values())
        flag = {f: self._fluent(name, complement=True) for f, name in FLAGS.items()}
        done, heard, silenced, helped, tries0 = (
            self._fluent(n, complement=True, i=Item) for n in ("done", "heard", "silenced", "helped", "tries0"))
        skipped, tries1, tries2 = (self._fluent(n, i=Item) for n in ("skipped", "tries1", "tries2"))
        skips = [self._fluent(f"skips{n}") for n in range(3)]
        self._atoms += [(skips[n](), f"skips({n})") for n in range(3)]  # the domain's counter too
        clinician_ok = self._fluent("clinician_ok")  # not (two skipped and the clinician not called)

        talk = [flag["present"](), clinician_ok()]  # talking needs the patient and no call pending
        todo = [obj[i] for i in st.todo]
        all_done = [done(o) for o in todo]
        self._act("greet", (), [*talk, flag["greeted"].isnt()], flag["greeted"].to(True))
        self._act("introduce", (), [*talk, flag["greeted"](), flag["introduced"].isnt()],
                  flag["introduced"].to(True))
        self._act("call_back", (), [flag["present"].isnt()], flag["present"].to(True))
        self._act("call_clinician", (), [flag["called"].isnt(), skips[2]()],
                  [*flag["called"].to(True), (clinician_ok(), True)])
        self._act("goodbye", (), [*talk, *all_done, flag["goodbye"].isnt()], flag["goodbye"].to(True))
        self._act("store_results", (), [flag["goodbye"](), flag["stored"].isnt()], flag["stored"].to(True))
        self._act("notify_clinician", (), [flag["stored"](), flag["notified"].isnt()],
                  flag["notified"].to(True))

        prev = st.prev()
        for name in st.todo:
            o, args = obj[name], (name,)
            mine = [done.isnt(o)]  # nothing is done to a finished item
            # A finished item's fluents stop there (cga.lp's changed/2 on done).
            finish = [*done.to(True, o), *tries0.to(False, o), (tries1(o), False), (tries2(o), False),
                      *heard.to(False, o), *silenced.to(False, o), *helped.to(False, o)]
            self._act("ask", args, [*talk, *mine, flag["introduced"](), tries0(o),
                                    *(done(obj[j]) for j in prev[name])],
                      [*tries0.to(False, o), (tries1(o), True), *heard.to(True, o)])
            self._act("repeat_options", args, [*talk, *mine, tries1(o), silenced(o)],
                      [(tries1(o), False), (tries2(o), True), *silenced.to(False, o), *heard.to(True, o)])
            self._act("describe_options", args, [*talk, *mine, helped(o)],
                      [*heard.to(True, o), *helped.to(False, o)])
            self._act("repeat_question", args, [*talk, *mine, tries0.isnt(o), heard.isnt(o),
                                                silenced.isnt(o), helped.isnt(o)], heard.to(True, o))
            self._act("record_answer", args, [*talk, *mine, heard(o)], finish)
            skip = [*mine, tries2(o), silenced(o)]
            skip_eff = [*finish, (skipped(o), True)]
            self._act("skip_item", args, [*skip, skips[0]()],
                      [*skip_eff, (skips[0](), False), (skips[1](), True)], "skips0")
            self._act("skip_item", args, [*skip, skips[1](), flag["called"].isnt()],
                      [*skip_eff, (skips[1](), False), (skips[2](), True), (clinician_ok(), False)],
                      "skips1")
            self._act("skip_item", args, [*skip, skips[1](), flag["called"]()],
                      [*skip_eff, (skips[1](), False), (skips[2](), True)], "skips1_called")
            self._act("skip_item", args, [*skip, skips[2]()], skip_eff, "skips2")

        for f, pair in flag.items():
            self._init(pair, f in st.flags)
            self._atoms.append((pair(), f))
        for name, o in obj.items():
            t = st.tries.get(name)
            for pair, holds in ((done, name in st.done), (heard, name in st.heard),
                                (silenced, name in st.silenced), (helped, name in st.helped),
                                (tries0, t == 0)):
                self._init(pair, holds, o)
            p.set_initial_value(skipped(o), name in st.skipped)
            p.set_initial_value(tries1(o), t == 1)
            p.set_initial_value(tries2(o), t == 2)
            q = clingo.String(name)
            self._atoms += [(done(o), f"done({q})"), (skipped(o), f"skipped({q})"),
                            (heard(o), f"heard({q})"), (silenced(o), f"silenced({q})"),
                            (helped(o), f"helped({q})"), (tries0(o), f"tries({q},0)"),
                            (tries1(o), f"tries({q},1)"), (tries2(o), f"tries({q},2)")]
        n = self._skips()
        for k, f in enumerate(skips):
            p.set_initial_value(f(), k == n)
        p.set_initial_value(clinician_ok(), n < 2 or "called" in st.flags)

        p.add_goal(flag["notified"]())
        for c in all_done:
            p.add_goal(c)
        p.add_goal(clinician_ok())

    def _init(self, pair: _Pair, value: bool, *args: Any) -> None:
        self.problem.set_initial_value(pair(*args), value)
        self.problem.set_initial_value(pair.isnt(*args), not value)

    def _skips(self) -> int:
        return min(len(self.state.skipped), 2)

    # -- plans both ways -------------------------------------------------------------------------

    def translate(self, steps: Sequence[Step]) -> SequentialPlan:
        """A clingo plan as a plan of the twin (``skip_item`` mapped to its counter variant).

        Raises:
            KeyError: a step names no action of the twin (e.g. an item already done).
        """
        skips, called = self._skips(), "called" in self.state.flags
        actions = []
        for s in steps:
            variant = ""
            if s.name == "skip_item":
                variant = _SKIP_VARIANTS[(skips, called)]
                skips = min(skips + 1, 2)
            elif s.name == "call_clinician":
                called = True
            try:
                actions.append(ActionInstance(self._action_of[(s.name, tuple(s.args), variant)]))
            except KeyError:
                raise KeyError(f"step {s.t} '{s}' is no action of the twin") from None
        return SequentialPlan(actions)

    def steps(self, plan: SequentialPlan) -> list[str]:
        """A plan of the twin (e.g. a baseline planner's) in clingo's notation."""
        return [self._step_of[a.action.name] for a in plan.actions]

    def validate(self, plan: SequentialPlan) -> tuple[bool, str]:
        """Whether unified-planning's validator accepts ``plan`` (and why not)."""
        with PlanValidator(problem_kind=self.problem.kind) as v:
            result = v.validate(self.problem, plan)
        return result.status.name == "VALID", str(result.reason or result.log_messages or "")

    def trace(self, plan: SequentialPlan) -> list[frozenset[str]]:
        """The states ``plan`` goes through, as ASP atoms (comparable with :attr:`Plan.states`)."""
        with SequentialSimulator(self.problem) as sim:
            state = sim.get_initial_state()
            out = [self._holding(state)]
            for a in plan.actions:
                state = sim.apply(state, a)
                if state is None:
                    break
                out.append(self._holding(state))
        return out

    def _holding(self, state: State) -> frozenset[str]:
        return frozenset(atom for f, atom in self._atoms if state.get_value(f).is_true())


def twin(g: Any) -> Twin:
    """The twin of the DSR ``g``, on the state the ASP domain plans from."""
    return Twin(lifted(g))


def problem(g: Any) -> Problem:
    """The planning problem of the DSR ``g``, as the ASP domain sees it."""
    return twin(g).problem


def validate(g: Any, plan: Plan) -> tuple[bool, str]:
    """Whether unified-planning's validator accepts clingo's ``plan`` for ``g`` (and why not)."""
    tw = twin(g)
    try:
        up_plan = tw.translate(plan.steps)
    except KeyError as e:
        return False, str(e.args[0])
    return tw.validate(up_plan)
