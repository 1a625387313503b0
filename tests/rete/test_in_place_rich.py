"""Updates in place under the CLIPS oracle's richer rules (several negated conjunctions,
guards with type errors, negated node attributes, attribute removal, multi-edit change
sets): the same matches and published changes as retracting and asserting."""

from __future__ import annotations

import hypothesis.strategies as st
from hypothesis import HealthCheck, given, note, settings

from tests.rete.test_clips_oracle import apply_rich, one_rule, rich_change, rich_rules, rich_seeds
from tests.rete.test_differential import seeded_graph
from tests.rete.test_in_place_updates import both, match_set, published, stands_on_current_elements


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(rich_rules(), min_size=1, max_size=3),
       st.lists(rich_change, min_size=1, max_size=25), rich_seeds)
def test_rich_rules_update_in_place_as_retract_and_assert(grammars: list[str], changes: list,
                                                          seed: tuple) -> None:
    rules_ = [one_rule(text.replace("name: r", f"name: r{i}")) for i, text in enumerate(grammars)]
    for text in grammars:
        note(text)
    g = seeded_graph(seed)
    fast, ref = both(rules_, g)
    fast_log, ref_log = published(fast), published(ref)
    for c in changes:
        apply_rich(g, c)
        assert fast_log == ref_log, f"after {c}"
        for i in range(len(rules_)):
            assert match_set(fast, i) == match_set(ref, i)
        stands_on_current_elements(fast, g)
