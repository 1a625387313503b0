"""``clarc lint``: checks of grammars, the ontology, snapshots and rule tests.

Each check is a small unit in :mod:`clarc.lint.checks` with an id, a
severity and a docstring (with a passing and a failing example) that is its
documentation (``clarc lint --explain ID``).
"""
