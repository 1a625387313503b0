"""The agenda: activations waiting to fire, in a fully deterministic order.

Order: higher ``priority`` first, then the most recent (the match that
appeared last), then rule order (grammar, then position in its file).
Activations of ``for:`` rules wait until the clock reaches their due time
and are withdrawn if their match disappears first.
"""

from __future__ import annotations

import heapq
import itertools
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

from clarc.grammar.model import Rule
from clarc.rete.matcher import MatchInstance


@dataclass(eq=False)
class Activation:
    """A rule instance ready (or waiting, for ``for:``) to fire."""

    rule: Rule
    rule_id: int
    match: MatchInstance
    stamp: int  # recency: larger is more recent
    order: int  # rule order across grammars
    due: float | None = None  # for ``for:`` rules: when it becomes ready
    event: Mapping[str, Any] | None = None  # bindings from an ``on:`` event
    withdrawn: bool = field(default=False, repr=False)

    @property
    def bindings(self) -> dict[str, Any]:
        out = dict(self.match.bindings)
        if self.event:
            out.update(self.event)
        return out

    def sort_key(self) -> tuple[int, int, int]:
        return (-self.rule.priority, -self.stamp, self.order)

    def __repr__(self) -> str:
        extra = f", event={dict(self.event)}" if self.event else ""
        return f"Activation({self.rule.name}, {self.match.names()}{extra})"


AgendaListener = Callable[[str, Activation], None]
"""``listener(event, activation)``: event ``added``, or ``removed`` (withdrawn before it fired)."""


class Agenda:
    def __init__(self) -> None:
        # Told every activation added or withdrawn (clarc run --watch activations); unset it costs a check.
        self.listener: AgendaListener | None = None
        self._ready: list[tuple[tuple[int, int, int], int, Activation]] = []
        self._waiting: list[tuple[float, int, Activation]] = []
        self._by_key: dict[tuple[int, Any], Activation] = {}
        self._events: dict[tuple[int, Any], list[Activation]] = {}  # event activations by match
        self._seq = itertools.count()
        self._live = 0

    def __len__(self) -> int:
        return self._live

    def add(self, act: Activation) -> None:
        if act.event is None:
            self._by_key[(act.rule_id, act.match.key)] = act
        else:
            self._events.setdefault((act.rule_id, act.match.key), []).append(act)
        self._live += 1
        if act.due is not None:
            heapq.heappush(self._waiting, (act.due, next(self._seq), act))
        else:
            heapq.heappush(self._ready, (act.sort_key(), next(self._seq), act))
        if self.listener is not None:
            self.listener("added", act)

    def get(self, rule_id: int, key: Any) -> Activation | None:
        return self._by_key.get((rule_id, key))

    def withdraw(self, rule_id: int, key: Any) -> Activation | None:
        act = self._by_key.pop((rule_id, key), None)
        if act is not None and not act.withdrawn:
            act.withdrawn = True
            self._live -= 1
            if self.listener is not None:
                self.listener("removed", act)
        return act

    def withdraw_rule_events(self, rule_id: int, key: Any) -> None:
        """Event activations whose match disappeared before they fired."""
        for act in self._events.pop((rule_id, key), ()):
            if not act.withdrawn:
                act.withdrawn = True
                self._live -= 1
                if self.listener is not None:
                    self.listener("removed", act)

    def _promote(self, now: float | None) -> None:
        while self._waiting and (now is None or self._waiting[0][0] <= now):
            due, _, act = heapq.heappop(self._waiting)
            if not act.withdrawn:
                heapq.heappush(self._ready, (act.sort_key(), next(self._seq), act))

    def pop(self, now: float | None = None) -> Activation | None:
        """The next activation ready at ``now`` (``None``: ignore due times)."""
        self._promote(now)
        while self._ready:
            _, _, act = heapq.heappop(self._ready)
            if act.withdrawn:
                continue
            act.withdrawn = True
            self._live -= 1
            if act.event is None:
                self._by_key.pop((act.rule_id, act.match.key), None)
            else:
                pending = self._events.get((act.rule_id, act.match.key))
                if pending is not None and act in pending:
                    pending.remove(act)
                    if not pending:
                        del self._events[(act.rule_id, act.match.key)]
            return act
        return None

    def next_due(self) -> float | None:
        """When the earliest waiting activation becomes ready."""
        while self._waiting and self._waiting[0][2].withdrawn:
            heapq.heappop(self._waiting)
        return self._waiting[0][0] if self._waiting else None

    def any_ready(self, now: float | None = None) -> bool:
        """Whether :meth:`pop` would give an activation at ``now``."""
        self._promote(now)
        return any(not a.withdrawn for _, _, a in self._ready)

    def ready(self, now: float | None = None) -> list[Activation]:
        """The ready activations in firing order (without taking them)."""
        self._promote(now)
        return [a for _, _, a in sorted(self._ready, key=lambda x: (x[0], x[1])) if not a.withdrawn]
