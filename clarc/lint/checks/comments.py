"""C901: the disable comments themselves (their problems are found by :mod:`clarc.lint.linter`)."""

from __future__ import annotations

from clarc.lint.checks.base import Check
from clarc.lint.diagnostics import WARNING


class DisableComment(Check):
    """A disable comment that names an unknown check, cannot be read, or turns nothing off.

    ``# clarc: disable=CODE`` turns checks off on its line,
    ``# clarc: disable-next-line=CODE`` on the next one and
    ``# clarc: disable-file=CODE`` in the whole file (``# noqa: CODE`` is
    the same as ``disable``). Codes are separated by commas, a reason may
    follow after ``--``. A ``# clarc:`` comment that turns off a check of
    the file's own (not a project-wide one such as C401) that reported
    nothing there is stale: remove it. (This is known only when the
    project has an ontology, so that every such check ran.)

    Passing::

        before: ["robot -lost-> person"]   # clarc: disable=C402 -- written by the planner

    Failing::

        before: ["robot -lost-> person"]   # clarc: disable=C042      # no such check
        before: ["robot -is_not-> speaking"]   # clarc: disable=C203  # stale: no unknown attribute here
    """

    # Its problems come from the linter (clarc.lint.linter), which knows the checks
    # and what each comment turned off: the check itself looks at nothing.
    code, name, severity, scope = "C901", "disable-comment", WARNING, "project"
